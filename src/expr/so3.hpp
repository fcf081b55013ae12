#pragma once
// Private: SO(3) helpers — exp, log, left Jacobian and its inverse — robust near 0 and π.

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "baton/expr/types.hpp"

namespace baton::expr::detail {

inline Matrix3 skew(const Vector3& v) noexcept {
  Matrix3 K;
  K << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return K;
}

/// Rotation by angle about the unit axis a: c I + s [a]× + (1 − c) a aᵀ.
inline Matrix3 axis_angle(const Vector3& a, double angle) noexcept {
  const double c = std::cos(angle), s = std::sin(angle), t = 1.0 - c;
  Matrix3 R;
  const double xy = a.x() * a.y() * t, xz = a.x() * a.z() * t, yz = a.y() * a.z() * t;
  R(0, 0) = c + a.x() * a.x() * t;
  R(1, 1) = c + a.y() * a.y() * t;
  R(2, 2) = c + a.z() * a.z() * t;
  R(0, 1) = xy - a.z() * s;
  R(1, 0) = xy + a.z() * s;
  R(0, 2) = xz + a.y() * s;
  R(2, 0) = xz - a.y() * s;
  R(1, 2) = yz - a.x() * s;
  R(2, 1) = yz + a.x() * s;
  return R;
}

/// exp([φ]×) = I + (sin θ/θ) K + ((1 − cos θ)/θ²) K², K = [φ]×.
inline Matrix3 so3_exp(const Vector3& phi) noexcept {
  const double t2 = phi.squaredNorm();
  double a, b;
  if (t2 < 1e-4) {  // θ < 1e-2: series, truncation error < 1e-16
    a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0);
    b = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0);
  } else {
    const double t = std::sqrt(t2);
    a = std::sin(t) / t;
    b = (1.0 - std::cos(t)) / t2;
  }
  const Matrix3 K = skew(phi);
  return Matrix3::Identity() + a * K + b * (K * K);
}

/// Left Jacobian J_l(φ) = I + ((1 − cos θ)/θ²) K + ((θ − sin θ)/θ³) K².
inline Matrix3 so3_left_jacobian(const Vector3& phi) noexcept {
  const double t2 = phi.squaredNorm();
  double a, b;
  if (t2 < 1e-4) {
    a = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0);
    b = 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0);
  } else {
    const double t = std::sqrt(t2);
    a = (1.0 - std::cos(t)) / t2;
    b = (t - std::sin(t)) / (t2 * t);
  }
  const Matrix3 K = skew(phi);
  return Matrix3::Identity() + a * K + b * (K * K);
}

/// Inverse left Jacobian J_l⁻¹(φ) = I − ½ K + (1/θ² − cos(θ/2)/(2θ sin(θ/2))) K²; finite up to
/// θ = π (where the coefficient is 1/π²).
inline Matrix3 so3_left_jacobian_inverse(const Vector3& phi) noexcept {
  const double t2 = phi.squaredNorm();
  double c;
  if (t2 < 1e-4) {
    c = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
  } else {
    const double t = std::sqrt(t2);
    const double h = 0.5 * t;
    c = 1.0 / t2 - std::cos(h) / (2.0 * t * std::sin(h));
  }
  const Matrix3 K = skew(phi);
  return Matrix3::Identity() - 0.5 * K + c * (K * K);
}

/// log(R)^∨ = θ u with θ ∈ [0, π], through a Shepperd quaternion with w ≥ 0 (robust near 0 and π).
inline Vector3 so3_log(const Matrix3& R) noexcept {
  const double t = R(0, 0) + R(1, 1) + R(2, 2);
  double w, x, y, z;
  if (t >= R(0, 0) && t >= R(1, 1) && t >= R(2, 2)) {
    const double r = std::sqrt(std::max(0.0, 1.0 + t));
    const double f = 0.5 / r;
    w = 0.5 * r;
    x = (R(2, 1) - R(1, 2)) * f;
    y = (R(0, 2) - R(2, 0)) * f;
    z = (R(1, 0) - R(0, 1)) * f;
  } else if (R(0, 0) >= R(1, 1) && R(0, 0) >= R(2, 2)) {
    const double r = std::sqrt(std::max(0.0, 1.0 + R(0, 0) - R(1, 1) - R(2, 2)));
    const double f = 0.5 / r;
    x = 0.5 * r;
    w = (R(2, 1) - R(1, 2)) * f;
    y = (R(0, 1) + R(1, 0)) * f;
    z = (R(0, 2) + R(2, 0)) * f;
  } else if (R(1, 1) >= R(2, 2)) {
    const double r = std::sqrt(std::max(0.0, 1.0 - R(0, 0) + R(1, 1) - R(2, 2)));
    const double f = 0.5 / r;
    y = 0.5 * r;
    w = (R(0, 2) - R(2, 0)) * f;
    x = (R(0, 1) + R(1, 0)) * f;
    z = (R(1, 2) + R(2, 1)) * f;
  } else {
    const double r = std::sqrt(std::max(0.0, 1.0 - R(0, 0) - R(1, 1) + R(2, 2)));
    const double f = 0.5 / r;
    z = 0.5 * r;
    w = (R(1, 0) - R(0, 1)) * f;
    x = (R(0, 2) + R(2, 0)) * f;
    y = (R(1, 2) + R(2, 1)) * f;
  }
  if (w < 0.0) {
    w = -w;
    x = -x;
    y = -y;
    z = -z;
  }
  const Vector3 v(x, y, z);
  const double n = v.norm();
  double scale;
  if (n < 1e-6) {  // θ < 2e-6: θ/n = (2/w)(1 − n²/(3w²) + ...)
    scale = 2.0 / w * (1.0 - n * n / (3.0 * w * w));
  } else {
    scale = 2.0 * std::atan2(n, w) / n;
  }
  return scale * v;
}

}  // namespace baton::expr::detail
