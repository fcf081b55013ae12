#include <gtest/gtest.h>

#include <limits>

#include "baton/robot/franka_conversion.hpp"

namespace baton::robot::franka {
namespace {

TEST(FrankaConversion, StateIsCopiedAndTheWrenchNegated) {
  StateFields f;
  f.time = 2.5;
  for (std::size_t i = 0; i < 7; ++i) {
    f.q[i] = 0.1 * static_cast<double>(i);
    f.dq[i] = -0.01 * static_cast<double>(i);
  }
  f.O_F_ext_hat_K = {1.0, 2.0, 3.0, 0.1, 0.2, 0.3};
  handover::RobotState s;
  s.q = Eigen::VectorXd::Zero(7);
  s.qdot = Eigen::VectorXd::Zero(7);
  to_robot_state(f, s);
  EXPECT_EQ(s.time, 2.5);
  EXPECT_DOUBLE_EQ(s.q[6], 0.6);
  EXPECT_DOUBLE_EQ(s.qdot[3], -0.03);
  EXPECT_EQ(s.wrench.force, expr::Vector3(-1.0, -2.0, -3.0));
  EXPECT_EQ(s.wrench.moment, expr::Vector3(-0.1, -0.2, -0.3));
}

TEST(FrankaConversion, GripperStates) {
  GripperFields g;
  EXPECT_EQ(hand_state(g), handover::HandState::open);
  g.commanded = handover::HandCommand::close;
  g.busy = true;
  EXPECT_EQ(hand_state(g), handover::HandState::closing);
  g.busy = false;
  EXPECT_EQ(hand_state(g), handover::HandState::closed);
  g.commanded = handover::HandCommand::open;
  g.busy = true;
  EXPECT_EQ(hand_state(g), handover::HandState::opening);
  // Held: a pre-shape stopped between open and closed, a grasp that holds, the open width.
  g.commanded = handover::HandCommand::hold;
  g.busy = false;
  g.width = 0.05;
  g.max_width = 0.08;
  EXPECT_EQ(hand_state(g), handover::HandState::stopped);
  g.width = 0.08;
  EXPECT_EQ(hand_state(g), handover::HandState::open);
  g.is_grasped = true;
  g.width = 0.03;
  EXPECT_EQ(hand_state(g), handover::HandState::closed);
  g.width = 0.02;
  g.max_width = 0.08;
  EXPECT_DOUBLE_EQ(hand_closure(g), 0.75);
  g.max_width = 0.0;
  EXPECT_EQ(hand_closure(g), 0.0);
}

TEST(FrankaConversion, CommandsAreFiniteAndSevenLong) {
  handover::RobotCommand c;
  c.joint_velocity = Eigen::VectorXd::Constant(7, 0.5);
  c.joint_velocity[2] = std::numeric_limits<double>::quiet_NaN();
  const auto v = joint_velocities(c);
  EXPECT_EQ(v[0], 0.5);
  EXPECT_EQ(v[2], 0.0);
  c.joint_velocity.resize(3);
  c.joint_velocity.setOnes();
  const auto w = joint_velocities(c);
  EXPECT_EQ(w[2], 1.0);
  EXPECT_EQ(w[5], 0.0);
}

CycleCommand command(std::uint64_t cycle, double v) {
  CycleCommand c;
  c.cycle = cycle;
  c.qdot.fill(v);
  return c;
}

// Each cycle applies the command for it; a cycle without one goes on at constant acceleration; a
// command after its cycle is dropped; one ahead of its cycle waits; the final command ends it.
TEST(FrankaCommandStream, AppliesEachCyclesCommandAndCarriesTheMotionOnWithoutOne) {
  CommandStream s(1e-3);
  EXPECT_EQ(s.next(1)[0], 0.0);  // before baton's first command: at rest, not a miss
  EXPECT_EQ(s.missed(), 0u);
  s.offer(command(2, 0.001));
  EXPECT_DOUBLE_EQ(s.next(2)[3], 0.001);
  s.offer(command(3, 0.003));
  EXPECT_DOUBLE_EQ(s.next(3)[3], 0.003);
  EXPECT_DOUBLE_EQ(s.acceleration()[3], 2.0);  // (0.003 − 0.001) / 1 ms
  // Cycle 4's command does not come in time: 0.003 + 1 ms · 2 rad/s².
  EXPECT_DOUBLE_EQ(s.next(4)[3], 0.005);
  EXPECT_DOUBLE_EQ(s.acceleration()[3], 2.0);
  EXPECT_EQ(s.missed(), 1u);
  s.offer(command(4, 0.004));  // late: dropped
  EXPECT_EQ(s.late(), 1u);
  s.offer(command(6, 0.009));  // ahead: waits for cycle 6
  s.offer(command(5, 0.007));
  EXPECT_DOUBLE_EQ(s.next(5)[0], 0.007);
  EXPECT_DOUBLE_EQ(s.next(6)[0], 0.009);
  EXPECT_FALSE(s.finished());
  CycleCommand last;
  last.final = true;
  s.offer(last);
  EXPECT_EQ(s.next(7)[0], 0.0);
  EXPECT_TRUE(s.finished());
}

}  // namespace
}  // namespace baton::robot::franka
