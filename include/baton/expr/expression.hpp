#pragma once
// Expression graphs: scalar, 3-vector, rotation and frame valued nodes with exact forward
// derivatives. Handles are cheap to copy (one shared pointer to an immutable node). Building a node
// allocates and throws baton::Error on bad input (NaN constant, zero axis, ...); evaluation happens
// only in a compiled baton::expr::Plan (plan.hpp).
//
// Derivative conventions, per variable column x_j (see docs/expr.md):
//   ScalarExpr   ∂s/∂x_j                                   (1 row)
//   VectorExpr   ∂v/∂x_j                                   (3 rows)
//   RotationExpr ω_j with ∂R/∂x_j = [ω_j]× R               (3 rows, in the reference frame)
//   FrameExpr    rows 0–2 ∂p/∂x_j, rows 3–5 ω_j            (6 rows: geometric Jacobian, linear
//   first)
// Units: for a revolute joint [m/rad] and [rad/rad]; for time [m/s], [rad/s].

#include <memory>
#include <span>
#include <string>

#include "baton/expr/types.hpp"

namespace baton::expr {

namespace detail {
struct Node;
using NodePtr = std::shared_ptr<const Node>;
}  // namespace detail

/// A scalar-valued expression. Implicitly constructible from a double (a constant).
class ScalarExpr {
 public:
  /// The constant 0.
  ScalarExpr();
  /// A constant; throws baton::Error if value is NaN or infinite.
  ScalarExpr(double value);  // NOLINT(google-explicit-constructor): deliberate convenience
  /// The expression of a graph node (the layer's own construction; users build with the
  /// functions below).
  explicit ScalarExpr(detail::NodePtr node) : node_(std::move(node)) {}
  /// The graph node (shared, immutable).
  const detail::NodePtr& node() const noexcept { return node_; }

 private:
  detail::NodePtr node_;
};

/// A 3-vector-valued expression (positions [m], directions, rotation vectors [rad]).
class VectorExpr {
 public:
  /// The constant zero vector.
  VectorExpr();
  /// The expression of a graph node.
  explicit VectorExpr(detail::NodePtr node) : node_(std::move(node)) {}
  /// The graph node (shared, immutable).
  const detail::NodePtr& node() const noexcept { return node_; }

 private:
  detail::NodePtr node_;
};

/// A rotation-valued expression (an orthonormal 3×3 matrix).
class RotationExpr {
 public:
  /// The constant identity.
  RotationExpr();
  /// The expression of a graph node.
  explicit RotationExpr(detail::NodePtr node) : node_(std::move(node)) {}
  /// The graph node (shared, immutable).
  const detail::NodePtr& node() const noexcept { return node_; }

 private:
  detail::NodePtr node_;
};

/// A frame-valued expression (rigid transform, x_ref = R x_local + p).
class FrameExpr {
 public:
  /// The constant identity frame.
  FrameExpr();
  /// The expression of a graph node.
  explicit FrameExpr(detail::NodePtr node) : node_(std::move(node)) {}
  /// The graph node (shared, immutable).
  const detail::NodePtr& node() const noexcept { return node_; }

