# The worked image example of docs/mdq-detect.md (examples/station_images), run as a user would
# run it.
add_test(NAME readme_image_example
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_readme_examples.sh ${CMAKE_BINARY_DIR}/bin)
