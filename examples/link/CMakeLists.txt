# Two programs built against an INSTALLED mdq with find_package:
#   cmake -S examples/link -B /tmp/link -DCMAKE_PREFIX_PATH=/usr/local && cmake --build /tmp/link
#   /tmp/link/calibrate --units m examples/jhu_pairs.csv | /tmp/link/calibration_msg
cmake_minimum_required(VERSION 3.16)
project(mdq_link_example C)
find_package(mdq 0.1 REQUIRED)

add_executable(calibrate calibrate.c)
target_link_libraries(calibrate PRIVATE mdq::mdq)              # libmdq.so.0

add_executable(calibrate_static calibrate.c)
target_link_libraries(calibrate_static PRIVATE mdq::mdq_static)  # libmdq.a (no heap, libm only)

add_executable(calibration_msg calibration_msg.c)
target_link_libraries(calibration_msg PRIVATE mdq::lcmtypes)   # libmdqlcm.a + liblcm
