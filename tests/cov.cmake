# The board pose covariance (board.h POSE COVARIANCE) calibrated on rendered
# images at 0.3-2 m, tilts 0-60 deg (RMS of error / predicted sigma per axis in [0.7, 1.4]).
add_executable(test_detect_cov ${CMAKE_CURRENT_SOURCE_DIR}/test_detect_cov.cpp)
target_link_libraries(test_detect_cov PRIVATE mdqvision)
target_compile_options(test_detect_cov PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(test_detect_cov PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_detect_cov COMMAND test_detect_cov)
set_tests_properties(test_detect_cov PROPERTIES TIMEOUT 300)  # ~40 s; 120 s was hit at load 8
