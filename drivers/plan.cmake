# drivers/plan: the plan's front end shared by mdqd and the tools: the stations CSV
# reader (stations.c) of mdqd --plan / plan: (drivers/mdqd/guidance.c) and mdq-sim --stations;
# its writer is mdq-plan's (tools/plan_cell.c). C99 over libmdq. Paths relative to
# CMAKE_SOURCE_DIR.
add_library(mdqstations STATIC ${CMAKE_SOURCE_DIR}/drivers/plan/stations.c)
target_include_directories(mdqstations PUBLIC ${CMAKE_SOURCE_DIR}/drivers/plan)
target_link_libraries(mdqstations PUBLIC mdq m)
target_compile_options(mdqstations PRIVATE -pedantic -Wall -Wextra -Werror)
set_target_properties(mdqstations PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
