# The output formats (drivers/result/format.c) and the HTML report
# (drivers/result/report.c) of mdq-calibrate and mdq-emit.

# URDF rpy and ROS quaternion order against Eigen on 1000 random rotations + gimbal lock.
add_executable(test_format_eigen test_format_eigen.cpp)
target_link_libraries(test_format_eigen PRIVATE mdqresult mdq Eigen3::Eigen)
add_test(NAME test_format_eigen COMMAND test_format_eigen)

# Every --format of mdq-calibrate (and mdq-emit) parsed back, frames, refusals.
add_test(NAME test_format_cli
         COMMAND ${MDQ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_format.py
                 $<TARGET_FILE:mdq-calibrate> ${CMAKE_SOURCE_DIR}
                 $<TARGET_FILE:mdq-emit> $<TARGET_FILE:mdqd> $<TARGET_FILE:mdq-sim>)

# --report: parses as HTML, SVGs as XML, carries the numbers; opened in headless chromium
# (scripts/install-deps): page loaded, every plot laid out and drawn, no console message.
# No chromium is a failure, not a skip.
add_test(NAME test_report
         COMMAND ${MDQ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_report.py
                 $<TARGET_FILE:mdq-calibrate> ${CMAKE_SOURCE_DIR})
add_test(NAME test_report_render
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_report_render.sh
                 $<TARGET_FILE:mdq-calibrate> ${CMAKE_SOURCE_DIR})
set_tests_properties(test_report_render PROPERTIES TIMEOUT 240)
