#pragma once
// The whole expression layer: value types, expressions, compiled plans, segment geometry.

#include "baton/expr/expression.hpp"  // IWYU pragma: export
#include "baton/expr/geometry.hpp"    // IWYU pragma: export
#include "baton/expr/plan.hpp"        // IWYU pragma: export
#include "baton/expr/types.hpp"       // IWYU pragma: export
