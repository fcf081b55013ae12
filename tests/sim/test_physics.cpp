// The MuJoCo world (docs/physics.md). Skipped, with a message, where MuJoCo was not found.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "baton/error.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/handover/skill.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/campaign.hpp"
#include "baton/sim/trial.hpp"
#include "passing_impedance.hpp"
#include "support/allocation_counter.hpp"
#include "support/fingered_panda.hpp"
#include "support/renamed_panda.hpp"
#include "support/tracked_person.hpp"
#include "support/unrestartable_world.hpp"

#ifdef BATON_HAVE_MUJOCO
#include <mujoco/mujoco.h>

#include "baton/sim/mujoco_render.hpp"
#include "baton/sim/mujoco_world.hpp"
#include "baton/sim/recorder.hpp"
#include "support/mujoco_allocations.hpp"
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
    qdot = t < T ? Eigen::VectorXd(A * 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * t / T)))
                 : Eigen::VectorXd::Zero(7);
    world.step(qdot, HandCommand::open);
    const double e = (world.desired_q() - world.measurements().q).cwiseAbs().maxCoeff();
    max_error = std::max(max_error, e);
    if (t > T + 0.5) max_error_late = std::max(max_error_late, e);
  }
  EXPECT_EQ(world.status().robot.velocity_violations, 0u);
  EXPECT_EQ(world.status().robot.acceleration_violations, 0u);
  // Measured (docs/physics.md): the lag is real but small (0.54 mrad with the Panda's internal
  // joint impedance; 11.5 mrad with libfranka's joint_impedance example gains); at rest it
  // settles within the joint friction's dead band, frictionloss / K_p = 0.2 / 2000 = 0.1 mrad.
  const PhysicsParams params;
  EXPECT_GT(max_error, 1e-4);
  EXPECT_LT(max_error, 1e-3) << "max joint tracking error " << max_error << " rad";
  EXPECT_LT(max_error_late, params.joint_friction / params.kp[6]);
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

TEST(Physics, TracksThePersonsArmAsTheKinematicWorldDoes) {
  // The shared part of the worlds (WorldBase) tracks the person's arm (hand centre, wrist,
  // elbow) and body (shoulder, pelvis, head) like the rod, so the skill's avoidance rows see them
  // in physics too.
  Scenario s = quiet();
  MujocoWorld world(panda(), s, kUrdf);
  const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
  while (world.time() < s.human.start_time + s.human.reach_duration + 0.5)
    world.step(still, HandCommand::open);
  const Measurements& m = world.measurements();
  const Body& body = world.human_body();
  test::expect_tracked_person(m, body);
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
    qdot[1] = k > 500 ? -0.3 * std::sin(2.0 * std::numbers::pi * (k - 500) / 1500.0) : 0.0;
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

TEST(Physics, TheEmptyHandsWristWrenchAtRestIsTheHandsWeightWithinTheNoise) {
  // The sensor's noise on (its default σ), bias, drift and model error off: every sample is the
  // hand's weight within 5 σ, and their mean within 5 σ/√N of it.
  Scenario s = quiet();
  s.wrench.force_noise = Scenario{}.wrench.force_noise;
  s.human.start_time = 100.0;
  MujocoWorld world(panda(), s, kUrdf);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < 500; ++k)
    world.step(zero, HandCommand::open);  // settle
  const Vector3 weight(0.0, 0.0, s.hand.mass * kG);
  const int n = 2000;
  Vector3 sum = Vector3::Zero();
  double worst = 0.0;
  for (int k = 0; k < n; ++k) {
    const Vector3 f = world.step(zero, HandCommand::open).wrench.force;
    sum += f;
    worst = std::max(worst, (f - weight).cwiseAbs().maxCoeff());
  }
  const double sigma = s.wrench.force_noise;
  ASSERT_GT(sigma, 0.0);
  const Vector3 mean = sum / n;
  std::printf(
      "[ physics  ] empty hand at rest: mean force %.4f %.4f %.4f N (m_h g = %.4f N), "
      "largest sample error %.3f N (sigma %.2f N)\n",
      mean.x(), mean.y(), mean.z(), weight.z(), worst, sigma);
  EXPECT_LT((mean - weight).cwiseAbs().maxCoeff(), 5.0 * sigma / std::sqrt(double(n)))
      << mean.transpose();
  EXPECT_LT(worst, 5.0 * sigma);
}

TEST(Physics, ABlowUpEndsTheTrialAsSimulationDivergedWithItsTime) {
  // A tracking loop far too stiff for its time step (unbounded torques): the explicit loop
  // oscillates up until the state runs away; the trial ends, it does not hang.
  PhysicsParams unstable;
  unstable.substeps = 1;
  unstable.kp.fill(1e9);
  unstable.kd.fill(0.0);
  unstable.torque_limit.fill(1e12);
  unstable.torque_rate_limit = 1e18;
  const TrialSpec spec = load_trial(kModels / "scenarios" / "giver_default.yaml");
  handover::Parameters params;
  Trial trial(*panda(), spec, params, mujoco_world_factory(kUrdf, unstable));
  const TrialSummary& summary = trial.run();
  EXPECT_TRUE(trial.done());
  EXPECT_EQ(summary.outcome.kind, FailureKind::diverged) << summary.failure.value_or("success");
  EXPECT_GT(summary.outcome.time, 0.0);
  EXPECT_LT(summary.outcome.time, 1.0);
  EXPECT_LT(summary.duration_s, 1.1);
  ASSERT_TRUE(summary.failure);
  EXPECT_NE(summary.failure->find("simulation diverged"), std::string::npos) << *summary.failure;
}

