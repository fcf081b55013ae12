// The MuJoCo world (docs/physics.md). Skipped, with a message, where MuJoCo was not found.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "baton/error.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/trial.hpp"
#include "support/allocation_counter.hpp"

#ifdef BATON_HAVE_MUJOCO
#include "baton/sim/mujoco_world.hpp"
#endif

namespace baton::sim {
namespace {

#ifndef BATON_HAVE_MUJOCO

TEST(Physics, SkippedWithoutMujoco) {
  GTEST_SKIP() << "MuJoCo was not found when this build was configured: the physics world is "
                  "not built (scripts/install-deps installs libmujoco-dev)";
}

#else

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";
const std::filesystem::path kUrdf = kModels / "panda" / "panda.urdf";
constexpr double kG = 9.81;

std::shared_ptr<const model::RobotModel> panda() {
  static const auto model =
      std::make_shared<const model::RobotModel>(model::RobotModel::panda(kModels));
  return model;
}

// Sensors without noise or bias, a person without tremor or drift.
Scenario quiet() {
  Scenario s;
  s.tracker.position_noise = s.tracker.angle_noise = 0.0;
  s.tracker.dropout_rate = 0.0;
  s.wrench.bias_force = s.wrench.bias_moment = 0.0;
  s.wrench.drift_force = s.wrench.drift_moment = 0.0;
  s.wrench.force_noise = s.wrench.moment_noise = 0.0;
  s.wrench.model_error_mass = s.wrench.model_error_damping = 0.0;
  s.human.tremor_amplitude = 0.0;
  s.human.drift_amplitude = 0.0;
  return s;
}

TEST(Physics, AtRestTheRobotStaysAndTheWristFeelsTheHandsWeight) {
  Scenario s = quiet();
  s.human.start_time = 100.0;  // the person does not come
  MujocoWorld world(panda(), s, kUrdf);
  const Eigen::VectorXd q0 = world.measurements().q;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < 1000; ++k)
    world.step(zero, HandCommand::open);
  EXPECT_LT((world.measurements().q - q0).cwiseAbs().maxCoeff(), 2e-3);
  // The robot carries its hand: it exerts m_h g upwards on it (docs/sim.md's sign).
  const Vector3 f = world.measurements().wrench.force;
  EXPECT_NEAR(f.z(), s.hand.mass * kG, 0.05 * s.hand.mass * kG) << f.transpose();
  EXPECT_LT(f.head<2>().norm(), 0.1);
  EXPECT_EQ(world.status().failed, false);
}

TEST(Physics, TheRobotTracksAVelocityCommandWithAMeasuredLag) {
  // A reach-like smooth velocity profile on every joint (within the Panda's velocity,
  // acceleration and jerk limits): q̇_c(t) = A_i (1 − cos(2π t / T)) / 2 for one period.
  Scenario s = quiet();
  s.human.start_time = 100.0;
  MujocoWorld world(panda(), s, kUrdf);
  const double T = 1.5;
  const Eigen::VectorXd A = (Eigen::VectorXd(7) << 0.6, 0.5, 0.6, -0.6, 0.8, 0.8, 1.0).finished();
  double max_error = 0.0, max_error_late = 0.0;
  Eigen::VectorXd qdot(7);
  for (int k = 0; k < 2500; ++k) {
    const double t = k * s.dt;
    qdot = t < T ? Eigen::VectorXd(A * 0.5 * (1.0 - std::cos(2.0 * M_PI * t / T)))
                 : Eigen::VectorXd::Zero(7);
    world.step(qdot, HandCommand::open);
    const double e = (world.desired_q() - world.measurements().q).cwiseAbs().maxCoeff();
    max_error = std::max(max_error, e);
    if (t > T + 0.5) max_error_late = std::max(max_error_late, e);
  }
  EXPECT_EQ(world.status().robot.velocity_violations, 0u);
  EXPECT_EQ(world.status().robot.acceleration_violations, 0u);
  // Measured (docs/physics.md): the lag is real but small; at rest it settles within the joint
  // friction's dead band, frictionloss / K_p = 0.2 / 50 = 0.004 rad on joint 7.
  EXPECT_GT(max_error, 1e-4);
  EXPECT_LT(max_error, 0.02) << "max joint tracking error " << max_error << " rad";
  EXPECT_LT(max_error_late, 0.2 / 50.0 + 5e-4);
  RecordProperty("max_tracking_error_rad", std::to_string(max_error));
  std::printf("[ physics  ] max joint tracking error %.5f rad, after settling %.5f rad\n",
              max_error, max_error_late);
}

TEST(Physics, ARodLetGoByThePersonWithTheHandOpenFallsOnTheTable) {
  Scenario s = quiet();
  s.human.let_go_time = 1.5;  // while holding at the offer; the robot never comes
  MujocoWorld world(panda(), s, kUrdf);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  double z_before = 0.0;
  while (world.time() < 4.0 && !world.status().rod_dropped) {
    world.step(zero, HandCommand::open);
    if (world.time() < 1.45) z_before = world.truth().object.p.z();
  }
  ASSERT_TRUE(world.status().rod_dropped);
  EXPECT_GT(world.status().drop_time, 1.5);
  EXPECT_LT(world.truth().object.p.z(), z_before - 0.1);
  EXPECT_LT(world.truth().object.p.z(), s.world.table_height + s.rod.length);
  EXPECT_EQ(world.truth().holder, RodHolder::none);
}

TEST(Physics, AMovedWorldRunsOn) {
  Scenario s = quiet();
  auto first = std::make_unique<MujocoWorld>(panda(), s, kUrdf);
  MujocoWorld reference(panda(), s, kUrdf);
  const Eigen::VectorXd qdot = Eigen::VectorXd::Constant(7, 0.05);
  for (int k = 0; k < 200; ++k) {
    first->step(qdot, HandCommand::open);
    reference.step(qdot, HandCommand::open);
  }
  MujocoWorld moved(std::move(*first));
  first.reset();
  for (int k = 0; k < 200; ++k) {
    moved.step(qdot, HandCommand::open);
    reference.step(qdot, HandCommand::open);
  }
  EXPECT_TRUE(moved.measurements().q == reference.measurements().q);
  EXPECT_TRUE(moved.truth().object.p == reference.truth().object.p);
}

TEST(Physics, StepDoesNotAllocate) {
  Scenario s = quiet();
  MujocoWorld world(panda(), s, kUrdf);
  const Eigen::VectorXd qdot = Eigen::VectorXd::Constant(7, 0.05);
  world.step(qdot, HandCommand::open);
  testing::AllocationCounter counter;
  for (int k = 0; k < 500; ++k)
    world.step(qdot, k > 100 ? HandCommand::close : HandCommand::open);
  EXPECT_EQ(counter.count(), 0u);
}

TEST(Physics, AModelMuJoCoCannotBuildIsAClearError) {
  Scenario s = quiet();
  try {
    MujocoWorld world(panda(), s, kModels / "panda" / "missing.urdf");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.urdf"), std::string::npos) << e.what();
  }
}

// How far the rod held in the closed hand slides in 2 s, the robot at rest then moving its
// last joint back and forth (a receiver who never comes) [m].
double hold_slip(double mass) {
  Scenario s = quiet();
  s.human = HumanParams{};
  s.human.role = HumanRole::receiver;
  s.human.start_time = 100.0;
  s.human.tremor_amplitude = s.human.drift_amplitude = 0.0;
  s.rod.mass = mass;
  MujocoWorld world(panda(), s, kUrdf);
  const Frame start = compose(inverse(world.truth().tool), world.truth().object);
  Eigen::VectorXd qdot = Eigen::VectorXd::Zero(7);
  double slip = 0.0;
  for (int k = 0; k < 2000; ++k) {
    qdot[1] = k > 500 ? -0.3 * std::sin(2.0 * M_PI * (k - 500) / 1500.0) : 0.0;
    world.step(qdot, HandCommand::close);
    const Frame now = compose(inverse(world.truth().tool), world.truth().object);
    slip = std::max(slip, (now.p - start.p).norm());
  }
  return slip;
}

TEST(Physics, TheClosedHandHoldsA1KgRodByFrictionNotA3KgOne) {
  // Friction only: 2 fingers × 10 N squeeze × μ = 1 hold 20 N: 1 kg (9.8 N) stays, 3 kg (29.4 N)
  // slides out. Measured: 0.2 and 1 kg settle by ≈ 5.5 mm into the palm, 3 kg falls out.
  const double light = hold_slip(1.0), heavy = hold_slip(3.0);
  std::printf("[ physics  ] slide in the closed hand: 1 kg %.4f m, 3 kg %.4f m\n", light, heavy);
  EXPECT_LT(light, 0.01);
  EXPECT_GT(heavy, 0.1);
}

TEST(Physics, TheDemoHandoverRunsToAnOutcome) {
  // The skill in physics, not tuned for it: the outcome is reported, whatever it is; the test
  // fails only if the trial does not end or ends in a simulation failure.
  const TrialSpec spec = load_trial(kModels / "scenarios" / "demo_fig7.yaml");
  handover::Parameters params;
  params.robot_to_human = true;
  Trial trial(*panda(), spec, params, mujoco_world_factory(kUrdf));
  const TrialSummary& summary = trial.run();
  EXPECT_TRUE(trial.done());
  EXPECT_NE(summary.outcome.kind, FailureKind::diverged);
  EXPECT_GT(summary.transitions.size(), 1u);
  std::printf("[ physics  ] demo in MuJoCo: %s after %.3f s (%zu transitions)\n",
              summary.success ? "success" : summary.failure->c_str(), summary.duration_s,
              summary.transitions.size());
}

#endif

}  // namespace
}  // namespace baton::sim
