#include "baton/expr/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace baton::expr {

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

double capsule_distance(const Capsule& c1, const Capsule& c2) noexcept {
  return closest_segments(c1.a, c1.b, c2.a, c2.b).distance - c1.radius - c2.radius;
}

}  // namespace baton::expr
