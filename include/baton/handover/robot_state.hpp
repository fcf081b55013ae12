#pragma once
// The one robot state/command type set: what a robot (a simulated world, a driver for a real
// Panda, a network bridge) measures and what it is commanded, per 1 kHz cycle. The handover
// skill reads RobotState and its output is a RobotCommand; the simulated worlds
// (baton/sim/world_backend.hpp) produce RobotState and take a RobotCommand; the robot layer's
// drivers (baton/robot/, docs/realtime.md) translate it to and from a robot's own interface.
// Plain data: copying a state into one of the same joint count does not allocate.

#include <Eigen/Core>
#include <cstdint>

#include "baton/expr/types.hpp"
#include "baton/handover/hand.hpp"

namespace baton::handover {

/// A wrench: force [N] and moment [N·m], both in {w}.
struct Wrench {
  expr::Vector3 force = expr::Vector3::Zero();   ///< [N], {w}
  expr::Vector3 moment = expr::Vector3::Zero();  ///< [N·m], {w}
};

/// One sample of the tracked object.
struct ObjectPose {
  expr::Frame pose;            ///< measured {obj} in {w}
  double stamp = -1.0;         ///< capture time of the sample [s] (< 0: no sample yet)
  bool valid = false;          ///< false before the first sample and during a dropout
  std::uint64_t sequence = 0;  ///< increments with every delivered sample
};

/// What the robot measures, once per cycle.
struct RobotState {
  double time = 0.0;     ///< [s]
  Eigen::VectorXd q;     ///< measured joint positions [rad], dim 7
  Eigen::VectorXd qdot;  ///< measured joint velocities [rad/s], dim 7 (empty: not measured)
  ObjectPose object;     ///< tracked {obj} in {w}, with validity and capture time
  /// The wrench the robot exerts on its environment at the wrist (the negative of the external
  /// wrench on the robot, −O_F_ext_hat_K on a Panda), in {w}; the moment is about the {tf}
  /// origin. Not filtered.
  Wrench wrench;
  HandState hand = HandState::open;  ///< the hand's reported state
  double hand_closure = 0.0;         ///< 0 open … 1 closed (a hand that does not report it: 0)
  /// The person's arm as a tracking system reports it (a skeleton tracker, or markers on the
  /// wrist and the elbow of the rod's tracking system; only the positions are meant), in {w}: the
  /// hand's centre, the wrist and the elbow. A robot without arm tracking leaves them invalid, and
  /// the skill then knows the person from the rod alone (docs/handover.md "Collision avoidance").
  ObjectPose person_hand;
  ObjectPose person_wrist;  ///< see person_hand
  ObjectPose person_elbow;  ///< see person_hand
  /// The rest of the person's body as a skeleton tracker reports it, in {w}: the shoulder of the
  /// arm that holds (or takes) the rod, the pelvis and the head's centre. Invalid without body
  /// tracking; the skill then keeps the robot from the arm (or the rod's held end) alone.
  ObjectPose person_shoulder;
  ObjectPose person_pelvis;  ///< see person_shoulder
  ObjectPose person_head;    ///< see person_shoulder
};

/// What the robot is commanded, once per cycle.
struct RobotCommand {
  Eigen::VectorXd joint_velocity;        ///< [rad/s], dim 7
  HandCommand hand = HandCommand::open;  ///< open or close the hand
};

}  // namespace baton::handover
