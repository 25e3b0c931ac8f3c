# FS100 bridge: the HSES codec (pure C99, no I/O; fuzzed in fuzz/) and the
# mdq-fs100 program that reads the controller over UDP and publishes fs100_pose_t.
set(MDQ_FS100_WARNINGS -pedantic -Wall -Wextra -Werror)

add_library(mdqhses STATIC ${CMAKE_SOURCE_DIR}/drivers/fs100/hses.c
                           ${CMAKE_SOURCE_DIR}/drivers/fs100/hses_file.c)
target_include_directories(mdqhses PUBLIC ${CMAKE_SOURCE_DIR}/drivers/fs100)
target_compile_options(mdqhses PRIVATE ${MDQ_FS100_WARNINGS})
set_target_properties(mdqhses PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                         POSITION_INDEPENDENT_CODE ON)

add_executable(mdq-fs100 ${CMAKE_SOURCE_DIR}/tools/mdq-fs100.c ${CMAKE_SOURCE_DIR}/tools/fs100_upload.c)
target_link_libraries(mdq-fs100 PRIVATE mdqhses mdqopt mdqlcm mdq)
target_compile_definitions(mdq-fs100 PRIVATE _POSIX_C_SOURCE=200809L)
target_compile_options(mdq-fs100 PRIVATE ${MDQ_FS100_WARNINGS})
set_target_properties(mdq-fs100 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
