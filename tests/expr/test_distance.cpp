// Distance nodes (point–segment, segment–segment) and the n-ary sum: values against the geometry
// functions and brute force, exact derivatives against central differences away from the
// non-smooth set, and the documented behaviour on it (parallel, zero-length and intersecting
// segments).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "baton/expr/expr.hpp"
#include "baton/expr/geometry.hpp"
#include "expr_test_support.hpp"

namespace baton::expr {
namespace {

// Points as vectors of variables: point k is (x[3k], x[3k+1], x[3k+2]).
struct Points {
  std::vector<ScalarExpr> x;
  std::vector<VectorExpr> p;
  explicit Points(int n) {
    x = test::joint_variables(3 * n);
    for (int k = 0; k < n; ++k)
      p.push_back(vector(x[static_cast<std::size_t>(3 * k)], x[static_cast<std::size_t>(3 * k + 1)],
                         x[static_cast<std::size_t>(3 * k + 2)]));
  }
};

Eigen::VectorXd stack(const std::vector<Vector3>& points) {
  Eigen::VectorXd x(3 * static_cast<Eigen::Index>(points.size()));
  for (std::size_t k = 0; k < points.size(); ++k)
    x.segment<3>(3 * static_cast<Eigen::Index>(k)) = points[k];
  return x;
}

// Smallest distance over a grid of parameter pairs (an upper bound of the true distance).
double grid_distance(const Vector3& p0, const Vector3& p1, const Vector3& q0, const Vector3& q1) {
  double best = std::numeric_limits<double>::infinity();
  const int n = 400;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const Vector3 a = p0 + (static_cast<double>(i) / n) * (p1 - p0);
      const Vector3 b = q0 + (static_cast<double>(j) / n) * (q1 - q0);
      best = std::min(best, (a - b).norm());
    }
  }
  return best;
}

TEST(Distance, SegmentSegmentMatchesFiniteDifferences) {
  Points pts(4);
  PlanBuilder pb(pts.x);
  const auto out = pb.add(segment_distance(pts.p[0], pts.p[1], pts.p[2], pts.p[3]));
  Plan plan = pb.compile();
  EXPECT_EQ(plan.num_instructions(), 5);  // 4 make_vector + 1 distance
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int tested = 0, clamped = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<Vector3> p(4);
    for (auto& v : p)
      v = Vector3(u(rng), u(rng), u(rng));
    const SegmentClosest c = closest_segments(p[0], p[1], p[2], p[3]);
    const Vector3 d1 = p[1] - p[0], d2 = p[3] - p[2];
    const double sin2 = d1.cross(d2).squaredNorm() / (d1.squaredNorm() * d2.squaredNorm());
    if (c.distance < 1e-3 || sin2 < 1e-4) continue;  // away from the non-smooth set
    const Eigen::VectorXd x = stack(p);
    plan.set_variables(x);
    plan.evaluate();
    EXPECT_NEAR(plan.value(out), c.distance, 1e-14);
    EXPECT_LT(test::jacobian_error(plan, out, x), 1e-6) << "trial " << trial;
    clamped += (c.s == 0.0 || c.s == 1.0 || c.t == 0.0 || c.t == 1.0) ? 1 : 0;
    ++tested;
  }
  EXPECT_GT(tested, 300);
  EXPECT_GT(clamped, 100);  // the end-point cases are among those tested
  EXPECT_LT(clamped, tested);
}

TEST(Distance, SegmentSegmentIsTheMinimumDistance) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector3 p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng));
    const Vector3 q0(u(rng), u(rng), u(rng)), q1(u(rng), u(rng), u(rng));
    const double d = closest_segments(p0, p1, q0, q1).distance;
    const double grid = grid_distance(p0, p1, q0, q1);
    EXPECT_LE(d, grid + 1e-12);
    EXPECT_GE(d, grid - 1e-2);  // grid spacing × segment lengths
  }
}

TEST(Distance, PointSegmentMatchesFiniteDifferences) {
  Points pts(3);
  PlanBuilder pb(pts.x);
  const auto out = pb.add(point_segment_distance(pts.p[0], pts.p[1], pts.p[2]));
  Plan plan = pb.compile();
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int tested = 0, clamped = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Vector3> p(3);
    for (auto& v : p)
      v = Vector3(u(rng), u(rng), u(rng));
    const double t = closest_on_segment(p[1], p[2], p[0]);
    const double dist = (p[0] - (p[1] + t * (p[2] - p[1]))).norm();
    if (dist < 1e-3) continue;
    const Eigen::VectorXd x = stack(p);
    plan.set_variables(x);
    plan.evaluate();
    EXPECT_NEAR(plan.value(out), dist, 1e-14);
    EXPECT_LT(test::jacobian_error(plan, out, x), 1e-6) << "trial " << trial;
    clamped += (t == 0.0 || t == 1.0) ? 1 : 0;
    ++tested;
  }
  EXPECT_GT(clamped, 50);
  EXPECT_LT(clamped, tested);
}

