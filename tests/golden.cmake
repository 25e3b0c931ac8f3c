# The safety nets of a behaviour-unchanged restructuring.
# test_golden: every output a user sees (make demo, make demo-plan, mdq-calibrate on the
# examples in every --format, its errors, mdqd --result on the shipped log, mdq-emit, every
# --help, ...) byte for byte against tests/golden/ (tests/test_golden.sh says what is covered
# and what is normalised; GOLDEN_UPDATE=1 rewrites the files for an intended change).
add_test(NAME test_golden
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_golden.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
set_tests_properties(test_golden PROPERTIES LABELS integration TIMEOUT 300)
