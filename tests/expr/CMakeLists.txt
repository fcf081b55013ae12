baton_add_test(test_expr
  SOURCES test_ops.cpp test_rotation.cpp test_chain.cpp test_plan.cpp test_subset.cpp
  LIBS baton_expr)
