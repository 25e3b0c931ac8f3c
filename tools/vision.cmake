# Vision front end (issue 5): mdq-detect, mdq-board, bench_detect and the shared
# tools/common/tagrender + tagdetect. Paths relative to CMAKE_SOURCE_DIR.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)
find_package(apriltag REQUIRED)

# mdqboard (tools/common/board.cpp + miniyaml.c) is defined in tools/CMakeLists.txt.

set(MDQ_VISION_WARNINGS -Wall -Wextra -Werror)

add_library(mdqvision STATIC ${CMAKE_SOURCE_DIR}/tools/common/tagrender.cpp
                             ${CMAKE_SOURCE_DIR}/tools/common/tagdetect.cpp)
target_include_directories(mdqvision PUBLIC ${CMAKE_SOURCE_DIR}/tools/common ${OpenCV_INCLUDE_DIRS})
target_link_libraries(mdqvision PUBLIC mdqboard apriltag::apriltag
                      opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)
target_compile_options(mdqvision PRIVATE ${MDQ_VISION_WARNINGS})

add_executable(mdq-detect ${CMAKE_SOURCE_DIR}/tools/mdq-detect.cpp)
target_link_libraries(mdq-detect PRIVATE mdqvision mdqlcm opencv_videoio)
target_compile_options(mdq-detect PRIVATE ${MDQ_VISION_WARNINGS})

add_executable(mdq-board ${CMAKE_SOURCE_DIR}/tools/mdq-board.cpp)
target_link_libraries(mdq-board PRIVATE mdqvision)
target_compile_options(mdq-board PRIVATE ${MDQ_VISION_WARNINGS})

# Not a test: the accuracy / timing sweep whose numbers are in docs/vision.md.
add_executable(bench_detect ${CMAKE_SOURCE_DIR}/tools/bench_detect.cpp)
target_link_libraries(bench_detect PRIVATE mdqvision)
target_compile_options(bench_detect PRIVATE ${MDQ_VISION_WARNINGS})
target_compile_definitions(bench_detect PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
