// The joint-limit box: a simulated Panda that checks every command as the real one does (backward
// Euler differences at 1 kHz) never rejects a command clamped into the box, the positions never
// leave the limits, the box is never empty; non-viable states are relaxed, flagged and recovered.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "baton/control/joint_limits.hpp"
#include "baton/error.hpp"
#include "support/allocation_counter.hpp"
#include "support/expect_error.hpp"

namespace baton::control {
namespace {

using test::expect_error;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDt = 1e-3;

// The box's top speed with missed_cycles > 0 (the default): 0.1 % below v_max, at zero acceleration
// (docs/joint_limits.md §5a).
double cruise_velocity(double v_max) {
  return v_max * (1.0 - 1e-3);
}

// docs/panda.md.
JointLimitSet panda_limits() {
  JointLimitSet l;
  l.q_max.resize(7);
  l.q_min.resize(7);
  l.v_max.resize(7);
  l.a_max.resize(7);
  l.j_max.resize(7);
  l.q_max << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  l.q_min << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  l.v_max << 2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100;
  l.a_max << 15, 7.5, 10, 12.5, 15, 20, 20;
  l.j_max << 7500, 3750, 5000, 6250, 7500, 10000, 10000;
  return l;
}

// The robot's side: differentiates the command stream with backward Euler and checks it, then
// integrates the positions. Exact comparisons against the nominal limits.
struct Robot {
  JointLimitSet limits;
  double dt;
  Eigen::VectorXd q, v, a;  // position; last command and its acceleration
  std::string failure;

  Robot(JointLimitSet l, double h, Eigen::VectorXd q0)
      : limits(std::move(l)), dt(h), q(std::move(q0)) {
    v = Eigen::VectorXd::Zero(q.size());
    a = Eigen::VectorXd::Zero(q.size());
  }

  // Checks and applies one command; false (with `failure`) if the robot would stop.
  bool step(const Eigen::VectorXd& cmd, bool check_kinematics = true, bool check_position = true) {
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      const double ak = (cmd[i] - v[i]) / dt;
      const double jk = (ak - a[i]) / dt;
      const std::string at = " joint " + std::to_string(i) + " cmd " + std::to_string(cmd[i]);
      if (!std::isfinite(cmd[i])) failure = "non-finite" + at;
      if (check_kinematics) {
        if (std::abs(cmd[i]) > limits.v_max[i]) failure = "velocity" + at;
        if (std::abs(ak) > limits.a_max[i]) failure = "acceleration " + std::to_string(ak) + at;
        if (std::abs(jk) > limits.j_max[i]) failure = "jerk " + std::to_string(jk) + at;
      }
      q[i] = q[i] + cmd[i] * dt;
      if (check_position && (q[i] > limits.q_max[i] || q[i] < limits.q_min[i])) {
        failure = "position " + std::to_string(q[i]) + at;
      }
      a[i] = ak;
      v[i] = cmd[i];
    }
    return failure.empty();
  }
};

// Desired velocities of one joint: bang-bang jumps, constant pushes, chatter, box ends.
class Desire {
 public:
  Desire(std::uint64_t seed, double v_max) : rng_(seed), v_max_(v_max) { pick(); }

  // The command for a box [lo, hi].
  double next(double lo, double hi) {
    if (--left_ <= 0) pick();
    double d = 0.0;
    switch (mode_) {
      case 0:
        d = sign_ * v_max_;
        break;  // push
      case 1:
        d = (std::uniform_int_distribution<int>(0, 1)(rng_) ? 1 : -1) * v_max_;
        break;
      case 2:
        d = std::uniform_real_distribution<double>(-v_max_, v_max_)(rng_);
        break;
      case 3:
        return std::uniform_int_distribution<int>(0, 1)(rng_) ? lo : hi;  // box ends
      case 4:
        d = 0.0;
        break;
      default:
        d = sign_ * v_max_ * std::sin(phase_ += 0.01);
        break;
    }
    return std::clamp(d, lo, hi);
  }

