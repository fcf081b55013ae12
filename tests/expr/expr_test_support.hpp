#pragma once
// Shared helpers of the expr tests: central finite differences of plan outputs and the Panda-like
// chain built from the URDF joint origins.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "baton/expr/expr.hpp"

namespace baton::expr::test {

/// ω from a central difference of R: vee((R(x+h) − R(x−h))/(2h) · Rᵀ(x)).
inline Vector3 omega_fd(const Matrix3& plus, const Matrix3& minus, const Matrix3& at, double h) {
  const Matrix3 W = (plus - minus) / (2.0 * h) * at.transpose();
  return 0.5 * Vector3(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1));
}

inline Eigen::VectorXd fd_column(double plus, double minus, const double&, double h) {
  Eigen::VectorXd c(1);
  c[0] = (plus - minus) / (2.0 * h);
  return c;
}
inline Eigen::VectorXd fd_column(const Vector3& plus, const Vector3& minus, const Vector3&,
                                 double h) {
  return (plus - minus) / (2.0 * h);
}
inline Eigen::VectorXd fd_column(const Matrix3& plus, const Matrix3& minus, const Matrix3& at,
                                 double h) {
  return omega_fd(plus, minus, at, h);
}
inline Eigen::VectorXd fd_column(const Frame& plus, const Frame& minus, const Frame& at, double h) {
  Eigen::VectorXd c(6);
  c.head<3>() = (plus.p - minus.p) / (2.0 * h);
  c.tail<3>() = omega_fd(plus.R, minus.R, at.R, h);
  return c;
}

template <class T>
T copy_value(const Plan& plan, Output<T> out) {
  return plan.value(out);
}

/// Central finite-difference Jacobian of an output at x (leaves the plan evaluated at x).
template <class T>
Eigen::MatrixXd numeric_jacobian(Plan& plan, Output<T> out, const Eigen::VectorXd& x,
                                 double h = 1e-6) {
  plan.set_variables(x);
  plan.evaluate();
  const T at = copy_value(plan, out);
  Eigen::MatrixXd J;
  for (int j = 0; j < x.size(); ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    plan.set_variables(xp);
    plan.evaluate();
    const T plus = copy_value(plan, out);
    plan.set_variables(xm);
    plan.evaluate();
    const T minus = copy_value(plan, out);
    const Eigen::VectorXd col = fd_column(plus, minus, at, h);
    if (J.size() == 0) J.setZero(col.size(), x.size());
    J.col(j) = col;
  }
  plan.set_variables(x);
  plan.evaluate();
  return J;
}

/// Largest column error relative to max(1, |column|).
inline double relative_error(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& numeric) {
  // Plain loops: GCC 12 reports a false maybe-uninitialized in Eigen's AVX-512 reductions.
  double worst = 0.0;
  for (Eigen::Index j = 0; j < numeric.cols(); ++j) {
    double n2 = 0.0, e2 = 0.0;
    for (Eigen::Index i = 0; i < numeric.rows(); ++i) {
      const double e = analytic(i, j) - numeric(i, j);
      n2 += numeric(i, j) * numeric(i, j);
      e2 += e * e;
    }
    worst = std::max(worst, std::sqrt(e2) / std::max(1.0, std::sqrt(n2)));
  }
  return worst;
}

/// Analytic Jacobian at x against central differences; returns the relative error.
template <class T>
double jacobian_error(Plan& plan, Output<T> out, const Eigen::VectorXd& x, double h = 1e-6) {
  plan.set_variables(x);
  plan.evaluate();
  const Eigen::MatrixXd analytic = plan.jacobian(out);
  const Eigen::MatrixXd numeric = numeric_jacobian(plan, out, x, h);
  return relative_error(analytic, numeric);
}

inline Frame urdf_origin(const Vector3& xyz, double roll) {
  Frame f;
  f.R = Eigen::AngleAxisd(roll, Vector3::UnitX()).toRotationMatrix();
  f.p = xyz;
  return f;
}

/// Panda-like chain from the URDF joint origins (all joint axes z), flange included.
inline std::vector<Frame> panda_origins() {
  constexpr double h = std::numbers::pi / 2;
  return {urdf_origin({0, 0, 0.333}, 0),        urdf_origin({0, 0, 0}, -h),
          urdf_origin({0, -0.316, 0}, h),       urdf_origin({0.0825, 0, 0}, h),
          urdf_origin({-0.0825, 0.384, 0}, -h), urdf_origin({0, 0, 0}, h),
          urdf_origin({0.088, 0, 0}, h)};
}

inline Frame panda_flange() {
  return urdf_origin({0, 0, 0.107}, 0);
}

/// Tool frame expression T = Π Origin_i · Rot_z(q_i) · Flange, as the model layer builds it.
inline FrameExpr panda_tool(const std::vector<ScalarExpr>& q) {
  FrameExpr T = constant(Frame{});
  const auto origins = panda_origins();
  for (std::size_t i = 0; i < origins.size(); ++i) {
    T = T * constant(origins[i]) * frame(rot_axis(Vector3::UnitZ(), q[i]));
  }
  return T * constant(panda_flange());
}

/// Numeric forward kinematics of the same chain (reference values).
inline Frame panda_fk(const Eigen::VectorXd& q) {
  Frame T;
  const auto origins = panda_origins();
  for (std::size_t i = 0; i < origins.size(); ++i) {
    const Matrix3 Rz =
        Eigen::AngleAxisd(q[static_cast<Eigen::Index>(i)], Vector3::UnitZ()).toRotationMatrix();
    T.p = T.R * origins[i].p + T.p;
    T.R = T.R * origins[i].R * Rz;
  }
  T.p = T.R * panda_flange().p + T.p;
  T.R = T.R * panda_flange().R;
  return T;
}

inline std::vector<ScalarExpr> joint_variables(int n) {
  std::vector<ScalarExpr> q;
  for (int i = 0; i < n; ++i) {
    std::string name = "q";  // (not "q" + to_string: GCC 12 -Wrestrict false positive)
    name += std::to_string(i + 1);
    q.push_back(variable(std::move(name), VariableKind::joint));
  }
  return q;
}

inline Matrix3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

inline Vector3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector3 v(n(rng), n(rng), n(rng));
  return v.normalized();
}

}  // namespace baton::expr::test