TEST(Distance, ParallelSegmentsAreContinuousAndTranslateExactly) {
  // p: (0,0,0)–(1,0,0); q: (0.2, h, 0)–(0.8, h + ε, 0) tilting to parallel.
  Points pts(4);
  PlanBuilder pb(pts.x);
  const auto out = pb.add(segment_distance(pts.p[0], pts.p[1], pts.p[2], pts.p[3]));
  Plan plan = pb.compile();
  const double h = 0.3;
  double previous = 0.0;
  for (const double eps : {1e-2, 1e-4, 1e-6, 1e-8, 0.0}) {
    const Eigen::VectorXd x =
        stack({Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0.2, h, 0), Vector3(0.8, h + eps, 0)});
    plan.set_variables(x);
    plan.evaluate();
    const double d = plan.value(out);
    EXPECT_NEAR(d, h, eps + 1e-15);  // continuous into the parallel case
    if (eps < 1e-2) {
      EXPECT_NEAR(d, previous, 1e-2 * 1.01);
    }
    previous = d;
    const auto J = plan.jacobian(out);
    // Translating a whole segment along the normal (0, 1, 0) changes d exactly by ±1.
    EXPECT_NEAR(J(0, 1) + J(0, 4), -1.0, 1e-12) << eps;
    EXPECT_NEAR(J(0, 7) + J(0, 10), 1.0, 1e-12) << eps;
    // Along the segments' direction d is stationary.
    EXPECT_NEAR(J(0, 0) + J(0, 3), 0.0, 1e-9) << eps;
  }
  // Exactly parallel: the pair at p0's end of the overlap (s at q0, t = 0), as documented.
  const SegmentClosest c =
      closest_segments(Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0.2, h, 0), Vector3(0.8, h, 0));
  EXPECT_DOUBLE_EQ(c.distance, h);
  EXPECT_NEAR(c.s, 0.2, 1e-15);
  EXPECT_EQ(c.t, 0.0);
}

TEST(Distance, ZeroLengthSegmentsArePoints) {
  Points pts(4);
  PlanBuilder pb(pts.x);
  const auto seg = pb.add(segment_distance(pts.p[0], pts.p[1], pts.p[2], pts.p[3]));
  const auto pt = pb.add(point_segment_distance(pts.p[0], pts.p[2], pts.p[3]));
  Plan plan = pb.compile();
  const Vector3 a(0.1, 0.5, -0.2);
  const Eigen::VectorXd x = stack({a, a, Vector3(-0.3, 0, 0), Vector3(0.4, 0.1, 0.2)});
  plan.set_variables(x);
  plan.evaluate();
  EXPECT_NEAR(plan.value(seg), plan.value(pt), 1e-15);
  const auto Js = plan.jacobian(seg);
  const auto Jp = plan.jacobian(pt);
  // The point is p0 (s = 0): p0 carries the point's derivative, p1 none.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(Js(0, i), Jp(0, i), 1e-15);
    EXPECT_EQ(Js(0, 3 + i), 0.0);
  }
  for (int i = 6; i < 12; ++i)
    EXPECT_NEAR(Js(0, i), Jp(0, i), 1e-15);
  // Both segments points: the distance of two points, derivative ±n.
  const Vector3 b(0.4, 0.1, 0.2);
  plan.set_variables(stack({a, a, b, b}));
  plan.evaluate();
  const Vector3 n = (a - b).normalized();
  EXPECT_NEAR(plan.value(seg), (a - b).norm(), 1e-15);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(plan.jacobian(seg)(0, i), n[i], 1e-15);
    EXPECT_NEAR(plan.jacobian(seg)(0, 6 + i), -n[i], 1e-15);
  }
}

