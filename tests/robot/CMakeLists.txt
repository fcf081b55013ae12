baton_add_test(test_robot SOURCES test_stop_ramp.cpp test_runner.cpp test_udp.cpp
  test_franka_conversion.cpp
  LIBS baton_robot baton_robot_sim $<$<TARGET_EXISTS:baton_sim_mujoco>:baton_sim_mujoco>)
# The UDP bridge with its reference robot on loopback, in lockstep on a virtual clock (the
# protocol, the faults and the watchdogs; deterministic on a loaded machine). The 1 kHz wall-clock
# run is a measured command, not a test (docs/realtime.md).
baton_add_test(test_robot_loopback SOURCES test_udp_loopback.cpp
  LIBS baton_robot baton_robot_sim)
