#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/world.hpp"
#include "sim/fingers.hpp"
#include "support/allocation_counter.hpp"
#include "support/fingered_panda.hpp"
#include "support/tracked_person.hpp"

namespace baton::sim {
namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";
constexpr double kG = 9.81;

const model::RobotModel& panda() {
  static const model::RobotModel model = model::RobotModel::panda(kModels);
  return model;
}

// Sensors without noise, bias or dropouts, a person without tremor or drift: exact checks.
Scenario quiet(HumanRole role = HumanRole::giver) {
  Scenario s;
  s.human.role = role;
  s.tracker.position_noise = s.tracker.angle_noise = 0.0;
  s.tracker.dropout_rate = 0.0;
  s.wrench.bias_force = s.wrench.bias_moment = 0.0;
  s.wrench.drift_force = s.wrench.drift_moment = 0.0;
  s.wrench.force_noise = s.wrench.moment_noise = 0.0;
  s.human.tremor_amplitude = 0.0;
  s.human.drift_amplitude = 0.0;
  return s;
}

Vector3 rotation_vector(const Matrix3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// A scripted robot: resolved-rate control of {tf} to a goal pose (damped least squares with a
// finite-difference Jacobian of RobotModel::forward_kinematics). Allocates; tests only.
class Scripted {
 public:
  explicit Scripted(const model::RobotModel& m)
      : model_(m), tool_(m.link_index("panda_grasp_centre")), poses_(m.num_links()) {}

  Eigen::VectorXd qdot(const Eigen::VectorXd& q, const Frame& goal, double gain = 3.0) {
    const Frame T = fk(q);
    Eigen::Matrix<double, 6, 1> v;
    v.head<3>() = gain * (goal.p - T.p);
    v.tail<3>() = gain * rotation_vector(goal.R * T.R.transpose());
    if (v.head<3>().norm() > 0.3) v.head<3>() *= 0.3 / v.head<3>().norm();
    if (v.tail<3>().norm() > 1.0) v.tail<3>() *= 1.0 / v.tail<3>().norm();
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, q.size());
    const double h = 1e-7;
    for (int j = 0; j < q.size(); ++j) {
      Eigen::VectorXd qh = q;
      qh[j] += h;
      const Frame Th = fk(qh);
      J.col(j).head<3>() = (Th.p - T.p) / h;
      J.col(j).tail<3>() = rotation_vector(Th.R * T.R.transpose()) / h;
    }
    const Eigen::Matrix<double, 6, 6> A =
        J * J.transpose() + 1e-4 * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::VectorXd qd = J.transpose() * A.ldlt().solve(v);
    for (int j = 0; j < qd.size(); ++j)
      qd[j] = std::clamp(qd[j], -1.5, 1.5);
    return qd;
  }

  Frame fk(const Eigen::VectorXd& q) {
    model_.forward_kinematics(q, poses_);
    return poses_[static_cast<std::size_t>(tool_)];
  }

 private:
  const model::RobotModel& model_;
  int tool_;
  std::vector<Frame> poses_;
};

// Runs the world until `until` [s], the robot tracking `goal(t)` and commanding `hand(t)`.
template <typename Goal, typename HandFn>
void run(World& world, Scripted& robot, double until, Goal&& goal, HandFn&& hand) {
  while (world.time() < until - 1e-9) {
    const Eigen::VectorXd qd = robot.qdot(world.measurements().q, goal(world.time()));
    world.step(qd, hand(world.time()));
  }
}

Frame offer_grasp(const Scenario& s) {
  return {s.human.offer_orientation, s.human.offer_position};
}

Frame shifted(Frame f, const Vector3& d) {
  f.p += d;
  return f;
}

// The giver script up to contact: pre-grasp 12 cm behind the offered rod, then along +x_tf at
// 5 cm/s until the measured force (minus the hand's weight and inertial force: the script's
// velocity steps accelerate the hand by up to 20 m/s²) exceeds 1 N. Returns the contact time.
double approach_until_contact(World& world, Scripted& robot, Frame& goal) {
  const Frame grasp = offer_grasp(world.scenario());
  const Vector3 n = grasp.R.col(0);
  goal = shifted(grasp, -0.12 * n);
  run(
      world, robot, 3.0, [&](double) { return goal; }, [](double) { return HandCommand::open; });
  const HandParams& hand = world.scenario().hand;
  while (world.time() < 6.0) {
    goal.p += 0.05 * world.dt() * n;
    world.step(robot.qdot(world.measurements().q, goal), HandCommand::open);
    const Frame& tf = world.truth().tool;
    HandMotion motion;  // at rest: the weight only (wrench.inertia false)
    motion.frame = tf;
    if (world.scenario().wrench.inertia) motion = world.hand_motion();
    const Vector3 f = world.measurements().wrench.force -
                      carried_load_wrench(hand.mass, tf.p + tf.R * hand.com, motion).force;
    if (f.norm() > 1.0) return world.time();
  }
  return -1.0;
}

TEST(World, InitialStateAndStaticWrench) {
  World world(panda(), quiet());
  EXPECT_EQ(world.truth().holder, RodHolder::human);
  EXPECT_EQ(world.measurements().hand, HandState::open);
  // Only the hand's weight: the robot holds its 0.5 kg hand up, so it exerts +m g in z.
  EXPECT_NEAR((world.measurements().wrench.force - Vector3(0, 0, 0.5 * kG)).norm(), 0.0, 1e-12);
  EXPECT_FALSE(world.status().failed);
}

TEST(World, GiverContactGraspLiftRelease) {
  Scenario s = quiet();
  World world(panda(), s);
  Scripted robot(panda());
  Frame goal;
  const double t_contact = approach_until_contact(world, robot, goal);
  ASSERT_GT(t_contact, 0.0) << "no contact";
  // Contact: the robot pushes the rod along the approach direction (+x here).
  EXPECT_GT(world.measurements().wrench.force.x(), 0.9);
  EXPECT_GT(world.truth().contact_force, 0.9);
  EXPECT_LT(world.truth().contact_force, 5.0);
  EXPECT_EQ(world.truth().holder, RodHolder::human);
  // Close the hand where it is: the rod is in the capture region when it finishes.
  const Frame hold = goal;
  run(
      world, robot, t_contact + 1.05, [&](double) { return hold; },
      [](double) { return HandCommand::close; });
  EXPECT_EQ(world.measurements().hand, HandState::closed);
  EXPECT_EQ(world.status().grasps, 1u);
  EXPECT_EQ(world.truth().holder, RodHolder::both);
  EXPECT_NEAR(world.status().grasp_time, t_contact + 1.0, 0.002);
  // Lift 3 cm at 5 cm/s: the person feels the load go and releases after the reaction delay.
  const double t_lift = world.time();
  double t_unloaded = -1.0;
  while (world.time() < t_lift + 3.0) {
    const double tau = std::min(world.time() - t_lift, 0.6);
    const Frame g = shifted(hold, Vector3(0, 0, 0.05 * tau));
    world.step(robot.qdot(world.measurements().q, g), HandCommand::close);
    if (t_unloaded < 0 && world.truth().holder == RodHolder::both &&
        world.truth().human_load <= s.human.release_load_fraction * s.rod.mass * kG) {
      t_unloaded = world.time();
    }
  }
  ASSERT_GT(t_unloaded, 0.0);
  const double t_release = world.human().release_time();
  ASSERT_GT(t_release, 0.0);
  // Perceived one step later, confirmed for 50 ms, then the 0.15 s reaction delay.
  EXPECT_NEAR(t_release - t_unloaded, s.human.release_confirm_time + s.human.reaction_delay, 0.003);
  EXPECT_EQ(world.truth().holder, RodHolder::robot);
  EXPECT_FALSE(world.human().holds());
  // Static: the robot holds its hand and the rod: F_meas = (0, 0, (0.5 + 0.2) g).
  for (int i = 0; i < 1000; ++i) {
    world.step(robot.qdot(world.measurements().q, shifted(hold, Vector3(0, 0, 0.03))),
               HandCommand::close);
  }
  EXPECT_EQ(world.truth().human_phase, HumanPhase::done);
  EXPECT_NEAR((world.measurements().wrench.force - Vector3(0, 0, 0.7 * kG)).norm(), 0.0, 1e-3);
  // The hand's weight acts 5 cm behind {tf} (along −x_tf = −x here): moment about {tf}.
  const Vector3 r = world.truth().tool.R * s.hand.com;
  // ... plus the rod's weight at {obj}, a few mm from {tf}.
  const Vector3 expected_m =
      r.cross(Vector3(0, 0, 0.5 * kG)) +
      (world.truth().object.p - world.truth().tool.p).cross(Vector3(0, 0, s.rod.mass * kG));
  EXPECT_NEAR((world.measurements().wrench.moment - expected_m).norm(), 0.0, 2e-3);
  EXPECT_FALSE(world.status().failed) << world.collisions().size();
  EXPECT_FALSE(world.status().rod_dropped);
}

TEST(World, HoldForeverNeverReleases) {
  Scenario s = quiet();
  s.human.hold_forever = true;
  World world(panda(), s);
  Scripted robot(panda());
  Frame goal;
  const double t_contact = approach_until_contact(world, robot, goal);
  ASSERT_GT(t_contact, 0.0);
  const Frame hold = goal;
  run(
      world, robot, t_contact + 1.05, [&](double) { return hold; },
      [](double) { return HandCommand::close; });
  ASSERT_EQ(world.truth().holder, RodHolder::both);
  const Frame lifted = shifted(hold, Vector3(0, 0, 0.03));
  run(
      world, robot, world.time() + 5.0, [&](double) { return lifted; },
      [](double) { return HandCommand::close; });
  EXPECT_EQ(world.truth().holder, RodHolder::both);
  EXPECT_LT(world.human().release_time(), 0.0);
  // The person resists the lift: the robot pulls the rod up against the person's spring.
  EXPECT_GT(world.measurements().wrench.force.z(), 0.5 * kG + 5.0);
}

TEST(World, ClosingFarFromTheRodDoesNotGrasp) {
  World world(panda(), quiet());
  Scripted robot(panda());
  const Frame grasp = offer_grasp(world.scenario());
  const Frame away = shifted(grasp, -0.10 * grasp.R.col(0));
  run(
      world, robot, 2.5, [&](double) { return away; }, [](double) { return HandCommand::open; });
  run(
      world, robot, 4.0, [&](double) { return away; }, [](double) { return HandCommand::close; });
  EXPECT_EQ(world.measurements().hand, HandState::closed);
  EXPECT_EQ(world.status().grasps, 0u);
  EXPECT_EQ(world.status().failed_grasps, 1u);
  EXPECT_EQ(world.truth().holder, RodHolder::human);
  EXPECT_FALSE(world.status().failed);
}

// The one actuator under hold stops where it is (the pre-shape), reported stopped; an open or
// closed hand stays so; close then finishes from there.
TEST(SoftHand, HoldStopsTheFingersWhereTheyAre) {
  HandParams params;
  SoftHand hand(params);
  const double dt = 1e-3;
  EXPECT_FALSE(hand.step(HandCommand::hold, dt));
  EXPECT_EQ(hand.state(), HandState::open);
  for (int i = 0; i < 400; ++i)
    hand.step(HandCommand::close, dt);
  const double shaped = hand.closure();
  EXPECT_NEAR(shaped, 0.4, 1e-9);
  for (int i = 0; i < 1000; ++i)
    EXPECT_FALSE(hand.step(HandCommand::hold, dt));
  EXPECT_EQ(hand.state(), HandState::stopped);
  EXPECT_EQ(hand.closure(), shaped);
  int steps = 0;
  while (!hand.step(HandCommand::close, dt) && steps < 2000)
    ++steps;
  EXPECT_NEAR(steps + 1, 600, 1);  // the remaining 0.6 of the 1 s closing time
  EXPECT_EQ(hand.state(), HandState::closed);
  hand.step(HandCommand::hold, dt);
  EXPECT_EQ(hand.state(), HandState::closed);
}

TEST(World, ReceiverReachesPullsAndTakesTheRod) {
  Scenario s = quiet(HumanRole::receiver);
  World world(panda(), s);
  Scripted robot(panda());
  EXPECT_EQ(world.truth().holder, RodHolder::robot);
  EXPECT_EQ(world.measurements().hand, HandState::closed);
  // Held at the start: the rod's weight adds to the hand's.
  EXPECT_NEAR((world.measurements().wrench.force - Vector3(0, 0, 0.7 * kG)).norm(), 0.0, 1e-9);
  // Present the rod where a giver would offer it, then hold still; open on a pull > 5 N.
  const Frame present = offer_grasp(s);
  double t_open = -1.0;
  double pull_x = 0.0;
  while (world.time() < 8.0) {
    const Eigen::VectorXd qd = robot.qdot(world.measurements().q, present);
    const Wrench& w = world.measurements().wrench;
    const double horizontal = std::hypot(w.force.x(), w.force.y());
    if (t_open < 0 && world.truth().holder == RodHolder::both && horizontal > 5.0) {
      t_open = world.time();
      pull_x = w.force.x();
    }
    world.step(qd, t_open < 0 ? HandCommand::close : HandCommand::open);
  }
  ASSERT_GT(world.human().grasp_time(), 0.0);
  ASSERT_GT(t_open, 0.0);
  // The person pulls the rod towards themselves (+x): the robot exerts the opposite, −x.
  EXPECT_LT(pull_x, -4.0);
  EXPECT_GT(world.status().robot_release_time, t_open);
  EXPECT_NEAR(world.status().robot_release_time - t_open,
              (1.0 - s.hand.release_progress) * s.hand.opening_time, 0.003);
  EXPECT_EQ(world.truth().holder, RodHolder::human);
  EXPECT_EQ(world.truth().human_phase, HumanPhase::done);
  EXPECT_NEAR((world.truth().object.p - s.human.start_position).norm(), 0.0, 1e-6);
  // Only the hand's weight is left on the robot.
  EXPECT_NEAR((world.measurements().wrench.force - Vector3(0, 0, 0.5 * kG)).norm(), 0.0, 1e-6);
  EXPECT_FALSE(world.status().failed);
  EXPECT_FALSE(world.status().rod_dropped);
}

TEST(World, RobotTouchingTheHumanHandIsACollision) {
  Scenario s = quiet();
  World probe(panda(), s);
  // Offer so that the person's hand ends on the robot's {tf} at the ready pose.
  const Vector3 tf = probe.truth().tool.p;
  s.human.offer_position = tf + Vector3(0, 0, s.rod.grasp_height - s.rod.grip_height);
  World world(panda(), s);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  while (world.time() < 2.0)
    world.step(zero, HandCommand::open);
  ASSERT_TRUE(world.status().failed);
  bool found = false;
  for (const CollisionEvent& e : world.collisions()) {
    if (e.kind == CollisionKind::robot_person) {
      found = true;
      EXPECT_GT(e.time, s.human.start_time);
      EXPECT_LT(e.time, s.human.start_time + s.human.reach_duration + 1e-9);
      EXPECT_FALSE(e.link.empty());
    }
  }
  EXPECT_TRUE(found);
}

// The fingers' envelope (docs/model.md): the world checks the two fingers it encloses, where the
// hand's closure puts them, against the person; the envelope itself decides nothing.
TEST(World, APersonsHandOnAnOpenFingerIsACollisionOnlyWithTheFingersEnvelope) {
  const std::filesystem::path dir = test::write_fingered_panda(
      kModels, std::filesystem::path(BATON_BINARY_DIR) / "tests" / "fingered_panda_world");
  const auto fingered = std::make_shared<const model::RobotModel>(model::RobotModel::panda(dir));
  // The person holds the rod still (never reaches), standing away in front of the robot.
  Scenario s = quiet();
  s.human.start_time = 100.0;
  s.human.has_stand_position = true;
  s.human.stand_position = Vector3(1.1, 0.3, 0.0);
  const World probe(fingered, s);
  const Frame tf = probe.truth().tool;
  const double finger_x = 0.0166;  // the open fingers' line for a 2 cm rod: at y_tf = ±0.07 m
  // Where the person's hand centre goes, in {tf}, and the rod's axis there.
  struct Case {
    Vector3 hand;
    Vector3 axis;
    bool fingers_touch;
  };
  const Case cases[] = {
      // Beside the open finger at +y (4 mm into it), the rod parallel to the finger (clear of
      // it: a rod the finger presses is pushed away, moving the hand).
      {{finger_x + 0.01, 0.115, 0.0}, Vector3::UnitZ(), true},
      // In front of the palm between the open fingers: inside the envelope, 3 cm from a finger.
      {{finger_x + 0.045, 0.0, 0.0}, Vector3::UnitX(), false}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.fingers_touch ? "beside the finger" : "between the fingers");
    Scenario t = s;
    t.human.offer_orientation = rotation_with_z(tf.R * c.axis, tf.R.col(2));
    const Vector3 grip =
        probe.human().grip_point(Frame{t.human.offer_orientation, Vector3::Zero()});
    t.human.start_position = tf.p + tf.R * c.hand - grip;
    t.human.offer_position = t.human.start_position;
    for (const bool with_fingers : {true, false}) {
      const World world(
          with_fingers ? fingered : std::make_shared<const model::RobotModel>(panda()), t);
      ASSERT_NEAR((world.human_body()[0].a - (tf.p + tf.R * c.hand)).norm(), 0.0, 1e-9);
      // Nothing but the fingers reaches the person: every link's capsule is clear of the body.
      const auto caps = world.robot().capsules();
      for (std::size_t i = 0; i < caps.size(); ++i) {
        if (world.model().collision_capsules()[i].link == "panda_fingers") continue;
        for (const WorldCapsule& part : world.human_body()) {
          EXPECT_GT(capsule_distance(caps[i], part), 0.0)
              << world.model().collision_capsules()[i].link;
        }
      }
      // Every event the fingers touching the person (their hand, and the wrist's end of the
      // forearm beside it).
      std::string events;
      bool fingers_hit = false, others = false;
      for (const CollisionEvent& e : world.collisions()) {
        events += std::string(to_string(e.kind)) + "/" + std::string(e.link) + "/" +
                  std::string(e.other) + " ";
        fingers_hit = fingers_hit || (e.kind == CollisionKind::robot_person &&
                                      e.link == "panda_fingers" && e.other == "hand");
        others = others || e.kind != CollisionKind::robot_person || e.link != "panda_fingers";
      }
      SCOPED_TRACE(events);
      EXPECT_EQ(fingers_hit, with_fingers && c.fingers_touch);
      EXPECT_FALSE(others);
    }
  }
}