 private:
  void pick() {
    mode_ = std::uniform_int_distribution<int>(0, 5)(rng_);
    sign_ = std::uniform_int_distribution<int>(0, 1)(rng_) ? 1.0 : -1.0;
    left_ = std::uniform_int_distribution<int>(1, 1500)(rng_);
  }
  std::mt19937_64 rng_;
  double v_max_;
  int mode_ = 0, left_ = 0;
  double sign_ = 1.0, phase_ = 0.0;
};

// Runs `cycles` cycles from rest at q0 with the desired velocities of `seed`; checks everything.
void run_viable(const JointLimitSet& limits, double dt, const Eigen::VectorXd& q0,
                std::uint64_t seed, int cycles, JointLimitOptions options = {}) {
  JointLimitShaper shaper(limits, dt, options);
  Robot robot(limits, dt, q0);
  const Eigen::Index n = limits.size();
  std::vector<Desire> desire;
  for (Eigen::Index i = 0; i < n; ++i)
    desire.emplace_back(seed * 131 + std::uint64_t(i), limits.v_max[i]);
  Eigen::VectorXd lo(n), hi(n), cmd(n);
  for (int k = 0; k < cycles; ++k) {
    const BoxStatus status = shaper.compute_box(robot.q, lo, hi);
    if (status != BoxStatus::ok) {
      std::string what;
      for (Eigen::Index i = 0; i < n; ++i) {
        const JointBoxFlags f = shaper.flags()[std::size_t(i)];
        if (f.relaxed) {
          what += " joint " + std::to_string(i) + " relaxed " + std::to_string(f.relaxed) + " q " +
                  std::to_string(robot.q[i]) + " v " + std::to_string(robot.v[i]) + " a " +
                  std::to_string(robot.a[i]);
        }
      }
      FAIL() << "seed " << seed << " cycle " << k << what;
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      ASSERT_TRUE(std::isfinite(lo[i]) && std::isfinite(hi[i]));
      ASSERT_LE(lo[i], hi[i]) << "empty box, seed " << seed << " cycle " << k << " joint " << i;
      ASSERT_EQ(shaper.flags()[std::size_t(i)].relaxed, 0);
      cmd[i] = desire[std::size_t(i)].next(lo[i], hi[i]);
      // Invariance: whatever is picked inside the box leaves a viable state.
      ASSERT_TRUE(shaper.is_viable(i, robot.q[i], robot.v[i], cmd[i]))
          << "seed " << seed << " cycle " << k << " joint " << i;
    }
    ASSERT_EQ(shaper.commit(cmd), CommitStatus::ok);
    ASSERT_TRUE(robot.step(cmd)) << robot.failure << " seed " << seed << " cycle " << k;
  }
}

Eigen::VectorXd random_rest_position(const JointLimitSet& l, std::mt19937_64& rng) {
  Eigen::VectorXd q(l.size());
  for (Eigen::Index i = 0; i < l.size(); ++i) {
    const int which = std::uniform_int_distribution<int>(0, 9)(rng);
    const double lo = std::isfinite(l.q_min[i]) ? l.q_min[i] : -10.0;
    const double hi = std::isfinite(l.q_max[i]) ? l.q_max[i] : 10.0;
    q[i] = which == 0 ? lo : which == 1 ? hi : std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

TEST(JointLimits, PandaRandomCommandsNeverViolateAnything) {
  const JointLimitSet limits = panda_limits();
  std::mt19937_64 rng(20261214);
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    run_viable(limits, kDt, random_rest_position(limits, rng), seed, 5000);
  }
}

// Invariance from arbitrary states, not only from reachable ones: for random (q, v_prev, a_prev)
// whose box is ok, any command in the box gives an ok box in the next cycle.
TEST(JointLimits, InvarianceFromRandomViableStates) {
  const JointLimitSet limits = panda_limits();
  JointLimitShaper shaper(limits, kDt);
  std::mt19937_64 rng(123);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Eigen::VectorXd q(7), v0(7), a0(7), lo(7), hi(7), cmd(7);
  int viable = 0;
  for (int trial = 0; trial < 100000; ++trial) {
    for (int i = 0; i < 7; ++i) {
      // Concentrate near the limits, where the position bounds act.
      const double span = limits.q_max[i] - limits.q_min[i];
      const double d = span * std::pow(uni(0, 1), 3);
      q[i] = uni(0, 1) < 0.5 ? limits.q_min[i] + d : limits.q_max[i] - d;
      v0[i] = uni(-1, 1) * limits.v_max[i];
      a0[i] = uni(-1, 1) * limits.a_max[i];
    }
    shaper.reset(v0, a0);
    if (shaper.compute_box(q, lo, hi) != BoxStatus::ok) continue;
    ++viable;
    for (int i = 0; i < 7; ++i) {
      const int pick = std::uniform_int_distribution<int>(0, 2)(rng);
      cmd[i] = pick == 0 ? lo[i] : pick == 1 ? hi[i] : uni(lo[i], hi[i]);
    }
    shaper.commit(cmd);
    for (int i = 0; i < 7; ++i)
      q[i] = q[i] + cmd[i] * kDt;
    ASSERT_EQ(shaper.compute_box(q, lo, hi), BoxStatus::ok) << "trial " << trial;
    for (int i = 0; i < 7; ++i)
      ASSERT_LE(lo[i], hi[i]);
  }
  EXPECT_GT(viable, 1000);
}

// A missed command, as a Panda handles it: the motion goes on at constant acceleration
// (v += a·dt, q += v·dt). Returns false (with `failure`) if the robot would stop on its velocity
// limit or leave its position limits.
bool miss(Robot& robot) {
  for (Eigen::Index i = 0; i < robot.q.size(); ++i) {
    robot.v[i] = robot.v[i] + robot.a[i] * robot.dt;
    robot.q[i] = robot.q[i] + robot.v[i] * robot.dt;
    const std::string at = " joint " + std::to_string(i) + " v " + std::to_string(robot.v[i]);
    if (std::abs(robot.v[i]) > robot.limits.v_max[i]) robot.failure = "velocity" + at;
    if (robot.q[i] > robot.limits.q_max[i] || robot.q[i] < robot.limits.q_min[i]) {
      robot.failure = "position " + std::to_string(robot.q[i]) + at;
    }
  }
  return robot.failure.empty();
}

// Whether the robot's state is viable for a box with missed_cycles = 0 (the robot's state after a
// gap is not required to be robust to further gaps).
bool viable_after_gap(const JointLimitSet& limits, const Robot& robot) {
  JointLimitShaper after(limits, kDt, {.missed_cycles = 0});
  after.reset(robot.v, robot.a);
  Eigen::VectorXd lo(robot.q.size()), hi(robot.q.size());
  return after.compute_box(robot.q, lo, hi) == BoxStatus::ok;
}

// Joint 1 accelerating at full rate towards its velocity limit (the fast reach of the UDP runs,
// docs/realtime.md): with the default box, one to three missed commands at any cycle leave the
// velocity within v_max and a viable state; with missed_cycles = 0 (the box before) one missed
// command at the limit exceeds v_max.
TEST(JointLimits, MissedCommandsWhileAcceleratingToTheVelocityLimitStayWithinIt) {
  const JointLimitSet limits = panda_limits();
  for (const int missed : {1, 3, 20}) {
    JointLimitShaper shaper(limits, kDt, {.missed_cycles = missed});
    EXPECT_EQ(shaper.options().missed_cycles, missed);
    // From the middle of each range, joint 1 (range 5.8 rad) reaches its velocity limit.
    Robot robot(limits, kDt, 0.5 * (limits.q_min + limits.q_max));
    Eigen::VectorXd lo(7), hi(7);
    double peak = 0.0;
    for (int k = 0; k < 400; ++k) {
      ASSERT_EQ(shaper.compute_box(robot.q, lo, hi), BoxStatus::ok) << "cycle " << k;
      shaper.commit(hi);  // as fast as allowed, every joint
      ASSERT_TRUE(robot.step(hi)) << robot.failure;
      peak = std::max(peak, robot.v[0]);
      for (int n = 1; n <= missed; ++n) {
        Robot gap = robot;
        for (int m = 0; m < n; ++m)
          ASSERT_TRUE(miss(gap)) << gap.failure << " cycle " << k << " missed " << n;
        ASSERT_TRUE(viable_after_gap(limits, gap)) << "cycle " << k << " missed " << n;
      }
    }
    // Cruises just below the limit, with zero acceleration: robust to any gap there.
    const double cruise = cruise_velocity(limits.v_max[0]);
    EXPECT_GT(peak, cruise - 1e-6) << "reaches the cruise velocity";
    EXPECT_EQ(robot.a[0], 0.0);
    Robot gap = robot;
    for (int m = 0; m < 100; ++m)
      ASSERT_TRUE(miss(gap)) << gap.failure;
  }
  // The box before (no robustness to a missed command): at the limit, one missed command goes
  // beyond it.
  JointLimitShaper before(limits, kDt, {.missed_cycles = 0});
  Robot robot(limits, kDt, 0.5 * (limits.q_min + limits.q_max));
  Eigen::VectorXd lo(7), hi(7);
  int beyond = 0;
  double worst = 0.0;
  for (int k = 0; k < 400; ++k) {
    ASSERT_EQ(before.compute_box(robot.q, lo, hi), BoxStatus::ok);
    before.commit(hi);
    ASSERT_TRUE(robot.step(hi)) << robot.failure;
    Robot gap = robot;
    if (!miss(gap)) {
      ++beyond;
      worst = std::max(worst, gap.v[0] - limits.v_max[0]);
    }
  }
  EXPECT_GT(beyond, 0);
  EXPECT_GT(worst, 1e-4);
}

// The position certificate alone does not cover the robot's extrapolation: from random viable
// states of a box with missed_cycles = 0, one missed command sometimes leaves the position limits
// (near rest on a limit: the certificate brakes within a cycle, the extrapolation does not);
// with the default box (3) never, and the state after 1–3 missed commands is viable.
TEST(JointLimits, MissedCommandsFromRandomViableStatesStayWithinTheLimitsAndViable) {
  const JointLimitSet limits = panda_limits();
  std::mt19937_64 rng(2026);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  for (const int missed : {0, 3}) {
    JointLimitShaper shaper(limits, kDt, {.missed_cycles = missed});
    Eigen::VectorXd q(7), v0(7), a0(7), lo(7), hi(7), cmd(7);
    int viable = 0, position_failures = 0, velocity_failures = 0, not_viable_after = 0;
    for (int trial = 0; trial < 100000; ++trial) {
      for (int i = 0; i < 7; ++i) {
        const double span = limits.q_max[i] - limits.q_min[i];
        // Near the limits, many states close to rest.
        const double d = span * std::pow(uni(0, 1), 6);
        q[i] = uni(0, 1) < 0.5 ? limits.q_min[i] + d : limits.q_max[i] - d;
        v0[i] = uni(-1, 1) * std::pow(uni(0, 1), 4) * limits.v_max[i];
        a0[i] = uni(-1, 1) * limits.a_max[i];
      }
      shaper.reset(v0, a0);
      if (shaper.compute_box(q, lo, hi) != BoxStatus::ok) continue;
      ++viable;
      for (int i = 0; i < 7; ++i) {
        const int pick = std::uniform_int_distribution<int>(0, 2)(rng);
        cmd[i] = pick == 0 ? lo[i] : pick == 1 ? hi[i] : uni(lo[i], hi[i]);
      }
      Robot robot(limits, kDt, q);
      robot.v = v0;
      robot.a = a0;
      ASSERT_TRUE(robot.step(cmd)) << robot.failure << " trial " << trial;
      const int n =
          std::max(1, missed > 0 ? std::uniform_int_distribution<int>(1, missed)(rng) : 1);
      for (int m = 0; m < n; ++m) {
        if (!miss(robot)) {
          (robot.failure.rfind("position", 0) == 0 ? position_failures : velocity_failures)++;
          break;
        }
      }
      if (robot.failure.empty() && !viable_after_gap(limits, robot)) ++not_viable_after;
    }
    EXPECT_GT(viable, 5000);
    if (missed == 0) {
      EXPECT_GT(position_failures, 0);
    } else {
      EXPECT_EQ(position_failures, 0);
      EXPECT_EQ(velocity_failures, 0);
      EXPECT_EQ(not_viable_after, 0);
    }
  }
}

// Recursive feasibility with the robustness to missed commands, over whole runs: a stream of
// random commands clamped into the box, with missed commands at random (runs of 1–3, the robot
// extrapolating), and the box after each gap reset to the robot's state as baton's runner does:
// the robot never leaves its limits, the box is never empty, and relaxes only the robustness to a
// further gap right after one, for a few cycles.
TEST(JointLimits, RandomRunsWithMissedCommandsNeverViolateAnything) {
  const JointLimitSet limits = panda_limits();
  std::mt19937_64 rng(31);
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    JointLimitShaper shaper(limits, kDt);
    Robot robot(limits, kDt, random_rest_position(limits, rng));
    std::vector<Desire> desire;
    for (int i = 0; i < 7; ++i)
      desire.emplace_back(seed * 17 + std::uint64_t(i), limits.v_max[i]);
    Eigen::VectorXd lo(7), hi(7), cmd(7);
    int gaps = 0, recovering = 0, longest_recovery = 0;
    for (int k = 0; k < 5000; ++k) {
      const BoxStatus status = shaper.compute_box(robot.q, lo, hi);
      recovering = status == BoxStatus::ok ? 0 : recovering + 1;
      longest_recovery = std::max(longest_recovery, recovering);
      for (int i = 0; i < 7; ++i) {
        ASSERT_LE(lo[i], hi[i]);
        ASSERT_EQ(shaper.flags()[std::size_t(i)].relaxed & ~limit::missed_cycles, 0)
            << "seed " << seed << " cycle " << k << " joint " << i;
        cmd[i] = desire[std::size_t(i)].next(lo[i], hi[i]);
      }
      ASSERT_TRUE(status == BoxStatus::ok || status == BoxStatus::relaxed);
      shaper.commit(cmd);
      ASSERT_TRUE(robot.step(cmd)) << robot.failure << " seed " << seed << " cycle " << k;
      // A gap while the box is robust to one (not while it recovers from the last).
      if (status == BoxStatus::ok && std::uniform_int_distribution<int>(0, 99)(rng) == 0) {
        const int n = std::uniform_int_distribution<int>(1, 3)(rng);
        for (int m = 0; m < n; ++m)
          ASSERT_TRUE(miss(robot)) << robot.failure << " seed " << seed << " cycle " << k;
        shaper.reset(robot.v, robot.a);
        k += n;
        ++gaps;
      }
    }
    EXPECT_GT(gaps, 20);
    EXPECT_LT(longest_recovery, 100) << "seed " << seed;
  }
}

TEST(JointLimits, PandaWithPositionMargin) {
  const JointLimitSet limits = panda_limits();
  JointLimitSet inner = limits;
  inner.q_min.array() += 0.05;
  inner.q_max.array() -= 0.05;
  std::mt19937_64 rng(7);
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    // The robot checks the inner limits: the margin is kept.
    JointLimitShaper shaper(limits, kDt, {0.05});
    Robot robot(inner, kDt, random_rest_position(inner, rng));
    Eigen::VectorXd lo(7), hi(7), cmd(7);
    std::vector<Desire> desire;
    for (int i = 0; i < 7; ++i)
      desire.emplace_back(seed * 7 + std::uint64_t(i), limits.v_max[i]);
    for (int k = 0; k < 4000; ++k) {
      ASSERT_EQ(shaper.compute_box(robot.q, lo, hi), BoxStatus::ok);
      for (int i = 0; i < 7; ++i)
        cmd[i] = desire[std::size_t(i)].next(lo[i], hi[i]);
      shaper.commit(cmd);
      ASSERT_TRUE(robot.step(cmd)) << robot.failure;
    }
  }
}

