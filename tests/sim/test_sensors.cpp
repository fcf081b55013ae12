#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <vector>

#include "baton/model/robot_model.hpp"
#include "baton/sim/campaign.hpp"
#include "baton/sim/scenario.hpp"
#include "baton/sim/sensor_variation.hpp"
#include "baton/sim/tracker.hpp"
#include "baton/sim/world.hpp"
#include "baton/sim/wrench_sensor.hpp"
#include "support/allocation_counter.hpp"
#include "support/expect_error.hpp"

namespace baton::sim {
namespace {

constexpr double kDt = 0.001;
constexpr double kG = 9.81;
constexpr double kDeg = std::numbers::pi / 180.0;

const model::RobotModel& panda() {
  static const model::RobotModel model =
      model::RobotModel::panda(std::filesystem::path(BATON_SOURCE_DIR) / "models");
  return model;
}

Matrix3 rot_z(double angle) {
  return Eigen::AngleAxisd(angle, Vector3::UnitZ()).toRotationMatrix();
}

// A world without noise, drift, dropouts, tremor or drift of the person: exact checks.
Scenario quiet_world() {
  Scenario s;
  s.tracker.position_noise = s.tracker.angle_noise = 0.0;
  s.tracker.dropout_rate = 0.0;
  s.tracker.latency_jitter = 0.0;
  s.wrench.drift_force = s.wrench.drift_moment = 0.0;
  s.wrench.force_noise = s.wrench.moment_noise = 0.0;
  s.human.tremor_amplitude = 0.0;
  s.human.drift_amplitude = 0.0;
  return s;
}

// The joint velocity that moves {tf} with linear velocity `v` and no rotation (finite-difference
// Jacobian, least squares). Allocates; tests only.
Eigen::VectorXd tool_velocity_command(const Eigen::VectorXd& q, const Vector3& v) {
  const model::RobotModel& m = panda();
  const auto tool = static_cast<std::size_t>(m.link_index("panda_grasp_centre"));
  std::vector<Frame> poses(static_cast<std::size_t>(m.num_links()));
  m.forward_kinematics(q, poses);
  const Frame T0 = poses[tool];
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, q.size());
  const double h = 1e-7;
  for (int j = 0; j < q.size(); ++j) {
    Eigen::VectorXd qh = q;
    qh[j] += h;
    m.forward_kinematics(qh, poses);
    const Eigen::AngleAxisd turn(Matrix3(poses[tool].R * T0.R.transpose()));
    J.block<3, 1>(0, j) = (poses[tool].p - T0.p) / h;
    J.block<3, 1>(3, j) = turn.angle() * turn.axis() / h;
  }
  Eigen::Matrix<double, 6, 1> twist;
  twist << v, Vector3::Zero();
  return J.transpose() * (J * J.transpose()).ldlt().solve(twist);
}

TrackerParams quiet_tracker() {
  TrackerParams p;
  p.position_noise = 0.0;
  p.angle_noise = 0.0;
  p.dropout_rate = 0.0;
  p.latency_jitter = 0.0;
  p.occlusion = false;
  return p;
}

TEST(Tracker, RateAndLatencyAsConfigured) {
  const TrackerParams p = quiet_tracker();
  Tracker tracker(p, kDt, 7);
  EXPECT_EQ(tracker.period_steps(), 4);
  EXPECT_EQ(tracker.latency_steps(), 22);
  std::uint64_t last_seq = 0;
  int deliveries = 0;
  for (std::uint64_t k = 0; k <= 2000; ++k) {
    const double t = static_cast<double>(k) * kDt;
    Frame truth;
    truth.p = Vector3(t, 0.0, 0.0);  // moves 1 m/s: position encodes the time
    tracker.step(k, truth);
    const TrackedPose& out = tracker.output();
    if (t < 0.022 - 1e-9) {
      EXPECT_FALSE(out.valid) << t;
      continue;
    }
    ASSERT_TRUE(out.valid) << t;
    // The sample shown is at most one period + latency old, and exactly `latency` at delivery.
    EXPECT_NEAR(out.pose.p.x(), out.stamp, 1e-12);
    EXPECT_GE(t - out.stamp, 0.022 - 1e-9);
    EXPECT_LE(t - out.stamp, 0.022 + 0.004 - 1e-9);
    if (out.sequence != last_seq) {
      EXPECT_NEAR(t - out.stamp, 0.022, 1e-9);
      ++deliveries;
      last_seq = out.sequence;
    }
  }
  // 250 Hz over ~1.978 s of deliveries.
  EXPECT_NEAR(deliveries, 495, 2);
}

TEST(Tracker, NoiseStatisticsMatchSigma) {
  TrackerParams p;
  p.dropout_rate = 0.0;
  Tracker tracker(p, kDt, 11);
  Frame truth;
  truth.p = Vector3(0.5, 0.1, 0.3);
  std::vector<Vector3> dp, dr;
  std::uint64_t last = 0;
  for (std::uint64_t k = 0; k < 200000; ++k) {
    tracker.step(k, truth);
    const TrackedPose& o = tracker.output();
    if (!o.valid || o.sequence == last) continue;
    last = o.sequence;
    dp.push_back(o.pose.p - truth.p);
    const Eigen::AngleAxisd aa(Matrix3(o.pose.R * truth.R.transpose()));
    dr.push_back(aa.angle() * aa.axis());
  }
  ASSERT_GT(dp.size(), 40000u);
  for (int axis = 0; axis < 3; ++axis) {
    double m = 0, m2 = 0, r2 = 0;
    for (std::size_t i = 0; i < dp.size(); ++i) {
      m += dp[i][axis];
      m2 += dp[i][axis] * dp[i][axis];
      r2 += dr[i][axis] * dr[i][axis];
    }
    const double n = static_cast<double>(dp.size());
    EXPECT_NEAR(m / n, 0.0, 5e-6);
    EXPECT_NEAR(std::sqrt(m2 / n), p.position_noise, 0.03 * p.position_noise);
    EXPECT_NEAR(std::sqrt(r2 / n), p.angle_noise, 0.03 * p.angle_noise);
  }
}

TEST(Tracker, ScheduledDropoutIsReportedAndJumpsTheOffset) {
  TrackerParams p = quiet_tracker();
  p.jump_position = 0.003;
  p.jump_angle = 0.0;
  p.dropouts = {{1.0, 0.2}};
  Tracker tracker(p, kDt, 5);
  Frame truth;
  bool seen_invalid = false;
  for (std::uint64_t k = 0; k <= 2000; ++k) {
    const double t = static_cast<double>(k) * kDt;
    tracker.step(k, truth);
    const TrackedPose& o = tracker.output();
    if (t > 0.5 && t < 0.999) {
      EXPECT_TRUE(o.valid);
      EXPECT_NEAR(o.pose.p.norm(), 0.0, 1e-15);
    }
    if (t > 1.004 && t < 1.199) {
      EXPECT_FALSE(o.valid) << t;
      seen_invalid = true;
    }
    if (t > 1.21) {
      EXPECT_TRUE(o.valid);
      EXPECT_GT(o.pose.p.norm(), 1e-5);  // the offset jumped at re-acquisition
      EXPECT_LT(o.pose.p.norm(), 0.03);
    }
  }
  EXPECT_TRUE(seen_invalid);
  EXPECT_EQ(tracker.dropouts(), 1u);
}

TEST(Tracker, RandomDropoutsOccurAtTheConfiguredRate) {
  TrackerParams p = quiet_tracker();
  p.dropout_rate = 0.5;
  p.dropout_duration = 0.1;
  Tracker tracker(p, kDt, 9);
  for (std::uint64_t k = 0; k < 400000; ++k)
    tracker.step(k, Frame{});
  // ≈ 0.5/s over 400 s minus the time spent in dropouts.
  EXPECT_NEAR(static_cast<double>(tracker.dropouts()), 0.5 * 400 * (1 - 0.05), 40);
}

TEST(WrenchSensor, NoiseSigmaAndBias) {
  WrenchParams p;
  WrenchSensor sensor(p, kDt, 3);
  EXPECT_NEAR(sensor.bias().force.norm(), p.bias_force, 1e-12);
  EXPECT_NEAR(sensor.bias().moment.norm(), p.bias_moment, 1e-12);
  Wrench w;
  w.force = Vector3(1, 2, 3);
  double s2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    sensor.step(w, HandMotion{});
    const Vector3 e = sensor.output().force - w.force - sensor.bias().force;
    s2 += e.squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(s2 / (3.0 * n)), p.force_noise, 0.01);
  // The bias drifts, slowly: within a few σ_drift of where it started after 100 s.
  EXPECT_LT(sensor.bias().force.norm(), p.bias_force + 5 * p.drift_force);
}

