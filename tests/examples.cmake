# The README's worked examples, run as a user would run them.
add_test(NAME readme_image_example
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_readme_examples.sh ${CMAKE_BINARY_DIR}/bin)
