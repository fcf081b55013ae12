baton_add_layer(expr
  SOURCES expression.cpp geometry.cpp plan.cpp
  DEPENDS Eigen3::Eigen)
