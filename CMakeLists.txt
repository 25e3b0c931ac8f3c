cmake_minimum_required(VERSION 3.16)
project(mdq VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Install layout (cmake/MdqInstall.cmake); install() rules without a COMPONENT
# go into the runtime package (mdq), headers and static libraries into dev (mdq-dev).
include(GNUInstallDirs)
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)

option(MDQ_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(MDQ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(lib)          # libmdq: C99, no heap, libm only
add_subdirectory(lcmtypes)     # lcm-gen output: target mdqlcm
add_subdirectory(tools)        # command-line tools (build/bin/)
# Programs added by later parts declare themselves in tools/<name>.cmake and
# drivers/<name>.cmake (included here, paths relative to CMAKE_SOURCE_DIR).
file(GLOB mdq_program_parts ${CMAKE_SOURCE_DIR}/tools/*.cmake ${CMAKE_SOURCE_DIR}/drivers/*.cmake)
foreach(part ${mdq_program_parts})
  include(${part})
endforeach()
include(${CMAKE_SOURCE_DIR}/python/python.cmake)   # import mdq (libmdqpy.so)
if(EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

include(cmake/MdqInstall.cmake)   # make install: programs, libraries, headers, man pages, unit
include(cmake/MdqPackage.cmake)   # make deb: CPack DEB (mdq, mdq-dev)

enable_testing()
add_subdirectory(tests)
