// log/exp of rotations: values robust near 0 and π, derivatives exact (inverse left Jacobian)
// against finite differences near 0 (1e-9..1e-3 rad), near π/2 and within 0.01 of π.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "baton/error.hpp"
#include "baton/expr/expr.hpp"
#include "expr_test_support.hpp"

namespace baton::expr {
namespace {

constexpr double kPi = std::numbers::pi;

Matrix3 aa(double angle, const Vector3& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// e = log(R_targetᵀ R(q)) with R(q) = Rz(q1) Ry(q2) Rx(q3) and R_target chosen so that the
// relative angle at q0 is θ: R_target = R(q0) exp(−θ u).
struct RelativeLog {
  std::vector<ScalarExpr> q = test::joint_variables(3);
  PlanBuilder builder{q};
  Output<Vector3> out;
  Input<Matrix3> target;
  Plan plan;
  RelativeLog() {
    const RotationExpr R = rot_z(q[0]) * rot_y(q[1]) * rot_x(q[2]);
    out = builder.add(log(inverse(input_rotation("target")) * R));
    plan = builder.compile();
    target = plan.input_rotation("target");
  }
  static Matrix3 R_of(const Eigen::VectorXd& x) {
    return aa(x[0], Vector3::UnitZ()) * aa(x[1], Vector3::UnitY()) * aa(x[2], Vector3::UnitX());
  }
};

void check_relative_log(double theta_lo, double theta_hi, bool log_scale, unsigned seed) {
  RelativeLog f;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uq(-kPi, kPi);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q0(3);
    q0 << uq(rng), 0.5 * uq(rng), uq(rng);
    const double s = u01(rng);
    const double theta = log_scale ? theta_lo * std::pow(theta_hi / theta_lo, s)
                                   : theta_lo + (theta_hi - theta_lo) * s;
    const Vector3 u = test::random_unit(rng);
    // R_targetᵀ R(q0) = exp(θ u)  ⇔  R_target = R(q0) exp(θ u)ᵀ
    f.plan.set_input(f.target, RelativeLog::R_of(q0) * aa(theta, u).transpose());
    f.plan.set_variables(q0);
    f.plan.evaluate();
    const Vector3 phi = f.plan.value(f.out);
    ASSERT_NEAR((phi - theta * u).norm(), 0.0, 1e-12 * std::max(1.0, 1.0 / (kPi - theta)))
        << "theta " << theta;
    // Perturbation small against the distance to π and resolving tiny angles.
    const double h = std::min(1e-6, 0.1 * (kPi - theta));
    const double err = test::jacobian_error(f.plan, f.out, q0, h);
    ASSERT_LT(err, 1e-6) << "theta " << theta;
  }
}

TEST(Log, DerivativeNearZero) {
  check_relative_log(1e-9, 1e-3, true, 21);
}
TEST(Log, DerivativeNearHalfPi) {
  check_relative_log(kPi / 2 - 0.1, kPi / 2 + 0.1, false, 22);
}
TEST(Log, DerivativeNearPi) {
  check_relative_log(kPi - 0.01, kPi - 1e-4, false, 23);
}
TEST(Log, DerivativeGeneric) {
  check_relative_log(1e-3, kPi - 0.01, false, 24);
}

TEST(Log, ValueRobustAtTheEnds) {
  const RotationExpr R = input_rotation("R");
  PlanBuilder pb({});
  const auto out = pb.add(log(R));
  const auto back = pb.add(exp(log(R)));
  Plan plan = pb.compile();
  const auto in = plan.input_rotation("R");
  std::mt19937 rng(31);
  const std::vector<double> thetas = {0.0,        1e-15,      1e-12,       1e-9, 1e-6,
                                      1e-3,       0.5,        kPi / 2,     3.0,  kPi - 1e-3,
                                      kPi - 1e-6, kPi - 1e-9, kPi - 1e-12, kPi};
  for (int trial = 0; trial < 50; ++trial) {
    const Vector3 u = test::random_unit(rng);
    for (double theta : thetas) {
      const Matrix3 Rv = aa(theta, u);
      plan.set_input(in, Rv);
      plan.evaluate();
      const Vector3 phi = plan.value(out);
      ASSERT_TRUE(phi.allFinite());
      ASSERT_NEAR(phi.norm(), theta, 1e-9) << theta;
      if (theta > kPi - 1e-3) {
        // at π the sign of the axis is arbitrary
        ASSERT_NEAR(std::abs(phi.normalized().dot(u)), 1.0, 1e-9) << theta;
      } else {
        ASSERT_NEAR((phi - theta * u).norm(), 0.0, 1e-12) << theta;
      }
      ASSERT_NEAR((plan.value(back) - Rv).norm(), 0.0, 1e-12) << theta;
    }
  }
}

TEST(Log, ExactlyPiDerivativeIsFinite) {
  const ScalarExpr q = variable("q", VariableKind::joint);
  PlanBuilder pb({q});
  const auto out = pb.add(log(rot_axis(Vector3(1, 1, 0), q)));
  Plan plan = pb.compile();
  plan.set_variable(0, kPi);
  plan.evaluate();
  EXPECT_TRUE(plan.jacobian(out).allFinite());
  // along the axis, d log / dq = axis (J_l⁻¹(φ) φ = φ)
  EXPECT_NEAR((plan.jacobian(out).col(0) - Vector3(1, 1, 0).normalized()).norm(), 0.0, 1e-12);
}

TEST(Exp, DerivativeNearZeroAndPi) {
  // exp of a rotation vector with a tiny and a near-π magnitude.
  const auto q = test::joint_variables(3);
  PlanBuilder pb(q);
  const VectorExpr phi = vector(q[0], q[1], q[2]);
  const auto out = pb.add(exp(phi));
  Plan plan = pb.compile();
  std::mt19937 rng(41);
  for (double theta : {1e-9, 1e-5, 1e-2, 1.0, kPi - 0.01, kPi, 4.0}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd x = theta * test::random_unit(rng);
      EXPECT_LT(test::jacobian_error(plan, out, x), 1e-6) << theta;
    }
  }
}

TEST(Rotation, ConstantRotationIsValidated) {
  Matrix3 M = Matrix3::Identity();
  M(0, 1) = 0.1;
  EXPECT_THROW(constant_rotation(M), Error);
  EXPECT_THROW(constant_rotation(-Matrix3::Identity()), Error);  // det −1
  try {
    constant_rotation(M);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("constant_rotation"), std::string::npos);
  }
  EXPECT_NO_THROW(constant_rotation(aa(0.3, Vector3(1, 2, 3))));
}

