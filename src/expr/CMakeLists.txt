baton_add_layer(expr
  SOURCES expression.cpp plan.cpp
  DEPENDS Eigen3::Eigen)
