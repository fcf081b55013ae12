baton_add_test(test_handover SOURCES test_phases.cpp test_skill.cpp LIBS baton_handover)
