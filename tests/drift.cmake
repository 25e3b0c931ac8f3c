# Drift against a stored calibration: the reader of a stored calibration
# (drivers/result/calfile.c) on the tools' own outputs and its refusals.
mdq_c_test(test_drift_calfile test_drift_calfile.c)
target_link_libraries(test_drift_calfile PRIVATE mdqresult)
target_compile_definitions(test_drift_calfile PRIVATE MDQ_SRC="${CMAKE_SOURCE_DIR}")
# lib/drift.c: the sequential test (no false alarm over 20000 samples, a 0.3 deg / 1 mm bump
# found within 2 samples of its start), the batch verification and the refusals.
mdq_c_test(test_drift test_drift.c)
# mdq-calibrate --reference: consistent / bumped sets and the refused references.
add_test(NAME test_drift_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_drift_cli.sh $<TARGET_FILE_DIR:mdq-calibrate>
                 ${CMAKE_SOURCE_DIR})
# mdqd --reference on mdq-sim logs: a bumped camera detected (change point, change of X,
# drift_t read back by mdq-emit), drift-free logs never fire, bad references refused.
add_test(NAME test_drift_mdqd
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_drift_mdqd.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(test_drift_mdqd PROPERTIES TIMEOUT 300)
# The real ETH streams: do their halves differ beyond the error bars inflated by the measured
# scatter of contiguous 30 Hz blocks (docs/benchmarks.md, drift section)?
add_test(NAME test_drift_eth
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_drift_eth.py
                 $<TARGET_FILE:mdq-calibrate> ${CMAKE_SOURCE_DIR})
# The camera scale on four-axis data (check, estimate, not observable) and a calibration's
# stored scale applied by mdq-calibrate --reference (calfile.h).
add_test(NAME test_scale_4dof_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_scale_4dof_cli.sh $<TARGET_FILE:mdq-calibrate>
                 ${CMAKE_SOURCE_DIR})
