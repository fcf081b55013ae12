// Every operation's value and derivative: derivatives against central finite differences at many
// seeded random points; values against direct formulas.

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "baton/expr/expr.hpp"
#include "expr_test_support.hpp"

namespace baton::expr {
namespace {

using test::jacobian_error;

constexpr double kTol = 1e-6;

struct Fixture {
  ScalarExpr a = variable("a", VariableKind::joint);
  ScalarExpr b = variable("b", VariableKind::feature);
  ScalarExpr c = variable("c", VariableKind::joint);
  ScalarExpr t = variable("t", VariableKind::time);
  std::vector<ScalarExpr> vars{a, b, c, t};
};

Eigen::VectorXd random_point(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> ut(-1.0, 4.0);
  Eigen::VectorXd x(4);
  x << u(rng), u(rng), u(rng), ut(rng);
  return x;
}

template <class T>
struct Named {
  std::string name;
  Output<T> out;
};

struct Checker {
  PlanBuilder builder;
  std::vector<Named<double>> s;
  std::vector<Named<Vector3>> v;
  std::vector<Named<Matrix3>> r;
  std::vector<Named<Frame>> f;
  explicit Checker(std::vector<ScalarExpr> vars) : builder(std::move(vars)) {}
  void add(std::string name, const ScalarExpr& e) {
    s.push_back({std::move(name), builder.add(e)});
  }
  void add(std::string name, const VectorExpr& e) {
    v.push_back({std::move(name), builder.add(e)});
  }
  void add(std::string name, const RotationExpr& e) {
    r.push_back({std::move(name), builder.add(e)});
  }
  void add(std::string name, const FrameExpr& e) { f.push_back({std::move(name), builder.add(e)}); }