 private:
  detail::NodePtr node_;
};

// ---------------------------------------------------------------------------------------------
// Leaves

/// A constant scalar; throws baton::Error on NaN or inf.
ScalarExpr constant(double value);
/// A constant vector; throws baton::Error on NaN or inf entries.
VectorExpr constant(const Vector3& value);
/// A constant rotation; throws baton::Error unless R is orthonormal with det +1 (to 1e-9).
RotationExpr constant_rotation(const Matrix3& R);
/// A constant frame; R is validated as in constant_rotation.
FrameExpr constant(const Frame& value);

/// A new derivative column: a joint, feature or time variable. Each call makes a distinct variable
/// (identity by node, not by name). Throws baton::Error on an empty name.
ScalarExpr variable(std::string name, VariableKind kind);

/// Input channels, written by the application every cycle (Plan::set_input); no derivative. In one
/// plan, inputs with the same name and type are one channel; the same name with different types is
/// an error at compile. Throw baton::Error on an empty name.
ScalarExpr input_scalar(std::string name);
VectorExpr input_vector(std::string name);      ///< a vector input channel (see input_scalar)
RotationExpr input_rotation(std::string name);  ///< a rotation input channel (see input_scalar)
FrameExpr input_frame(std::string name);        ///< a frame input channel (see input_scalar)

// ---------------------------------------------------------------------------------------------
// Scalar operations

ScalarExpr operator+(const ScalarExpr& a, const ScalarExpr& b);  ///< a + b
ScalarExpr operator-(const ScalarExpr& a, const ScalarExpr& b);  ///< a − b
ScalarExpr operator*(const ScalarExpr& a, const ScalarExpr& b);  ///< a · b
ScalarExpr operator/(const ScalarExpr& a, const ScalarExpr& b);  ///< IEEE on division by 0
ScalarExpr operator-(const ScalarExpr& a);                       ///< −a

ScalarExpr sin(const ScalarExpr& a);   ///< sin a (a in [rad])
ScalarExpr cos(const ScalarExpr& a);   ///< cos a (a in [rad])
ScalarExpr tan(const ScalarExpr& a);   ///< tan a (a in [rad]; IEEE at the poles)
ScalarExpr asin(const ScalarExpr& a);  ///< argument clamped to [-1, 1]; derivative 0 at |a| ≥ 1
ScalarExpr acos(const ScalarExpr& a);  ///< argument clamped to [-1, 1]; derivative 0 at |a| ≥ 1
ScalarExpr atan2(const ScalarExpr& y, const ScalarExpr& x);  ///< derivative 0 at (0, 0)
ScalarExpr exp(const ScalarExpr& a);                         ///< eᵃ
ScalarExpr log(const ScalarExpr& a);                         ///< natural log of max(a, DBL_MIN)
ScalarExpr sqrt(const ScalarExpr& a);    ///< sqrt(max(a, 0)); derivative 0 at a ≤ 0
ScalarExpr abs(const ScalarExpr& a);     ///< derivative sign(a), 0 at 0
ScalarExpr square(const ScalarExpr& a);  ///< a²
ScalarExpr min(const ScalarExpr& a, const ScalarExpr& b);  ///< ties pick a
ScalarExpr max(const ScalarExpr& a, const ScalarExpr& b);  ///< ties pick a
/// x limited to [lo, hi] (lo if x < lo, hi if x > hi), derivative of the selected operand.
ScalarExpr clamp(const ScalarExpr& x, const ScalarExpr& lo, const ScalarExpr& hi);
/// Switch: a if c ≥ 0 else b; derivative of the selected branch (c's derivative does not enter).
ScalarExpr conditional(const ScalarExpr& c, const ScalarExpr& a, const ScalarExpr& b);
/// C¹ blend of the switch over c ∈ [-width/2, width/2]: w a + (1 − w) b with
/// w = 3τ² − 2τ³, τ = clamp(c/width + 1/2, 0, 1). Exact derivative (incl. ∂w/∂c (a − b)).
/// Throws baton::Error unless width > 0 and finite.
ScalarExpr smooth_conditional(const ScalarExpr& c, const ScalarExpr& a, const ScalarExpr& b,
                              double width);
/// The sum of any number of terms (one n-ary node); the empty sum is the constant 0.
ScalarExpr sum(std::span<const ScalarExpr> terms);
/// Minimum-jerk profile s = 10τ³ − 15τ⁴ + 6τ⁵, τ = clamp((t − t0)/duration, 0, 1), in [0, 1].
/// Exact derivatives w.r.t. t, t0 and duration; duration ≤ 0 gives the step (t ≥ t0 ? 1 : 0).
ScalarExpr min_jerk(const ScalarExpr& t, const ScalarExpr& t0, const ScalarExpr& duration);

// ---------------------------------------------------------------------------------------------
// Vector operations

VectorExpr operator+(const VectorExpr& a, const VectorExpr& b);  ///< a + b
VectorExpr operator-(const VectorExpr& a, const VectorExpr& b);  ///< a − b
VectorExpr operator-(const VectorExpr& a);                       ///< −a
VectorExpr operator*(const ScalarExpr& s, const VectorExpr& v);  ///< s v
VectorExpr operator*(const VectorExpr& v, const ScalarExpr& s);  ///< same node as s * v
VectorExpr operator/(const VectorExpr& v, const ScalarExpr& s);  ///< v / s (IEEE at s = 0)
ScalarExpr dot(const VectorExpr& a, const VectorExpr& b);        ///< a · b
VectorExpr cross(const VectorExpr& a, const VectorExpr& b);      ///< a × b
ScalarExpr norm(const VectorExpr& v);                            ///< derivative 0 at v = 0
/// v / |v|; the zero vector gives the zero vector with zero derivative.
VectorExpr normalized(const VectorExpr& v);
/// Component i ∈ {0, 1, 2}; throws baton::Error otherwise.
ScalarExpr coord(const VectorExpr& v, int i);
ScalarExpr x(const VectorExpr& v);  ///< component 0
ScalarExpr y(const VectorExpr& v);  ///< component 1
ScalarExpr z(const VectorExpr& v);  ///< component 2
/// The vector (sx, sy, sz).
VectorExpr vector(const ScalarExpr& sx, const ScalarExpr& sy, const ScalarExpr& sz);
/// a + s (b − a).
VectorExpr lerp(const VectorExpr& a, const VectorExpr& b, const ScalarExpr& s);

// ---------------------------------------------------------------------------------------------
// Distances (baton/expr/geometry.hpp), [m], with exact derivatives where they exist (docs/expr.md)

/// Distance from point p to segment a–b (a point if a = b). Derivative n · (dp − (1 − t) da − t db)
/// at the closest point a + t (b − a), n the unit direction from it to p; 0 at distance 0.
ScalarExpr point_segment_distance(const VectorExpr& p, const VectorExpr& a, const VectorExpr& b);
/// Distance between segments p0–p1 and q0–q1 (closest_segments). Derivative
/// n · ((1 − s) dp0 + s dp1 − (1 − t) dq0 − t dq1) at the closest pair (s, t); 0 at distance 0.
/// Between two capsules: segment_distance(...) − r1 − r2.
ScalarExpr segment_distance(const VectorExpr& p0, const VectorExpr& p1, const VectorExpr& q0,
                            const VectorExpr& q1);

// ---------------------------------------------------------------------------------------------
// Rotation operations

RotationExpr operator*(const RotationExpr& a, const RotationExpr& b);  ///< a b (compose)
RotationExpr inverse(const RotationExpr& R);                       ///< transpose; ω' = −Rᵀ ω
VectorExpr operator*(const RotationExpr& R, const VectorExpr& v);  ///< R v (rotate)
VectorExpr x_axis(const RotationExpr& R);                          ///< column 0
VectorExpr y_axis(const RotationExpr& R);                          ///< column 1
VectorExpr z_axis(const RotationExpr& R);                          ///< column 2
RotationExpr rot_x(const ScalarExpr& angle);  ///< rotation by angle [rad] about x
RotationExpr rot_y(const ScalarExpr& angle);  ///< rotation by angle [rad] about y
RotationExpr rot_z(const ScalarExpr& angle);  ///< rotation by angle [rad] about z
/// Rotation by angle [rad] about a constant axis (normalised here; throws baton::Error if zero or
/// not finite). The fast path for revolute joints: frame(rot_axis(axis, q)).
RotationExpr rot_axis(const Vector3& axis, const ScalarExpr& angle);
/// Rotation by angle about a variable axis: exp(angle · normalized(axis)). A constant axis takes
/// the constant-axis path (and is validated).
RotationExpr rot_axis(const VectorExpr& axis, const ScalarExpr& angle);
/// Rotation vector log(R)^∨ = θ u, θ ∈ [0, π]; exact derivative J_l⁻¹(φ) ω, finite up to θ = π.
VectorExpr log(const RotationExpr& R);
/// exp([φ]×); derivative ω = J_l(φ) dφ.
RotationExpr exp(const VectorExpr& phi);
/// R0 · exp(s · log(R0ᵀ R1)): R0 at s = 0, R1 at s = 1.
RotationExpr slerp(const RotationExpr& R0, const RotationExpr& R1, const ScalarExpr& s);

// ---------------------------------------------------------------------------------------------
// Frame operations

FrameExpr operator*(const FrameExpr& a, const FrameExpr& b);  ///< a b (compose transforms)
FrameExpr inverse(const FrameExpr& F);                        ///< (Rᵀ, −Rᵀ p)
/// Transform a point: R v + p.
VectorExpr operator*(const FrameExpr& F, const VectorExpr& point);
VectorExpr origin(const FrameExpr& F);                        ///< p
RotationExpr rotation(const FrameExpr& F);                    ///< R
FrameExpr frame(const RotationExpr& R, const VectorExpr& p);  ///< the frame (R, p)
FrameExpr frame(const RotationExpr& R);                       ///< zero translation
FrameExpr frame(const VectorExpr& p);                         ///< identity rotation
/// frame(d · constant(axis)) with axis normalised (throws if zero): a prismatic joint's motion.
FrameExpr translate(const Vector3& axis, const ScalarExpr& d);

// Compile-time fast paths (plan.hpp), chosen by pattern, not by separate functions:
//   F * constant(C),  constant(C) * F,  F * frame(rot_axis(a, q)),  F * frame(q * constant(a)),
//   (F * constant(C)) * frame(rot_axis(a, q))  — a robot chain T = T · Origin · Motion(q);
//   inverse(F1) * F2, inverse(R1) * R2, inverse(R) * v.
// A sub-expression is fused into its user only if nothing else uses it.

}  // namespace baton::expr
