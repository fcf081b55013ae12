baton_add_test(test_expr
  SOURCES test_ops.cpp test_rotation.cpp test_chain.cpp test_plan.cpp test_subset.cpp test_distance.cpp
  LIBS baton_expr)