// Trial `label` of `baton campaign --protocol workspace --n 200 --seed 1 --world mujoco` in
// physics (as `--rerun LABEL` runs it), with the world's parameters `physics`.
TrialSummary rerun_workspace(const std::string& label, const PhysicsParams& physics = {},
                             const handover::Parameters& parameters = handover::Parameters{}) {
  Protocol protocol = make_protocol("workspace", 200, 1);
  protocol.set_world(WorldKind::mujoco);
  std::size_t index = protocol.size();
  for (std::size_t i = 0; i < protocol.size(); ++i) {
    if (protocol.offer(i).label == label) index = i;
  }
  EXPECT_LT(index, protocol.size());
  CampaignOptions options;  // as the CLI's campaign: human-to-robot
  options.parameters = parameters;
  options.parameters.robot_to_human = false;
  options.seed = 1;
  options.world = mujoco_world_factory(kUrdf, physics);
  return rerun_trial(*panda(), protocol, index, options, nullptr);
}

// The reach as it was measured: with the transfer point prediction the reach leads the rod
// sooner and the clamped loop below no longer runs away.
TrialSummary rerun_workspace_0097(const PhysicsParams& physics) {
  handover::Parameters parameters;
  parameters.prediction.enabled = false;
  return rerun_workspace("workspace-0097", physics, parameters);
}

// workspace-0038 and -0108: the person holds the rod 9–11 cm below the grasp, their hand and
// forearm beside the fingers, which have no avoidance rows (docs/handover.md, "The fingers get no
// rows"). Reaching for the grasp itself, a finger touched the person's hand as the palm arrived;
// the grasp now slides up the rod until the pre-shaped fingers clear them by safe_distance.
TEST(Physics, TheGraspSlidesUpTheRodUntilTheFingersClearThePersonsHand) {
  handover::Parameters no_slide;
  no_slide.reach_search.slide_length = 0.0;
  for (const char* label : {"workspace-0038", "workspace-0108"}) {
    const TrialSummary with = rerun_workspace(label);
    EXPECT_TRUE(with.success) << label << ": " << with.failure.value_or("");
    EXPECT_TRUE(with.collisions.empty()) << label << ": " << with.failure.value_or("");
    const TrialSummary without = rerun_workspace(label, PhysicsParams{}, no_slide);
    EXPECT_EQ(without.outcome.kind, FailureKind::collision_robot_person)
        << label << " (without the slide): " << without.failure.value_or("success");
  }
}

// A hand that squeezes with 10 N per finger, the physics world's until 2026-12-18 (half the
// Franka driver's grasp force).
PhysicsParams weak_grip() {
  PhysicsParams p;
  p.finger_force = 10.0;
  return p;
}

// workspace-0051 and -0081: heavy rods (0.99 and 0.68 kg) the shorter turn of joint 7 retracted
// upside down. Hung from the fingers' contact line, they pivoted out under their weight's moment
// and fell (`dropped` at 6.7 and 9.5 s) from a hand squeezing with 10 N. The retraction now ends
// with the rod upright; with retracting.upright off, the shorter turn drops them from that hand
// as before (with the driver's 20 N grip it still drops -0051, and -0081 stays in the hand).
TEST(Physics, AHeavyRodIsRetractedUprightAndStaysInTheFingers) {
  handover::Parameters shorter;
  shorter.retract_upright = false;
  for (const char* label : {"workspace-0051", "workspace-0081"}) {
    const TrialSummary with = rerun_workspace(label, weak_grip());
    EXPECT_TRUE(with.success) << label << ": " << with.failure.value_or("");
    const TrialSummary without = rerun_workspace(label, weak_grip(), shorter);
    EXPECT_EQ(without.outcome.kind, FailureKind::dropped)
        << label << " (the shorter turn): " << without.failure.value_or("success");
  }
}

// workspace-0154: both fingers press on the rod 56 ms after the hand has closed (the fingers
// follow the closure through their actuator, and the first to touch pushes the rod across the
// palm to the other). Judged at the instant of closing, the grasp missed and the trial, which
// then carried the rod away, ended `not grasped`; the grasp is judged once the fingers have
// settled.
TEST(Physics, AGraspIsJudgedOnceTheFingersHaveSettledOnTheRod) {
  const TrialSummary summary = rerun_workspace("workspace-0154");
  EXPECT_TRUE(summary.success) << summary.failure.value_or("");
  EXPECT_TRUE(summary.grasped);
  EXPECT_EQ(summary.failed_grasps, 0u);
}

// workspace-0025 (workspace-0006 until the release check pushed down with 6 N, 2026-12-18, in a
// hand squeezing with 10 N): carried away, the rod's held end (up to 22 cm below the grasp)
// struck the table (36 N in -0006), which the skill took for the person holding on: it stopped
// the retraction and held the free rod until the passing timeout opened the hand, and the rod
// fell. The held rod's ends are kept above the table while the robot carries it; kept to the
// grasp point alone (held_below = held_above = 0), the rod strikes the table and falls as before.
// (With the driver's 20 N grip -0006's rod end, resting on the table, loads the hand as it leaves
// it 40 ms into the retraction: ARodLiftedOffTheTableIsNotAPersonHoldingOn.)
TEST(Physics, TheHeldRodIsCarriedClearOfTheTable) {
  const TrialSummary with = rerun_workspace("workspace-0025");
  EXPECT_TRUE(with.success) << with.failure.value_or("");
  handover::Parameters point;
  point.avoidance.held_below = 0.0;
  point.avoidance.held_above = 0.0;
  const TrialSummary without = rerun_workspace("workspace-0025", PhysicsParams{}, point);
  EXPECT_EQ(without.outcome.kind, FailureKind::dropped)
      << "(the grasp point alone): " << without.failure.value_or("success");
}

// workspace-0006 with the driver's 20 N grip: the rod's held end rested on the table as the
// person let go; lifted off it 40 ms into the retraction, the support's going loaded the hand by
// 3.1–4.3 N over the 3 N of the retraction's watch for 25 ms, which read as the person holding on:
// passing again, the free rod held until the passing timeout opened the hand, and it fell. The
// watch needs the change sustained for release.resist_time (50 ms); at 0 the rod is dropped as
// before.
TEST(Physics, ARodLiftedOffTheTableIsNotAPersonHoldingOn) {
  const TrialSummary with = rerun_workspace("workspace-0006");
  EXPECT_TRUE(with.success) << with.failure.value_or("");
  handover::Parameters instant;
  instant.release.resist_time = 0.0;
  const TrialSummary without = rerun_workspace("workspace-0006", {}, instant);
  EXPECT_EQ(without.outcome.kind, FailureKind::dropped)
      << "(resist_time 0): " << without.failure.value_or("success");
}

