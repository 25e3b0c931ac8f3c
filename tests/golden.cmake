# The safety nets of a behaviour-unchanged restructuring.
# test_golden: every output a user sees (make demo, make demo-plan, mdq-calibrate on the
# examples in every --format, its errors, mdqd --result on the shipped log, mdq-emit, every
# --help, ...) byte for byte against tests/golden/ (tests/test_golden.sh says what is covered
# and what is normalised; GOLDEN_UPDATE=1 rewrites the files for an intended change).
add_test(NAME test_golden
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_golden.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
set_tests_properties(test_golden PROPERTIES LABELS integration TIMEOUT 300)

# test_layers: scripts/layers (upward includes, call circles between the files of a folder,
# functions over 110 lines, files naming an issue) on the tree, then on a temporary tree with
# one violation of each rule (--self-test). On the tree every finding fails the test
# (MDQ_LAYERS_STRICT, default ON; OFF prints the counts only).
option(MDQ_LAYERS_STRICT "test_layers fails on any scripts/layers finding in the tree" ON)
if(MDQ_LAYERS_STRICT)
  set(MDQ_LAYERS_MODE "")
else()
  set(MDQ_LAYERS_MODE "--report")
endif()
add_test(NAME test_layers
         COMMAND sh -c "\"$0\" \"$1/scripts/layers\" --root \"$1\" $2 && \"$0\" \"$1/scripts/layers\" --self-test"
                 ${MDQ_PYTHON3} ${CMAKE_SOURCE_DIR} "${MDQ_LAYERS_MODE}")
set_tests_properties(test_layers PROPERTIES LABELS lint TIMEOUT 120)

# test_format: the .c / .cpp files of lib/ drivers/ tools/ as .clang-format has them
# (scripts/format-check; clang-format from scripts/install-deps).
add_test(NAME test_format COMMAND ${CMAKE_SOURCE_DIR}/scripts/format-check)
set_tests_properties(test_format PROPERTIES LABELS lint TIMEOUT 300)
