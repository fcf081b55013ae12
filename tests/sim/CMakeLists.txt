baton_add_test(test_sim
  SOURCES test_geometry.cpp test_scenario.cpp test_sensors.cpp test_world.cpp test_trial.cpp
    test_replay.cpp test_campaign.cpp test_skill_safety.cpp test_output_file.cpp test_input_checks.cpp
    test_dt.cpp test_renamed_robot.cpp
  LIBS baton_sim)
# test_input_checks.cpp tests the private YAML checks (src/common).
target_include_directories(test_sim PRIVATE ${PROJECT_SOURCE_DIR}/src)

# The physics world (MuJoCo): skipped with a message where MuJoCo was not found.
baton_add_test(test_physics SOURCES test_physics.cpp
  LIBS baton_sim $<$<TARGET_EXISTS:baton_sim_mujoco>:baton_sim_mujoco>)
