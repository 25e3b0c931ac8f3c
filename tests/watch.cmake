# mdq-emit --watch under tmux (live udpm:// in a network namespace the test makes) and
# mdq-emit --channel MDQ_STATUS against mdqd's own summary. About 20 s; every wait in it
# polls for content (up to 60 s each), so a loaded machine stretches it: a generous timeout.
add_test(NAME test_emit_watch
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/test_emit_watch.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples)
set_tests_properties(test_emit_watch PROPERTIES TIMEOUT 300)
# What the view and the status report make of the messages (tools/emit_watch.c included).
mdq_c_test(test_emit_watch_model test_emit_watch_model.c ${CMAKE_SOURCE_DIR}/tools/emit_drift.c
           ${CMAKE_SOURCE_DIR}/tools/emit_axis.c ${CMAKE_SOURCE_DIR}/tools/emit_table.c)
target_link_libraries(test_emit_watch_model PRIVATE mdqd_core)
target_include_directories(test_emit_watch_model PRIVATE ${CMAKE_SOURCE_DIR}/tools
                           ${CMAKE_SOURCE_DIR}/drivers/mdqd)
set_target_properties(test_emit_watch_model PROPERTIES C_STANDARD 99 LINKER_LANGUAGE CXX)
# mdq-emit's calibration_axis_t view (tools/emit_axis.c included) and its per-calibration table.
mdq_c_test(test_emit_axis test_emit_axis.c ${CMAKE_SOURCE_DIR}/tools/emit_table.c)
target_link_libraries(test_emit_axis PRIVATE mdqd_core) # mdqd_wire_calibration_axis
target_include_directories(test_emit_axis PRIVATE ${CMAKE_SOURCE_DIR}/tools
                           ${CMAKE_SOURCE_DIR}/drivers/mdqd)
set_target_properties(test_emit_axis PROPERTIES C_STANDARD 99 LINKER_LANGUAGE CXX)