TEST(WrenchSensor, BiasDriftsSlowly) {
  WrenchParams p;
  p.force_noise = 0.0;
  WrenchSensor sensor(p, kDt, 4);
  const Vector3 b0 = sensor.bias().force;
  for (int i = 0; i < 1000; ++i)
    sensor.step(Wrench{}, HandMotion{});
  // After 1 s the drift (σ 0.5 N, τ 30 s) has moved ≈ 0.5·sqrt(2/30) ≈ 0.13 N per axis.
  EXPECT_LT((sensor.bias().force - b0).norm(), 0.6);
  EXPECT_GT((sensor.bias().force - b0).norm(), 1e-4);
}

// --- The wrench: bias in the sensor frame, inertia, the held rod, model error -----------------

TEST(WrenchSensor, BiasIsFixedInTheSensorFrame) {
  WrenchParams p;
  p.force_noise = p.moment_noise = 0.0;
  p.drift_force = p.drift_moment = 0.0;
  WrenchSensor sensor(p, kDt, 3);
  HandMotion motion;
  sensor.step(Wrench{}, motion);
  const Wrench before = sensor.output();
  motion.frame.R = rot_z(std::numbers::pi / 2);
  sensor.step(Wrench{}, motion);
  const Wrench after = sensor.output();
  EXPECT_NEAR((after.force - motion.frame.R * before.force).norm(), 0.0, 1e-12);
  EXPECT_NEAR((after.moment - motion.frame.R * before.moment).norm(), 0.0, 1e-12);
  // The earlier friendly world's bias model (fixed in {w}) does not turn.
  p.bias_frame = BiasFrame::world;
  WrenchSensor fixed(p, kDt, 3);
  fixed.step(Wrench{}, motion);
  EXPECT_NEAR((fixed.output().force - before.force).norm(), 0.0, 1e-12);
}

