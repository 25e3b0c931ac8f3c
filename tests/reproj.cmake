# --method reprojection (drivers/vision/reproj.h).
add_executable(test_reproj ${CMAKE_CURRENT_SOURCE_DIR}/test_reproj.cpp)
target_link_libraries(test_reproj PRIVATE mdqreproj mdqvision)
target_compile_options(test_reproj PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(test_reproj PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_reproj COMMAND test_reproj)
set_tests_properties(test_reproj PROPERTIES TIMEOUT 120)

# mdq-detect --corners -> join-csv -> mdq-calibrate --method reprojection, and bad corners
# files (one-line errors or flagged stations).
add_test(NAME test_reproj_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_reproj_cli.sh
                 $<TARGET_FILE:mdq-detect> $<TARGET_FILE:test_detect_gen>
                 $<TARGET_FILE:mdq-calibrate> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/reproj_cli)
set_tests_properties(test_reproj_cli PROPERTIES TIMEOUT 120)

# mdqd --method reprojection (drivers/mdqd/reproj_live.h): rendered stations ->
# mdq-detect (LCM log) + robot poses -> mdqd: X vs truth and vs offline mdq-calibrate on the
# same images, restart from the journal, an older journal, target_pose_t only.
add_test(NAME test_reproj_mdqd
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_reproj_mdqd.sh
                 $<TARGET_FILE:mdq-detect> $<TARGET_FILE:test_detect_gen>
                 $<TARGET_FILE:make_station_log> $<TARGET_FILE:make_pose_log>
                 $<TARGET_FILE:mdqd> $<TARGET_FILE:mdq-calibrate> $<TARGET_FILE:mdq-emit>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/reproj_mdqd)
set_tests_properties(test_reproj_mdqd PROPERTIES TIMEOUT 120 LABELS integration)

# mdqd's corner store for --method reprojection (reproj_live.h): settle means, the tag cap,
# the journal's sample_corners_t records.
mdq_c_test(test_reproj_live test_reproj_live.c)
target_link_libraries(test_reproj_live PRIVATE mdqd_core)
target_compile_definitions(test_reproj_live PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(test_reproj_live PROPERTIES C_STANDARD 99 LINKER_LANGUAGE CXX)

# On images: weighted vs unweighted refinement on a mixed-distance rendered set
# with truth, the detector's own pose covariances (4 cells x 10 rendered stations, ~20 s).
add_executable(test_weighted_render ${CMAKE_CURRENT_SOURCE_DIR}/test_weighted_render.cpp)
target_link_libraries(test_weighted_render PRIVATE mdqreproj mdqvision)
target_compile_options(test_weighted_render PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(test_weighted_render PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_weighted_render COMMAND test_weighted_render)
set_tests_properties(test_weighted_render PROPERTIES TIMEOUT 120)
