#pragma once
// Segment and capsule geometry: closest points between segments and capsule distances, the core
// of the distance expressions (point_segment_distance, segment_distance) and of the world's
// collision checks. Allocation-free, noexcept. Positions [m], in any one frame.

#include <Eigen/Core>

#include "baton/expr/types.hpp"

namespace baton::expr {

/// Closest points of segments p0–p1 and q0–q1: parameters s, t in [0, 1] with the closest points
/// p0 + s (p1 − p0) and q0 + t (q1 − q0) (Ericson, Real-Time Collision Detection, §5.1.9).
/// Degenerate segments (|p1 − p0|² or |q1 − q0|² below 1e-14 m²) are points (parameter 0).
/// Parallel segments (sin² of their angle ≤ 1e-14): s = 0 unless that puts t outside [0, 1], where
/// t is clamped and s recomputed — one of the closest pairs of an overlap, at p0's end.
struct SegmentClosest {
  double s = 0.0;         ///< on p0–p1, in [0, 1]
  double t = 0.0;         ///< on q0–q1, in [0, 1]
  double distance = 0.0;  ///< distance between the closest points [m]
};
/// The closest points of segments p0–p1 and q0–q1 (see SegmentClosest).
SegmentClosest closest_segments(const Vector3& p0, const Vector3& p1, const Vector3& q0,
                                const Vector3& q1) noexcept;

/// Closest point parameter s in [0, 1] on segment a–b to point p (0 for a point segment).
double closest_on_segment(const Vector3& a, const Vector3& b, const Vector3& p) noexcept;

/// A capsule: the points within `radius` [m] of segment a–b.
struct Capsule {
  Vector3 a = Vector3::Zero();  ///< one end of the core segment [m]
  Vector3 b = Vector3::Zero();  ///< the other end [m] (= a: a sphere)
  double radius = 0.0;          ///< [m], ≥ 0
};

/// Signed distance between two capsules' surfaces [m] (negative: penetration depth).
double capsule_distance(const Capsule& c1, const Capsule& c2) noexcept;

}  // namespace baton::expr