TEST(JointLimits, RestAnywhereIsViableIncludingOnTheLimits) {
  const JointLimitSet limits = panda_limits();
  JointLimitShaper shaper(limits, kDt);
  std::mt19937_64 rng(3);
  Eigen::VectorXd lo(7), hi(7);
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::VectorXd q = random_rest_position(limits, rng);
    shaper.reset();
    ASSERT_EQ(shaper.compute_box(q, lo, hi), BoxStatus::ok);
    for (int i = 0; i < 7; ++i) {
      EXPECT_LE(lo[i], 0.0);
      EXPECT_GE(hi[i], 0.0);
      EXPECT_TRUE(shaper.is_viable(i, q[i], 0.0, 0.0));
      // Moving away from a limit is possible at once (by the full jerk step).
      const double step = limits.j_max[i] * kDt * kDt * (1 - 1e-6);
      if (q[i] < limits.q_max[i]) {
        EXPECT_GT(hi[i], 0.0);
      }
      if (q[i] > limits.q_min[i]) {
        EXPECT_LT(lo[i], 0.0);
      }
      if (q[i] == limits.q_max[i]) {
        EXPECT_LT(lo[i], -step * 0.99);
      }
    }
  }
}

// One joint at 1 kHz, driven by `desired` for `cycles`; returns the robot.
template <typename Desired>
void drive(JointLimitShaper& shaper, Robot& robot, int cycles, Desired desired,
           bool expect_ok = true) {
  Eigen::VectorXd lo(robot.q.size()), hi(robot.q.size()), cmd(robot.q.size());
  for (int k = 0; k < cycles; ++k) {
    const BoxStatus s = shaper.compute_box(robot.q, lo, hi);
    if (expect_ok) {
      ASSERT_EQ(s, BoxStatus::ok) << "cycle " << k;
    }
    for (Eigen::Index i = 0; i < cmd.size(); ++i)
      cmd[i] = std::clamp(desired(k, i), lo[i], hi[i]);
    shaper.commit(cmd);
    ASSERT_TRUE(robot.step(cmd)) << robot.failure << " cycle " << k;
  }
}