// In the world: the measured force with the hand still changes when the flange turns 90° about
// joint 7, by R·b − b, while the weight stays.
TEST(WrenchSensor, BiasMeasuredInTheWorldChangesWhenTheFlangeTurns) {
  Scenario s = quiet_world();
  s.wrench.bias_force = 3.0;
  World world(panda(), s);
  const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
  for (int i = 0; i < 10; ++i)
    world.step(still, HandCommand::open);
  const Vector3 f0 = world.measurements().wrench.force;
  const Matrix3 R0 = world.truth().tool.R;
  Eigen::VectorXd turn = still;
  turn[6] = 0.5;  // 0.5 rad/s for π s: 90° (π/2)
  for (int i = 0; i < 3142; ++i)
    world.step(turn, HandCommand::open);
  for (int i = 0; i < 10; ++i)
    world.step(still, HandCommand::open);
  const Vector3 f1 = world.measurements().wrench.force;
  const Matrix3 R1 = world.truth().tool.R;
  const Eigen::AngleAxisd turned(Matrix3(R1 * R0.transpose()));
  EXPECT_NEAR(turned.angle(), std::numbers::pi / 2, 1e-3);
  const Vector3 b = world.wrench_sensor().bias().force;  // in {s}
  const Vector3 weight(0, 0, s.hand.mass * kG);
  EXPECT_NEAR((f0 - weight - R0 * b).norm(), 0.0, 1e-9);
  EXPECT_NEAR((f1 - weight - R1 * b).norm(), 0.0, 1e-9);
  EXPECT_NEAR((f1 - f0).norm(), (R1 * b - R0 * b).norm(), 1e-9);
  EXPECT_GT((f1 - f0).norm(), 1.0) << "the bias' component across the joint-7 axis is small";
}

