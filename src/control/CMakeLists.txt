baton_add_layer(control
  SOURCES joint_limits.cpp controller.cpp
  DEPENDS baton_task baton_qp Eigen3::Eigen)
