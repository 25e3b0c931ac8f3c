# drivers/pairing: pairing front end shared by mdqd and the tools: the camera-to-robot clock
# offset of two recorded streams (clock.c, over lib/'s mdq_pair_clock_offset). C99 over
# libmdq. Paths relative to CMAKE_SOURCE_DIR.
add_library(mdqpairing STATIC ${CMAKE_SOURCE_DIR}/drivers/pairing/clock.c)
target_include_directories(mdqpairing PUBLIC ${CMAKE_SOURCE_DIR}/drivers/pairing)
target_link_libraries(mdqpairing PUBLIC mdq)
target_compile_options(mdqpairing PRIVATE -pedantic -Wall -Wextra -Werror)
set_target_properties(mdqpairing PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                            POSITION_INDEPENDENT_CODE ON)