TEST(JointLimits, PushingIntoALimitStopsAndPullingAwayWorksAtOnce) {
  const JointLimitSet limits = panda_limits();
  for (int i = 0; i < 7; ++i) {
    for (const double dir : {1.0, -1.0}) {
      JointLimitShaper shaper(limits, kDt);
      Eigen::VectorXd q0 = 0.5 * (limits.q_min + limits.q_max);
      Robot robot(limits, kDt, q0);
      const double v = limits.v_max[i];
      drive(shaper, robot, 4000, [&](int, Eigen::Index j) { return j == i ? dir * v : 0.0; });
      const double limit = dir > 0 ? limits.q_max[i] : limits.q_min[i];
      // Stopped within the limit, close to it, and at rest.
      EXPECT_LE(dir * (robot.q[i] - limit), 0.0);
      EXPECT_LT(std::abs(robot.q[i] - limit), 1e-4) << "joint " << i;
      EXPECT_LT(std::abs(robot.v[i]), 1e-6);
      EXPECT_TRUE(shaper.flags()[std::size_t(i)].active &
                  (dir > 0 ? limit::position_upper : limit::position_lower));
      // Stable: keeps pushing for another second, the command stays zero-ish.
      double max_v = 0.0;
      drive(shaper, robot, 1000, [&](int, Eigen::Index j) {
        max_v = std::max(max_v, std::abs(robot.v[i]));
        return j == i ? dir * v : 0.0;
      });
      EXPECT_LT(max_v, 1e-6);
      // Pull away: the very next command moves away by the full jerk step.
      Eigen::VectorXd lo(7), hi(7);
      ASSERT_EQ(shaper.compute_box(robot.q, lo, hi), BoxStatus::ok);
      const double away = dir > 0 ? lo[i] : hi[i];
      EXPECT_LT(dir * away, -0.99 * limits.j_max[i] * kDt * kDt);
      drive(shaper, robot, 500, [&](int, Eigen::Index j) { return j == i ? -dir * v : 0.0; });
      EXPECT_NEAR(robot.v[i], -dir * cruise_velocity(v), 1e-12);  // full speed away
    }
  }
}

