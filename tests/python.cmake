# The Python package (python/mdq): against mdq-calibrate's JSON on the jhu pairs,
# random cells with a known X, DQ round trips, bad input, the install component.
# Debian's python3 (with python3-numpy) first: a python3 earlier in PATH (pyenv, venv) may
# have no numpy.
find_program(MDQ_PYTHON3_SYSTEM python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT MDQ_PYTHON3_SYSTEM)
  find_program(MDQ_PYTHON3_SYSTEM python3 REQUIRED)
endif()
add_test(NAME test_python
         COMMAND ${MDQ_PYTHON3_SYSTEM} -B ${CMAKE_CURRENT_SOURCE_DIR}/test_python.py -v)
set_tests_properties(test_python PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/python;MDQ_LIBRARY=$<TARGET_FILE:mdqpy>;MDQ_CALIBRATE=$<TARGET_FILE:mdq-calibrate>;MDQ_JHU_CSV=${CMAKE_SOURCE_DIR}/examples/jhu_pairs.csv;MDQ_BUILD_DIR=${CMAKE_BINARY_DIR};MDQ_CMAKE=${CMAKE_COMMAND}"
  TIMEOUT 120)
set_tests_properties(test_python PROPERTIES LABELS integration)

# mdqpy.c alone (labelled unit: also under ASan + UBSan and valgrind)
add_executable(test_mdqpy test_mdqpy.c)
target_include_directories(test_mdqpy PRIVATE ${CMOCKA_INCLUDE_DIR} ${CMAKE_SOURCE_DIR}/lib
                           ${CMAKE_SOURCE_DIR}/python)
target_link_libraries(test_mdqpy PRIVATE mdqpy ${CMOCKA_LIBRARIES} m)
target_compile_options(test_mdqpy PRIVATE -Wall -Wextra -Werror)
set_target_properties(test_mdqpy PROPERTIES C_STANDARD 99)
add_test(NAME test_mdqpy COMMAND test_mdqpy)
set_tests_properties(test_mdqpy PROPERTIES LABELS unit ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout")