// workspace-0011 with the shaped approach: the hand touched the rod 5 cm beside its grasp centre,
// passing started and the hand closed beside the rod, its fingers around the rod the person held.
// Going idle at once (towards rest while the hand opened) pulled the person's hand 2 cm with
// 14.5 N. A missed grasp now opens where it is and backs away only once the hand is open: the
// person is not pulled, through every retry (the trial still fails: each reach meets the rod
// 5 cm beside the grasp centre).
TEST(Physics, AMissedGraspOpensBeforeTheRobotMovesAway) {
  handover::Parameters shaped;
  shaped.approach.shaped = true;
  const TrialSummary s = rerun_workspace("workspace-0011", PhysicsParams{}, shaped);
  EXPECT_NE(s.outcome.kind, FailureKind::pulled_from_person) << s.failure.value_or("success");
  int missed = 0;
  for (std::size_t i = 0; i < s.transitions.size(); ++i) {
    if (s.transitions[i].reason != handover::Reason::missed_grasp) continue;
    ++missed;
    EXPECT_EQ(s.transitions[i].to, handover::State::retracting_empty);
  }
  EXPECT_GE(missed, 1);
}

// workspace-0017 and -0025: heavy rods (0.79 and 0.92 kg) slid out of a hand squeezing with 10 N
// as it retracted (the palm carried their weight along the axis by friction; the retraction drew
// them to the hand's open front). The hand squeezes with the Franka driver's grasp force, 20 N per
// finger, and holds them. (-0025 is held by the 10 N hand too since the pre-shape holds its
// closure instead of opening and closing: the grasp closes elsewhere on the rod.)
TEST(Physics, HeavyRodsStayInTheHandAtTheDriversGraspForce) {
  for (const char* label : {"workspace-0017", "workspace-0025"}) {
    const TrialSummary with = rerun_workspace(label);
    EXPECT_TRUE(with.success) << label << ": " << with.failure.value_or("");
  }
  const TrialSummary weak = rerun_workspace("workspace-0017", weak_grip());
  EXPECT_EQ(weak.outcome.kind, FailureKind::dropped)
      << "workspace-0017 (10 N): " << weak.failure.value_or("success");
}

// workspace-0077: the palm pressed a rod 2.3–4 cm beside its centre at 1–4 N, below the push
// force, for 0.75 s, and moved the person's hand 2.1 cm before the hand closed; the closing then
// dragged it past the world's 2 cm (`pulled from the person`, with the 20 N grip). A press beside
// the palm's centre held for thresholds.press_beside_time backs off as a push does.
// (The transfer point prediction off: the reach as measured, whose press it was.)
TEST(Physics, APalmPressingTheRodBesideItsCentreBacksOff) {
  handover::Parameters measured;
  measured.prediction.enabled = false;
  const TrialSummary with = rerun_workspace("workspace-0077", PhysicsParams{}, measured);
  EXPECT_TRUE(with.success) << with.failure.value_or("");
  EXPECT_GE(std::count_if(with.transitions.begin(), with.transitions.end(),
                          [](const auto& t) { return t.reason == handover::Reason::pushed; }),
            1);
  handover::Parameters pressing = measured;
  pressing.press_beside_time = 5.0;
  const TrialSummary without = rerun_workspace("workspace-0077", PhysicsParams{}, pressing);
  EXPECT_EQ(without.outcome.kind, FailureKind::pulled_from_person)
      << "(pressing on): " << without.failure.value_or("success");
}

// workspace-0173: the person holds the rod's lower end 5 cm below the table's plane (where the
// rod does not touch the table). The table's contact with the rod came back when the robot's hand
// closed on it: the rod, inside the table, was shot out along its axis at 4 m/s and the trial
// ended `pulled from the person` with 112 N at 3.845 s (the kinematic world's ends as a passing
// timeout). A held rod does not touch the table.
TEST(Physics, ARodHeldBelowTheTablesPlaneIsNotShotOutWhenTheHandCloses) {
  const TrialSummary summary = rerun_workspace("workspace-0173");
  std::printf("[ physics  ] workspace-0173: %s, max contact force %.1f N\n",
              summary.failure.value_or("success").c_str(), summary.max_contact_force_n);
  EXPECT_NE(summary.outcome.kind, FailureKind::pulled_from_person) << *summary.failure;
  EXPECT_LT(summary.max_contact_force_n, 50.0);
}

// The reach of workspace-0097 asks joint 2 for 10 rad/s² within the Panda's jerk limit: a torque
// rate of I·jerk far above 1000 N·m/s. With the torque clamped to that rate inside the joint
// controller (the world before), the stiff loop lagged, oscillated up from 2.1 s (q̇2 −2.7 →
// +6.2 → −16.6 rad/s, the limit 2.175) and the hand hit the table at 3.089 s with 101 position
// limit violations. The Panda's own controller tracks it.
TEST(Physics, TheJointControllerTracksAReachThatNeedsAFastTorqueRise) {
  const TrialSummary summary = rerun_workspace_0097(PhysicsParams{});
  std::printf(
      "[ physics  ] workspace-0097: %s at %.3f s, %llu position limit violations, peak "
      "approach speed %.2f m/s\n",
      summary.failure.value_or("success").c_str(), summary.duration_s,
      static_cast<unsigned long long>(summary.violations.position),
      summary.peak_approach_speed_mps);
  EXPECT_NE(summary.outcome.kind, FailureKind::diverged) << *summary.failure;
  EXPECT_EQ(summary.violations.total(), 0u);
  EXPECT_LT(summary.peak_approach_speed_mps, 1.7);  // the Panda's Cartesian speed limit [m/s]
  for (const CollisionRecord& c : summary.collisions)
    EXPECT_NE(c.type, CollisionKind::robot_table) << c.link;
}

