# Vision front end: rendered-image checks of drivers/vision/tagrender + tagdetect,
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

# End to end through the daemon: rendered stations -> mdq-detect (LCM log) -> a merged log
# with the robot's fs100_pose_t (make_station_log) -> mdqd --lcm-url file:// -> X vs truth.
add_executable(make_station_log ${CMAKE_CURRENT_SOURCE_DIR}/make_station_log.c)
target_link_libraries(make_station_log PRIVATE mdqevlog mdqlcm mdq m)
target_include_directories(make_station_log PRIVATE ${CMAKE_SOURCE_DIR}/lib)
set_target_properties(make_station_log PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_compile_options(make_station_log PRIVATE -Wall -Wextra -Werror)
add_test(NAME test_detect_mdqd
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_detect_mdqd.sh
                 $<TARGET_FILE:mdq-detect> $<TARGET_FILE:test_detect_gen>
                 $<TARGET_FILE:make_station_log> $<TARGET_FILE:mdqd> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/detect_mdqd)
set_tests_properties(test_detect_mdqd PROPERTIES TIMEOUT 120 LABELS integration)

# Single-tag poses over family x size x distance x tilt with blur, noise and
# JPEG; accuracy scaled with tag size and distance, ambiguous views refused.
add_executable(test_detect_single ${CMAKE_CURRENT_SOURCE_DIR}/test_detect_single.cpp)
target_link_libraries(test_detect_single PRIVATE mdqvision)
target_compile_definitions(test_detect_single PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_detect_single COMMAND test_detect_single)
set_tests_properties(test_detect_single PROPERTIES TIMEOUT 300)

# mdq-verify on rendered held-out stations: consistent, 0.3 deg / 1 mm off, bad inputs,
# --json, the overlay's markers (test_verify_png).
add_executable(test_verify_png ${CMAKE_CURRENT_SOURCE_DIR}/test_verify_png.cpp)
target_link_libraries(test_verify_png PRIVATE opencv_core opencv_imgcodecs)
add_test(NAME test_verify_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_verify_cli.sh
                 $<TARGET_FILE:mdq-verify> $<TARGET_FILE:mdq-detect> $<TARGET_FILE:test_detect_gen>
                 $<TARGET_FILE:mdq-calibrate> $<TARGET_FILE:test_verify_png> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/verify_cli)
set_tests_properties(test_verify_cli PROPERTIES TIMEOUT 600)
# mdq-verify against a --scale estimate calibration of a 98.5 % print: consistent with its
# camera_scale, flagged without it (calfile.h).
add_test(NAME test_verify_scale
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_verify_scale.sh
                 $<TARGET_FILE:mdq-verify> $<TARGET_FILE:mdq-detect> $<TARGET_FILE:test_detect_gen>
                 $<TARGET_FILE:mdq-calibrate> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/verify_scale)

# The rule without images: chi-square quantiles, both setups' prediction, false-alarm rate
# of draws from the model in three regimes, a calibration 0.3 deg / 1 mm off.
add_executable(test_verify_model ${CMAKE_CURRENT_SOURCE_DIR}/test_verify_model.cpp)
target_link_libraries(test_verify_model PRIVATE mdqverify)
add_test(NAME test_verify_model COMMAND test_verify_model)
set_tests_properties(test_verify_model PROPERTIES TIMEOUT 120)

# Tags the decimated quad search loses on a far, steep board (kalibrgrid.h MISSING TAGS).
add_executable(test_detect_far ${CMAKE_CURRENT_SOURCE_DIR}/test_detect_far.cpp)
target_link_libraries(test_detect_far PRIVATE mdqvision)
target_compile_options(test_detect_far PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(test_detect_far PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_detect_far COMMAND test_detect_far)
set_tests_properties(test_detect_far PROPERTIES TIMEOUT 120)
