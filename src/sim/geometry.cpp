#include "baton/sim/geometry.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace baton::sim {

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