TEST(Distance, IntersectingSegmentsHaveDistanceZeroAndZeroDerivative) {
  Points pts(4);
  PlanBuilder pb(pts.x);
  const auto seg = pb.add(segment_distance(pts.p[0], pts.p[1], pts.p[2], pts.p[3]));
  const auto pt = pb.add(point_segment_distance(pts.p[0], pts.p[2], pts.p[3]));
  Plan plan = pb.compile();
  // p0 = (−1, 0, 0) lies on q's segment (at t = ½), which touches p there.
  plan.set_variables(
      stack({Vector3(-1, 0, 0), Vector3(1, 0, 0), Vector3(-1, -1, 0), Vector3(-1, 1, 0)}));
  plan.evaluate();
  EXPECT_EQ(plan.value(seg), 0.0);
  EXPECT_EQ(plan.value(pt), 0.0);
  for (int j = 0; j < 12; ++j) {
    EXPECT_EQ(plan.jacobian(seg)(0, j), 0.0);
    EXPECT_EQ(plan.jacobian(pt)(0, j), 0.0);
  }
  // Crossing in both interiors, at the origin.
  plan.set_variables(
      stack({Vector3(-1, 0, 0), Vector3(1, 0, 0), Vector3(0, -1, 0), Vector3(0, 1, 0)}));
  plan.evaluate();
  EXPECT_EQ(plan.value(seg), 0.0);
  for (int j = 0; j < 12; ++j)
    EXPECT_EQ(plan.jacobian(seg)(0, j), 0.0);
}

TEST(Distance, CapsulesOnTheChainMatchGeometryAndFiniteDifferences) {
  // Link 4's and link 6's capsules against an input rod; capsule distance = d − r1 − r2.
  const auto q = test::joint_variables(7);
  std::vector<FrameExpr> links;
  FrameExpr T = constant(Frame{});
  const auto origins = test::panda_origins();
  for (std::size_t i = 0; i < origins.size(); ++i) {
    T = T * constant(origins[i]) * frame(rot_axis(Vector3::UnitZ(), q[i]));
    links.push_back(T);
  }
  const VectorExpr rod_a = input_vector("rod_a"), rod_b = input_vector("rod_b");
  const Vector3 la(0, 0, -0.1), lb(0, 0, 0.1);
  PlanBuilder pb(q);
  std::vector<Output<double>> outs;
  for (const std::size_t i : {3u, 5u}) {
    outs.push_back(
        pb.add(segment_distance(links[i] * constant(la), links[i] * constant(lb), rod_a, rod_b) -
               0.06 - 0.02));
  }
  Plan plan = pb.compile();
  const Vector3 ra(0.5, 0.2, 0.3), rb(0.5, -0.2, 0.5);
  plan.set_input(plan.input_vector("rod_a"), ra);
  plan.set_input(plan.input_vector("rod_b"), rb);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 30; ++trial) {
    Eigen::VectorXd x(7);
    for (int j = 0; j < 7; ++j)
      x[j] = u(rng);
    plan.set_variables(x);
    plan.evaluate();
    for (std::size_t k = 0; k < outs.size(); ++k) {
      const std::size_t i = k == 0 ? 3 : 5;
      // Reference: the numeric chain and the geometry function.
      Frame L;
      for (std::size_t j = 0; j <= i; ++j) {
        const Matrix3 Rz =
            Eigen::AngleAxisd(x[static_cast<Eigen::Index>(j)], Vector3::UnitZ()).toRotationMatrix();
        L.p = L.R * origins[j].p + L.p;
        L.R = L.R * origins[j].R * Rz;
      }
      const Capsule link{L.R * la + L.p, L.R * lb + L.p, 0.06};
      const Capsule rod{ra, rb, 0.02};
      EXPECT_NEAR(plan.value(outs[k]), capsule_distance(link, rod), 1e-12);
      EXPECT_LT(test::jacobian_error(plan, outs[k], x), 1e-6) << "trial " << trial << " link " << i;
    }
  }
}

TEST(Sum, NaryNodeValueAndDerivative) {
  const auto q = test::joint_variables(7);
  std::vector<ScalarExpr> terms;
  for (int i = 0; i < 7; ++i)
    terms.push_back(static_cast<double>(i + 1) * sin(q[static_cast<std::size_t>(i)]));
  PlanBuilder pb(q);
  const auto total = pb.add(sum(terms));
  const auto empty = pb.add(sum({}));
  Plan plan = pb.compile();
  EXPECT_EQ(plan.num_instructions(), 7 + 7 + 1);  // sin, mul by a constant, one sum
  Eigen::VectorXd x(7);
  for (int i = 0; i < 7; ++i)
    x[i] = 0.1 * (i + 1);
  plan.set_variables(x);
  plan.evaluate();
  double expected = 0.0;
  for (int i = 0; i < 7; ++i)
    expected += (i + 1) * std::sin(x[i]);
  EXPECT_NEAR(plan.value(total), expected, 1e-14);
  EXPECT_EQ(plan.value(empty), 0.0);
  for (int i = 0; i < 7; ++i)
    EXPECT_NEAR(plan.jacobian(total)(0, i), (i + 1) * std::cos(x[i]), 1e-14);
  EXPECT_LT(test::jacobian_error(plan, total, x), 1e-8);
}

}  // namespace
}  // namespace baton::expr