TEST(JointLimits, AbruptReversalsAtFullSpeed) {
  const JointLimitSet limits = panda_limits();
  JointLimitShaper shaper(limits, kDt);
  Robot robot(limits, kDt, 0.5 * (limits.q_min + limits.q_max));
  // +v_max / −v_max every 150 ms: the box shapes each jump into a jerk-limited profile.
  drive(shaper, robot, 6000,
        [&](int k, Eigen::Index j) { return ((k / 150) % 2 ? -1.0 : 1.0) * limits.v_max[j]; });
}

// Drives from a non-viable start until the state is viable again; checks never NaN / never empty,
// the flags name `expected`, and the robot's checks (except those the start makes impossible).
void recover(JointLimitShaper& shaper, Robot& robot, Eigen::Index joint, std::uint8_t expected,
             double desired, int max_cycles = 3000) {
  Eigen::VectorXd lo(robot.q.size()), hi(robot.q.size()), cmd(robot.q.size());
  bool seen = false;
  int viable_since = -1;
  for (int k = 0; k < max_cycles; ++k) {
    const BoxStatus s = shaper.compute_box(robot.q, lo, hi);
    for (Eigen::Index i = 0; i < lo.size(); ++i) {
      ASSERT_TRUE(std::isfinite(lo[i]) && std::isfinite(hi[i]));
      ASSERT_LE(lo[i], hi[i]);
      ASSERT_LE(std::abs(lo[i]), robot.limits.v_max[i]);
      ASSERT_LE(std::abs(hi[i]), robot.limits.v_max[i]);
    }
    const std::uint8_t relaxed = shaper.flags()[std::size_t(joint)].relaxed;
    if (k == 0) {
      EXPECT_EQ(s, BoxStatus::relaxed);
      EXPECT_TRUE(relaxed & expected) << int(relaxed);
    }
    seen = seen || (relaxed & expected);
    if (s == BoxStatus::ok && viable_since < 0) viable_since = k;
    if (viable_since >= 0) {
      ASSERT_EQ(s, BoxStatus::ok) << "relapse at " << k;
    }
    for (Eigen::Index i = 0; i < cmd.size(); ++i) {
      cmd[i] = std::clamp(i == joint ? desired : 0.0, lo[i], hi[i]);
    }
    shaper.commit(cmd);
    // Once viable, the stream passes every check of the robot.
    robot.failure.clear();
    robot.step(cmd, viable_since >= 0 && k > viable_since + 1, viable_since >= 0);
    if (viable_since >= 0) {
      ASSERT_TRUE(robot.failure.empty()) << robot.failure << " cycle " << k;
    }
  }
  EXPECT_TRUE(seen);
  ASSERT_GE(viable_since, 0) << "never became viable";
  EXPECT_LE(robot.q[joint], robot.limits.q_max[joint]);
  EXPECT_GE(robot.q[joint], robot.limits.q_min[joint]);
}

