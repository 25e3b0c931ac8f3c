# mdqd with pose covariances (drivers/mdqd/cov.c): target_pose_cov_t pairing and
# validation, weighted samples, the journal's sample_cov_t records (memq://, < 5 s) ...
mdq_c_test(test_mdqd_cov test_mdqd_cov.c)
target_link_libraries(test_mdqd_cov PRIVATE mdqd_core)
set_target_properties(test_mdqd_cov PROPERTIES C_STANDARD 99 LINKER_LANGUAGE CXX)
# ... and end to end on rendered stations at 0.45-1.6 m: mdqd (target poses + covariances,
# and tag detections) weighted, equal to mdq-calibrate --method refined on mdq-detect's CSV.
add_test(NAME test_mdqd_cov_e2e
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_mdqd_cov_e2e.sh
                 $<TARGET_FILE:mdq-detect> $<TARGET_FILE:test_detect_gen>
                 $<TARGET_FILE:make_station_log> $<TARGET_FILE:mdqd> $<TARGET_FILE:mdq-calibrate>
                 $<TARGET_FILE:mdq-emit>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/mdqd_cov_e2e)
set_tests_properties(test_mdqd_cov_e2e PROPERTIES TIMEOUT 120 LABELS integration)
