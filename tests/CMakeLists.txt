include(GoogleTest)

# Support shared by all tests: a global allocation counter (operator new/delete replacement) and
# a lock counter (the POSIX lock calls interposed, in the binaries that use it).
add_library(baton_test_support STATIC support/allocation_counter.cpp support/lock_counter.cpp)
target_include_directories(baton_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(baton_test_support PUBLIC ${CMAKE_DL_LIBS})
baton_set_compile_options(baton_test_support)
baton_set_interface_options(baton_test_support PUBLIC)

# baton_add_test(<name> SOURCES <files...> LIBS <targets...>)
function(baton_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} baton_test_support GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    BATON_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BATON_BINARY_DIR="${PROJECT_BINARY_DIR}")
  baton_set_compile_options(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

foreach(layer IN LISTS BATON_LAYERS ITEMS apps install cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