TEST(World, HandBackStrikingTheRodIsACollisionPalmContactIsNot) {
  for (const bool back : {true, false}) {
    Scenario s = quiet();
    s.human.start_time = 0.0;
    // A longer rod, held far from the robot's hand (the hand spans ±0.1 m across the palm).
    s.rod.length = 0.45;
    s.rod.grasp_height = 0.3;
    s.rod.grip_height = 0.04;
    World probe(panda(), s);
    const Frame tf = probe.truth().tool;
    // A horizontal rod across the hand (along y_tf), 12 cm behind or in front of the palm.
    s.human.offer_orientation = rotation_with_z(tf.R.col(1), tf.R.col(0));
    s.human.offer_position = tf.p + (back ? -0.14 : 0.08) * tf.R.col(0);
    s.human.start_position = s.human.offer_position;
    World world(panda(), s);
    Scripted robot(panda());
    // Move the hand towards the rod along x_tf (back: backwards), 5 cm/s, for 2 s.
    Frame goal = tf;
    const Vector3 dir = (back ? -1.0 : 1.0) * tf.R.col(0);
    double peak_contact = 0.0;
    while (world.time() < 2.5) {
      if (world.time() < 2.0) goal.p += 0.05 * world.dt() * dir;
      world.step(robot.qdot(world.measurements().q, goal, 5.0), HandCommand::open);
      peak_contact = std::max(peak_contact, world.truth().contact_force);
    }
    bool hand_back = false;
    std::string kinds;
    for (const CollisionEvent& e : world.collisions()) {
      hand_back = hand_back || e.kind == CollisionKind::rod_hand_back;
      kinds += std::string(to_string(e.kind)) + "/" + std::string(e.link) + " ";
    }
    SCOPED_TRACE(kinds);
    EXPECT_EQ(hand_back, back);
    EXPECT_EQ(world.status().failed, back);
    if (!back) {
      EXPECT_GT(peak_contact, 1.0);
    }
  }
}