  void run(int trials, unsigned seed) {
    Plan plan = builder.compile();
    std::mt19937 rng(seed);
    for (int trial = 0; trial < trials; ++trial) {
      const Eigen::VectorXd x = random_point(rng);
      for (const auto& o : s)
        EXPECT_LT(jacobian_error(plan, o.out, x), kTol) << o.name;
      for (const auto& o : v)
        EXPECT_LT(jacobian_error(plan, o.out, x), kTol) << o.name;
      for (const auto& o : r)
        EXPECT_LT(jacobian_error(plan, o.out, x), kTol) << o.name;
      for (const auto& o : f)
        EXPECT_LT(jacobian_error(plan, o.out, x), kTol) << o.name;
    }
  }
};

TEST(Ops, ScalarDerivatives) {
  Fixture fx;
  const auto& [a, b, c, t] = std::tie(fx.a, fx.b, fx.c, fx.t);
  Checker k(fx.vars);
  k.add("add", a + b);
  k.add("sub", a - b);
  k.add("mul", a * b);
  k.add("div", a / (b + 3.0));
  k.add("neg", -a);
  k.add("sin", sin(a * b));
  k.add("cos", cos(a + c));
  k.add("tan", tan(0.5 * a));
  k.add("asin", asin(0.9 * sin(a)));
  k.add("acos", acos(0.9 * cos(b)));
  k.add("atan2", atan2(a, b));
  k.add("exp", exp(a * c));
  k.add("log", log(2.0 + sin(a)));
  k.add("sqrt", sqrt(2.0 + cos(b)));
  k.add("abs", abs(a - b));
  k.add("square", square(a + c));
  k.add("min", min(a, b));
  k.add("max", max(a, c));
  k.add("clamp", clamp(a, b - 0.3, b + 0.3));
  k.add("conditional", conditional(a - b, a * b, a + c));
  k.add("smooth_conditional", smooth_conditional(a - b, sin(a), cos(c), 0.5));
  k.add("min_jerk", min_jerk(t, a, 2.0 + b));
  k.add("min_jerk_of_t", min_jerk(t, 0.5, 2.0));
  k.add("constant_times", 2.0 * a + 1.0);
  k.run(200, 1);
}

TEST(Ops, VectorDerivatives) {
  Fixture fx;
  const auto& [a, b, c, t] = std::tie(fx.a, fx.b, fx.c, fx.t);
  const VectorExpr v1 = vector(a, b * c, sin(c));
  const VectorExpr v2 = vector(sin(b), c * a, cos(a) + 2.0);
  Checker k(fx.vars);
  k.add("vector", v1);
  k.add("vadd", v1 + v2);
  k.add("vsub", v1 - v2);
  k.add("vneg", -v1);
  k.add("smulv", a * v2);
  k.add("vmuls", v2 * b);
  k.add("vdivs", v1 / (2.0 + sin(c)));
  k.add("dot", dot(v1, v2));
  k.add("cross", cross(v1, v2));
  k.add("norm", norm(v2));
  k.add("normalized", normalized(v2));
  k.add("coord", coord(v2, 1));
  k.add("x", x(v1) * y(v2) + z(v1));
  k.add("lerp", lerp(v1, v2, sin(a)));
  k.add("lerp_time", lerp(v1, v2, min_jerk(t, 0.0, 3.0)));
  k.add("constant_vector", constant(Vector3(1, 2, 3)) + a * constant(Vector3(0, 1, 0)));
  k.run(200, 2);
}

TEST(Ops, RotationDerivatives) {
  Fixture fx;
  const auto& [a, b, c, t] = std::tie(fx.a, fx.b, fx.c, fx.t);
  const VectorExpr v1 = vector(a, b * c, sin(c));
  const VectorExpr v2 = vector(sin(b), c * a, cos(a) + 2.0);
  const RotationExpr Ra = rot_x(a) * rot_y(b) * rot_z(c);
  const RotationExpr Rb = rot_axis(Vector3(1, 2, 3), b * c + a);
  Checker k(fx.vars);
  k.add("rot_x_y_z", Ra);
  k.add("rot_axis_const", Rb);
  k.add("rot_mul", Ra * Rb);
  k.add("rot_inv", inverse(Ra));
  k.add("rot_inv_mul", inverse(Ra) * Rb);
  k.add("rot_inv_mul_vec", inverse(Rb) * v1);
  const RotationExpr Ri = inverse(Ra);  // shared: not fused away
  k.add("rot_inv_shared", Ri * Rb * Ri);
  k.add("rot_mul_vec", Ra * v1);
  k.add("x_axis", x_axis(Ra));
  k.add("y_axis", y_axis(Rb));
  k.add("z_axis", z_axis(Ra * Rb));
  k.add("rot_axis_var", rot_axis(v2, a + 0.5));
  k.add("log", log(Ra * Rb));
  k.add("exp", exp(0.5 * v1));
  k.add("slerp", slerp(Ra, Rb, sin(c)));
  k.add("slerp_time", slerp(Ra, constant_rotation(Matrix3::Identity()), min_jerk(t, 0.0, 3.0)));
  k.add("const_rot_mul",
        constant_rotation(Eigen::AngleAxisd(0.3, Vector3::UnitY()).toRotationMatrix()) * Ra);
  k.run(200, 3);
}

TEST(Ops, FrameDerivatives) {
  Fixture fx;
  const auto& [a, b, c, t] = std::tie(fx.a, fx.b, fx.c, fx.t);
  const VectorExpr v1 = vector(a, b * c, sin(c));
  const VectorExpr v2 = vector(sin(b), c * a, cos(a) + 2.0);
  const RotationExpr Ra = rot_x(a) * rot_y(b) * rot_z(c);
  const RotationExpr Rb = rot_axis(Vector3(1, 2, 3), b * c + a);
  const FrameExpr Fa = frame(Ra, v1);
  const FrameExpr Fb = frame(Rb, v2);
  Frame C;
  C.R = Eigen::AngleAxisd(0.7, Vector3(1, -1, 2).normalized()).toRotationMatrix();
  C.p = Vector3(0.1, -0.2, 0.3);
  const Vector3 axis = Vector3(0.2, 1.0, -0.5).normalized();
  Checker k(fx.vars);
  k.add("frame_rp", Fa);
  k.add("frame_mul", Fa * Fb);
  k.add("frame_inv", inverse(Fa));
  k.add("frame_mul_point", Fa * v2);
  k.add("origin", origin(Fa * Fb));
  k.add("rotation", rotation(Fa * Fb));
  k.add("frame_r", frame(Ra) * Fb);
  k.add("frame_p", frame(v1) * Fb);
  k.add("const_left", constant(C) * Fa);
  k.add("const_right", Fa * constant(C));
  k.add("rot_joint", Fa * frame(rot_axis(axis, b)));
  k.add("rot_joint_expr_angle", Fa * frame(rot_axis(axis, a * b + t)));
  k.add("const_rot_joint", Fa * constant(C) * frame(rot_axis(axis, c)));
  k.add("const_rot_joint_same_var", Fa * constant(C) * frame(rot_axis(axis, a)));
  k.add("trans_joint", Fa * translate(axis, c));
  k.add("trans_joint_expr", Fa * frame(sin(b) * constant(axis)));
  k.add("relative", inverse(Fb) * Fa);
  k.add("relative_joint", inverse(Fa * frame(rot_x(t))) * Fb);
  k.run(200, 4);
}

// Values against direct formulas.
TEST(Ops, ScalarValues) {
  const ScalarExpr a = variable("a", VariableKind::joint);
  const ScalarExpr b = variable("b", VariableKind::joint);
  PlanBuilder pb({a, b});
  struct Case {
    const char* name;
    Output<double> out;
    double (*ref)(double, double);
  };
  std::vector<Case> cases = {
      {"add", pb.add(a + b), [](double x, double y) { return x + y; }},
      {"sub", pb.add(a - b), [](double x, double y) { return x - y; }},
      {"mul", pb.add(a * b), [](double x, double y) { return x * y; }},
      {"div", pb.add(a / b), [](double x, double y) { return x / y; }},
      {"neg", pb.add(-a), [](double x, double) { return -x; }},
      {"sin", pb.add(sin(a)), [](double x, double) { return std::sin(x); }},
      {"cos", pb.add(cos(a)), [](double x, double) { return std::cos(x); }},
      {"tan", pb.add(tan(a)), [](double x, double) { return std::tan(x); }},
      {"asin", pb.add(asin(a)),
       [](double x, double) { return std::asin(std::clamp(x, -1.0, 1.0)); }},
      {"acos", pb.add(acos(a)),
       [](double x, double) { return std::acos(std::clamp(x, -1.0, 1.0)); }},
      {"atan2", pb.add(atan2(a, b)), [](double x, double y) { return std::atan2(x, y); }},
      {"exp", pb.add(exp(a)), [](double x, double) { return std::exp(x); }},
      {"log", pb.add(log(b)), [](double, double y) { return std::log(std::max(y, DBL_MIN)); }},
      {"sqrt", pb.add(sqrt(b)), [](double, double y) { return y > 0 ? std::sqrt(y) : 0.0; }},
      {"abs", pb.add(abs(a)), [](double x, double) { return std::abs(x); }},
      {"square", pb.add(square(a)), [](double x, double) { return x * x; }},
      {"min", pb.add(min(a, b)), [](double x, double y) { return std::min(x, y); }},
      {"max", pb.add(max(a, b)), [](double x, double y) { return std::max(x, y); }},
      {"clamp", pb.add(clamp(a, -0.5, b)),
       [](double x, double y) { return x < -0.5 ? -0.5 : (x > y ? y : x); }},
      {"conditional", pb.add(conditional(a, a, b)),
       [](double x, double y) { return x >= 0 ? x : y; }},
  };
  Plan plan = pb.compile();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 100; ++trial) {
    const double xa = u(rng), xb = u(rng);
    plan.set_variable(0, xa);
    plan.set_variable(1, xb);
    plan.evaluate();
    for (const auto& cs : cases) {
      EXPECT_DOUBLE_EQ(plan.value(cs.out), cs.ref(xa, xb)) << cs.name;
      EXPECT_TRUE(std::isfinite(plan.jacobian(cs.out)(0, 0))) << cs.name;
    }
  }
}

TEST(Ops, MinJerkProfile) {
  const ScalarExpr t = variable("t", VariableKind::time);
  PlanBuilder pb({t});
  const auto s = pb.add(min_jerk(t, 1.0, 2.0));
  const auto step = pb.add(min_jerk(t, 1.0, 0.0));
  Plan plan = pb.compile();
  const auto at = [&](double time) {
    plan.set_variable(0, time);
    plan.evaluate();
  };
  at(0.5);
  EXPECT_EQ(plan.value(s), 0.0);
  EXPECT_EQ(plan.jacobian(s)(0, 0), 0.0);
  EXPECT_EQ(plan.value(step), 0.0);
  at(2.0);  // midpoint: s = 1/2, ds/dt = 30/16 / duration = 1.875 / 2
  EXPECT_NEAR(plan.value(s), 0.5, 1e-15);
  EXPECT_NEAR(plan.jacobian(s)(0, 0), 1.875 / 2.0, 1e-14);
  EXPECT_EQ(plan.value(step), 1.0);
  EXPECT_EQ(plan.jacobian(step)(0, 0), 0.0);
  at(3.5);
  EXPECT_EQ(plan.value(s), 1.0);
  EXPECT_EQ(plan.jacobian(s)(0, 0), 0.0);
}

TEST(Ops, SmoothConditionalBlends) {
  const ScalarExpr c = variable("c", VariableKind::feature);
  PlanBuilder pb({c});
  const auto out = pb.add(smooth_conditional(c, 3.0, 1.0, 0.2));
  Plan plan = pb.compile();
  const auto at = [&](double v) {
    plan.set_variable(0, v);
    plan.evaluate();
    return plan.value(out);
  };
  EXPECT_DOUBLE_EQ(at(0.0), 2.0);
  EXPECT_NEAR(plan.jacobian(out)(0, 0), 2.0 * 1.5 / 0.2, 1e-12);  // (a − b) · 6τ(1−τ)/w at τ = ½
  EXPECT_DOUBLE_EQ(at(0.1), 3.0);
  EXPECT_DOUBLE_EQ(at(0.5), 3.0);
  EXPECT_DOUBLE_EQ(at(-0.1), 1.0);
  EXPECT_EQ(plan.jacobian(out)(0, 0), 0.0);
}

TEST(Ops, VectorValuesAndZeroNormalisation) {
  const ScalarExpr a = variable("a", VariableKind::joint);
  PlanBuilder pb({a});
  const VectorExpr v = vector(a, 2.0 * a, -a);
  const auto n = pb.add(normalized(v));
  const auto len = pb.add(norm(v));
  const auto cr = pb.add(cross(v, constant(Vector3(1, 0, 0))));
  const auto dt = pb.add(dot(v, constant(Vector3(1, 1, 1))));
  const auto lp = pb.add(lerp(constant(Vector3(0, 0, 0)), constant(Vector3(2, 4, 6)), a));
  Plan plan = pb.compile();
  plan.set_variable(0, 0.0);
  plan.evaluate();
  EXPECT_EQ(plan.value(n), Vector3::Zero());
  EXPECT_TRUE(plan.jacobian(n).allFinite());
  EXPECT_EQ(Vector3(plan.jacobian(n).col(0)).norm(), 0.0);
  EXPECT_EQ(plan.value(len), 0.0);
  EXPECT_EQ(plan.jacobian(len)(0, 0), 0.0);
  plan.set_variable(0, 0.5);
  plan.evaluate();
  EXPECT_NEAR((plan.value(n) - Vector3(1, 2, -1).normalized()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(plan.value(len), 0.5 * std::sqrt(6.0), 1e-15);
  EXPECT_NEAR((plan.value(cr) - Vector3(0.5, 1.0, -0.5).cross(Vector3(1, 0, 0))).norm(), 0, 1e-15);
  EXPECT_NEAR(plan.value(dt), 1.0, 1e-15);
  EXPECT_NEAR((plan.value(lp) - Vector3(1, 2, 3)).norm(), 0.0, 1e-15);
}

TEST(Ops, FrameValues) {
  std::mt19937 rng(11);
  Frame A, B;
  A.R = test::random_rotation(rng);
  A.p = Vector3(0.1, 0.2, 0.3);
  B.R = test::random_rotation(rng);
  B.p = Vector3(-0.3, 0.5, 0.25);
  const ScalarExpr q = variable("q", VariableKind::joint);
  PlanBuilder pb({q});
  const FrameExpr Fa = input_frame("A");
  const auto ab = pb.add(Fa * constant(B));
  const auto inv = pb.add(inverse(Fa));
  const auto pt = pb.add(Fa * constant(Vector3(1, 2, 3)));
  const auto joint = pb.add(Fa * constant(B) * frame(rot_z(q)));
  const auto slide = pb.add(Fa * translate(Vector3(0, 0, 2), q));
  Plan plan = pb.compile();
  plan.set_input(plan.input_frame("A"), A);
  plan.set_variable(0, 0.4);
  plan.evaluate();
  EXPECT_NEAR((plan.value(ab).R - A.R * B.R).norm(), 0.0, 1e-14);
  EXPECT_NEAR((plan.value(ab).p - (A.R * B.p + A.p)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((plan.value(inv).R - A.R.transpose()).norm(), 0.0, 1e-14);
  EXPECT_NEAR((plan.value(inv).p + A.R.transpose() * A.p).norm(), 0.0, 1e-14);
  EXPECT_NEAR((plan.value(pt) - (A.R * Vector3(1, 2, 3) + A.p)).norm(), 0.0, 1e-14);
  const Matrix3 Rz = Eigen::AngleAxisd(0.4, Vector3::UnitZ()).toRotationMatrix();
  EXPECT_NEAR((plan.value(joint).R - A.R * B.R * Rz).norm(), 0.0, 1e-14);
  EXPECT_NEAR((plan.value(slide).p - (A.p + 0.4 * A.R.col(2))).norm(), 0.0, 1e-14);
  // A revolute joint's Jacobian column is [z × (p_tip − p_joint); z] = [0; z] at the joint frame.
  EXPECT_NEAR((plan.jacobian(joint).col(0).tail<3>() - (A.R * B.R).col(2)).norm(), 0.0, 1e-14);
  EXPECT_NEAR(plan.jacobian(joint).col(0).head<3>().norm(), 0.0, 1e-14);
  EXPECT_NEAR((plan.jacobian(slide).col(0).head<3>() - A.R.col(2)).norm(), 0.0, 1e-14);
}

}  // namespace
}  // namespace baton::expr
