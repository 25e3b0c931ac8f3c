mdq_c_test(test_handeye test_handeye.c)
target_compile_definitions(test_handeye PRIVATE MDQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
mdq_c_test(test_halfturn test_halfturn.c)

# libmdq must not use the heap: neither the CMake-built archive nor the stand-alone one
# that `make -C lib` builds with nothing but cc (-std=c99 -pedantic -Wall -Wextra -Werror).
add_test(NAME lib_no_heap_cmake
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_no_heap.sh $<TARGET_FILE:mdq>)
add_test(NAME lib_standalone_cc
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_no_heap.sh --build
                 ${CMAKE_SOURCE_DIR}/lib ${CMAKE_CURRENT_BINARY_DIR}/lib-standalone)