// The fingers block a rod (docs/sim.md, "Hand–rod contact"): closing on a thin rod (1.2 cm) whose
// axis is 1.5 cm in front of the palm's centre, still in front of the fingers' line (0.9 cm), they
// meet it and push it out of the hand — no grasp, though it lay within the 2 cm capture radius
// where the closing began; 0.4 cm in front, behind their line, they wrap it and the hand holds it.
TEST(World, FingersClosingOnARodInFrontOfTheirLinePushItOutBehindItTheyHoldIt) {
  for (const double in_front : {0.015, 0.004}) {
    SCOPED_TRACE(in_front);
    Scenario s = quiet();
    s.rod.radius = 0.012;
    World world(panda(), s);
    Scripted robot(panda());
    const Frame grasp = offer_grasp(world.scenario());
    const Frame at = shifted(grasp, -in_front * grasp.R.col(0));
    run(
        world, robot, 2.5, [&](double) { return at; }, [](double) { return HandCommand::open; });
    ASSERT_LT(world.truth().contact_force, 1e-9);
    double peak = 0.0, farthest = 0.0;
    while (world.time() < 3.6) {
      world.step(robot.qdot(world.measurements().q, at, 5.0), HandCommand::close);
      peak = std::max(peak, world.truth().contact_force);
      const Frame& tf = world.truth().tool;
      farthest = std::max(farthest, (tf.R.transpose() * (world.truth().object.p - tf.p)).x());
    }
    EXPECT_EQ(world.measurements().hand, HandState::closed);
    const bool pushed = in_front > 0.01;
    EXPECT_EQ(world.status().grasps, pushed ? 0u : 1u);
    EXPECT_EQ(world.status().failed_grasps, pushed ? 1u : 0u);
    EXPECT_EQ(peak > 1.0, pushed) << peak;
    EXPECT_EQ(farthest > 0.02, pushed) << farthest;
    EXPECT_FALSE(world.status().failed);
  }
}

