# Install and package (test_install_deb: the four .deb files lintian clean, the licence in
# each). Both install the finished build tree (cmake --install,
# cpack), so they share a lock; neither runs under the sanitizer build's `-L unit`.
string(REPLACE ";" " " mdq_programs_str "${MDQ_PROGRAMS}")
add_test(NAME test_install
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/install "${mdq_programs_str}")
add_test(NAME test_install_deb
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install_deb.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/install_deb "${mdq_programs_str}")
set_tests_properties(test_install test_install_deb PROPERTIES
                     RESOURCE_LOCK mdq_install LABELS "install;package" TIMEOUT 600)
