#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>

#include "baton/error.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/campaign.hpp"
#include "baton/sim/replay.hpp"
#include "baton/sim/world.hpp"
#include "support/allocation_counter.hpp"
#include "support/expect_error.hpp"

namespace baton::sim {
namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

const model::RobotModel& panda() {
  static const model::RobotModel model = model::RobotModel::panda(kModels);
  return model;
}

// Expects `text` to fail with a message containing every one of `parts`.
void expect_error(const std::string& text, std::initializer_list<const char*> parts) {
  test::expect_error([&] { recording_from_string(text, "rec.csv"); }, parts);
}

// A person's reach recorded at 100 Hz: from (0.95, 0.05, 0.15) to (0.55, 0, 0.40) in 1 s
// (minimum jerk), the rod turning 30° about x_w on the way.
std::string reach_csv() {
  std::string csv = "t,x,y,z,qx,qy,qz,qw\n# a recorded reach\n";
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k;
    const double s = t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
    const Vector3 p = Vector3(0.95, 0.05, 0.15) + s * Vector3(-0.40, -0.05, 0.25);
    const double half = 0.5 * (std::numbers::pi / 6.0) * s;
    char line[160];
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g,0,0,%.17g\n", t, p.x(), p.y(),
                  p.z(), std::sin(half), std::cos(half));
    csv += line;
  }
  return csv;
}

Scenario quiet_giver() {
  Scenario s;
  s.tracker.position_noise = s.tracker.angle_noise = 0.0;
  s.tracker.dropout_rate = 0.0;
  s.human.tremor_amplitude = 0.0;
  s.human.drift_amplitude = 0.0;
  return s;
}

TEST(Replay, ParsesInterpolatesAndClamps) {
  const MotionRecording rec = recording_from_string(
      "t,x,y,z,qx,qy,qz,qw\n"
      "# comment\n"
      "\n"
      "1.0, 0.5, 0.0, 0.4, 0, 0, 0, 1\n"
      "2.0, 0.7, 0.2, 0.4, 0, 0, 0.7071067811865476, 0.7071067811865476\n",
      "rec.csv");
  ASSERT_EQ(rec.size(), 2u);
  EXPECT_DOUBLE_EQ(rec.start_time(), 1.0);
  EXPECT_DOUBLE_EQ(rec.duration(), 1.0);
  std::size_t cursor = 0;
  const Frame mid = rec.at(1.5, cursor);
  EXPECT_NEAR((mid.p - Vector3(0.6, 0.1, 0.4)).norm(), 0.0, 1e-12);
  // Half of the 90° turn about z.
  EXPECT_NEAR(Eigen::AngleAxisd(mid.R).angle(), std::numbers::pi / 4, 1e-9);
  EXPECT_NEAR((rec.at(0.0, cursor).p - Vector3(0.5, 0.0, 0.4)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((rec.at(9.0, cursor).p - Vector3(0.7, 0.2, 0.4)).norm(), 0.0, 1e-15);
  // The cursor also moves back.
  EXPECT_NEAR((rec.at(1.25, cursor).p - Vector3(0.55, 0.05, 0.4)).norm(), 0.0, 1e-12);
}

TEST(Replay, TransformPlacesTheRecording) {
  Frame T;
  T.R = Eigen::AngleAxisd(std::numbers::pi / 2, Vector3::UnitZ()).toRotationMatrix();
  T.p = Vector3(0.1, 0.0, 0.2);
  const MotionRecording rec =
      recording_from_string("0,1,0,0,0,0,0,1\n1,1,0,1,0,0,0,1\n", "rec.csv", T);
  EXPECT_NEAR((rec.front().p - Vector3(0.1, 1.0, 0.2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((rec.back().p - Vector3(0.1, 1.0, 1.2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((rec.front().R - T.R).norm(), 0.0, 1e-12);
}

TEST(Replay, BadFilesNameTheLine) {
  expect_error("t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n1,0,0,0,0,0,1\n",
               {"rec.csv:3:", "expected 8 columns", "got 7"});
  expect_error("0,0,0,0,0,0,0,1\n1,0,abc,0,0,0,0,1\n", {"rec.csv:2:", "column 'y'", "'abc'"});
  expect_error("0,0,0,0,0,0,0,1\n0,0,0,0,0,0,0,1\n", {"rec.csv:2:", "not after"});
  expect_error("0,0,0,0,0,0,0,0\n", {"rec.csv:1:", "quaternion"});
  expect_error("# nothing\n", {"rec.csv", "no samples"});
  EXPECT_THROW(load_recording("/nonexistent/rec.csv"), Error);
}

TEST(Replay, DrivesTheGiverThenHolds) {
  auto rec = std::make_shared<const MotionRecording>(recording_from_string(reach_csv(), "reach"));
  Scenario s = quiet_giver();
  s.human.start_time = 0.5;
  s.human.replay = rec;
  World world(panda(), s);
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(7);
  EXPECT_NEAR((world.truth().object.p - rec->front().p).norm(), 0.0, 1e-12);  // waits at it
  double worst = 0.0, worst_angle = 0.0, t0 = -1.0;
  std::size_t cursor = 0;
  for (int k = 0; k < 2500; ++k) {
    world.step(qd, HandCommand::open);
    const double t = world.time();
    if (t0 < 0.0 && world.truth().human_phase == HumanPhase::reaching) t0 = t;
    if (t0 >= 0.0 && t <= t0 + 1.0) {
      const Frame want = rec->at(t - t0, cursor);
      worst = std::max(worst, (world.truth().object.p - want.p).norm());
      worst_angle = std::max(
          worst_angle, Eigen::AngleAxisd(want.R.transpose() * world.truth().object.R).angle());
      if (t < t0 + 0.99) {
        EXPECT_EQ(world.truth().human_phase, HumanPhase::reaching) << t;
      }
    }
  }
  EXPECT_NEAR(t0, 0.5, 1.5e-3);  // replays from start_time
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_angle, 1e-9);
  // After the recording: the model holds at its last pose.
  EXPECT_EQ(world.truth().human_phase, HumanPhase::holding);
  EXPECT_NEAR((world.truth().object.p - rec->back().p).norm(), 0.0, 1e-9);
  EXPECT_FALSE(world.status().failed);
}

TEST(Replay, StepDoesNotAllocate) {
  Scenario s;  // with tremor, drift, noise and dropouts
  s.tracker.dropout_rate = 1.0;
  s.human.replay =
      std::make_shared<const MotionRecording>(recording_from_string(reach_csv(), "reach"));
  World world(panda(), s);
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(7);
  std::uint64_t allocations = 0;
  for (int k = 0; k < 3000; ++k) {
    baton::testing::AllocationCounter counter;
    world.step(qd, HandCommand::open);
    allocations += counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(world.truth().human_phase, HumanPhase::holding);
}

TEST(Replay, ApplyReplayOffersTheLastPose) {
  auto rec = std::make_shared<const MotionRecording>(recording_from_string(reach_csv(), "reach"));
  Protocol p = random_protocol(3, 5);
  apply_replay(p, rec);
  for (const Offer& o : p.offers) {
    EXPECT_EQ(o.scenario.human.replay, rec);
    EXPECT_NEAR((o.scenario.human.offer_position - rec->back().p).norm(), 0.0, 1e-15);
  }
}

}  // namespace
}  // namespace baton::sim
