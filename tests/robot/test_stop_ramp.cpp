#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <random>
#include <thread>

#include "baton/control/joint_limits.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/robot/cycle_statistics.hpp"
#include "baton/robot/ring_buffer.hpp"
#include "baton/robot/stop_ramp.hpp"
#include "support/allocation_counter.hpp"
#include "support/panda_checker.hpp"

namespace baton::robot {
namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

const model::RobotModel& panda() {
  static const model::RobotModel model = model::RobotModel::panda(kModels);
  return model;
}

constexpr double kDt = 1e-3;

// Feeds the checker a history with velocity v0 and acceleration a0, then the ramp until it is
// done (and 50 cycles more); returns the first violation and the number of ramp cycles.
std::string ramp_violations(StopRamp& ramp, const Eigen::VectorXd& v0, const Eigen::VectorXd& a0,
                            long& cycles) {
  testing::PandaChecker checker(panda(), kDt);
  const Eigen::VectorXd q = 0.5 * (panda().position_lower() + panda().position_upper());
  checker.check(q, v0 - 2.0 * kDt * a0);
  checker.check(q, v0 - kDt * a0);
  checker.check(q, v0);  // the robot's backward differences now see v0 and a0
  ramp.start(v0, a0);
  Eigen::VectorXd v(v0.size());
  cycles = 0;
  for (long k = 0; k < 40000 && !ramp.done(); ++k, ++cycles) {
    ramp.step(v);
    const std::string what = checker.check(q, v);
    if (!what.empty()) return "cycle " + std::to_string(k) + ":" + what;
  }
  for (int k = 0; k < 50; ++k) {
    ramp.step(v);
    if (!v.isZero(0.0)) return "not zero after the ramp";
    const std::string what = checker.check(q, v);
    if (!what.empty()) return "after the ramp:" + what;
  }
  return "";
}

TEST(StopRamp, StopsFromRandomMotionWithinThePandasLimits) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  StopRamp ramp(panda(), kDt);
  const Eigen::VectorXd vmax = panda().velocity_limits(), amax = panda().acceleration_limits();
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd v0(7), a0(7);
    const double vs = trial % 2 ? 0.95 : 0.2, as = trial % 3 ? 0.95 : 0.0;
    for (int i = 0; i < 7; ++i) {
      v0[i] = vs * u(rng) * vmax[i];
      a0[i] = as * u(rng) * amax[i];
    }
    long cycles = 0;
    EXPECT_EQ(ramp_violations(ramp, v0, a0, cycles), "") << "trial " << trial;
    EXPECT_GT(cycles, 0);
    EXPECT_LT(ramp.duration(), 3.0) << "trial " << trial;
  }
}

// A stop that starts while a joint accelerates into its velocity limit as fast as a joint-limit box
// without robustness to missed commands allows (missed_cycles = 0: the guarantee v + (a −
// j·dt/2)²/(2j) ≤ v_max that the robot's state also has right after a gap of up to the default
// box's 3 missed commands): the ramp stays within the limit. (With half the jerk throughout, the
// velocity gained while the acceleration is released passed the limit.)
TEST(StopRamp, AStopWhileAcceleratingIntoTheVelocityLimitStaysWithinIt) {
  StopRamp ramp(panda(), kDt);
  control::JointLimitSet limits{panda().position_lower(), panda().position_upper(),
                                panda().velocity_limits(), panda().acceleration_limits(),
                                panda().jerk_limits()};
  control::JointLimitShaper shaper(limits, kDt, {.missed_cycles = 0});
  Eigen::VectorXd q = 0.5 * (panda().position_lower() + panda().position_upper());
  Eigen::VectorXd lo(7), hi(7);
  for (int k = 0; k < 300; ++k) {
    ASSERT_EQ(shaper.compute_box(q, lo, hi), control::BoxStatus::ok);
    shaper.commit(hi);
    q += kDt * hi;
    long cycles = 0;
    ASSERT_EQ(
        ramp_violations(ramp, shaper.previous_velocity(), shaper.previous_acceleration(), cycles),
        "")
        << "stop at cycle " << k;
  }
  EXPECT_GT(shaper.previous_velocity()[0], 0.999 * limits.v_max[0]);
}

TEST(StopRamp, AtRestIsDoneAtOnceAndSmallMotionStopsQuickly) {
  StopRamp ramp(panda(), kDt);
  ramp.start(Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7));
  EXPECT_TRUE(ramp.done());
  Eigen::VectorXd v0 = Eigen::VectorXd::Constant(7, 0.01);
  long cycles = 0;
  EXPECT_EQ(ramp_violations(ramp, v0, Eigen::VectorXd::Zero(7), cycles), "");
  EXPECT_LT(ramp.duration(), 0.1);
}

TEST(StopRamp, StartAndStepDoNotAllocate) {
  StopRamp ramp(panda(), kDt);
  Eigen::VectorXd v0 = Eigen::VectorXd::Constant(7, 1.0), a0 = Eigen::VectorXd::Constant(7, 2.0);
  Eigen::VectorXd v(7);
  testing::AllocationCounter counter;
  ramp.start(v0, a0);
  while (!ramp.done())
    ramp.step(v);
  EXPECT_EQ(counter.count(), 0u);
}

TEST(StopRamp, ANonFiniteStartStopsFromRest) {
  StopRamp ramp(panda(), kDt);
  Eigen::VectorXd v0 = Eigen::VectorXd::Zero(7), a0 = Eigen::VectorXd::Zero(7);
  v0[2] = std::numeric_limits<double>::quiet_NaN();
  ramp.start(v0, a0);
  EXPECT_TRUE(ramp.done());
  Eigen::VectorXd v = Eigen::VectorXd::Ones(7);
  ramp.step(v);
  EXPECT_TRUE(v.isZero(0.0));
}

TEST(SpscRing, KeepsOrderAcrossThreadsAndReportsFull) {
  SpscRing<std::uint64_t> small(3);
  EXPECT_EQ(small.capacity(), 4u);
  for (std::uint64_t i = 0; i < 4; ++i)
    EXPECT_TRUE(small.push(i));
  EXPECT_FALSE(small.push(99));
  std::uint64_t x = 0;
  EXPECT_TRUE(small.pop(x));
  EXPECT_EQ(x, 0u);

  SpscRing<std::uint64_t> ring(64);
  constexpr std::uint64_t kCount = 200000;
  std::atomic<bool> ordered{true};
  std::thread consumer([&] {
    std::uint64_t expected = 0, value = 0;
    while (expected < kCount) {
      if (ring.pop(value)) {
        if (value != expected) ordered = false;
        ++expected;
      }
    }
  });
  for (std::uint64_t i = 0; i < kCount;) {
    if (ring.push(i)) ++i;
  }
  consumer.join();
  EXPECT_TRUE(ordered.load());
}

TEST(Histogram, QuantilesToTheMicrosecond) {
  Histogram h;
  for (int i = 1; i <= 100; ++i)
    h.add(i * 1e-6);
  h.add(0.5);  // beyond the range: the last bin, the exact max
  EXPECT_EQ(h.count(), 101u);
  EXPECT_NEAR(h.quantile(0.5), 51e-6, 1.01e-6);
  EXPECT_NEAR(h.quantile(0.99), 100e-6, 1.01e-6);
  EXPECT_DOUBLE_EQ(h.max(), 0.5);
}

}  // namespace
}  // namespace baton::robot
