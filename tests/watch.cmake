# mdq-emit --watch under tmux (live udpm:// in a network namespace the test makes) and
# mdq-emit --channel MDQ_STATUS against mdqd's own summary (issue 12.5).
add_test(NAME test_emit_watch
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/test_emit_watch.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples)
set_tests_properties(test_emit_watch PROPERTIES TIMEOUT 120)