TEST(WrenchSensor, InertialForceIsMassTimesAcceleration) {
  // {tf} moves with p(t) = ½ a t²: backward differences give exactly a.
  const Vector3 a(2.4, -1.0, 0.5);
  HandMotionEstimator estimator;
  estimator.reset(Frame{});
  for (int k = 1; k <= 100; ++k) {
    const double t = k * kDt;
    Frame f;
    f.p = 0.5 * a * t * t;
    estimator.update(f, kDt);
  }
  const HandMotion& m = estimator.motion();
  EXPECT_NEAR((m.acceleration - a).norm(), 0.0, 1e-6);
  EXPECT_NEAR((m.velocity - a * (0.1 - 0.5 * kDt)).norm(), 0.0, 1e-9);
  const double mass = 0.5;
  const Wrench w = carried_load_wrench(mass, m.frame.p, m);
  EXPECT_NEAR((w.force - mass * (a + Vector3(0, 0, kG))).norm(), 0.0, 1e-5);
  EXPECT_NEAR(w.moment.norm(), 0.0, 1e-12);
  // Off the reference point: the moment is the lever arm times that force.
  const Vector3 r(-0.05, 0.0, 0.0);
  const Wrench off = carried_load_wrench(mass, m.frame.p + r, m);
  EXPECT_NEAR((off.moment - r.cross(off.force)).norm(), 0.0, 1e-12);
}

TEST(WrenchSensor, TurningAddsTheCentripetalAndTangentialTerms) {
  HandMotion m;
  m.angular_velocity = Vector3(0, 0, 2.0);      // [rad/s]
  m.angular_acceleration = Vector3(0, 0, 3.0);  // [rad/s²]
  const Vector3 r(0.1, 0.0, 0.0);
  const Wrench w = carried_load_wrench(1.0, r, m);
  // a_c = α × r + ω × (ω × r) = (0, 0.3, 0) + (−0.4, 0, 0).
  EXPECT_NEAR((w.force - Vector3(-0.4, 0.3, kG)).norm(), 0.0, 1e-12);
}

