baton_add_layer(qp
  SOURCES
    check_input.cpp
    solver.cpp
    status.cpp
    instance_file.cpp
  DEPENDS Eigen3::Eigen ZLIB::ZLIB)