TEST(JointLimits, PushedBeyondAPositionLimitRecovers) {
  const JointLimitSet limits = panda_limits();
  for (int i = 0; i < 7; ++i) {
    for (const double dir : {1.0, -1.0}) {
      JointLimitShaper shaper(limits, kDt);
      Eigen::VectorXd q0 = 0.5 * (limits.q_min + limits.q_max);
      q0[i] = dir > 0 ? limits.q_max[i] + 0.05 : limits.q_min[i] - 0.05;
      Robot robot(limits, kDt, q0);
      // Even while the task keeps pushing further out.
      recover(shaper, robot, i, dir > 0 ? limit::position_upper : limit::position_lower,
              dir * limits.v_max[i]);
    }
  }
}

TEST(JointLimits, TooFastTowardsALimitBrakesAsHardAsAllowed) {
  const JointLimitSet limits = panda_limits();
  for (int i = 0; i < 7; ++i) {
    JointLimitShaper shaper(limits, kDt);
    Eigen::VectorXd q0 = 0.5 * (limits.q_min + limits.q_max);
    q0[i] = limits.q_max[i] - 0.01;  // at v_max, 1 cm before the limit: cannot stop in time
    Robot robot(limits, kDt, q0);
    Eigen::VectorXd v0 = Eigen::VectorXd::Zero(7), a0 = Eigen::VectorXd::Zero(7);
    v0[i] = limits.v_max[i];
    shaper.reset(v0, a0);
    robot.v = v0;
    Eigen::VectorXd lo(7), hi(7);
    ASSERT_EQ(shaper.compute_box(robot.q, lo, hi), BoxStatus::relaxed);
    EXPECT_TRUE(shaper.flags()[std::size_t(i)].relaxed & limit::position_upper);
    // The hardest braking the jerk limit allows.
    EXPECT_NEAR(hi[i], v0[i] - limits.j_max[i] * kDt * kDt, 1e-9);
    EXPECT_EQ(lo[i], hi[i]);
    shaper.reset(v0, a0);
    recover(shaper, robot, i, limit::position_upper, limits.v_max[i]);
  }
}

TEST(JointLimits, InconsistentPreviousStateIsRelaxedAndRecovered) {
  const JointLimitSet limits = panda_limits();
  struct Case {
    double v, a;
    std::uint8_t expected;
  };
  for (const Case c : {Case{3.0, 0.0, limit::acceleration}, Case{-3.0, 0.0, limit::acceleration},
                       Case{0.0, 150.0, limit::jerk}, Case{1.0, -200.0, limit::jerk},
                       Case{2.17, 15.0, limit::velocity | limit::jerk}}) {
    JointLimitShaper shaper(limits, kDt);
    Robot robot(limits, kDt, 0.5 * (limits.q_min + limits.q_max));
    Eigen::VectorXd v0 = Eigen::VectorXd::Zero(7), a0 = Eigen::VectorXd::Zero(7);
    v0[0] = c.v;
    a0[0] = c.a;
    shaper.reset(v0, a0);
    robot.v = v0;
    robot.a = a0;
    recover(shaper, robot, 0, c.expected, 0.0);
  }
}

