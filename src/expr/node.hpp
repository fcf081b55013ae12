#pragma once
// Private: the immutable graph node behind the expression handles.

#include <array>
#include <cstdint>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "baton/expr/expression.hpp"
#include "baton/expr/types.hpp"

namespace baton::expr::detail {

enum class Type : std::uint8_t { scalar = 0, vector = 1, rotation = 2, frame = 3 };

inline constexpr int rows_of(Type t) noexcept {
  return t == Type::scalar ? 1 : (t == Type::frame ? 6 : 3);
}

enum class Payload : std::uint8_t {
  none,    // —
  index,   // Node::index → Instruction::aux[0]
  vector,  // Node::v → a vector constant, its pool index in Instruction::aux[0]
  scalar,  // Node::s → a scalar constant, its pool index in Instruction::aux[0]
};

/// Operands of an n-ary op (any number; stored in the plan's operand pool, not inline).
inline constexpr int kAnyArity = -1;

// The operation table, the one list of node operations: X(name, result type, operands, payload).
// Adding an op: a line here, its kernel `BATON_KERNEL(name)` in src/expr/kernels.hpp (the plan's
// dispatch is generated from this table: an op without a kernel does not compile), and its
// builder function in expression.hpp/.cpp (`make<Op::name>(operands...)`, whose operand count is
// checked against this table at compile time). See docs/expr.md, "Adding an op".
#define BATON_EXPR_OPS(X)                                         \
  /* scalar */                                                    \
  X(add, scalar, 2, none)                                         \
  X(sub, scalar, 2, none)                                         \
  X(mul, scalar, 2, none)                                         \
  X(div, scalar, 2, none)                                         \
  X(neg, scalar, 1, none)                                         \
  X(sin, scalar, 1, none)                                         \
  X(cos, scalar, 1, none)                                         \
  X(tan, scalar, 1, none)                                         \
  X(asin, scalar, 1, none)                                        \
  X(acos, scalar, 1, none)                                        \
  X(atan2, scalar, 2, none)                                       \
  X(exp, scalar, 1, none)                                         \
  X(log, scalar, 1, none)                                         \
  X(sqrt, scalar, 1, none)                                        \
  X(abs, scalar, 1, none)                                         \
  X(square, scalar, 1, none)                                      \
  X(min, scalar, 2, none)                                         \
  X(max, scalar, 2, none)                                         \
  X(clamp, scalar, 3, none)                                       \
  X(conditional, scalar, 3, none)                                 \
  X(smooth_conditional, scalar, 3, scalar) /* s = width */        \
  X(min_jerk, scalar, 3, none)                                    \
  X(sum, scalar, kAnyArity, none)                                 \
  X(dot, scalar, 2, none)                                         \
  X(norm, scalar, 1, none)                                        \
  X(coord, scalar, 1, index)                                      \
  X(point_segment_distance, scalar, 3, none) /* p, a, b */        \
  X(segment_distance, scalar, 4, none)       /* p0, p1, q0, q1 */ \
  /* vector */                                                    \
  X(vadd, vector, 2, none)                                        \
  X(vsub, vector, 2, none)                                        \
  X(vneg, vector, 1, none)                                        \
  X(smulv, vector, 2, none) /* scalar · vector: (s, v) */        \
  X(vdivs, vector, 2, none)                                       \
  X(cross, vector, 2, none)                                       \
  X(normalized, vector, 1, none)                                  \
  X(make_vector, vector, 3, none)                                 \
  X(lerp, vector, 3, none)                                        \
  X(rot_mul_vec, vector, 2, none)                                 \
  X(rot_col, vector, 1, index)                                    \
  X(rot_log, vector, 1, none)                                     \
  X(origin, vector, 1, none)                                      \
  X(frame_mul_point, vector, 2, none)                             \
  /* rotation */                                                  \
  X(rot_mul, rotation, 2, none)                                   \
  X(rot_inv, rotation, 1, none)                                   \
  X(rot_axis_const, rotation, 1, vector) /* v = unit axis */      \
  X(rot_exp, rotation, 1, none)                                   \
  X(rotation_of, rotation, 1, none)                               \
  /* frame */                                                     \
  X(frame_mul, frame, 2, none)                                    \
  X(frame_inv, frame, 1, none)                                    \
  X(frame_rp, frame, 2, none)                                     \
  X(frame_r, frame, 1, none)                                      \
  X(frame_p, frame, 1, none)

/// Graph operations (node level): the table's ops, then the leaves (which are not instructions).
/// The plan's instruction codes (src/expr/kernels.hpp) add fused forms.
enum class Op : std::uint8_t {
#define BATON_EXPR_OP_ENUM(name, type, arity, payload) name,
  BATON_EXPR_OPS(BATON_EXPR_OP_ENUM)
#undef BATON_EXPR_OP_ENUM
  // leaves
  constant,
  variable,
  input,
};

inline constexpr bool is_leaf(Op op) noexcept {
  return op >= Op::constant;
}

struct OpInfo {
  Type type;
  int arity;
  Payload payload;
};

/// The table's row of a (non-leaf) op.
inline constexpr OpInfo kOpInfo[] = {
#define BATON_EXPR_OP_INFO(name, type, arity, payload) {Type::type, arity, Payload::payload},
    BATON_EXPR_OPS(BATON_EXPR_OP_INFO)
#undef BATON_EXPR_OP_INFO
};
static_assert(std::size(kOpInfo) == static_cast<std::size_t>(Op::constant),
              "one table row per op, the leaves after the ops");

inline constexpr const OpInfo& op_info(Op op) noexcept {
  return kOpInfo[static_cast<std::size_t>(op)];
}

struct Node {
  Type type = Type::scalar;
  Op op = Op::constant;
  int nargs = 0;
  std::vector<NodePtr> args;  // nargs operands
  // payload
  double s = 0.0;
  Vector3 v = Vector3::Zero();
  Matrix3 m = Matrix3::Identity();
  int index = 0;
  std::string name;
  VariableKind kind = VariableKind::joint;
};

}  // namespace baton::expr::detail
