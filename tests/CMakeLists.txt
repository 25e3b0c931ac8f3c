# CMocka 1.1.5's CMake config only sets CMOCKA_LIBRARIES / CMOCKA_INCLUDE_DIR.
find_package(cmocka REQUIRED CONFIG)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)

# mdq_c_test(name sources...): a CMocka test linked with libmdq, labelled "unit"
# (unit tests also run under ASan + UBSan in `make test-sanitize`).
function(mdq_c_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMOCKA_INCLUDE_DIR} ${CMAKE_SOURCE_DIR}/lib)
  target_link_libraries(${name} PRIVATE mdq ${CMOCKA_LIBRARIES} m)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS unit ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout")
endfunction()

# Python tests run Debian's python3 (scripts/install-deps installs python3-numpy and
# python3-yaml there), not whatever python3 comes first in PATH; defined before the parts.
find_program(MDQ_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT MDQ_PYTHON3)
  find_program(MDQ_PYTHON3 python3 REQUIRED)
endif()

# Each part of the project registers its tests in tests/<part>.cmake.
file(GLOB mdq_test_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${mdq_test_parts})
  include(${part})
endforeach()