TEST(JointLimits, NonFiniteInputs) {
  const JointLimitSet limits = panda_limits();
  JointLimitShaper shaper(limits, kDt);
  Eigen::VectorXd v0 = Eigen::VectorXd::Constant(7, 1.0), a0 = Eigen::VectorXd::Zero(7);
  v0[2] = std::nan("");
  shaper.reset(v0, a0);
  EXPECT_EQ(shaper.previous_velocity()[2], 0.0);
  Eigen::VectorXd q = 0.5 * (limits.q_min + limits.q_max), lo(7), hi(7);
  EXPECT_EQ(shaper.compute_box(q, lo, hi), BoxStatus::relaxed);
  EXPECT_TRUE(shaper.flags()[2].relaxed & limit::state);
  // NaN / Inf positions: a braking box, flagged.
  q[1] = std::nan("");
  q[4] = kInf;
  EXPECT_EQ(shaper.compute_box(q, lo, hi), BoxStatus::invalid_measurement);
  EXPECT_TRUE(lo.allFinite() && hi.allFinite());
  for (int i : {1, 4}) {
    EXPECT_TRUE(shaper.flags()[std::size_t(i)].relaxed & limit::measurement);
    EXPECT_EQ(lo[i], hi[i]);
    EXPECT_NEAR(lo[i], 1.0 - limits.j_max[i] * kDt * kDt, 1e-9);  // braking from 1 rad/s
  }
  // A NaN command: replaced by the braking point of the box.
  Eigen::VectorXd cmd = 0.5 * (lo + hi);
  cmd[3] = std::nan("");
  EXPECT_EQ(shaper.commit(cmd), CommitStatus::invalid_command);
  EXPECT_TRUE(shaper.previous_velocity().allFinite());
  EXPECT_TRUE(shaper.previous_acceleration().allFinite());
  // Out-of-box commands are clamped.
  q = 0.5 * (limits.q_min + limits.q_max);
  shaper.compute_box(q, lo, hi);
  cmd = hi + Eigen::VectorXd::Constant(7, 1.0);
  EXPECT_EQ(shaper.commit(cmd), CommitStatus::clamped);
  for (int i = 0; i < 7; ++i)
    EXPECT_EQ(shaper.previous_velocity()[i], hi[i]);
  // Absurd (finite) previous states: still finite, non-empty boxes within ±v_max.
  Eigen::VectorXd huge = Eigen::VectorXd::Constant(7, 1e308);
  shaper.reset(huge, -huge);
  for (int k = 0; k < 3; ++k) {
    shaper.compute_box(q, lo, hi);
    for (int i = 0; i < 7; ++i) {
      ASSERT_TRUE(std::isfinite(lo[i]) && std::isfinite(hi[i]) && lo[i] <= hi[i]);
      ASSERT_LE(std::abs(hi[i]), limits.v_max[i]);
    }
    shaper.commit(hi);
    ASSERT_TRUE(shaper.previous_acceleration().allFinite());
  }
  // Wrong sizes.
  Eigen::VectorXd small(3);
  EXPECT_EQ(shaper.compute_box(small, lo, hi), BoxStatus::size_mismatch);
  EXPECT_EQ(shaper.commit(small), CommitStatus::size_mismatch);
}

TEST(JointLimits, ContinuousAndHugeRanges) {
  JointLimitSet l;
  l.q_min = Eigen::Vector4d(-kInf, -1e6, -kInf, -3.0);
  l.q_max = Eigen::Vector4d(kInf, 1e6, 2.0, kInf);
  l.v_max = Eigen::Vector4d(2.0, 3.0, 1.0, 0.5);
  l.a_max = Eigen::Vector4d(10, 20, 5, 4);
  l.j_max = Eigen::Vector4d(5000, 8000, 1000, 2000);
  std::mt19937_64 rng(11);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    run_viable(l, kDt, random_rest_position(l, rng), seed, 5000);
  }
  // Far from everything, the box reaches its cruise velocity (±v_max without missed cycles).
  for (const int missed : {0, 3}) {
    JointLimitShaper shaper(l, kDt, {.missed_cycles = missed});
    Robot robot(l, kDt, Eigen::Vector4d(1e9, 5e5, 0.0, 1e3));
    drive(shaper, robot, 3000, [&](int, Eigen::Index j) { return l.v_max[j]; });
    auto top = [&](double v) { return missed > 0 ? cruise_velocity(v) : v; };
    EXPECT_NEAR(robot.v[0], top(2.0), 1e-12);
    EXPECT_NEAR(robot.v[1], top(3.0), 1e-12);
    EXPECT_NEAR(robot.v[3], top(0.5), 1e-12);
    EXPECT_LT(robot.v[2], 1.0);  // approaching q_max = 2 from 0 at 1 rad/s: braking or stopped
  }
}

TEST(JointLimits, OtherRatesAndRandomLimits) {
  std::mt19937_64 rng(99);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  for (std::uint64_t seed = 0; seed < 80; ++seed) {
    const double dt = std::array<double, 4>{1e-3, 4e-3, 1e-4, 2e-3}[seed % 4];
    JointLimitSet l;
    l.q_min.resize(3);
    l.q_max.resize(3);
    l.v_max.resize(3);
    l.a_max.resize(3);
    l.j_max.resize(3);
    for (int i = 0; i < 3; ++i) {
      l.v_max[i] = std::exp(uni(std::log(0.1), std::log(5.0)));
      l.a_max[i] = std::exp(uni(std::log(0.5), std::log(50.0)));
      l.j_max[i] = std::exp(uni(std::log(10.0), std::log(1e5)));
      l.q_min[i] = uni(-3, 0);
      // Ranges from 1 µrad (far below the braking distances) up to 6 rad.
      l.q_max[i] = l.q_min[i] + std::exp(uni(std::log(1e-6), std::log(6.0)));
    }
    run_viable(l, dt, random_rest_position(l, rng), seed, 4000);
  }
}