// An open finger is solid wherever the rod is (docs/sim.md, "Hand–rod contact"), and the rod is
// pushed out on the side it was on at the step before, never through the finger. Swept sideways
// into the axis of a held rod beside the hand 4 mm behind the fingers' line, the finger used to
// pass through it (a rod behind the line counted as wrapped, closing or not); and a finger whose
// axis crossed a pushed rod's pushed it out on the other side, the person's hand with it, in one
// step (`workspace-0343`: 6 cm, into the back of the robot's hand). Now the rod is pushed ahead
// and slides round the finger.
TEST(World, AnOpenFingerSweptIntoAHeldRodPushesItRoundNeverThroughIt) {
  Scenario s = quiet();
  s.rod.radius = 0.012;
  s.human.start_time = 0.0;
  World probe(panda(), s);
  Frame at = probe.truth().tool;
  // The rod upright along z_tf, its axis 4 mm in front of the palm's centre (behind the fingers'
  // line) and 9.5 cm beside it along +y_tf: just outside the open finger.
  s.human.offer_orientation = at.R;
  s.human.offer_position = at.p + 0.004 * at.R.col(0) + 0.095 * at.R.col(1);
  s.human.start_position = s.human.offer_position;
  World world(panda(), s);
  Scripted robot(panda());
  run(
      world, robot, 0.5, [&](double) { return at; }, [](double) { return HandCommand::open; });
  ASSERT_LT(world.truth().contact_force, 1e-9);
  const double line = finger_x(panda(), s.rod.radius);
  ASSERT_LT(0.004, line);
  // The rod's axis from the +y finger's, across z_tf [m].
  const auto from_finger = [&] {
    const Frame& tf = world.truth().tool;
    const Vector3 l = tf.R.transpose() * (world.truth().object.p - tf.p);
    return std::hypot(l.x() - line, l.y() - FingerGeometry::travel);
  };
  ASSERT_GT(from_finger(), FingerGeometry::radius + s.rod.radius);
  double nearest = 1.0, peak = 0.0;
  while (world.time() < 3.0) {
    at.p += 0.02 * world.dt() * at.R.col(1);  // 2 cm/s along +y_tf: 5 cm
    world.step(robot.qdot(world.measurements().q, at, 5.0), HandCommand::open);
    nearest = std::min(nearest, from_finger());
    peak = std::max(peak, world.truth().contact_force);
  }
  EXPECT_GT(nearest, FingerGeometry::radius);  // never through the finger
  EXPECT_GT(peak, 1.0);                        // it pushed the rod
}

TEST(World, IntentBreakWithdrawsAndReoffers) {
  Scenario s = quiet();
  s.human.intent_break_time = 1.5;
  s.human.reoffer_time = 3.0;
  s.human.reoffer_position = Vector3(0.5, -0.15, 0.45);
  World world(panda(), s);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  while (world.time() < 1.4)
    world.step(zero, HandCommand::open);
  EXPECT_EQ(world.truth().human_phase, HumanPhase::holding);
  EXPECT_NEAR((world.truth().object.p - s.human.offer_position).norm(), 0.0, 1e-9);
  while (world.time() < 1.6)
    world.step(zero, HandCommand::open);
  EXPECT_EQ(world.truth().human_phase, HumanPhase::breaking);
  EXPECT_NEAR(world.human().intent_break_time(), 1.5, 1e-9);
  while (world.time() < 2.9)
    world.step(zero, HandCommand::open);
  EXPECT_EQ(world.truth().human_phase, HumanPhase::waiting);
  EXPECT_NEAR((world.truth().object.p - s.human.start_position).norm(), 0.0, 1e-9);
  EXPECT_EQ(world.truth().holder, RodHolder::human);
  while (world.time() < 4.0)
    world.step(zero, HandCommand::open);
  EXPECT_EQ(world.truth().human_phase, HumanPhase::holding);
  EXPECT_NEAR((world.truth().object.p - s.human.reoffer_position).norm(), 0.0, 1e-9);
  // The tracker saw the whole motion, 22 ms late.
  EXPECT_TRUE(world.measurements().object.valid);
  EXPECT_NEAR(world.time() - world.measurements().object.stamp, 0.022, 0.004 + 1e-9);
  EXPECT_FALSE(world.status().failed);
}

TEST(World, ShippedScenariosRun) {
  const auto dir = kModels / "scenarios";
  for (const char* name : {"giver_default.yaml", "giver_interrupt.yaml", "giver_hold_forever.yaml",
                           "giver_cautious.yaml", "receiver_default.yaml"}) {
    World world(panda(), load_scenario(dir / name));
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
    const HandCommand h =
        world.scenario().human.role == HumanRole::receiver ? HandCommand::close : HandCommand::open;
    baton::testing::AllocationCounter counter;
    while (world.time() < 3.0)
      world.step(zero, h);
    EXPECT_EQ(counter.count(), 0u) << name;
    EXPECT_FALSE(world.status().failed) << name;
    if (world.scenario().human.role == HumanRole::giver) {
      EXPECT_GT(world.measurements().object.sequence, 600u) << name;
    } else {
      // The receiver's rod lies in the palm-down hand at the ready pose with its tracked end
      // towards the robot: the hand hides it from the tracker (2 m in front, 1 m up).
      EXPECT_GT(world.tracker().occluded_samples(), 600u) << name;
      EXPECT_FALSE(world.measurements().object.valid) << name;
    }
  }
}

std::vector<double> trace(std::uint64_t seed, int steps) {
  Scenario s;  // with all noise
  s.seed = seed;
  World world(panda(), s);
  Scripted robot(panda());
  const Frame pre = shifted(offer_grasp(s), Vector3(-0.12, 0, 0));
  std::vector<double> out;
  for (int k = 0; k < steps; ++k) {
    world.step(robot.qdot(world.measurements().q, pre), HandCommand::open);
    const Measurements& m = world.measurements();
    for (int i = 0; i < 3; ++i) {
      out.push_back(m.wrench.force[i]);
      out.push_back(m.wrench.moment[i]);
      out.push_back(m.object.pose.p[i]);
      out.push_back(world.truth().object.p[i]);
    }
    out.push_back(m.object.valid ? 1.0 : 0.0);
  }
  return out;
}

