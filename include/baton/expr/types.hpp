#pragma once
// Value types of the expression layer. SI units: positions [m], angles [rad], time [s].

#include <Eigen/Core>

namespace baton::expr {

using Vector3 = Eigen::Vector3d;  ///< points [m], directions, angular velocities [rad/s]
using Matrix3 = Eigen::Matrix3d;  ///< rotation matrices (orthonormal, det +1)

/// A rigid transform: a point with coordinates x_local in this frame has x_ref = R x_local + p in
/// the reference frame.
struct Frame {
  Matrix3 R = Matrix3::Identity();  ///< the frame's axes in the reference frame
  Vector3 p = Vector3::Zero();      ///< the frame's origin in the reference frame [m]
};

/// What a variable stands for. All kinds are derivative columns; the kind is metadata for the
/// layers above (the controller solves for joint and feature velocities; time gives ∂e/∂t).
enum class VariableKind { joint, feature, time };

}  // namespace baton::expr