// The same reach with the torque-rate clamp in the loop (PhysicsParams::torque_rate_limit): the
// servo runs away from a command that passes the Panda's checks; the world says so (a joint at
// more than twice its velocity limit) instead of simulating a robot that no Panda is.
TEST(Physics, AJointControllerThatRunsAwayEndsTheTrialAsSimulationDiverged) {
  PhysicsParams clamped;
  clamped.torque_rate_limit = 1000.0;
  const TrialSummary summary = rerun_workspace_0097(clamped);
  ASSERT_TRUE(summary.failure);
  std::printf("[ physics  ] workspace-0097 with the torque rate clamped: %s\n",
              summary.failure->c_str());
  EXPECT_EQ(summary.outcome.kind, FailureKind::diverged) << *summary.failure;
  EXPECT_GT(summary.outcome.time, 2.0);  // the oscillation grows from 2.1 s
  EXPECT_LT(summary.outcome.time, 3.0);  // before the hand reaches the table (3.089 s)
}

TEST(Physics, AThinRodHeldByThePersonDoesNotSpinUp) {
  // The workspace protocol's thinnest, heaviest, longest rod (radius 1.2 cm, 1 kg, 0.40 m, its
  // centre of mass at 90 % of the length), held by a person who reaches out and keeps holding; the
  // robot stays. Its inertia about its own axis (½ m r² = 7.2e-5 kg·m²) is 1/1300 of the
  // transverse one about the grip: a rotational damper sized for the transverse axes is unstable
  // about the rod's axis in the explicit step (c h / I = 5.4) and the rod spins up until the
  // simulation diverges (docs/physics.md, "The person's grip").
  Scenario s = quiet();
  s.human.hold_forever = true;
  s.rod.radius = 0.012;
  s.rod.mass = 1.0;
  s.rod.length = 0.40;
  s.rod.grip_height = 0.03;
  s.rod.grasp_height = 0.37;
  s.rod.com_height = 0.36;
  MujocoWorld world(panda(), s, kUrdf);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  double spin = 0.0;
  for (int k = 0; k < 3000 && world.status().diverged_time < 0.0; ++k) {
    world.step(zero, HandCommand::open);
    const mjData* d = world.mj_data();
    const mjModel* m = world.mj_model();
    const int body = mj_name2id(m, mjOBJ_BODY, "rod");
    double vel[6];
    mj_objectVelocity(m, d, mjOBJ_BODY, body, vel, 1);  // in the rod's frame
    spin = std::max(spin, std::abs(vel[2]));
  }
  std::printf("[ physics  ] thin rod held 3 s: largest spin about its axis %.4f rad/s\n", spin);
  EXPECT_LT(world.status().diverged_time, 0.0) << "diverged at " << world.status().diverged_time;
  EXPECT_LT(spin, 1.0);
  EXPECT_EQ(world.truth().holder, RodHolder::human);
}

TEST(Physics, APersonHoldsAHeavyRodAtTheOrientationTheyOfferIt) {
  // workspace-0024's rod (1 kg, 0.375 m, its centre of mass 0.21 m above the grip) offered 18°
  // from the vertical; the robot stays away. The kinematic world's person holds the target pose
  // exactly. Carrying the weight at the grip without its moment, the wrist's 3 N·m/rad let the
  // rod tip to 46° from the vertical, 28° from the offer, before the robot reached it
  // (docs/physics.md, "The person's grip"). The reach swings the rod on the wrist's spring (up
  // to 11°); from 1 s after it the rod is where the person offers it.
  Scenario s = quiet();
  s.human.hold_forever = true;
  s.rod.mass = 1.0;
  s.rod.length = 0.375;
  s.rod.radius = 0.021;
  s.rod.grip_height = 0.05;
  s.rod.grasp_height = 0.23;
  s.rod.com_height = 0.26;
  const double tilt = 18.0 * std::numbers::pi / 180.0;
  s.human.offer_orientation = Eigen::AngleAxisd(tilt, Vector3::UnitX()).toRotationMatrix();
  MujocoWorld world(panda(), s, kUrdf);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  const double settled = s.human.start_time + s.human.reach_duration + 1.0;
  double worst = 0.0;
  while (world.time() < settled + 1.0) {
    world.step(zero, HandCommand::open);
    if (world.time() < settled) continue;
    const double c = world.truth().object.R.col(2).dot(world.human().target().R.col(2));
    worst = std::max(worst, std::acos(std::min(1.0, c)));
  }
  std::printf("[ physics  ] heavy rod offered at 18 deg: largest tilt from the offer %.2f deg\n",
              worst * 180.0 / std::numbers::pi);
  EXPECT_EQ(world.truth().holder, RodHolder::human);
  EXPECT_LT(worst, 1.0 * std::numbers::pi / 180.0);
}

// The skill in physics with a giver scenario; returns the summary and the time the passing
// started (< 0: never).
double passing_start(Trial& trial) {
  double start = -1.0;
  while (trial.step()) {
    if (start < 0.0 && trial.skill().state() == handover::State::passing_receive) {
      start = trial.time();
    }
  }
  trial.finish();
  return start;
}

// giver_default with the person letting go 0.2 s after the palm's contact: a first run with
// `params` finds when the hand reaches the rod (passing starts, `contact`); the scenario returned
// is the same trial with the early release.
TrialSpec let_go_after_contact(const handover::Parameters& params, double& contact) {
  const TrialSpec spec = load_trial(kModels / "scenarios" / "giver_default.yaml");
  Trial first(*panda(), spec, params, mujoco_world_factory(kUrdf));
  contact = passing_start(first);
  EXPECT_GT(contact, 0.0) << first.summary().failure.value_or("success");
  TrialSpec early = spec;
  early.stages.front().human.let_go_time = contact + 0.2;
  return early;
}