TEST(World, SameSeedSameRunDifferentSeedDifferentRun) {
  const auto a = trace(17, 2500);
  const auto b = trace(17, 2500);
  const auto c = trace(18, 2500);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b);  // bit for bit
  EXPECT_FALSE(a == c);
}

// A world built at one configuration and restarted (before its first step) at another runs bit
// for bit as one built there: the state, the collision state and the random streams (the tracker's
// latency jitter is drawn at the initial capture). Both roles, with all noise; a world that has
// stepped refuses.
TEST(World, ARestartedWorldRunsAsOneBuiltWhereItRestarted) {
  for (const HumanRole role : {HumanRole::giver, HumanRole::receiver}) {
    SCOPED_TRACE(role == HumanRole::giver ? "giver" : "receiver");
    Scenario s;  // with all noise
    s.human.role = role;
    s.seed = 23;
    ASSERT_GT(s.tracker.latency_jitter, 0.0);
    Scenario at = s;
    at.q0 = handover::Parameters{}.rest_configuration;
    at.duration = 2.0;
    Scenario elsewhere = s;
    elsewhere.q0 = at.q0;
    elsewhere.q0[0] += 0.3;
    elsewhere.q0[3] += 0.2;
    World built(panda(), at);
    World restarted(panda(), elsewhere);
    ASSERT_GT((built.truth().tool.p - restarted.truth().tool.p).norm(), 0.05);
    ASSERT_TRUE(restarted.restartable());
    ASSERT_TRUE(restarted.restart(at.q0, at.duration));
    Scripted robot(panda());
    const Frame pre = shifted(offer_grasp(s), Vector3(-0.12, 0, 0));
    const auto same = [&] {
      const Measurements& a = built.measurements();
      const Measurements& b = restarted.measurements();
      return a.time == b.time && a.q == b.q && a.qdot == b.qdot &&
             a.wrench.force == b.wrench.force && a.wrench.moment == b.wrench.moment &&
             a.object.valid == b.object.valid && a.object.pose.p == b.object.pose.p &&
             a.object.stamp == b.object.stamp && a.hand == b.hand &&
             a.person_hand.pose.p == b.person_hand.pose.p &&
             built.truth().object.p == restarted.truth().object.p &&
             built.truth().human_robot_distance == restarted.truth().human_robot_distance &&
             built.status().time_up == restarted.status().time_up &&
             built.status().failed == restarted.status().failed;
    };
    EXPECT_TRUE(same());
    int steps = 0;
    for (; steps < 2500 && same(); ++steps) {
      const Eigen::VectorXd qdot = robot.qdot(built.measurements().q, pre);
      const HandCommand hand = steps > 1500 ? HandCommand::open : HandCommand::close;
      built.step(qdot, hand);
      restarted.step(qdot, hand);
    }
    EXPECT_EQ(steps, 2500);
    EXPECT_TRUE(same());
    EXPECT_TRUE(built.status().time_up);  // the restart's duration rules
    EXPECT_FALSE(restarted.restart(at.q0, at.duration));
  }
}

TEST(World, AMovedWorldRunsOnAsTheOriginalWould) {
  // Two identical worlds step alike; one is moved (construction and assignment) halfway, and its
  // original storage is destroyed: the moved world must continue bit for bit.
  const Scenario s = quiet();
  World reference(panda(), s);
  auto moved_from = std::make_unique<World>(panda(), s);
  Scripted robot(panda());
  const Frame goal = offer_grasp(s);
  const auto command = [&](World& w) { return robot.qdot(w.measurements().q, goal); };
  for (int k = 0; k < 1000; ++k) {
    reference.step(command(reference), HandCommand::open);
    moved_from->step(command(*moved_from), HandCommand::open);
  }
  World moved(std::move(*moved_from));
  moved_from.reset();
  World assigned(panda(), quiet(HumanRole::receiver));
  assigned = std::move(moved);
  for (int k = 0; k < 1500; ++k) {
    reference.step(command(reference), k > 500 ? HandCommand::close : HandCommand::open);
    assigned.step(command(assigned), k > 500 ? HandCommand::close : HandCommand::open);
  }
  EXPECT_EQ(assigned.time(), reference.time());
  EXPECT_TRUE(assigned.measurements().q == reference.measurements().q);
  EXPECT_TRUE(assigned.truth().tool.p == reference.truth().tool.p);
  EXPECT_TRUE(assigned.truth().object.p == reference.truth().object.p);
  EXPECT_EQ(assigned.robot().capsules().size(), reference.robot().capsules().size());
  EXPECT_TRUE(assigned.robot().capsules().back().a == reference.robot().capsules().back().a);
  EXPECT_EQ(&assigned.robot().model(), &assigned.model());
  EXPECT_GT((assigned.truth().tool.p - World(panda(), s).truth().tool.p).norm(), 0.05);
}

// Runs a scripted grasp of the offered rod (approach until contact, close where it is) and
// returns whether it held it.
bool scripted_grasp(World& world, Scripted& robot, Frame& hold) {
  const double t_contact = approach_until_contact(world, robot, hold);
  if (t_contact < 0.0) return false;
  const Frame at = hold;
  run(
      world, robot, t_contact + 1.05, [&](double) { return at; },
      [](double) { return HandCommand::close; });
  return world.status().grasps == 1;
}

TEST(World, RobotDrivenIntoTheTableIsACollision) {
  for (const double table : {0.0, -0.5}) {
    Scenario s = quiet();
    s.world.table_height = table;
    s.human.start_time = 100.0;  // the person stays away
    World world(panda(), s);
    Scripted robot(panda());
    Frame goal = world.truth().tool;
    goal.p = Vector3(0.5, 0.0, -0.05);  // the hand 5 cm into the table top at z = 0
    run(
        world, robot, 4.0, [&](double) { return goal; }, [](double) { return HandCommand::open; });
    bool table_hit = false;
    std::string links;
    for (const CollisionEvent& e : world.collisions()) {
      if (e.kind != CollisionKind::robot_table) continue;
      table_hit = true;
      links += std::string(e.link) + " ";
      EXPECT_NE(e.link, "panda_link0");
      EXPECT_NE(e.link, "panda_link1");
    }
    SCOPED_TRACE("table at " + std::to_string(table) + ": " + links);
    EXPECT_EQ(table_hit, table == 0.0);
    EXPECT_EQ(world.status().failed, table == 0.0);
  }
}

TEST(World, NoSelfCollisionAtTheRestAndReadyPoses) {
  for (const Eigen::VectorXd& q :
       {model::panda_ready_configuration(), handover::Parameters{}.rest_configuration}) {
    Scenario s = quiet();
    s.q0 = q;
    s.human.start_time = 100.0;
    World world(panda(), s);
    const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
    for (int k = 0; k < 10; ++k)
      world.step(still, HandCommand::open);
    EXPECT_FALSE(world.status().failed) << world.collisions().size();
  }
}

