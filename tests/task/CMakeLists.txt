baton_add_test(test_task SOURCES test_task_spec.cpp LIBS baton_task)
