# mdqd: the LCM calibration daemon. Paths relative to CMAKE_SOURCE_DIR.
find_package(OpenCV REQUIRED COMPONENTS core calib3d)

# mdqboard (drivers/vision), mdqresult (drivers/result) and mdqstations (drivers/plan) are
# defined beside this file.

set(MDQD_DIR ${CMAKE_SOURCE_DIR}/drivers/mdqd)
add_library(mdqd_core STATIC
  ${MDQD_DIR}/ingest.c ${MDQD_DIR}/pairing.c ${MDQD_DIR}/calib.c ${MDQD_DIR}/journal.c
  ${MDQD_DIR}/wire.c ${MDQD_DIR}/security.c ${MDQD_DIR}/config.cpp
  ${MDQD_DIR}/guidance.c ${MDQD_DIR}/reproj_live.c ${MDQD_DIR}/cov.c ${MDQD_DIR}/drift.c
  ${MDQD_DIR}/core.c ${MDQD_DIR}/replay.c ${MDQD_DIR}/daemon.c
  ${MDQD_DIR}/cov_record.c ${MDQD_DIR}/calib_axis.c)
target_include_directories(mdqd_core PUBLIC ${MDQD_DIR})
target_link_libraries(mdqd_core PUBLIC mdqlcm mdqboard mdqresult mdqreproj mdqstations mdqpairing mdq m)
set_target_properties(mdqd_core PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(mdqd_core PRIVATE $<$<COMPILE_LANGUAGE:C>:-pedantic> -Wall -Wextra -Werror)

add_executable(mdqd ${MDQD_DIR}/main.c)
target_link_libraries(mdqd PRIVATE mdqd_core)
set_target_properties(mdqd PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(mdqd PRIVATE -pedantic -Wall -Wextra -Werror)

# Benchmark: messages/s ingested from a log and accepted-sample -> published latency.
add_executable(bench_ingest ${MDQD_DIR}/bench_ingest.c)
target_link_libraries(bench_ingest PRIVATE mdqd_core)
set_target_properties(bench_ingest PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(bench_ingest PRIVATE -pedantic -Wall -Wextra -Werror)
