baton_add_layer(sim
  SOURCES geometry.cpp scenario.cpp soft_hand.cpp robot.cpp human.cpp tracker.cpp
    wrench_sensor.cpp world.cpp
  DEPENDS baton_model yaml-cpp)