TEST(Rotation, SlerpEndpoints) {
  std::mt19937 rng(51);
  const Matrix3 R0 = test::random_rotation(rng), R1 = test::random_rotation(rng);
  const ScalarExpr s = variable("s", VariableKind::time);
  PlanBuilder pb({s});
  const auto out = pb.add(slerp(constant_rotation(R0), constant_rotation(R1), s));
  Plan plan = pb.compile();
  plan.set_variable(0, 0.0);
  plan.evaluate();
  EXPECT_NEAR((plan.value(out) - R0).norm(), 0.0, 1e-12);
  plan.set_variable(0, 1.0);
  plan.evaluate();
  EXPECT_NEAR((plan.value(out) - R1).norm(), 0.0, 1e-12);
  // constant angular velocity: ω = R0 log(R0ᵀ R1)
  const Vector3 w = R0 * Eigen::AngleAxisd(R0.transpose() * R1).angle() *
                    Eigen::AngleAxisd(R0.transpose() * R1).axis();
  for (double sv : {0.0, 0.3, 0.9}) {
    plan.set_variable(0, sv);
    plan.evaluate();
    EXPECT_NEAR((plan.jacobian(out).col(0) - w).norm(), 0.0, 1e-12);
  }
}

// The joints' rotations take sine and cosine from an inlined kernel (src/expr/so3.hpp, sin_cos):
// within 1 ulp of std::sin / std::cos up to |q| = 1e5 (random angles, and angles within 1e-9 of
// multiples of π/2, where the reduction cancels most), std::sin / std::cos beyond, NaN kept.
TEST(Rotation, FastSinCosIsWithinOneUlp) {
  const std::vector<ScalarExpr> q = test::joint_variables(1);
  PlanBuilder builder(q);
  const Output<Matrix3> out = builder.add(rot_x(q[0]));
  Plan plan = builder.compile();
  const auto ulps = [](double a, double b) {
    return std::abs(a - b) / std::max(std::nextafter(std::abs(b), HUGE_VAL) - std::abs(b), 1e-300);
  };
  std::mt19937_64 rng(11);
  double worst = 0.0;
  for (const double range : {4.0, 100.0, 1e5}) {
    std::uniform_real_distribution<double> angle(-range, range), tiny(-1e-9, 1e-9);
    for (int i = 0; i < 200000; ++i) {
      double x = angle(rng);
      if (i % 4 == 0) x = std::nearbyint(x / (kPi / 2)) * (kPi / 2) + tiny(rng);
      plan.set_variable(0, x);
      plan.evaluate();
      const Matrix3& R = plan.value(out);
      worst = std::max({worst, ulps(R(1, 1), std::cos(x)), ulps(R(2, 1), std::sin(x))});
    }
  }
  EXPECT_LE(worst, 1.0);
  for (const double x : {3e5, -1e7, 1e12}) {
    plan.set_variable(0, x);
    plan.evaluate();
    EXPECT_EQ(plan.value(out)(1, 1), std::cos(x)) << x;
    EXPECT_EQ(plan.value(out)(2, 1), std::sin(x)) << x;
  }
  plan.set_variable(0, std::numeric_limits<double>::quiet_NaN());
  plan.evaluate();
  EXPECT_TRUE(std::isnan(plan.value(out)(1, 1)));
}

}  // namespace
}  // namespace baton::expr
