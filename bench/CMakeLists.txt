# Benchmarks (build targets only, no tests): mdq vs OpenCV calibrateHandEye and an Eigen
# Levenberg-Marquardt maximum-likelihood reference. Run with `make bench` (bench/bench.mk).
add_executable(mdq-bench bench.cpp)
target_include_directories(mdq-bench PRIVATE ${CMAKE_SOURCE_DIR}/lib)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
target_link_libraries(mdq-bench PRIVATE mdq Eigen3::Eigen ${OpenCV_LIBS})
target_compile_options(mdq-bench PRIVATE -O2)
