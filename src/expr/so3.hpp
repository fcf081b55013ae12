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

/// sin and cos of x, inlined (once per joint and per rotation per cycle, where a call to the
/// library's sincos costs more than the kinematics around it): reduction by π/2 with fused
/// multiply-adds (π/2 in three parts, so that x near a multiple of π/2 keeps its digits), then
/// fdlibm's minimax kernels on [−π/4, π/4]. Within 1 ulp of std::sin / std::cos for |x| ≤ 1e5 (test
/// `FastSinCosIsWithinOneUlp`); beyond, and for NaN and ±inf, std::sin / std::cos.
inline void sin_cos(double x, double& sine, double& cosine) noexcept {
  if (!(std::abs(x) <= 1e5)) {
    sine = std::sin(x);
    cosine = std::cos(x);
    return;
  }
  const double k = std::nearbyint(x * 0x1.45f306dc9c883p-1);  // x · 2/π
  double r = std::fma(-k, 0x1.921fb54442d18p+0, x);           // − k · (π/2)_hi
  r = std::fma(-k, 0x1.1a62633145c07p-54, r);                 // − k · (π/2)_mid
  r = std::fma(-k, -0x1.f1976b7ed8fbcp-110, r);               // − k · (π/2)_lo
  const double z = r * r;
  const double sr = 8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 +
                         z * (2.75573137070700676789e-06 +
                              z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)));
  const double s = r + r * z * (-1.66666666666666324348e-01 + z * sr);
  const double cr =
      z * (4.16666666666666019037e-02 +
           z * (-1.38888888888741095749e-03 +
                z * (2.48015872894767294178e-05 +
                     z * (-2.75573143513906633035e-07 +
                          z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  const double c = w + (((1.0 - w) - hz) + z * cr);
  // Quadrant n: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s).
  const int n = static_cast<int>(k) & 3;
  sine = (n & 1) != 0 ? c : s;
  cosine = (n & 1) != 0 ? s : c;
  if (n >= 2) sine = -sine;
  if (n == 1 || n == 2) cosine = -cosine;
}

/// Rotation by angle about the unit axis a: c I + s [a]× + (1 − c) a aᵀ.
inline Matrix3 axis_angle(const Vector3& a, double angle) noexcept {
  double s, c;
  sin_cos(angle, s, c);
  const double t = 1.0 - c;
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
    double s, c;
    sin_cos(t, s, c);
    a = s / t;
    b = (1.0 - c) / t2;
  }
  const Matrix3 K = skew(phi);
  return Matrix3::Identity() + a * K + b * (K * K);
}

/// exp([φ]×) (as so3_exp) and the left Jacobian J_l(φ) = I + ((1 − cos θ)/θ²) K + ((θ − sin θ)/θ³)
/// K², from one sine and cosine.
inline void so3_exp_and_left_jacobian(const Vector3& phi, Matrix3& R, Matrix3& J) noexcept {
  const double t2 = phi.squaredNorm();
  double a, b, c3;  // sin θ/θ, (1 − cos θ)/θ², (θ − sin θ)/θ³
  if (t2 < 1e-4) {
    a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0);
    b = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0);
    c3 = 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0);
  } else {
    const double t = std::sqrt(t2);
    double s, c;
    sin_cos(t, s, c);
    a = s / t;
    b = (1.0 - c) / t2;
    c3 = (t - s) / (t2 * t);
  }
  const Matrix3 K = skew(phi);
  const Matrix3 K2 = K * K;
  R = Matrix3::Identity() + a * K + b * K2;
  J = Matrix3::Identity() + b * K + c3 * K2;
}

/// log(R)^∨ = θ u with θ ∈ [0, π], through a Shepperd quaternion with w ≥ 0 (robust near 0 and π).
/// With `jacobian_inverse`, also the inverse left Jacobian there, J_l⁻¹(φ) = I − ½ K + (1/θ² −
/// cos(θ/2)/(2θ sin(θ/2))) K² (finite up to θ = π, where the coefficient is 1/π²), from the same
/// quaternion: cos(θ/2)/sin(θ/2) = w/|(x, y, z)|, no trigonometric call.
inline Vector3 so3_log(const Matrix3& R, Matrix3* jacobian_inverse = nullptr) noexcept {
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
  const Vector3 phi = scale * v;
  if (jacobian_inverse != nullptr) {
    const double t2 = phi.squaredNorm();
    double c;
    if (t2 < 1e-4) {
      c = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
    } else {
      const double theta = scale * n;
      c = 1.0 / t2 - w / (2.0 * theta * n);
    }
    const Matrix3 K = skew(phi);
    *jacobian_inverse = Matrix3::Identity() - 0.5 * K + c * (K * K);
  }
  return phi;
}

}  // namespace baton::expr::detail
