baton_add_layer(model
  SOURCES robot_model.cpp robot_description.cpp
  DEPENDS baton_expr urdfdom::urdfdom_model console_bridge::console_bridge yaml-cpp)
