#pragma once
// Private: the immutable graph node behind the expression handles.

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "baton/expr/expression.hpp"
#include "baton/expr/types.hpp"

namespace baton::expr::detail {

enum class Type : std::uint8_t { scalar = 0, vector = 1, rotation = 2, frame = 3 };

inline constexpr int rows_of(Type t) noexcept {
  return t == Type::scalar ? 1 : (t == Type::frame ? 6 : 3);
}

/// Graph operations (node level). The plan's instruction opcodes (plan.cpp) add fused forms.
enum class Op : std::uint8_t {
  // leaves
  constant,
  variable,
  input,
  // scalar
  add,
  sub,
  mul,
  div,
  neg,
  sin,
  cos,
  tan,
  asin,
  acos,
  atan2,
  exp,
  log,
  sqrt,
  abs,
  square,
  min,
  max,
  clamp,
  conditional,
  smooth_conditional,  // payload s = width
  min_jerk,
  dot,
  norm,
  coord,  // payload index
  // vector
  vadd,
  vsub,
  vneg,
  smulv,  // scalar · vector: args (s, v)
  vdivs,
  cross,
  normalized,
  make_vector,
  lerp,
  rot_mul_vec,
  rot_col,  // payload index
  rot_log,
  origin,
  frame_mul_point,
  // rotation
  rot_mul,
  rot_inv,
  rot_axis_const,  // payload v = unit axis; arg angle
  rot_exp,
  rotation_of,
  // frame
  frame_mul,
  frame_inv,
  frame_rp,
  frame_r,
  frame_p,
};

struct Node {
  Type type = Type::scalar;
  Op op = Op::constant;
  int nargs = 0;
  std::array<NodePtr, 3> args;
  // payload
  double s = 0.0;
  Vector3 v = Vector3::Zero();
  Matrix3 m = Matrix3::Identity();
  int index = 0;
  std::string name;
  VariableKind kind = VariableKind::joint;
};

}  // namespace baton::expr::detail
