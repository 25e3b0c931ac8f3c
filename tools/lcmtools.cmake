# mdq-sim and mdq-emit: LCM tools around mdqd. Paths relative to CMAKE_SOURCE_DIR.
# mdqd_core / mdqboard come from drivers/mdqd.cmake (the glob includes tools/ before drivers/,
# so the targets are linked by name and resolved at generate time).
foreach(t mdq-sim mdq-emit)
  add_executable(${t} ${CMAKE_SOURCE_DIR}/tools/${t}.c)
  set_target_properties(${t} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                        LINKER_LANGUAGE CXX)
  target_compile_options(${t} PRIVATE -pedantic -Wall -Wextra -Werror)
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/tools/common ${CMAKE_SOURCE_DIR}/drivers/mdqd)
endforeach()
target_link_libraries(mdq-sim PRIVATE mdqboard mdqlcm mdqtool mdqevlog mdq m)
# mdq-emit --watch and the status_t report
target_sources(mdq-emit PRIVATE ${CMAKE_SOURCE_DIR}/tools/emit_watch.c ${CMAKE_SOURCE_DIR}/tools/emit_drift.c
                           ${CMAKE_SOURCE_DIR}/tools/emit_axis.c ${CMAKE_SOURCE_DIR}/tools/emit_table.c)
target_link_libraries(mdq-emit PRIVATE mdqd_core mdqlcm mdqtool mdq m)