// Closing on contact (the paper's grasp), the hand is 20 % closed 0.2 s after it: the rod falls
// through it onto the table.
TEST(Physics, APersonWhoLetsGoWhileTheHandIsStillOpenDropsTheRod) {
  handover::Parameters params;
  params.grasp.anticipate = false;
  double contact = -1.0;
  const TrialSpec early = let_go_after_contact(params, contact);
  ASSERT_GT(contact, 0.0);
  Trial trial(*panda(), early, params, mujoco_world_factory(kUrdf));
  const TrialSummary& summary = trial.run();
  EXPECT_EQ(summary.outcome.kind, FailureKind::dropped) << summary.failure.value_or("success");
  EXPECT_TRUE(trial.world().status().rod_dropped);
  EXPECT_GT(trial.world().status().drop_time, contact + 0.2);
  EXPECT_LT(trial.world().truth().object.p.z(), early.stages.front().world.table_height + 0.3);
  EXPECT_EQ(trial.world().truth().holder, RodHolder::none);
}

// The same early release against the anticipated grasp (the default): the hand arrives pre-shaped
// at its entry closure and holds it there, so 0.2 s after the palm's contact it is most of the way
// closed, and the falling rod is caught.
TEST(Physics, APreShapedHandCatchesARodLetGoJustAfterContact) {
  const handover::Parameters params;
  ASSERT_TRUE(params.grasp.anticipate);
  double contact = -1.0;
  const TrialSpec early = let_go_after_contact(params, contact);
  ASSERT_GT(contact, 0.0);
  Trial trial(*panda(), early, params, mujoco_world_factory(kUrdf));
  const TrialSummary& summary = trial.run();
  EXPECT_TRUE(summary.grasped) << summary.failure.value_or("success");
  EXPECT_FALSE(trial.world().status().rod_dropped);
}

TEST(Physics, PassingIsTheImpedanceOfEquation15PerAxis) {
  // A person who holds on and whose hand drifts slowly (passing_impedance.hpp): per axis, the
  // stiffness of eq. 15 and the damping D_eq,f of the same weighted least squares, within 10 %.
  handover::Parameters params;
  const PassingImpedance fit =
      passing_impedance(*panda(), kModels, params, mujoco_world_factory(kUrdf));
  expect_equation15("physics  ", fit, params.passing);
}

TEST(Physics, TheDemoHandoverSucceedsWithNoViolationAndNoCollision) {
  // The Fig. 7 sequence in physics (docs/physics.md, "The demo in physics"): the robot-to-human
  // demo ends in success, the Panda's command checks see no violation and nothing collides.
  const TrialSpec spec = load_trial(kModels / "scenarios" / "demo_fig7.yaml");
  handover::Parameters params;
  params.robot_to_human = true;
  Trial trial(*panda(), spec, params, mujoco_world_factory(kUrdf));
  // Where the commanded (integrated) and the measured joint positions come closest to a limit:
  // the skill keeps the measured q inside its margin; the command runs ahead of it by the
  // tracking loop's static error (docs/physics.md, "The demo in physics").
  const model::RobotModel& robot = *panda();
  double worst_desired = 1.0, worst_measured = 1.0, worst_gap = 0.0;
  int worst_joint = -1;
  // Who holds the rod, each change (docs/physics.md, "Who holds the rod").
  std::vector<RodHolder> holders{trial.world().truth().holder};
  std::string holder_changes(to_string(holders.back()));
  while (trial.step()) {
    const auto& world = dynamic_cast<const MujocoWorld&>(trial.world());
    if (world.truth().holder != holders.back()) {
      holders.push_back(world.truth().holder);
      if (holders.size() <= 12) holder_changes.append(" ").append(to_string(holders.back()));
    }
    const Eigen::VectorXd& qd = world.desired_q();
    const Eigen::VectorXd& q = world.measurements().q;
    for (int i = 0; i < 7; ++i) {
      const double lo = robot.position_lower()[i], hi = robot.position_upper()[i];
      const double margin_d = std::min(qd[i] - lo, hi - qd[i]);
      if (margin_d < worst_desired) {
        worst_desired = margin_d;
        worst_measured = std::min(q[i] - lo, hi - q[i]);
        worst_gap = std::abs(qd[i] - q[i]);
        worst_joint = i + 1;
      }
    }
  }
  const TrialSummary& summary = trial.finish();
  std::printf(
      "[ physics  ] demo: closest approach to a limit: joint %d, command %.5f rad "
      "inside, measured %.5f rad inside, |q_d - q| %.5f rad\n",
      worst_joint, worst_desired, worst_measured, worst_gap);
  EXPECT_TRUE(trial.done());
  EXPECT_TRUE(summary.success) << summary.failure.value_or("");
  EXPECT_EQ(summary.violations.total(), 0u);
  EXPECT_TRUE(summary.collisions.empty());
  EXPECT_GE(worst_desired, 0.0) << "the command ran past joint " << worst_joint << "'s limit";
  EXPECT_GT(summary.transitions.size(), 1u);
  // No blow on the rod near the person: the true contact force stays below the judge's 20 N
  // (the Panda's default collision reflex) at every step, not only beyond 50 ms. Before, 127.9 N
  // for 1 ms when the person's arm damper differentiated a jump of their target
  // (docs/physics.md, "The contact force").
  EXPECT_LT(summary.max_contact_force_n, WorldLimits::contact_force);
  // The rod goes person -> both -> robot -> both -> person, once each: a hand opening on a rod
  // the person pulls does not let go and grasp again with the contact solver's stick-slip (it
  // did 50 times, and the person withdrew at the first).
  const std::vector<RodHolder> expected{RodHolder::human, RodHolder::both, RodHolder::robot,
                                        RodHolder::both, RodHolder::human};
  EXPECT_TRUE(holders == expected) << holders.size() << " holders: " << holder_changes;
  std::printf(
      "[ physics  ] demo in MuJoCo: %s after %.3f s (%zu transitions), max contact force %.2f "
      "N, %zu holders\n",
      summary.success ? "success" : summary.failure->c_str(), summary.duration_s,
      summary.transitions.size(), summary.max_contact_force_n, holders.size());
}

