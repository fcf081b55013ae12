baton_add_test(test_qp_solver SOURCES test_qp_solver.cpp LIBS baton_qp)
baton_add_test(test_qp_instance_file SOURCES test_qp_instance_file.cpp LIBS baton_qp)
baton_add_test(test_qp_bounded SOURCES test_qp_bounded.cpp LIBS baton_qp)
baton_add_test(test_qp_elastic SOURCES test_qp_elastic.cpp LIBS baton_qp)
