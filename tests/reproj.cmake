# Issue 14.3: --method reprojection (drivers/vision/reproj.h).
add_executable(test_reproj ${CMAKE_CURRENT_SOURCE_DIR}/test_reproj.cpp)
target_link_libraries(test_reproj PRIVATE mdqreproj mdqvision)
target_compile_options(test_reproj PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(test_reproj PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_reproj COMMAND test_reproj)
set_tests_properties(test_reproj PROPERTIES TIMEOUT 120)