// Links 1 and 3 of the Panda: their capsules lie on the joint-1 and joint-3 axes, so their
// distance depends on q2 alone, and they overlap for |q2| ≥ 1.29 rad, within the ±1.7628 rad
// joint 2 travels on the real robot with nothing touching (MoveIt's Panda SRDF: "Never"). The
// overlap is the coarse capsules', not a collision: the world does not check the pair.
TEST(World, PandaLink1AndLink3NeverCollide) {
  const model::RobotModel& m = panda();
  std::vector<Frame> poses(static_cast<std::size_t>(m.num_links()));
  const auto capsule_of = [&](const std::string& link) {
    for (const model::Capsule& c : m.collision_capsules()) {
      if (c.link != link) continue;
      const Frame& T = poses[static_cast<std::size_t>(m.link_index(link))];
      return WorldCapsule{T.R * c.a + T.p, T.R * c.b + T.p, c.radius};
    }
    return WorldCapsule{};
  };
  const auto distance = [&](const Eigen::VectorXd& q) {
    m.forward_kinematics(q, poses);
    return capsule_distance(capsule_of("panda_link1"), capsule_of("panda_link3"));
  };
  Eigen::VectorXd q = model::panda_ready_configuration();
  for (const double q2 : {1.5, -1.5}) {
    q[1] = q2;
    const double d = distance(q);
    EXPECT_LT(d, 0.0) << "q2 = " << q2;  // the capsules overlap
    Eigen::VectorXd other = q;
    other << 1.0, q2, -2.0, -0.3, 2.0, 0.5, -1.0;  // every joint but joint 2 changed
    EXPECT_NEAR(distance(other), d, 1e-12);
    Scenario s = quiet();
    s.q0 = q;
    s.q0[3] = -0.5;  // the elbow stretched: no other pair comes close
    s.human.start_time = 100.0;
    s.world.table_height = -2.0;
    World world(m, s);
    const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
    for (int k = 0; k < 10; ++k)
      world.step(still, HandCommand::open);
    EXPECT_TRUE(world.collisions().empty())
        << "q2 = " << q2 << ": "
        << (world.collisions().empty() ? std::string()
                                       : std::string(world.collisions()[0].link) + "/" +
                                             std::string(world.collisions()[0].other));
  }
}

TEST(World, TracksThePersonsArmWithTheRodsTracker) {
  Scenario s = quiet();
  World world(panda(), s);
  const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
  while (world.time() < s.human.start_time + s.human.reach_duration + 0.5)
    world.step(still, HandCommand::open);
  const Measurements& m = world.measurements();
  const Body& body = world.human_body();
  // Noise off, the person holding still: the samples are the body's points.
  test::expect_tracked_person(m, body);
}

TEST(World, HandDrivenIntoTheShoulderIsASelfCollision) {
  Scenario s = quiet();
  s.human.start_time = 100.0;
  s.world.table_height = -2.0;
  World world(panda(), s);
  Scripted robot(panda());
  Frame goal = world.truth().tool;
  goal.p = Vector3(0.08, 0.0, 0.30);  // next to links 1 and 2, the shoulder
  bool self = false;
  std::string pair;
  while (world.time() < 5.0 && !self) {
    world.step(robot.qdot(world.measurements().q, goal), HandCommand::open);
    for (const CollisionEvent& e : world.collisions()) {
      if (e.kind == CollisionKind::self) {
        self = true;
        pair = std::string(e.link) + "/" + std::string(e.other);
      }
    }
  }
  EXPECT_TRUE(self);
  SCOPED_TRACE(pair);
  EXPECT_NE(pair.find("panda_link"), std::string::npos);
}

// The person's forearm as the World sees it while the person holds at the offer.
WorldCapsule forearm_at_offer(const Scenario& s) {
  World world(panda(), s);
  const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
  while (world.time() < s.human.start_time + s.human.reach_duration + 0.2)
    world.step(still, HandCommand::open);
  return world.human_body()[static_cast<std::size_t>(BodyPart::forearm)];
}

TEST(World, PersonStandingAt40DegreesCollidesWhereTheRobotCrossesTheirForearm) {
  for (const double side : {+1.0, -1.0}) {
    Scenario s = quiet();
    s.human.start_time = 0.2;
    s.human.offer_position = Vector3(0.5, 0.0, 0.35);
    const double azimuth = side * 40.0 * std::numbers::pi / 180.0;
    s.human.has_stand_position = true;
    s.human.stand_position = Vector3(0.5 + 0.45 * std::cos(azimuth), 0.45 * std::sin(azimuth), 0);
    s.human.start_position = Vector3(0.5 + 0.3 * std::cos(azimuth), 0.3 * std::sin(azimuth), 0.1);
    const WorldCapsule forearm = forearm_at_offer(s);
    const Vector3 crossing = 0.5 * (forearm.a + forearm.b);
    // The same robot path (the tool to the forearm's middle, from the robot's side) against the
    // person standing at ±40° and against the person on the ray through the offer.
    for (const bool at_40 : {true, false}) {
      Scenario t = s;
      if (!at_40) {
        t.human.stand_position = Vector3(0.95, 0.0, 0.0);
        t.human.start_position = Vector3(0.8, 0.0, 0.1);
      }
      World world(panda(), t);
      Scripted robot(panda());
      Frame goal = world.truth().tool;
      goal.p = crossing;
      bool forearm_hit = false;
      std::string parts;
      while (world.time() < 4.0) {
        world.step(robot.qdot(world.measurements().q, goal), HandCommand::open);
        for (const CollisionEvent& e : world.collisions()) {
          if (e.kind == CollisionKind::robot_person) {
            parts += std::string(e.other) + " ";
            forearm_hit = forearm_hit || e.other == "forearm";
          }
        }
      }
      SCOPED_TRACE(std::string(at_40 ? "at 40°" : "on the ray") + " side " + std::to_string(side) +
                   ": " + parts);
      EXPECT_EQ(forearm_hit, at_40);
    }
  }
}

TEST(World, TheBodyHasHumanProportions) {
  Scenario s = quiet();
  World world(panda(), s);
  // A hand within easy reach (no leaning in): 0.3 m in front of the right shoulder, 0.25 m
  // lower.
  const Body body = world.human().body(Vector3(0.7, -0.19, 0.43));
  const auto& head = body[static_cast<std::size_t>(BodyPart::head)];
  const auto& torso = body[static_cast<std::size_t>(BodyPart::torso)];
  const auto& upper = body[static_cast<std::size_t>(BodyPart::upper_arm)];
  const auto& forearm = body[static_cast<std::size_t>(BodyPart::forearm)];
  // Head top 1.73 m above a floor 0.75 m under the table; torso over the standing point, 0.45 m
  // beyond the offer on its ray.
  EXPECT_NEAR(head.a.z() + head.radius, 1.73 - 0.75, 1e-9);
  EXPECT_NEAR(torso.a.x(), 0.55 + 0.45, 1e-9);
  EXPECT_NEAR((upper.a - upper.b).norm(), s.human.upper_arm_length, 1e-9);
  EXPECT_NEAR((forearm.b - body[0].a).norm(), s.human.forearm_length, 1e-6);
  // The elbow is below the shoulder (elbow down).
  EXPECT_LT(upper.a.z(), upper.b.z());
}

