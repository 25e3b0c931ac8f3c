mdq_c_test(test_refine test_refine.c)
mdq_c_test(test_sigma test_sigma.c)
mdq_c_test(test_refine_weighted test_refine_weighted.c)
