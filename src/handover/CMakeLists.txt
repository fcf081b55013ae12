baton_add_layer(handover
  SOURCES avoidance.cpp grasp_choice.cpp phases.cpp phase_benchmark.cpp parameters.cpp perception.cpp skill.cpp
  DEPENDS baton_control yaml-cpp)