TEST(WrenchSensor, ModelErrorFollowsTheHandsMotion) {
  WrenchParams p;
  p.bias_force = p.bias_moment = 0.0;
  p.drift_force = p.drift_moment = p.force_noise = p.moment_noise = 0.0;
  p.model_error_mass = 0.5;
  p.model_error_damping = 4.0;
  WrenchSensor sensor(p, kDt, 1);
  HandMotion m;
  sensor.step(Wrench{}, m);
  EXPECT_EQ(sensor.output().force, Vector3::Zero());  // none at rest
  m.velocity = Vector3(0.5, 0, 0);
  m.acceleration = Vector3(0, 2.0, 0);
  sensor.step(Wrench{}, m);
  EXPECT_NEAR((sensor.output().force - Vector3(2.0, 1.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((sensor.model_error().force - Vector3(2.0, 1.0, 0.0)).norm(), 0.0, 1e-12);
}

// The rod lies in the palm-down hand at the ready pose along z_tf with its centre of mass 5 cm
// from {tf}; the robot closes, lifts 3 cm so the person lets go, and holds still. The measured
// wrench is then the hand's and the rod's weight, with the rod's moment from its 5 cm lever arm.
Wrench held_rod_wrench(double rod_mass, Vector3& lever) {
  Scenario s = quiet_world();
  s.wrench.bias_force = s.wrench.bias_moment = 0.0;
  s.wrench.force_noise = 0.5;  // with the sensor's noise, averaged below
  s.wrench.moment_noise = 0.05;
  s.tracker.occlusion = false;
  s.rod.mass = rod_mass;
  const World probe(panda(), s);
  const Frame tf = probe.truth().tool;
  s.human.offer_position = tf.p - 0.05 * tf.R.col(2);
  s.human.offer_orientation = tf.R;
  s.human.start_position = s.human.offer_position;
  s.human.start_time = 0.0;
  World world(panda(), s);
  const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
  while (world.time() < 1.5)
    world.step(still, HandCommand::close);
  EXPECT_EQ(world.status().grasps, 1u);
  const Eigen::VectorXd lift = tool_velocity_command(world.measurements().q, Vector3(0, 0, 0.05));
  while (world.time() < 2.1)
    world.step(lift, HandCommand::close);
  while (world.time() < 4.0)
    world.step(still, HandCommand::close);
  EXPECT_EQ(world.truth().holder, RodHolder::robot);
  EXPECT_FALSE(world.status().failed);
  Wrench mean;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    world.step(still, HandCommand::close);
    mean.force += world.measurements().wrench.force / n;
    mean.moment += world.measurements().wrench.moment / n;
  }
  const Frame& t = world.truth().tool;
  lever = world.truth().object.p - t.p;
  EXPECT_NEAR((lever + 0.05 * t.R.col(2)).norm(), 0.0, 1e-3);
  // Less the hand's weight and its moment (hand.com 5 cm behind {tf}).
  const Vector3 hand_weight(0, 0, s.hand.mass * kG);
  mean.force -= hand_weight;
  mean.moment -= (t.R * s.hand.com).cross(hand_weight);
  return mean;
}

TEST(WrenchSensor, HeldRodsOf1KgAnd100GGiveTheirWeightAndLeverArmMoment) {
  for (const double mass : {1.0, 0.1}) {
    Vector3 lever;
    const Wrench w = held_rod_wrench(mass, lever);
    const Vector3 weight(0, 0, mass * kG);
    // The noise averaged over 2000 samples: σ/√2000 = 0.011 N, 0.0011 N·m.
    EXPECT_NEAR((w.force - weight).norm(), 0.0, 0.05) << mass;
    EXPECT_NEAR((w.moment - lever.cross(weight)).norm(), 0.0, 0.005) << mass;
    EXPECT_NEAR(w.moment.norm(), 0.05 * mass * kG, 0.005 + 0.02 * mass) << mass;
  }
}

// --- The tracker: occlusion, calibration error, jitter ---------------------------------------

TEST(Tracker, LineOfSightBlockedByACapsule) {
  const WorldCapsule c{Vector3(1.0, -0.1, 0.0), Vector3(1.0, 0.1, 0.0), 0.05};
  const WorldCapsule caps[1] = {c};
  EXPECT_TRUE(line_of_sight_blocked(Vector3(0, 0, 0), Vector3(2, 0, 0), caps, 0.01));
  EXPECT_FALSE(line_of_sight_blocked(Vector3(0, 0, 0.2), Vector3(2, 0, 0.2), caps, 0.01));
  // The capsule is within the clearance of the target: not checked.
  EXPECT_FALSE(line_of_sight_blocked(Vector3(0, 0, 0), Vector3(1.0, 0, 0.0), caps, 0.06));
}

TEST(Tracker, OccludedCapturesAreInvalidAndTheRodIsRegained) {
  const TrackerParams p = quiet_tracker();
  Tracker tracker(p, kDt, 2);
  tracker.prime(Frame{});
  for (std::uint64_t k = 1; k <= 1000; ++k) {
    const double t = static_cast<double>(k) * kDt;
    const bool visible = !(t >= 0.3 && t < 0.5);
    tracker.step(k, Frame{}, visible);
    const TrackedPose& o = tracker.output();
    if (t > 0.25 && t < 0.3) {
      EXPECT_TRUE(o.valid) << t;
    }
    if (t > 0.3 + 0.022 + 0.004 && t < 0.5 + 0.022) {
      EXPECT_FALSE(o.valid) << t;
    }
    if (t > 0.5 + 0.022 + 0.004) {
      EXPECT_TRUE(o.valid) << t;
    }
  }
  EXPECT_EQ(tracker.dropouts(), 1u);
  EXPECT_EQ(tracker.occluded_samples(), 50u);  // 0.2 s at 250 Hz
}

// In the world: the rod beside the hand and the tracker on the other side, at the hand's height:
// the hand lies on the line of sight to the rod's top and the rod is lost; lifting the hand
// 15 cm clears the line and the rod is back.
TEST(Tracker, TheHandOccludesTheRodInTheWorld) {
  Scenario s = quiet_world();
  const World probe(panda(), s);
  // The hand's capsule (panda_hand) and its centre.
  Vector3 hand = Vector3::Zero();
  const auto& defs = panda().collision_capsules();
  std::vector<WorldCapsule> hand_only;
  for (std::size_t i = 0; i < defs.size(); ++i) {
    if (defs[i].link == "panda_hand") {
      hand_only.push_back(probe.robot().capsules()[i]);
      hand = 0.5 * (hand_only.back().a + hand_only.back().b);
    }
  }
  ASSERT_EQ(hand_only.size(), 1u);
  // The person waits with the (vertical) rod, its top at the hand's height 35 cm to the right.
  s.human.start_time = 100.0;
  const Vector3 top(hand.x(), -0.35, hand.z());
  s.human.start_position = top - (s.rod.length - s.rod.grasp_height) * Vector3::UnitZ();
  s.tracker.position = Vector3(hand.x(), 0.6, hand.z());
  ASSERT_TRUE(line_of_sight_blocked(s.tracker.position, top, hand_only, 0.01));
  World world(panda(), s);
  Vector3 bottom, rod_top;
  world.rod_axis(bottom, rod_top);
  ASSERT_NEAR((rod_top - top).norm(), 0.0, 1e-9);
  const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
  while (world.time() < 0.5)
    world.step(still, HandCommand::open);
  EXPECT_FALSE(world.measurements().object.valid);
  EXPECT_GT(world.tracker().occluded_samples(), 100u);
  const Eigen::VectorXd up = tool_velocity_command(world.measurements().q, Vector3(0, 0, 0.3));
  while (world.time() < 1.0)
    world.step(up, HandCommand::open);
  while (world.time() < 1.5)
    world.step(still, HandCommand::open);
  EXPECT_GT(world.truth().tool.p.z(), probe.truth().tool.p.z() + 0.1);
  EXPECT_TRUE(world.measurements().object.valid);
  EXPECT_NEAR((world.measurements().object.pose.p - world.truth().object.p).norm(), 0.0, 0.02);
  EXPECT_EQ(world.tracker().dropouts(), 1u);
  // With occlusion off the same tracker never loses it.
  s.tracker.occlusion = false;
  World blind(panda(), s);
  while (blind.time() < 0.5)
    blind.step(still, HandCommand::open);
  EXPECT_TRUE(blind.measurements().object.valid);
  EXPECT_EQ(blind.tracker().occluded_samples(), 0u);
}

TEST(Tracker, CalibrationErrorShiftsThePoseByTheDrawnTransform) {
  Scenario s;
  s.human.start_time = 0.5;
  s.human.reach_duration = 0.8;
  Random rng(42);
  vary_sensors(s, rng);
  TrackerParams p = s.tracker;
  EXPECT_GT(p.calibration_position.norm(), 0.0);
  EXPECT_LE(p.calibration_position.norm(), 0.005);
  EXPECT_GT(p.calibration_rotation.norm(), 0.0);
  EXPECT_LE(p.calibration_rotation.norm(), 1.0 * kDeg);
  p.position_noise = p.angle_noise = 0.0;
  p.dropout_rate = 0.0;
  p.dropouts.clear();
  p.latency_jitter = 0.0;
  Tracker tracker(p, kDt, 3);
  Frame truth;
  truth.p = Vector3(0.6, 0.2, 0.3);
  truth.R = rot_z(0.3);
  for (std::uint64_t k = 0; k < 100; ++k)
    tracker.step(k, truth);
  ASSERT_TRUE(tracker.output().valid);
  const Matrix3 E =
      Eigen::AngleAxisd(p.calibration_rotation.norm(), p.calibration_rotation.normalized())
          .toRotationMatrix();
  const Vector3 expected_p =
      p.calibration_centre + E * (truth.p - p.calibration_centre) + p.calibration_position;
  EXPECT_NEAR((tracker.output().pose.p - expected_p).norm(), 0.0, 1e-12);
  EXPECT_NEAR((tracker.output().pose.R - E * truth.R).norm(), 0.0, 1e-12);
  EXPECT_GT((tracker.output().pose.p - truth.p).norm(), 1e-4);
  // 0.3 m from the calibration centre at most 5 mm + 0.3·1° = 10 mm.
  EXPECT_LT((tracker.output().pose.p - truth.p).norm(), 0.011);
}

TEST(Tracker, LatencyJitterStaysWithin3Ms) {
  TrackerParams p = quiet_tracker();
  p.latency_jitter = 0.003;
  Tracker tracker(p, kDt, 8);
  EXPECT_EQ(tracker.jitter_steps(), 3);
  std::uint64_t last = 0;
  double lo = 1.0, hi = 0.0, last_stamp = -1.0;
  int deliveries = 0;
  for (std::uint64_t k = 0; k < 20000; ++k) {
    Frame truth;
    truth.p = Vector3(static_cast<double>(k) * kDt, 0, 0);
    tracker.step(k, truth);
    const TrackedPose& o = tracker.output();
    if (!o.valid || o.sequence == last) continue;
    last = o.sequence;
    ++deliveries;
    const double latency = static_cast<double>(k) * kDt - o.stamp;
    EXPECT_NEAR(latency, tracker.last_latency(), 1e-9);
    EXPECT_GT(o.stamp, last_stamp);  // in capture order
    EXPECT_NEAR(o.pose.p.x(), o.stamp, 1e-12);
    last_stamp = o.stamp;
    lo = std::min(lo, latency);
    hi = std::max(hi, latency);
  }
  EXPECT_NEAR(lo, 0.019, 1e-9);
  EXPECT_NEAR(hi, 0.025, 1e-9);
  // Samples overtaken by a later one are skipped, not delivered late: most still arrive.
  EXPECT_GT(deliveries, 4000);
}

// --- Per-step cost and configuration ---------------------------------------------------------

TEST(Sensors, WorldStepWithEverySensorEffectDoesNotAllocate) {
  Scenario s;  // noise, bias, drift, jitter, occlusion on
  s.tracker.calibration_position = Vector3(0.003, 0.0, -0.002);
  s.tracker.calibration_rotation = Vector3(0.0, 0.01, 0.0);
  s.tracker.dropouts = {{0.5, 0.2}};
  s.wrench.model_error_mass = 0.4;
  s.wrench.model_error_damping = 3.0;
  World world(panda(), s);
  Eigen::VectorXd qdot = Eigen::VectorXd::Zero(7);
  qdot[0] = 0.3;
  qdot[6] = 0.5;
  baton::testing::AllocationCounter counter;
  for (int i = 0; i < 3000; ++i)
    world.step(qdot, HandCommand::open);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_GT(world.measurements().object.sequence, 100u);
}

TEST(Sensors, VariationDrawsEveryRangeAndTheRowShowsIt) {
  Scenario s;
  Random rng(7);
  double max_calib = 0.0, max_angle = 0.0, min_mass = 1.0, max_mass = -1.0;
  for (int i = 0; i < 500; ++i) {
    Scenario t = s;
    vary_sensors(t, rng);
    validate(t, "varied");
    max_calib = std::max(max_calib, t.tracker.calibration_position.norm());
    max_angle = std::max(max_angle, t.tracker.calibration_rotation.norm());
    min_mass = std::min(min_mass, t.wrench.model_error_mass);
    max_mass = std::max(max_mass, t.wrench.model_error_mass);
    const TrialVariation v = variation_of(t);  // the trials.csv columns
    EXPECT_EQ(v.wrench_bias_force, t.wrench.bias_force);
    EXPECT_EQ(v.tracker_calibration_position, t.tracker.calibration_position.norm());
    EXPECT_EQ(v.wrench_model_error_damping, t.wrench.model_error_damping);
  }
  EXPECT_GT(max_calib, 0.0045);
  EXPECT_LE(max_calib, 0.005);
  EXPECT_GT(max_angle, 0.9 * kDeg);
  EXPECT_LT(min_mass, -0.4);
  EXPECT_GT(max_mass, 0.4);
}

TEST(Sensors, BadKeysNameTheFileLineAndKey) {
  const auto load = [](const char* yaml) {
    return [yaml] { (void)scenario_from_string(yaml, "bad.yaml"); };
  };
  test::expect_error(load("name: x\ntracker:\n  latency_jitter: 0.2\n"),
                     {"bad.yaml:3:", "key 'tracker.latency_jitter'", "0.2 is out of range"});
  test::expect_error(load("tracker: {occlusion: maybe}"),
                     {"bad.yaml:1:", "key 'tracker.occlusion'", "expected true or false"});
  test::expect_error(load("tracker:\n  position: [1, 2]\n"),
                     {"bad.yaml:2:", "key 'tracker.position'", "expected a list of 3 numbers"});
  test::expect_error(load("tracker:\n  calibration_rotation: [0.5, 0, 0]\n"),
                     {"bad.yaml:2:", "key 'tracker.calibration_rotation'", "out of range"});
  test::expect_error(load("tracker:\n  calibration_position: [0, x, 0]\n"),
                     {"bad.yaml:2:", "key 'tracker.calibration_position[1]'", "expected a number"});
  test::expect_error(
      load("wrench:\n  model_error_mass: heavy\n"),
      {"bad.yaml:2:", "key 'wrench.model_error_mass'", "expected a number, got 'heavy'"});
  test::expect_error(load("wrench:\n  model_error_damping: -1\n"),
                     {"bad.yaml:2:", "key 'wrench.model_error_damping'", "-1 is out of range"});
  test::expect_error(load("wrench:\n  bias_frame: flange\n"),
                     {"bad.yaml:2:", "key 'wrench.bias_frame'", "expected sensor or world"});
  test::expect_error(load("wrench:\n  inertia: 3\n"),
                     {"bad.yaml:2:", "key 'wrench.inertia'", "expected true or false"});
  test::expect_error(load("tracker:\n  occlusions: true\n"),
                     {"bad.yaml:2:", "key 'tracker.occlusions'", "unknown key"});
  // Set in code: validate() names the key.
  Scenario s;
  s.tracker.calibration_position = Vector3(0.1, 0, 0);
  test::expect_error([&] { validate(s, "code"); },
                     {"code", "key 'tracker.calibration_position'", "out of range"});
  // And good values load.
  const Scenario ok = scenario_from_string(
      "tracker: {latency_jitter: 0.002, position: [1.5, 0.5, 1.2], occlusion: false,\n"
      "          calibration_position: [0.001, 0, 0], calibration_rotation: [0, 0, 0.01]}\n"
      "wrench: {model_error_mass: -0.3, model_error_damping: 2, bias_frame: world, inertia: "
      "false}\n");
  EXPECT_EQ(ok.tracker.latency_jitter, 0.002);
  EXPECT_EQ(ok.tracker.position, Vector3(1.5, 0.5, 1.2));
  EXPECT_FALSE(ok.tracker.occlusion);
  EXPECT_EQ(ok.tracker.calibration_rotation, Vector3(0, 0, 0.01));
  EXPECT_EQ(ok.wrench.model_error_mass, -0.3);
  EXPECT_EQ(ok.wrench.bias_frame, BiasFrame::world);
  EXPECT_FALSE(ok.wrench.inertia);
}

}  // namespace
}  // namespace baton::sim
