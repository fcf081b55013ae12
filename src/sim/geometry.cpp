#include "baton/sim/geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace baton::sim {

namespace {
constexpr double kEps = 1e-14;
}

double closest_on_segment(const Vector3& a, const Vector3& b, const Vector3& p) noexcept {
  const Vector3 d = b - a;
  const double dd = d.squaredNorm();
  if (dd < kEps) return 0.0;
  return std::clamp((p - a).dot(d) / dd, 0.0, 1.0);
}

// Ericson, Real-Time Collision Detection, §5.1.9, with the degenerate cases.
SegmentClosest closest_segments(const Vector3& p0, const Vector3& p1, const Vector3& q0,
                                const Vector3& q1) noexcept {
  const Vector3 d1 = p1 - p0;
  const Vector3 d2 = q1 - q0;
  const Vector3 r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  double s = 0.0;
  double t = 0.0;
  if (a < kEps && e < kEps) {
    // Both points.
  } else if (a < kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e < kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      // Parallel segments: any s; take 0 and clamp t, then recompute s.
      s = denom > kEps * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  const Vector3 cp = p0 + s * d1;
  const Vector3 cq = q0 + t * d2;
  return {s, t, (cp - cq).norm()};
}

double capsule_distance(const WorldCapsule& c1, const WorldCapsule& c2) noexcept {
  return closest_segments(c1.a, c1.b, c2.a, c2.b).distance - c1.radius - c2.radius;
}

Matrix3 rotation_from_vector(const Vector3& w) noexcept {
  const double angle = w.norm();
  if (angle < 1e-12) return Matrix3::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

Matrix3 rotation_with_z(const Vector3& axis, const Vector3& hint_x) noexcept {
  const Vector3 z = axis.normalized();
  Vector3 x = hint_x - hint_x.dot(z) * z;
  if (x.norm() < 1e-6) {
    const Vector3 other = std::abs(z.x()) < 0.9 ? Vector3::UnitX() : Vector3::UnitY();
    x = other - other.dot(z) * z;
  }
  x.normalize();
  Matrix3 R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

Matrix3 rotation_from_rpy(double roll, double pitch, double yaw) noexcept {
  return (Eigen::AngleAxisd(yaw, Vector3::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3::UnitX()))
      .toRotationMatrix();
}

}  // namespace baton::sim
