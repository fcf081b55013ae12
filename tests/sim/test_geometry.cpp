#include <gtest/gtest.h>

#include <cmath>

#include "baton/sim/geometry.hpp"

namespace baton::sim {
namespace {

struct SegmentCase {
  const char* name;
  Vector3 p0, p1, q0, q1;
  double distance;
};

TEST(Geometry, SegmentDistanceTable) {
  const SegmentCase cases[] = {
      {"crossing", {-1, 0, 0}, {1, 0, 0}, {0, -1, 0.5}, {0, 1, 0.5}, 0.5},
      {"crossing at a point", {-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, 0.0},
      {"parallel overlapping", {0, 0, 0}, {2, 0, 0}, {1, 0.3, 0}, {3, 0.3, 0}, 0.3},
      {"parallel disjoint", {0, 0, 0}, {1, 0, 0}, {2, 0, 0.4}, {3, 0, 0.4}, std::hypot(1.0, 0.4)},
      {"collinear disjoint", {0, 0, 0}, {1, 0, 0}, {1.5, 0, 0}, {3, 0, 0}, 0.5},
      {"anti-parallel", {0, 0, 0}, {1, 0, 0}, {1, 0.2, 0}, {0, 0.2, 0}, 0.2},
      {"skew, endpoint nearest", {0, 0, 0}, {1, 0, 0}, {2, 1, 1}, {2, 2, 1}, std::sqrt(3.0)},
      {"point vs segment", {0.5, 1, 0}, {0.5, 1, 0}, {0, 0, 0}, {1, 0, 0}, 1.0},
      {"segment vs point beyond end", {0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 0, 0}, 1.0},
      {"point vs point", {0, 0, 0}, {0, 0, 0}, {0, 3, 4}, {0, 3, 4}, 5.0},
      {"T junction", {0, 0, 0}, {0, 0, 1}, {-1, 0, 1.2}, {1, 0, 1.2}, 0.2},
  };
  for (const auto& c : cases) {
    const SegmentClosest r = closest_segments(c.p0, c.p1, c.q0, c.q1);
    EXPECT_NEAR(r.distance, c.distance, 1e-12) << c.name;
    // Symmetric in the two segments.
    EXPECT_NEAR(closest_segments(c.q0, c.q1, c.p0, c.p1).distance, c.distance, 1e-12) << c.name;
    EXPECT_GE(r.s, 0.0);
    EXPECT_LE(r.s, 1.0);
    EXPECT_GE(r.t, 0.0);
    EXPECT_LE(r.t, 1.0);
    // The reported parameters give the reported distance.
    const Vector3 cp = c.p0 + r.s * (c.p1 - c.p0);
    const Vector3 cq = c.q0 + r.t * (c.q1 - c.q0);
    EXPECT_NEAR((cp - cq).norm(), r.distance, 1e-12) << c.name;
  }
}

TEST(Geometry, SegmentDistanceMatchesBruteForce) {
  // Random segments against a dense sampling of both segments.
  std::uint64_t x = 12345;
  auto uni = [&x] {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(x >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  };
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3 p0(uni(), uni(), uni()), p1(uni(), uni(), uni());
    const Vector3 q0(uni(), uni(), uni()), q1(uni(), uni(), uni());
    double best = 1e9;
    for (int i = 0; i <= 200; ++i) {
      for (int j = 0; j <= 200; ++j) {
        const Vector3 a = p0 + (i / 200.0) * (p1 - p0);
        const Vector3 b = q0 + (j / 200.0) * (q1 - q0);
        best = std::min(best, (a - b).norm());
      }
    }
    const double d = closest_segments(p0, p1, q0, q1).distance;
    EXPECT_LE(d, best + 1e-12);
    EXPECT_GE(d, best - 0.02);
  }
}

TEST(Geometry, CapsuleDistance) {
  const WorldCapsule a{{0, 0, 0}, {1, 0, 0}, 0.1};
  const WorldCapsule b{{0.5, 0.5, 0}, {0.5, 1.0, 0}, 0.2};
  EXPECT_NEAR(capsule_distance(a, b), 0.2, 1e-12);
  const WorldCapsule c{{0.5, 0.25, 0}, {0.5, 1.0, 0}, 0.2};
  EXPECT_NEAR(capsule_distance(a, c), -0.05, 1e-12);  // penetration
  const WorldCapsule sphere{{1.3, 0, 0}, {1.3, 0, 0}, 0.1};
  EXPECT_NEAR(capsule_distance(a, sphere), 0.1, 1e-12);  // beyond the cap
}

TEST(Geometry, Rotations) {
  const Matrix3 R = rotation_with_z(Vector3(0, 1, 1).normalized(), Vector3::UnitX());
  EXPECT_NEAR((R.transpose() * R - Matrix3::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_NEAR((R.col(2) - Vector3(0, 1, 1).normalized()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((R.col(0) - Vector3::UnitX()).norm(), 0.0, 1e-12);
  // A z axis parallel to the hint still gives a rotation.
  const Matrix3 P = rotation_with_z(Vector3::UnitX(), Vector3::UnitX());
  EXPECT_NEAR(P.determinant(), 1.0, 1e-12);
  const Matrix3 Rv = rotation_from_vector(Vector3(0, 0, std::acos(-1.0) / 2));
  EXPECT_NEAR((Rv * Vector3::UnitX() - Vector3::UnitY()).norm(), 0.0, 1e-12);
  const Frame T{Rv, Vector3(1, 2, 3)};
  const Frame I = compose(T, inverse(T));
  EXPECT_NEAR((I.R - Matrix3::Identity()).norm() + I.p.norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace baton::sim
