baton_add_test(test_handover SOURCES test_avoidance.cpp test_grasp_choice.cpp test_phases.cpp test_skill.cpp LIBS baton_handover)
# test_phases.cpp uses the private workload header handover/phase_benchmark.hpp.
target_include_directories(test_handover PRIVATE ${PROJECT_SOURCE_DIR}/src)
