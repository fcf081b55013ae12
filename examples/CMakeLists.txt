# The tutorial's examples (docs/tutorial.md), numbered as its steps; each prints what it shows and
# exits 1 when it does not reach its goal. Run from the build tree, e.g.
# ./build/release/examples/01_load_robot; the test command runs them all (ctest -L examples).
file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9]_*.cpp)
foreach(source ${example_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(example_${name} ${source})
  set_target_properties(example_${name} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(example_${name} PRIVATE baton::baton)
  target_compile_definitions(example_${name} PRIVATE BATON_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  baton_set_compile_options(example_${name})
  if(BATON_BUILD_TESTS)
    add_test(NAME example.${name} COMMAND example_${name} ${CMAKE_CURRENT_BINARY_DIR}/${name}_out
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(example.${name} PROPERTIES LABELS examples)
  endif()
endforeach()