TEST(JointLimits, BrakingExcursionMatchesFineSimulationAndIsMonotone) {
  const double A = 7.5, J = 3750.0;
  // Fine-step simulation of the certificate: −J until on the switching curve, ±A floor, +J on it.
  auto simulate = [&](double v, double a) {
    const double dt = 1e-7;
    double x = 0.0, best = 0.0;
    for (int k = 0; k < 20000000; ++k) {
      if (v < 0.0 && a <= 0.0) break;
      if (v <= 0.0 && a >= 0.0 && k > 0) break;
      const bool above = a > 0.0 || v > a * a / (2.0 * J);
      double jerk = above ? -J : J;
      if (above && a <= -A) jerk = 0.0;
      // Exact constant-jerk substep.
      x += v * dt + a * dt * dt / 2 + jerk * dt * dt * dt / 6;
      v += a * dt + jerk * dt * dt / 2;
      a = std::max(a + jerk * dt, -A);
      best = std::max(best, x);
    }
    return best;
  };
  for (const double v : {-1.0, -0.01, 0.0, 0.005, 0.02, 0.3, 1.5, 2.2}) {
    for (const double a : {-7.5, -5.0, -1.0, 0.0, 1.0, 3.0, 7.5}) {
      const double expected = simulate(v, a);
      EXPECT_NEAR(braking_excursion(v, a, A, J), expected, 1e-6 * (1.0 + expected))
          << "v " << v << " a " << a;
    }
  }
  for (double v = -2.5; v <= 2.5; v += 0.01) {
    for (double a = -A; a <= A; a += 0.05) {
      const double m = braking_excursion(v, a, A, J);
      ASSERT_TRUE(std::isfinite(m) && m >= 0.0);
      ASSERT_GE(braking_excursion(v + 1e-3, a, A, J), m - 1e-15) << v << " " << a;
      ASSERT_GE(braking_excursion(v, std::min(a + 1e-3, A), A, J), m - 1e-15) << v << " " << a;
    }
  }
}

TEST(JointLimits, PerCycleCallsDoNotAllocate) {
  const JointLimitSet limits = panda_limits();
  JointLimitShaper shaper(limits, kDt);
  Eigen::VectorXd q = limits.q_max, lo(7), hi(7), cmd(7);
  q.array() -= 0.05;
  std::uint64_t allocations = 0;
  for (int k = 0; k < 2000; ++k) {
    testing::AllocationCounter counter;
    shaper.compute_box(q, lo, hi);
    cmd = hi;  // push into the limits: the root-finding path
    shaper.commit(cmd);
    allocations += counter.count();
    q += cmd * kDt;
  }
  q[0] = std::nan("");
  testing::AllocationCounter counter;
  shaper.compute_box(q, lo, hi);
  shaper.commit(cmd);
  EXPECT_EQ(allocations + counter.count(), 0u);
}

TEST(JointLimits, InvalidLimitSetsNameJointAndField) {
  auto with = [](auto edit) {
    JointLimitSet l = panda_limits();
    edit(l);
    return l;
  };
  expect_error(
      [&] { JointLimitShaper(with([](JointLimitSet& l) { l.q_max[2] = std::nan(""); }), kDt); },
      {"joint 2", "q_max", "NaN"});
  expect_error([&] { JointLimitShaper(with([](JointLimitSet& l) { l.v_max[4] = 0.0; }), kDt); },
               {"joint 4", "v_max", "> 0"});
  expect_error([&] { JointLimitShaper(with([](JointLimitSet& l) { l.a_max[0] = -1.0; }), kDt); },
               {"joint 0", "a_max"});
  expect_error([&] { JointLimitShaper(with([](JointLimitSet& l) { l.j_max[6] = kInf; }), kDt); },
               {"joint 6", "j_max"});
  expect_error(
      [&] { JointLimitShaper(with([](JointLimitSet& l) { l.j_max[5] = std::nan(""); }), kDt); },
      {"joint 5", "j_max"});
  expect_error([&] { JointLimitShaper(with([](JointLimitSet& l) { l.q_min[3] = 0.0; }), kDt); },
               {"joint 3", "q_min", "above q_max"});
  expect_error(
      [&] {
        JointLimitShaper(with([](JointLimitSet& l) {
                           l.q_min[1] = kInf;
                           l.q_max[1] = kInf;
                         }),
                         kDt);
      },
      {"joint 1", "q_min", "+inf"});
  expect_error([&] { JointLimitShaper(with([](JointLimitSet& l) { l.a_max.resize(6); }), kDt); },
               {"a_max", "6 entries"});
  expect_error([&] { JointLimitShaper(JointLimitSet{}, kDt); }, {"no joints"});
  expect_error([&] { JointLimitShaper(panda_limits(), 0.0); }, {"dt"});
  expect_error([&] { JointLimitShaper(panda_limits(), kDt, {-0.1}); }, {"position_margin"});
  expect_error([&] { JointLimitShaper(panda_limits(), kDt, {1.6}); },
               {"joint 3", "position_margin"});
  // Equal limits (a locked joint) and infinite ranges are valid.
  EXPECT_NO_THROW(
      JointLimitShaper(with([](JointLimitSet& l) { l.q_min[0] = l.q_max[0] = 0.3; }), kDt));
}

}  // namespace
}  // namespace baton::control
