baton_add_layer(task
  SOURCES task_spec.cpp
  DEPENDS baton_expr baton_model)
