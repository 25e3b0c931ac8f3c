# Unit tests of the libmdq core (dq, eig, fs100, status). Included from tests/CMakeLists.txt.
mdq_c_test(test_dq test_dq.c)
mdq_c_test(test_eig test_eig.c)
mdq_c_test(test_fs100 test_fs100.c)
mdq_c_test(test_pair test_pair.c)

# Cross-check of the Jacobi kernels against Eigen.
add_executable(test_eig_eigen test_eig_eigen.cpp)
target_link_libraries(test_eig_eigen PRIVATE mdq Eigen3::Eigen)
add_test(NAME test_eig_eigen COMMAND test_eig_eigen)
