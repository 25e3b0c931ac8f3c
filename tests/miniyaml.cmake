# drivers/vision/miniyaml.c: the bounded YAML subset reader of the board / intrinsics files.
mdq_c_test(test_miniyaml ${CMAKE_CURRENT_SOURCE_DIR}/test_miniyaml.c
           ${CMAKE_SOURCE_DIR}/drivers/vision/miniyaml.c)
target_include_directories(test_miniyaml PRIVATE ${CMAKE_SOURCE_DIR}/drivers/vision)
set_target_properties(test_miniyaml PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(test_miniyaml PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(test_miniyaml PRIVATE MDQ_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