TEST(World, HeldRodWrenchFollowsItsMassAndCentreOfMass) {
  for (const double mass : {0.1, 1.0}) {
    Scenario s = quiet();
    s.rod.mass = mass;
    s.rod.com_height = 0.20;   // 4 cm above the grasp ({obj}) along the rod's axis
    s.wrench.inertia = false;  // the weights only: the script is still settling (≈ 0.01 m/s²)
    World world(panda(), s);
    Scripted robot(panda());
    Frame hold;
    ASSERT_TRUE(scripted_grasp(world, robot, hold)) << mass;
    // Lift 3 cm: the person's load drops below 30 % of m g (K_h 0.03 m = 12 N > m g) and they
    // let go.
    for (int i = 0; i < 2000 && world.human().holds(); ++i) {
      world.step(robot.qdot(world.measurements().q, shifted(hold, Vector3(0, 0, 0.03))),
                 HandCommand::close);
    }
    SCOPED_TRACE(mass);
    ASSERT_FALSE(world.human().holds());
    for (int i = 0; i < 500; ++i) {
      world.step(robot.qdot(world.measurements().q, shifted(hold, Vector3(0, 0, 0.03))),
                 HandCommand::close);
    }
    // Stand still, so the wrench is the static one (no inertial term of the hand and rod).
    const Eigen::VectorXd still = Eigen::VectorXd::Zero(world.measurements().q.size());
    for (int i = 0; i < 10; ++i)
      world.step(still, HandCommand::close);
    ASSERT_EQ(world.truth().holder, RodHolder::robot);
    const Truth& tr = world.truth();
    EXPECT_NEAR((tr.wrench.force - Vector3(0, 0, (0.5 + mass) * kG)).norm(), 0.0, 1e-9);
    const Vector3 com = tr.object.p + 0.04 * tr.object.R.col(2);
    const Vector3 expected_m = (tr.tool.R * s.hand.com).cross(Vector3(0, 0, 0.5 * kG)) +
                               (com - tr.tool.p).cross(Vector3(0, 0, mass * kG));
    EXPECT_NEAR((tr.wrench.moment - expected_m).norm(), 0.0, 1e-9);
  }
}

TEST(World, ThePersonLetsGoAndTheRodFallsToTheTable) {
  Scenario s = quiet();
  s.world.table_height = 0.1;
  // Before the robot's hand reached the rod: it falls from the offer, t = sqrt(2 h / g).
  {
    Scenario early = s;
    early.human.let_go_time = 2.0;
    World world(panda(), early);
    const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
    while (world.time() < 4.0 && !world.status().rod_dropped)
      world.step(still, HandCommand::open);
    ASSERT_TRUE(world.status().rod_dropped);
    EXPECT_TRUE(world.status().let_go_unreached);
    EXPECT_NEAR(world.status().let_go_time, 2.0, 2e-3);
    Vector3 bottom, top;
    world.rod_axis(bottom, top);
    EXPECT_NEAR(std::min(bottom.z(), top.z()) - s.rod.radius, 0.1, 1e-9);
    const double h = s.human.offer_position.z() - s.rod.grasp_height - s.rod.radius - 0.1;
    EXPECT_NEAR(world.status().drop_time - 2.0, std::sqrt(2.0 * h / kG), 0.01);
  }
  // With the palm at the rod (0.3 s after contact, the hand open): reached, and dropped.
  double t_contact = 0.0;
  {
    World probe(panda(), s);
    Scripted robot(panda());
    Frame goal;
    t_contact = approach_until_contact(probe, robot, goal);
    ASSERT_GT(t_contact, 0.0);
  }
  s.human.let_go_time = t_contact + 0.3;
  World world(panda(), s);
  Scripted robot(panda());
  Frame goal;
  ASSERT_NEAR(approach_until_contact(world, robot, goal), t_contact, 1e-9);
  while (world.time() < 8.0 && !world.status().rod_dropped)
    world.step(robot.qdot(world.measurements().q, goal), HandCommand::open);
  EXPECT_TRUE(world.status().rod_dropped);
  EXPECT_NEAR(world.status().let_go_time, t_contact + 0.3, 2e-3);
  EXPECT_FALSE(world.status().let_go_unreached);
}

TEST(World, ThePersonWithdrawsFromAFastHandNotFromASlowOne) {
  for (const double speed : {0.6, 0.05}) {
    Scenario s = quiet();
    s.human.withdraw_if_closer_than = 0.15;
    s.human.withdraw_if_faster_than = 0.3;
    World world(panda(), s);
    Scripted robot(panda());
    const Frame grasp = offer_grasp(s);
    Frame goal = shifted(grasp, -0.30 * grasp.R.col(0));
    run(
        world, robot, 3.0, [&](double) { return goal; }, [](double) { return HandCommand::open; });
    while (world.time() < 8.0 && world.status().withdrew_time < 0.0) {
      if ((goal.p - grasp.p).dot(grasp.R.col(0)) < 0.0)
        goal.p += speed * world.dt() * grasp.R.col(0);
      world.step(robot.qdot(world.measurements().q, goal, 20.0), HandCommand::open);
    }
    SCOPED_TRACE(speed);
    EXPECT_EQ(world.status().withdrew_time >= 0.0, speed > 0.3);
  }
}

TEST(World, HesitationDelaysTheReach) {
  Scenario s = quiet();
  World plain(panda(), s);
  s.human.hesitation_time = s.human.start_time + 0.3;
  s.human.hesitation_duration = 0.4;
  World hesitant(panda(), s);
  const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
  double plain_hold = -1.0, hesitant_hold = -1.0;
  while (plain.time() < 3.0) {
    plain.step(still, HandCommand::open);
    hesitant.step(still, HandCommand::open);
    if (plain_hold < 0 && plain.human().phase() == HumanPhase::holding) plain_hold = plain.time();
    if (hesitant_hold < 0 && hesitant.human().phase() == HumanPhase::holding) {
      hesitant_hold = hesitant.time();
    }
  }
  EXPECT_NEAR(hesitant_hold - plain_hold, 0.4, 2e-3);
}

TEST(World, GradualReleaseCarriesADecreasingShare) {
  Scenario s = quiet();
  s.human.release_duration = 0.2;
  s.human.let_go_time = 2.0;  // the rod simply hangs from the person; then the grip opens
  World world(panda(), s);
  const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
  while (world.time() < 2.1 - 1e-9)
    world.step(still, HandCommand::open);
  EXPECT_TRUE(world.human().holds());
  EXPECT_NEAR(world.human().grip_strength(), 0.5, 0.01);
  while (world.time() < 2.25)
    world.step(still, HandCommand::open);
  EXPECT_FALSE(world.human().holds());
}