TEST(Physics, TheDefaultGiverTrialPressesTheRodWithLessThan10N) {
  // giver_default both ways in physics. The hand closing on the rod the person holds: one finger
  // presses it into the palm before the other arrives, a squeeze inside the hand that the
  // person does not feel (the net force of the robot on the rod is what reaches them); the
  // person taking it back pulls with up to 8 N. Before: 128 N (the person's damper on a jump of
  // their target) and 18.5 N while closing (the sum of the normal forces counted the squeeze).
  const TrialSpec spec = load_trial(kModels / "scenarios" / "giver_default.yaml");
  handover::Parameters params;
  params.robot_to_human = true;
  Trial trial(*panda(), spec, params, mujoco_world_factory(kUrdf));
  const TrialSummary& summary = trial.run();
  std::printf("[ physics  ] giver_default in MuJoCo: %s, max contact force %.2f N\n",
              summary.success ? "success" : summary.failure->c_str(), summary.max_contact_force_n);
  EXPECT_TRUE(summary.success) << summary.failure.value_or("");
  EXPECT_LT(summary.max_contact_force_n, 10.0);
}

// A film strip's last caption carries the whole failure reason: wrapped at spaces to the frame's
// width, never cut (each line fits; no character is lost but the spaces broken at).
TEST(Physics, ALongCaptionIsWrappedToTheFramesWidth) {
  const auto glyph = [](char c) { return c == 'i' ? 6 : 15; };
  const std::string caption =
      "7  end: collision: robot_person (panda_fingers, forearm)\nt = 12.34 s";
  const int width = 480 - 4 * 15;  // a film strip frame less the overlay's margins [px]
  const std::string wrapped = wrap_caption(caption, width, glyph);
  EXPECT_NE(wrapped, caption);
  std::string joined;
  std::size_t lines = 0;
  for (std::size_t start = 0; start <= wrapped.size();) {
    const std::size_t end = std::min(wrapped.find('\n', start), wrapped.size());
    const std::string line = wrapped.substr(start, end - start);
    int px = 0;
    for (const char c : line)
      px += glyph(c);
    EXPECT_LE(px, width) << line;
    EXPECT_FALSE(line.empty());
    joined += line;
    ++lines;
    start = end + 1;
  }
  EXPECT_EQ(lines, 4u);
  EXPECT_EQ(wrapped, "7  end: collision:\nrobot_person (panda_fingers,\nforearm)\nt = 12.34 s");
  std::string letters = caption;
  std::erase_if(letters, [](char c) { return c == ' ' || c == '\n'; });
  std::erase_if(joined, [](char c) { return c == ' '; });
  EXPECT_EQ(joined, letters);
  // What fits stays as it is; a word wider than a line is broken inside it.
  EXPECT_EQ(wrap_caption("3  passing (receive)\nt = 4.00 s", width, glyph),
            "3  passing (receive)\nt = 4.00 s");
  EXPECT_EQ(wrap_caption("abcdef", 45, glyph), "abc\ndef");
  EXPECT_EQ(wrap_caption("", 45, glyph), "");
}

// The fingers' envelope of the description (docs/model.md) holds both finger geoms, open, closed
// on the rod and closed on nothing, for the rods it is sized for (radius 1.09–2.59 cm), and not
// for a thicker one; it has no geom of its own.
TEST(Physics, TheFingersEnvelopeEnclosesBothFingersAtEveryClosure) {
  const std::filesystem::path dir = test::write_fingered_panda(
      kModels, std::filesystem::path(BATON_BINARY_DIR) / "tests" / "fingered_panda_physics");
  const std::filesystem::path urdf = dir / "panda" / "panda.urdf";
  const auto fingered = std::make_shared<const model::RobotModel>(model::RobotModel::panda(dir));
  const std::string xml_file = (dir / "model.xml").string();
  for (const double radius : {0.011, 0.012, 0.02, 0.025, 0.0258, 0.035}) {
    SCOPED_TRACE("rod radius " + std::to_string(radius));
    Scenario s = quiet();
    s.rod.radius = radius;
    const std::string xml = mujoco_model_xml(urdf, *fingered, s, {});
    EXPECT_EQ(xml.find("type=\"capsule\" fromto=\"0.015"), std::string::npos);  // no envelope geom
    std::ofstream(xml_file) << xml;
    char error[1000] = "";
    mjModel* m = mj_loadXML(xml_file.c_str(), nullptr, error, sizeof error);
    ASSERT_NE(m, nullptr) << error;
    mjData* d = mj_makeData(m);
    const int body = mj_name2id(m, mjOBJ_BODY, "panda_fingers");
    ASSERT_GE(body, 0);
    const double travel = 0.07, finger_radius = 0.01;
    bool enclosed = true;
    for (const double slide : {0.0, travel - radius - finger_radius, travel}) {
      for (const char* finger : {"finger_a", "finger_b"}) {
        d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, finger)]] = slide;
      }
      mj_kinematics(m, d);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rb(d->xmat + 9 * body);
      const Eigen::Map<const Vector3> pb(d->xpos + 3 * body);
      for (const char* finger : {"finger_a", "finger_b"}) {
        const int g = mj_name2id(m, mjOBJ_GEOM, finger);
        ASSERT_NEAR(m->geom_size[3 * g], finger_radius, 1e-12);
        const Vector3 p = Eigen::Map<const Vector3>(d->geom_xpos + 3 * g);
        const Vector3 axis =
            Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->geom_xmat + 9 * g)
                .col(2);
        // A capsule lies in a union of capsules if both ends of its core lie in one of them
        // shrunk by its radius (the envelope's cores are parallel: the distance is convex).
        for (const double sign : {-1.0, 1.0}) {
          const Vector3 end = p + sign * m->geom_size[3 * g + 1] * axis;
          double inside = -1e9;
          for (const model::Capsule& c : fingered->collision_capsules()) {
            if (c.link != "panda_fingers") continue;
            const Vector3 a = Rb * c.a + pb, b = Rb * c.b + pb;
            const double t = closest_on_segment(a, b, end);
            inside = std::max(inside, c.radius - finger_radius - (a + t * (b - a) - end).norm());
          }
          enclosed = enclosed && inside >= -1e-9;
        }
      }
    }
    EXPECT_EQ(enclosed, radius < 0.03);
    mj_deleteData(d);
    mj_deleteModel(m);
  }
}

