#pragma once
// Step 1: validation of a problem against a solver's capacity.

#include "baton/qp/problem.hpp"
#include "baton/qp/result.hpp"

namespace baton::qp::detail {

/// Returns SolveStatus::optimal when `p` is valid for a solver of capacity `dims`; otherwise
/// SolveStatus::invalid_input with `fault` naming the field, row and column.
SolveStatus check_input(const ProblemView& p, const Dimensions& dims, Fault& fault) noexcept;

}  // namespace baton::qp::detail
