set(MDQ_TOOL_WARNINGS -pedantic -Wall -Wextra -Werror)

add_library(mdqtool STATIC common/csv.c common/json.c common/judge.c)
target_include_directories(mdqtool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(mdqtool PUBLIC mdq)
target_compile_options(mdqtool PRIVATE ${MDQ_TOOL_WARNINGS})
set_target_properties(mdqtool PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)

add_executable(mdq-calibrate mdq-calibrate.c)
target_link_libraries(mdq-calibrate PRIVATE mdqtool mdq)
target_compile_options(mdq-calibrate PRIVATE ${MDQ_TOOL_WARNINGS})
set_target_properties(mdq-calibrate PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)

# tools/common/board.{h,cpp} + miniyaml: board model, intrinsics, board pose (mdq_board_*),
# C-callable; shared by mdqd, mdq-sim, mdq-detect and the tests.
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
add_library(mdqboard STATIC common/board.cpp common/miniyaml.c)
set_target_properties(mdqboard PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(mdqboard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common ${OpenCV_INCLUDE_DIRS})
target_link_libraries(mdqboard PUBLIC ${OpenCV_LIBS})
target_compile_options(mdqboard PRIVATE -Wall -Wextra -Werror)
