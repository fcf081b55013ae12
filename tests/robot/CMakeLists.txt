baton_add_test(test_robot SOURCES test_stop_ramp.cpp test_runner.cpp test_udp.cpp
  test_franka_conversion.cpp
  LIBS baton_robot baton_robot_sim)
# The UDP bridge with its reference robot on loopback at 1 kHz, by the wall clock (two real-time
# threads). On this shared 2-core machine these runs end early with stale_state
# stops and limit violations at the robot (docs/realtime.md, "What has run where").
baton_add_test(test_robot_loopback SOURCES test_udp_loopback.cpp
  LIBS baton_robot baton_robot_sim)