// The physics model takes the hand, the tool, the table's links and the pairs that never collide
// from the robot description: a Panda with every name changed (tests/support/renamed_panda.hpp)
// gives the Panda's MJCF with the same names changed, and its world stands still at rest.
TEST(Physics, ARenamedPandaGivesThePandasModelUnderItsNames) {
  const test::RenamedPanda f = test::write_renamed_panda(
      kModels, std::filesystem::path(BATON_BINARY_DIR) / "tests" / "renamed_panda_physics");
  model::LoadOptions options;
  options.description = f.description;
  const auto arm =
      std::make_shared<const model::RobotModel>(model::RobotModel::load(f.urdf, f.limits, options));
  const Scenario s = quiet();
  const std::string xml = mujoco_model_xml(f.urdf, *arm, s, {});
  EXPECT_EQ(xml, test::rename_panda(mujoco_model_xml(kUrdf, *panda(), s, {})));
  EXPECT_NE(xml.find("<exclude body1=\"arm_segment1\" body2=\"arm_segment3\"/>"),
            std::string::npos);
  EXPECT_NE(xml.find("<exclude body1=\"finger_a\" body2=\"arm_segment7\"/>"), std::string::npos);
  Scenario rest = s;
  rest.human.start_time = 100.0;
  MujocoWorld world(arm, rest, f.urdf);
  const Eigen::VectorXd q0 = world.measurements().q;
  EXPECT_TRUE(q0.isApprox(arm->description().ready, 1e-9));
  for (int k = 0; k < 500; ++k)
    world.step(Eigen::VectorXd::Zero(7), HandCommand::open);
  EXPECT_LT((world.measurements().q - q0).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_TRUE(world.collisions().empty());
  EXPECT_FALSE(world.status().failed);
}

// n numbers of a and b, bit for bit.
template <typename T>
bool same_bits(const T* a, const T* b, long n) {
  return n <= 0 || std::memcmp(a, b, sizeof(T) * static_cast<std::size_t>(n)) == 0;
}

// MuJoCo's state of two worlds of the same model, bit for bit: the physical state, the solver's
// warm start, the controls and applied forces, the sensors, the mocap bodies and what the world
// changes in its mjModel (the person's capsules, the rod's table contact).
bool same_physics(const MujocoWorld& a, const MujocoWorld& b) {
  const mjModel* m = a.mj_model();
  const mjModel* mb = b.mj_model();
  const mjData* da = a.mj_data();
  const mjData* db = b.mj_data();
  return da->time == db->time && da->ncon == db->ncon && same_bits(da->qpos, db->qpos, m->nq) &&
         same_bits(da->qvel, db->qvel, m->nv) && same_bits(da->qacc, db->qacc, m->nv) &&
         same_bits(da->qacc_warmstart, db->qacc_warmstart, m->nv) &&
         same_bits(da->act, db->act, m->na) && same_bits(da->ctrl, db->ctrl, m->nu) &&
         same_bits(da->qfrc_applied, db->qfrc_applied, m->nv) &&
         same_bits(da->xfrc_applied, db->xfrc_applied, 6L * m->nbody) &&
         same_bits(da->sensordata, db->sensordata, m->nsensordata) &&
         same_bits(da->mocap_pos, db->mocap_pos, 3L * m->nmocap) &&
         same_bits(da->mocap_quat, db->mocap_quat, 4L * m->nmocap) &&
         same_bits(m->geom_size, mb->geom_size, 3L * m->ngeom) &&
         same_bits(m->geom_rbound, mb->geom_rbound, m->ngeom) &&
         same_bits(m->geom_contype, mb->geom_contype, m->ngeom) &&
         same_bits(m->geom_conaffinity, mb->geom_conaffinity, m->ngeom);
}

// What two worlds give the skill and the judge, bit for bit (== on doubles), and their tracking
// loops.
bool same_world(const MujocoWorld& a, const MujocoWorld& b) {
  const Measurements& x = a.measurements();
  const Measurements& y = b.measurements();
  const Truth& s = a.truth();
  const Truth& t = b.truth();
  const WorldStatus& u = a.status();
  const WorldStatus& v = b.status();
  return x.time == y.time && x.q == y.q && x.qdot == y.qdot && x.object.valid == y.object.valid &&
         x.object.pose.p == y.object.pose.p && x.object.pose.R == y.object.pose.R &&
         x.object.stamp == y.object.stamp && x.wrench.force == y.wrench.force &&
         x.wrench.moment == y.wrench.moment && x.hand == y.hand &&
         x.hand_closure == y.hand_closure && x.person_hand.pose.p == y.person_hand.pose.p &&
         x.person_wrist.pose.p == y.person_wrist.pose.p &&
         x.person_elbow.pose.p == y.person_elbow.pose.p && s.object.p == t.object.p &&
         s.object.R == t.object.R && s.tool.p == t.tool.p && s.wrench.force == t.wrench.force &&
         s.holder == t.holder && s.contact_force == t.contact_force &&
         s.human_force == t.human_force && s.human_robot_distance == t.human_robot_distance &&
         s.human_phase == t.human_phase && s.human_grip == t.human_grip && u.steps == v.steps &&
         u.time_up == v.time_up && u.failed == v.failed && u.grasps == v.grasps &&
         u.failed_grasps == v.failed_grasps && u.grasp_time == v.grasp_time &&
         u.robot_release_time == v.robot_release_time && u.rod_dropped == v.rod_dropped &&
         u.let_go_time == v.let_go_time && u.robot.jerk_violations == v.robot.jerk_violations &&
         u.robot.acceleration_violations == v.robot.acceleration_violations &&
         a.collisions().size() == b.collisions().size() && a.desired_q() == b.desired_q() &&
         a.torque() == b.torque() && a.finger_closure() == b.finger_closure();
}

// A world built at one configuration and restarted (before its first step) at another runs bit
// for bit as one built there (MuJoCo's data, the robot, the rod, the person's capsules, the
// sensors and their random streams), and the restart allocates nothing, MuJoCo's allocations
// included. Both roles with all noise: the giver's rod reached, grasped and taken by the skill;
// the receiver's rod held still in the closed hand, the person reaching for it, the hand opening.
// A world that has stepped refuses.
TEST(Physics, ARestartedWorldRunsAsOneBuiltWhereItRestarted) {
  const handover::Parameters params;
  for (const HumanRole role : {HumanRole::giver, HumanRole::receiver}) {
    const bool giver = role == HumanRole::giver;
    SCOPED_TRACE(giver ? "giver" : "receiver");
    Scenario s;  // with all noise
    s.human.role = role;
    s.seed = 23;
    ASSERT_GT(s.tracker.latency_jitter, 0.0);
    Scenario at = s;
    at.q0 = params.rest_configuration;
    at.duration = 9.0;
    Scenario elsewhere = s;
    elsewhere.q0 = at.q0;
    elsewhere.q0[0] += 0.3;
    elsewhere.q0[3] += 0.2;
    MujocoWorld built(panda(), at, kUrdf);
    MujocoWorld restarted(panda(), elsewhere, kUrdf);
    ASSERT_GT((built.truth().tool.p - restarted.truth().tool.p).norm(), 0.05);
    ASSERT_FALSE(same_physics(built, restarted));
    ASSERT_TRUE(restarted.restartable());
    {
      const testing::MujocoAllocationHook hook;
      const std::uint64_t mujoco_before = testing::mujoco_allocations_on_this_thread();
      const testing::AllocationCounter counter;
      ASSERT_TRUE(restarted.restart(at.q0, at.duration));
      EXPECT_EQ(counter.count(), 0u);
      EXPECT_EQ(testing::mujoco_allocations_on_this_thread() - mujoco_before, 0u);
    }
    EXPECT_TRUE(same_world(built, restarted));
    EXPECT_TRUE(same_physics(built, restarted));
    handover::HandoverSkill skill(*panda(), params, panda()->description().tool, s.dt);
    skill.reset(built.measurements().q, 0.0);
    const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
    bool both_held = false;
    int steps = 0;
    for (; steps < 9000 && same_world(built, restarted) && same_physics(built, restarted);
         ++steps) {
      Command command;
      if (giver) {
        command = skill.step(built.measurements());
      } else {
        command.joint_velocity = still;
        command.hand = built.time() < 4.0 ? HandCommand::close : HandCommand::open;
      }
      built.step(command);
      restarted.step(command);
      both_held = both_held || built.truth().holder == RodHolder::both;
    }
    EXPECT_EQ(steps, 9000);
    EXPECT_TRUE(same_world(built, restarted));
    EXPECT_TRUE(same_physics(built, restarted));
    EXPECT_TRUE(both_held);  // the stretch includes the person and the robot holding the rod
    if (giver) {
      EXPECT_GE(built.status().grasps, 1u);
    } else {
      EXPECT_EQ(built.truth().holder, RodHolder::human);  // the person took the rod
    }
    EXPECT_TRUE(built.status().time_up);  // the restart's duration rules
    EXPECT_FALSE(restarted.restart(at.q0, at.duration));
  }
}

// A MuJoCo world that cannot be restarted (as before MujocoWorld::restart): a trial then builds
// each later stage's world when the stage starts.
using UnrestartableMujoco = test::Unrestartable<MujocoWorld>;

// The demo in physics (giver, then receiver) with the receiver's world built at setup and
// restarted at the switch: cycle for cycle what building it at the switch gives (MuJoCo's state,
// the measurements, the truth, the commands, the summary), and no cycle allocates, the switch's
// included (MuJoCo's allocations counted too).
TEST(Physics, ALaterStagesWorldBuiltAtSetupRunsAsOneBuiltAtTheSwitch) {
  const TrialSpec spec = load_trial(kModels / "scenarios" / "demo_fig7.yaml");
  handover::Parameters params;
  params.robot_to_human = true;
  Trial prebuilt(*panda(), spec, params, mujoco_world_factory(kUrdf));
  Trial built(*panda(), spec, params,
              [](std::shared_ptr<const model::RobotModel> model, const Scenario& scenario) {
                return std::make_unique<UnrestartableMujoco>(std::move(model), scenario, kUrdf);
              });
  const testing::MujocoAllocationHook hook;
  std::uint64_t cycles = 0, allocations = 0, differing = 0, built_allocations = 0;
  std::uint64_t built_mujoco_allocations = 0;
  for (bool more = true; more;) {
    std::uint64_t mujoco_before = testing::mujoco_allocations_on_this_thread();
    const testing::AllocationCounter counter;
    more = prebuilt.step(nullptr);
    allocations += counter.count() + testing::mujoco_allocations_on_this_thread() - mujoco_before;
    mujoco_before = testing::mujoco_allocations_on_this_thread();
    const testing::AllocationCounter other;
    const bool built_more = built.step(nullptr);
    built_allocations += other.count();
    built_mujoco_allocations += testing::mujoco_allocations_on_this_thread() - mujoco_before;
    ++cycles;
    const auto& a = dynamic_cast<const MujocoWorld&>(prebuilt.world());
    const auto& b = dynamic_cast<const UnrestartableMujoco&>(built.world()).world();
    if (built_more != more || prebuilt.stage() != built.stage() || !same_world(a, b) ||
        !same_physics(a, b) || prebuilt.output().joint_velocity != built.output().joint_velocity ||
        prebuilt.output().hand != built.output().hand) {
      ++differing;
    }
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(prebuilt.stage(), 1u);  // the receiver stage ran
  EXPECT_GT(cycles, 10000u);
  EXPECT_EQ(allocations, 0u);
  // The unrestartable world is built at the switch: C++ and MuJoCo (mjModel, mjData) allocations.
  EXPECT_GT(built_allocations, 0u);
  EXPECT_GT(built_mujoco_allocations, 0u);
  const TrialSummary& s = prebuilt.finish();
  const TrialSummary& r = built.finish();
  ASSERT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_TRUE(s.taken);
  EXPECT_EQ(summary_json(s), summary_json(r));
}

#endif

}  // namespace
}  // namespace baton::sim
