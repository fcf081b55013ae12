cmake_minimum_required(VERSION 3.22)
project(baton VERSION 0.1.0 DESCRIPTION "Constraint-based robot control and reactive human-robot handovers"
  LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(BATON_BUILD_TESTS "Build the test suite" ON)
option(BATON_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(BATON_BUILD_APPS "Build the baton command-line program" ON)
option(BATON_BUILD_EXAMPLES "Build the examples" ON)
option(BATON_NATIVE "Compile for the host CPU (-march=native); propagated to consumers" OFF)
option(BATON_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(BATON_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BATON_FUZZ "Build the libFuzzer targets (fuzz/; needs clang: the fuzz preset)" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(cmake/BatonTargets.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)

# The library: one static library per layer (include/baton/<layer>, src/<layer>), linked in the
# one-way order of docs/architecture.md; baton::baton is all of them.
set(BATON_LAYERS expr model task qp control handover sim robot)
foreach(layer IN LISTS BATON_LAYERS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${layer}/CMakeLists.txt)
    add_subdirectory(src/${layer})
  endif()
endforeach()

add_library(baton INTERFACE)
add_library(baton::baton ALIAS baton)
foreach(layer IN LISTS BATON_LAYERS)
  if(TARGET baton_${layer})
    target_link_libraries(baton INTERFACE baton_${layer})
  endif()
endforeach()
foreach(adapter IN ITEMS sim_mujoco robot_sim robot_franka)
  if(TARGET baton_${adapter})
    target_link_libraries(baton INTERFACE baton_${adapter})
  endif()
endforeach()
set_target_properties(baton PROPERTIES EXPORT_NAME baton)

# The Python module `baton` (python/, docs/python.md). Debian's pybind11 is built for the system
# interpreter, so /usr/bin/python3 is the default even when another python3 is first on PATH
# (pass -DPython_EXECUTABLE=... for another). Off by default in the sanitizer and fuzz builds: an
# instrumented module does not load into an uninstrumented interpreter.
if(NOT BATON_SANITIZE AND NOT BATON_FUZZ)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the module")
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
if(pybind11_FOUND)
  set(baton_python_default ON)
else()
  set(baton_python_default OFF)
endif()
option(BATON_PYTHON "Build the Python module baton (needs pybind11-dev, python3-dev)"
  ${baton_python_default})
if(BATON_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "BATON_PYTHON is on but pybind11 was not found (apt-get install pybind11-dev python3-dev)")
  endif()
  add_subdirectory(python)
endif()

if(BATON_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(fmt REQUIRED)
  add_subdirectory(apps)
endif()

if(BATON_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(BATON_BUILD_EXAMPLES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()

if(BATON_BUILD_TESTS AND BATON_PYTHON)
  add_subdirectory(tests/python)
endif()

# The API reference (docs/api/): the `docs` target, and its test, when Doxygen is installed.
find_package(Doxygen 1.9 OPTIONAL_COMPONENTS dot)
option(BATON_DOCS "The API reference target docs (needs doxygen; graphviz for its diagrams)"
  ${DOXYGEN_FOUND})
if(BATON_DOCS)
  if(NOT DOXYGEN_FOUND)
    message(FATAL_ERROR "BATON_DOCS is ON but doxygen was not found (Debian: doxygen graphviz)")
  endif()
  add_subdirectory(docs/api)
endif()

if(BATON_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

if(BATON_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Installation and the find_package(baton) package.
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/baton/models)
install(TARGETS baton EXPORT batonTargets)
install(EXPORT batonTargets NAMESPACE baton:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/baton)
configure_package_config_file(cmake/batonConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/batonConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/baton
  PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/batonConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/batonConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/batonConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/baton)
