# Vision front end (issue 5): rendered-image checks of tools/common/tagrender + tagdetect,
# and mdq-detect / mdq-board / scripts/join-csv / mdq-calibrate end to end.
add_executable(test_detect_render ${CMAKE_CURRENT_SOURCE_DIR}/test_detect_render.cpp)
target_link_libraries(test_detect_render PRIVATE mdqvision)
target_compile_definitions(test_detect_render PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_detect_render COMMAND test_detect_render)
set_tests_properties(test_detect_render PROPERTIES TIMEOUT 120)

add_executable(test_detect_gen ${CMAKE_CURRENT_SOURCE_DIR}/test_detect_gen.cpp)
target_link_libraries(test_detect_gen PRIVATE mdqvision)

find_program(MDQ_PYTHON3 python3 REQUIRED)
add_test(NAME test_detect_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_detect_cli.sh
                 $<TARGET_FILE:mdq-detect> $<TARGET_FILE:mdq-board> $<TARGET_FILE:test_detect_gen>
                 $<TARGET_FILE:mdq-calibrate> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/detect_cli)
set_tests_properties(test_detect_cli PROPERTIES TIMEOUT 120)
