# The worked image example of docs/mdq-detect.md (examples/station_images), run as a user would
# run it.
add_test(NAME readme_image_example
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_readme_examples.sh ${CMAKE_BINARY_DIR}/bin)

# Every example shown with its output in README.md and docs/ (scripts/doc-examples; `make
# docs-examples` rewrites the shown outputs after an intended change). It installs into its
# run directory (docs/install.md), so it shares the install lock.
add_test(NAME test_docs
         COMMAND ${MDQ_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/doc-examples --build ${CMAKE_BINARY_DIR})
set_tests_properties(test_docs PROPERTIES LABELS integration TIMEOUT 900 RESOURCE_LOCK mdq_install)

# The README's library example compiles, links with libmdq and runs.
add_test(NAME test_readme_c
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_readme_c.sh ${CMAKE_SOURCE_DIR} $<TARGET_FILE:mdq>)
