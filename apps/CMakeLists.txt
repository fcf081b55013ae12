add_executable(baton_cli
  baton/main.cpp
  baton/common.cpp
  baton/model_command.cpp
  baton/simulate_command.cpp
  baton/run_command.cpp
  baton/campaign_command.cpp
  baton/bench_qp_command.cpp
  baton/bench_control_command.cpp
  baton/qp_generate_command.cpp
  # The allocation counter of the tests: `baton bench control` reports allocations per cycle.
  ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
target_include_directories(baton_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
set_target_properties(baton_cli PROPERTIES OUTPUT_NAME baton RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(baton_cli PRIVATE baton::baton CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(baton_cli PRIVATE BATON_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  BATON_VERSION="${PROJECT_VERSION}")
baton_set_compile_options(baton_cli)
install(TARGETS baton_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The reference robot side of the UDP bridge (docs/realtime.md).
add_executable(baton_udp_robot baton_udp_robot/main.cpp)
set_target_properties(baton_udp_robot PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(baton_udp_robot PRIVATE baton::baton CLI11::CLI11)
target_compile_definitions(baton_udp_robot PRIVATE BATON_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
baton_set_compile_options(baton_udp_robot)
install(TARGETS baton_udp_robot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
