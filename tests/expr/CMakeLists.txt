baton_add_test(test_expr
  SOURCES test_ops.cpp test_rotation.cpp test_chain.cpp test_plan.cpp test_subset.cpp test_distance.cpp
  LIBS baton_expr)

# An op of the table without an evaluation kernel fails to compile (op_kernel_check.cmake).
add_test(NAME expr.op_without_kernel_does_not_compile
  COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/op_kernel_check
    "-DINCLUDES=$<JOIN:$<TARGET_PROPERTY:baton_expr,INCLUDE_DIRECTORIES>,|>"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/op_kernel_check.cmake)
