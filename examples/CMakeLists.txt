# Examples, one feature each; each prints what it shows. Run from the build tree, e.g.
# ./build/release/examples/example_reaching
foreach(name reaching passing_impedance)
  add_executable(example_${name} ${name}.cpp)
  target_link_libraries(example_${name} PRIVATE baton::baton)
  target_compile_definitions(example_${name} PRIVATE BATON_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  baton_set_compile_options(example_${name})
endforeach()
