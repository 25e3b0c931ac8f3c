# Hardening: the bad-input catalogue (docs/bad-inputs.md), fault injection of the
# daemon, the security model's rules (docs/security.md), fuzzing, lint and valgrind.
mdq_c_test(test_badinput test_badinput.c)
target_link_libraries(test_badinput PRIVATE mdqd_core)
target_compile_definitions(test_badinput PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(test_badinput PROPERTIES C_STANDARD 99 LINKER_LANGUAGE CXX)

mdq_c_test(test_security test_security.c)
target_link_libraries(test_security PRIVATE mdqd_core)
target_compile_definitions(test_security PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(test_security PROPERTIES C_STANDARD 99 LINKER_LANGUAGE CXX)

# the CLIs on bad files: one line on stderr, the documented exit code, nothing on stdout
add_test(NAME test_badinput_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_badinput_cli.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples)
# the daemon's command line and shipped unit against the security model
add_test(NAME test_security_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_security.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR})
# SIGKILL at 20 seeded random points, a full disk (tmpfs), a journal cut mid-record
add_test(NAME test_fault_injection
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_fault_injection.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples)
set_tests_properties(test_badinput_cli test_security_cli test_fault_injection
                     PROPERTIES LABELS integration)
set_tests_properties(test_fault_injection PROPERTIES TIMEOUT 300)

# libFuzzer targets, FUZZ_SECONDS (60) each, in <repo>/build-fuzz
add_test(NAME fuzz_all COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz)
set_tests_properties(fuzz_all PROPERTIES LABELS fuzz TIMEOUT 1800)
# cppcheck + clang-tidy on lib/ and drivers/ (configuration: .clang-tidy, .cppcheck-suppressions)
add_test(NAME lint COMMAND ${CMAKE_SOURCE_DIR}/scripts/lint ${CMAKE_BINARY_DIR})
set_tests_properties(lint PROPERTIES LABELS lint TIMEOUT 1200)
# every unit test binary under valgrind memcheck
add_test(NAME valgrind_unit COMMAND ${CMAKE_SOURCE_DIR}/scripts/valgrind-tests ${CMAKE_BINARY_DIR})
set_tests_properties(valgrind_unit PROPERTIES LABELS valgrind TIMEOUT 1800)
