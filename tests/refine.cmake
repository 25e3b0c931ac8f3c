mdq_c_test(test_refine test_refine.c)
