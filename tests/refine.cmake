mdq_c_test(test_refine test_refine.c)
mdq_c_test(test_sigma test_sigma.c)
mdq_c_test(test_refine_weighted test_refine_weighted.c)
# mdq-calibrate with cov_* columns (weighted); the input from bench/weighted_bench.c --csv
if(TARGET mdq-weighted-bench)
  add_test(NAME test_calibrate_weighted
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_calibrate_weighted.sh
                   $<TARGET_FILE:mdq-calibrate> $<TARGET_FILE:mdq-weighted-bench>)
endif()
mdq_c_test(test_refine_repeat test_refine_repeat.c)
mdq_c_test(test_refine_4dof test_refine_4dof.c)
mdq_c_test(test_scale test_scale.c)
# the camera scale on four-axis robots (mdq_refine_scale_4dof)
mdq_c_test(test_scale_4dof test_scale_4dof.c)
mdq_c_test(test_holdout test_holdout.c)
# mdq-calibrate: held-out error and change point; the input from bench/holdout_bench.c --csv
if(TARGET mdq-holdout-bench)
  add_test(NAME test_change_point
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_change_point.sh
                   $<TARGET_FILE:mdq-calibrate> $<TARGET_FILE:mdq-holdout-bench>)
endif()
# mdq-calibrate: the held-out weak rule fires where the fit bends to one far station with an
# unmodelled wrist error (--outliers off), not on the same cell without it
add_test(NAME test_holdout_weak
         COMMAND ${MDQ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_holdout_weak.py
                 $<TARGET_FILE:mdq-calibrate> ${CMAKE_SOURCE_DIR})
# drivers/result/judge_holdout.c: the weak and change-point verdicts and their messages
mdq_c_test(test_judge_holdout test_judge_holdout.c)
target_link_libraries(test_judge_holdout PRIVATE mdqresult)
