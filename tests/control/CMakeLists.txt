baton_add_test(test_joint_limits SOURCES test_joint_limits.cpp LIBS baton_control)
baton_add_test(test_controller SOURCES test_controller.cpp LIBS baton_control)
baton_add_test(test_controller_bounded SOURCES test_controller_bounded.cpp LIBS baton_control)
# The adversarial cases are shared with bench/bench_control_adversarial.cpp.
target_include_directories(test_controller_bounded PRIVATE ${PROJECT_SOURCE_DIR}/bench)
baton_add_test(test_controller_rows SOURCES test_controller_rows.cpp LIBS baton_control)
