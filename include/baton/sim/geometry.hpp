#pragma once
// Closest points between segments and capsule distances, the geometric core of the collision
// checks. Allocation-free, noexcept.

#include <Eigen/Geometry>

#include "baton/expr/types.hpp"

namespace baton::sim {

using expr::Frame;
using expr::Matrix3;
using expr::Vector3;

/// Closest points of segments p0–p1 and q0–q1: parameters s, t in [0, 1] with the closest points
/// p0 + s (p1 − p0) and q0 + t (q1 − q0). Degenerate segments (points) are handled.
struct SegmentClosest {
  double s = 0.0;
  double t = 0.0;
  double distance = 0.0;  ///< distance between the closest points [m]
};
SegmentClosest closest_segments(const Vector3& p0, const Vector3& p1, const Vector3& q0,
                                const Vector3& q1) noexcept;

/// Closest point parameter s in [0, 1] on segment a–b to point p.
double closest_on_segment(const Vector3& a, const Vector3& b, const Vector3& p) noexcept;

/// A capsule in {w}: points within `radius` of segment a–b.
struct WorldCapsule {
  Vector3 a = Vector3::Zero();
  Vector3 b = Vector3::Zero();
  double radius = 0.0;
};

/// Signed distance between two capsules' surfaces [m] (negative: penetration depth).
double capsule_distance(const WorldCapsule& c1, const WorldCapsule& c2) noexcept;

/// Frame composition and inverse helpers.
inline Frame compose(const Frame& a, const Frame& b) noexcept {
  return {a.R * b.R, a.R * b.p + a.p};
}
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
