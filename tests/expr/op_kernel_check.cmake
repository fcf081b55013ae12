# An op without an evaluation kernel is caught at build time (issue 12; docs/expr.md, "Adding an
# op"). Run by ctest as `cmake -P`: copies src/expr, adds a row to the op table (node.hpp,
# BATON_EXPR_OPS) and compiles the plan (plan.cpp, where the dispatch is generated) twice:
#   without a kernel for the new op, the compile must fail with "use of deleted function" naming
#   the op's kernel;
#   with a kernel for it (BATON_KERNEL in kernels.hpp), the same compile must succeed, so the
#   failure above is the missing kernel and nothing else.
# Arguments: -DCXX=compiler -DSOURCE_DIR=repository -DWORK_DIR=scratch -DINCLUDES=a|b|...
foreach(var CXX SOURCE_DIR WORK_DIR INCLUDES)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "op_kernel_check.cmake: -D${var}=... missing")
  endif()
endforeach()
string(REPLACE "|" ";" includes "${INCLUDES}")
set(flags -std=c++20 -fsyntax-only -I${WORK_DIR})
foreach(dir IN LISTS includes)
  list(APPEND flags -I${dir})
endforeach()

set(op kernel_check_op)
set(row "X(add, scalar, 2, none)")

# Copies src/expr to WORK_DIR/expr with the op's row in the table, and its kernel if `kernel`.
function(prepare kernel)
  file(REMOVE_RECURSE ${WORK_DIR}/expr)
  file(COPY ${SOURCE_DIR}/src/expr DESTINATION ${WORK_DIR})
  file(READ ${WORK_DIR}/expr/node.hpp node)
  string(FIND "${node}" "${row}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "src/expr/node.hpp: the table row '${row}' to add an op after is gone")
  endif()
  string(REPLACE "${row}" "${row} X(${op}, scalar, 1, none)" node "${node}")
  file(WRITE ${WORK_DIR}/expr/node.hpp "${node}")
  if(kernel)
    file(READ ${WORK_DIR}/expr/kernels.hpp kernels)
    set(marker "/// Operand value indices")
    string(FIND "${kernels}" "${marker}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "src/expr/kernels.hpp: '${marker}' (before the dispatch) is gone")
    endif()
    string(REPLACE "${marker}"
      "BATON_KERNEL(${op}) {\n  s[in.out] = s[a[0]];\n  for (int k = 0; k < nc; ++k) o[k] = d[c[k]];\n}\n${marker}"
      kernels "${kernels}")
    file(WRITE ${WORK_DIR}/expr/kernels.hpp "${kernels}")
  endif()
endfunction()

function(compile out_result out_log)
  execute_process(COMMAND ${CXX} ${flags} ${WORK_DIR}/expr/plan.cpp
    RESULT_VARIABLE result OUTPUT_VARIABLE log ERROR_VARIABLE log)
  set(${out_result} ${result} PARENT_SCOPE)
  set(${out_log} "${log}" PARENT_SCOPE)
endfunction()

prepare(OFF)
compile(result log)
if(result EQUAL 0)
  message(FATAL_ERROR "an op without a kernel compiled: the dispatch no longer catches it")
endif()
if(NOT log MATCHES "deleted function[^\n]*Code::${op}")
  message(FATAL_ERROR "the compile without a kernel failed, but not for the missing kernel:\n${log}")
endif()
message(STATUS "without a kernel: the compile fails (use of deleted function kernel<Code::${op}>)")

prepare(ON)
compile(result log)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "with its kernel, the op does not compile either:\n${log}")
endif()
message(STATUS "with its kernel: the compile succeeds")
file(REMOVE_RECURSE ${WORK_DIR}/expr)