// A giver whose support yields (HumanParams::support_yield_time) gives up the share of the weight
// a robot that lifts the rod takes, over the yield time, without being displaced further; they
// never give up weight to a robot that pushes the rod down, and a rigid support gives up none. The
// yield is not a release: a person who never lets go keeps holding.
TEST(Human, ASupportThatYieldsGivesUpWhatTheRobotTakesNeverWhatItPushes) {
  RodParams rod;
  rod.mass = 1.0;
  const auto share_after = [&](double yield_time, double rise) {
    HumanParams h;
    h.hold_forever = true;
    h.support_yield_time = yield_time;
    h.tremor_amplitude = h.drift_amplitude = 0.0;
    Human person(h, rod, 0.0, 1);
    HumanPerception in;
    double t = 0.0;
    const double dt = 1e-3;
    for (; person.phase() != HumanPhase::holding; t += dt) {
      in.rod = person.target();
      person.step(t, dt, in);
    }
    in.robot_holds = true;
    for (const double end = t + 2.0; t < end; t += dt) {
      in.rod = person.target();
      in.rod.p.z() += rise;  // the robot holds the rod `rise` above where the arm holds it
      in.load = person.force_on_rod(in.rod, rod.mass).z();
      person.step(t, dt, in);
    }
    EXPECT_TRUE(person.holds());
    return person.weight_share();
  };
  // Lifted 1 cm against 400 N/m: 4 N less felt than supported, given up at 4 N / 0.5 s: the
  // 9.81 N in 1.2 s.
  EXPECT_LT(share_after(0.5, 0.01), 0.01);
  EXPECT_NEAR(share_after(2.0, 0.01), 1.0 - 4.0 / 9.81, 0.01);  // 4 N in 2 s at 4 N / 2 s
  EXPECT_EQ(share_after(0.5, -0.01), 1.0);  // pushed down: it feels more, gives up nothing
  EXPECT_EQ(share_after(0.0, 0.01), 1.0);   // a rigid support
}

TEST(World, StepDoesNotAllocate) {
  for (const HumanRole role : {HumanRole::giver, HumanRole::receiver}) {
    Scenario s;
    s.human.role = role;
    // The whole person: a standing point off the ray, left-handed, hesitating, gradual release,
    // ready to withdraw, holding on; a heavy rod with its centre of mass off the grasp.
    s.human.has_stand_position = true;
    s.human.stand_position = Vector3(0.9, 0.3, 0.0);
    s.human.handedness = Handedness::left;
    s.human.hesitation_time = 0.7;
    s.human.hesitation_duration = 0.2;
    s.human.release_duration = 0.2;
    s.human.hold_time = 0.3;
    s.human.withdraw_if_closer_than = 0.05;
    s.human.withdraw_if_faster_than = 2.0;
    s.rod.mass = 0.8;
    s.rod.com_height = 0.1;
    s.tracker.dropouts = {{1.0, 0.1}};
    s.tracker.dropout_rate = 1.0;
    World world(panda(), s);
    Scripted robot(panda());
    Frame goal = shifted(offer_grasp(s), Vector3(-0.12, 0, 0));
    if (role == HumanRole::receiver) goal = offer_grasp(s);
    std::uint64_t allocations = 0;
    for (int k = 0; k < 6000; ++k) {
      if (k > 3000 && role == HumanRole::giver) goal.p.x() += 0.05 * world.dt();
      const Eigen::VectorXd qd = robot.qdot(world.measurements().q, goal);
      const HandCommand h = k > 3500 ? HandCommand::close : HandCommand::open;
      baton::testing::AllocationCounter counter;
      world.step(qd, role == HumanRole::receiver ? HandCommand::close : h);
      allocations += counter.count();
    }
    EXPECT_EQ(allocations, 0u);
  }
}

TEST(World, BadCommandIsCountedNotThrown) {
  World world(panda(), quiet());
  Eigen::VectorXd qd = Eigen::VectorXd::Zero(7);
  qd[2] = std::nan("");
  const Eigen::VectorXd q0 = world.measurements().q;
  world.step(qd, HandCommand::open);
  EXPECT_EQ(world.status().robot.rejected_commands, 1u);
  EXPECT_TRUE(world.measurements().q == q0);
  qd.setZero();
  qd[0] = 5.0;  // above the 2.175 rad/s limit
  world.step(qd, HandCommand::open);
  EXPECT_GE(world.status().robot.velocity_violations, 1u);
}

// A trial's next stage builds a new world; the robot there continues the previous one's motion,
// so the limit checks of its first step see no jump in acceleration, and the wrench sensor its
// drifted bias.
TEST(World, ContinuedWorldHasNoJumpAtTheStageSwitch) {
  const Eigen::VectorXd ramp = Eigen::VectorXd::Constant(7, 2e-3);  // a = 2 rad/s², j = 2000
  World first(panda(), quiet());
  first.step(ramp, HandCommand::open);
  first.step(2.0 * ramp, HandCommand::open);  // constant acceleration
  EXPECT_EQ(first.status().robot.jerk_violations, 0u);
  Scenario next = quiet();
  next.q0 = first.measurements().q;
  World continued(panda(), next), restarted(panda(), next);
  continued.continue_from(first);
  continued.step(3.0 * ramp, HandCommand::open);
  restarted.step(3.0 * ramp, HandCommand::open);  // from rest: a = 6 rad/s² at once, j = 6000
  EXPECT_EQ(continued.status().robot.jerk_violations, 0u);
  EXPECT_EQ(continued.status().robot.acceleration_violations, 0u);
  EXPECT_GT(restarted.status().robot.jerk_violations, 0u);
  // The bias drifts; a world that continues keeps the drifted value.
  Scenario drifting;
  drifting.wrench.drift_time_constant = 0.5;
  drifting.wrench.drift_force = 1.0;
  World before(panda(), drifting);
  for (int i = 0; i < 2000; ++i)
    before.step(Eigen::VectorXd::Zero(7), HandCommand::open);
  drifting.q0 = before.measurements().q;
  World after(panda(), drifting);
  EXPECT_GT((after.wrench_sensor().bias().force - before.wrench_sensor().bias().force).norm(), 0.1);
  after.continue_from(before);
  EXPECT_EQ(after.wrench_sensor().bias().force, before.wrench_sensor().bias().force);
}

}  // namespace
}  // namespace baton::sim

namespace baton::sim {
namespace {

// The first samples the tracker delivers (after its latency) are of the pose the world started
// with, not of an unwritten delay-line slot at the origin.
TEST(World, FirstTrackerSamplesAreOfTheInitialPose) {
  Scenario s;
  s.tracker.position_noise = s.tracker.angle_noise = 0.0;
  s.tracker.dropout_rate = 0.0;
  World world(model::RobotModel::panda(std::filesystem::path(BATON_SOURCE_DIR) / "models"), s);
  const Vector3 start = world.truth().object.p;
  const Eigen::VectorXd still = Eigen::VectorXd::Zero(7);
  int valid = 0;
  for (int k = 0; k < 60; ++k) {
    const Measurements& m = world.step(still, HandCommand::open);
    if (!m.object.valid) continue;
    ++valid;
    EXPECT_LT((m.object.pose.p - start).norm(), 0.05) << "t = " << m.time;
  }
  EXPECT_GT(valid, 5);
}

}  // namespace
}  // namespace baton::sim
