baton_add_test(test_model SOURCES test_robot_model.cpp test_model_errors.cpp test_long_chain.cpp
  test_robot_description.cpp LIBS baton_model)
