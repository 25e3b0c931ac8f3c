# FS100 bridge: the HSES codec unit tests, and the bridge against a fake HSES
# controller on 127.0.0.1 (ephemeral port; nothing leaves the loopback interface).
mdq_c_test(test_hses test_hses.c)
target_link_libraries(test_hses PRIVATE mdqhses)
set_target_properties(test_hses PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(test_hses PRIVATE -pedantic -Wall -Wextra -Werror)

add_executable(test_fs100_bridge test_fs100_bridge.c)
target_link_libraries(test_fs100_bridge PRIVATE mdqhses mdqlcm)
target_compile_definitions(test_fs100_bridge PRIVATE _POSIX_C_SOURCE=200809L)
target_compile_options(test_fs100_bridge PRIVATE -pedantic -Wall -Wextra -Werror)
set_target_properties(test_fs100_bridge PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                                   C_EXTENSIONS OFF)
add_test(NAME test_fs100_bridge
         COMMAND test_fs100_bridge $<TARGET_FILE:mdq-fs100>
                 ${CMAKE_CURRENT_BINARY_DIR}/fs100_bridge.lcmlog)
set_tests_properties(test_fs100_bridge PROPERTIES LABELS integration TIMEOUT 60)
# --groups outside 1..2 refused unless --max-groups; the stats line while the
# controller is lost, and the achieved rate per group in it (same fake controller).
add_test(NAME test_fs100_groups
         COMMAND test_fs100_bridge $<TARGET_FILE:mdq-fs100>
                 ${CMAKE_CURRENT_BINARY_DIR}/fs100_groups.lcmlog groups)
add_test(NAME test_fs100_lost_stats
         COMMAND test_fs100_bridge $<TARGET_FILE:mdq-fs100>
                 ${CMAKE_CURRENT_BINARY_DIR}/fs100_lost.lcmlog lost)
set_tests_properties(test_fs100_groups test_fs100_lost_stats PROPERTIES LABELS integration
                     TIMEOUT 60)

# mdq-fs100 --upload-job against the fake controller's file control (tests/fake_hses_files.h)
add_executable(test_fs100_upload test_fs100_upload.c)
target_link_libraries(test_fs100_upload PRIVATE mdqhses)
target_compile_definitions(test_fs100_upload PRIVATE _POSIX_C_SOURCE=200809L)
set_target_properties(test_fs100_upload PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
add_test(NAME test_fs100_upload
         COMMAND test_fs100_upload $<TARGET_FILE:mdq-fs100> ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_fs100_upload PROPERTIES LABELS integration TIMEOUT 300)
