# Benchmarks (build targets only, no tests): mdq vs OpenCV calibrateHandEye and an Eigen
# Levenberg-Marquardt maximum-likelihood reference. Run with `make bench` (bench/bench.mk).
add_executable(mdq-bench bench.cpp ocv_handeye.cpp)
target_include_directories(mdq-bench PRIVATE ${CMAKE_SOURCE_DIR}/lib)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
target_link_libraries(mdq-bench PRIVATE mdq Eigen3::Eigen ${OpenCV_LIBS})
target_compile_options(mdq-bench PRIVATE -O2)
# Weighted vs unweighted refinement (libmdq only); also the CSV generator of
# tests/test_calibrate_weighted.sh
add_executable(mdq-weighted-bench weighted_bench.c)
target_include_directories(mdq-weighted-bench PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(mdq-weighted-bench PRIVATE mdq m)
set_target_properties(mdq-weighted-bench PROPERTIES C_STANDARD 99)
target_compile_options(mdq-weighted-bench PRIVATE -O2 -Wall -Wextra -Werror)

# --method reprojection vs refined vs an independent Eigen LM reference over the
# corners (section appended to docs/benchmarks.md by bench/bench.mk).
add_executable(mdq-reproj-bench reproj_bench.cpp)
target_link_libraries(mdq-reproj-bench PRIVATE mdqreproj mdqvision Eigen3::Eigen)
target_compile_options(mdq-reproj-bench PRIVATE -O2 -Wall -Wextra)
target_compile_definitions(mdq-reproj-bench PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Every output of mdq_refine_solve / mdq_he_diagnose bit for bit over fixed synthetic cases:
# a speed change that claims the same results leaves its output byte-identical.
add_executable(mdq-refine-digest refine_digest.c)
target_link_libraries(mdq-refine-digest PRIVATE mdq m)
set_target_properties(mdq-refine-digest PROPERTIES C_STANDARD 99)
target_compile_options(mdq-refine-digest PRIVATE -O2 -Wall -Wextra -Werror)

# The camera scale on simulated misprinted boards vs an independent Eigen ML that knows the
# scale, the judge's --scale check rates and the free scale's cost (section appended to
# docs/benchmarks.md by bench/bench.mk).
add_executable(mdq-scale-bench scale_bench.cpp)
target_link_libraries(mdq-scale-bench PRIVATE mdqresult mdq Eigen3::Eigen)
target_compile_options(mdq-scale-bench PRIVATE -O2 -Wall -Wextra)

# Four-axis robots (SCARA, delta): mdq_refine_solve_4dof vs an independent Eigen Gauss-Newton
# maximum-likelihood reference with the same component fixed, and OpenCV's five methods.
add_executable(mdq-fourdof-bench fourdof_bench.cpp ocv_handeye.cpp)
target_include_directories(mdq-fourdof-bench PRIVATE ${CMAKE_SOURCE_DIR}/lib)
target_link_libraries(mdq-fourdof-bench PRIVATE mdq Eigen3::Eigen ${OpenCV_LIBS})
target_compile_options(mdq-fourdof-bench PRIVATE -O2 -Wall -Wextra)

# lib/drift.h: detection delay, change estimate, false alarms (section appended to
# docs/benchmarks.md by bench/bench.mk).
add_executable(mdq-drift-bench drift_bench.c)
target_link_libraries(mdq-drift-bench PRIVATE mdq m)
set_target_properties(mdq-drift-bench PROPERTIES C_STANDARD 99)
target_compile_options(mdq-drift-bench PRIVATE -O2 -Wall -Wextra -Werror)

# Held-out error and change point (libmdq only); also the CSV generator of
# tests/test_change_point.sh
add_executable(mdq-holdout-bench holdout_bench.c)
target_link_libraries(mdq-holdout-bench PRIVATE mdq m)
set_target_properties(mdq-holdout-bench PROPERTIES C_STANDARD 99)
target_compile_options(mdq-holdout-bench PRIVATE -O2 -Wall -Wextra -Werror)
