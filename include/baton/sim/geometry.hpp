#pragma once
// Geometry of the simulated world: the segment and capsule functions of the expression layer
// (baton/expr/geometry.hpp, named here in baton::sim), frame helpers and rotation constructors.
// Allocation-free, noexcept.

#include <Eigen/Geometry>

#include "baton/expr/geometry.hpp"
#include "baton/expr/types.hpp"

namespace baton::sim {

using expr::Frame;
using expr::Matrix3;
using expr::Vector3;

using expr::capsule_distance;
using expr::closest_on_segment;
using expr::closest_segments;
using expr::SegmentClosest;

inline constexpr double kGravity = 9.81;  ///< standard gravity, along −z of {w} [m/s²]

/// A capsule in {w}: points within `radius` of segment a–b.
using WorldCapsule = expr::Capsule;

/// The composition a · b: b's frame given in a's, expressed in a's reference frame.
inline Frame compose(const Frame& a, const Frame& b) noexcept {
  return {a.R * b.R, a.R * b.p + a.p};
}
/// The inverse transform: a⁻¹ = (Rᵀ, −Rᵀ p).
inline Frame inverse(const Frame& a) noexcept {
  return {a.R.transpose(), -(a.R.transpose() * a.p)};
}
/// Rotation matrix of a rotation vector (axis · angle) [rad].
Matrix3 rotation_from_vector(const Vector3& w) noexcept;
/// A rotation whose z axis is `axis` (unit); x is the component of `hint_x` orthogonal to it
/// (or any orthogonal direction if `hint_x` is parallel to the axis).
Matrix3 rotation_with_z(const Vector3& axis, const Vector3& hint_x) noexcept;
/// Rotation from roll, pitch, yaw [rad] (R = Rz(yaw) Ry(pitch) Rx(roll), URDF convention).
Matrix3 rotation_from_rpy(double roll, double pitch, double yaw) noexcept;

}  // namespace baton::sim
