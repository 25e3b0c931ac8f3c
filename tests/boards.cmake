# Boards as people print them: Kalibr's aprilgrid (layout kalibr) against
# Kalibr's own definition, and mdq-board's paper sheets and refusals.
add_executable(test_board_kalibr ${CMAKE_CURRENT_SOURCE_DIR}/test_board_kalibr.cpp)
target_link_libraries(test_board_kalibr PRIVATE mdqvision)
target_compile_definitions(test_board_kalibr PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_board_kalibr COMMAND test_board_kalibr)
set_tests_properties(test_board_kalibr PROPERTIES TIMEOUT 120)

add_test(NAME test_board_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_board_cli.sh
                 $<TARGET_FILE:mdq-board> $<TARGET_FILE:mdq-detect> $<TARGET_FILE:test_board_kalibr>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/board_cli $<TARGET_FILE:mdqd>)
set_tests_properties(test_board_cli PROPERTIES TIMEOUT 120)

# Checkerboard and ChArUco boards (board.h POINT GRIDS, grids.h): the YAML, OpenCV's pattern,
# rendered views against the truth and against OpenCV's own pipeline, the covariance.
add_executable(test_grids ${CMAKE_CURRENT_SOURCE_DIR}/test_grids.cpp)
target_link_libraries(test_grids PRIVATE mdqvision)
target_compile_definitions(test_grids PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME test_grids COMMAND test_grids)
set_tests_properties(test_grids PROPERTIES TIMEOUT 300)
add_test(NAME test_grids_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_grids_cli.sh
                 $<TARGET_FILE:mdq-detect> $<TARGET_FILE:test_detect_gen>
                 $<TARGET_FILE:mdq-calibrate> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/grids_cli)
set_tests_properties(test_grids_cli PROPERTIES TIMEOUT 300)
# Through the daemon: mdq-detect's tag_detections_t of checkerboard / ChArUco points -> mdqd.
foreach(grid checkerboard charuco)
  add_test(NAME test_grids_mdqd_${grid}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_detect_mdqd.sh
                   $<TARGET_FILE:mdq-detect> $<TARGET_FILE:test_detect_gen>
                   $<TARGET_FILE:make_station_log> $<TARGET_FILE:mdqd> ${CMAKE_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/grids_mdqd_${grid})
  set_tests_properties(test_grids_mdqd_${grid} PROPERTIES TIMEOUT 300 LABELS integration
                       ENVIRONMENT GRID_BOARD=board_${grid}.yaml)
endforeach()
