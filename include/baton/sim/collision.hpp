#pragma once
// Collision events between the robot, the rod, the person's body and the table, from capsules:
// (a) any robot capsule touching one of the person's body capsules (hand, forearm, upper arm,
//     torso, head);
// (b) the rod (its cylinder, as a capsule) touching the robot anywhere outside the palm's
//     capture/approach region: the back or side of the hand, or another link;
// (c) a robot capsule below the table's top (links other than the two standing on it);
// (d) two robot capsules of links that are not adjacent in the chain touching each other.
// An event is recorded when a pair starts touching (rising edge); every event ends the trial as
// a failure. Storage is reserved at setup; events beyond the capacity are counted only.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "baton/sim/geometry.hpp"

namespace baton::sim {

/// What touched what (each a failure of the trial, docs/sim.md).
enum class CollisionKind {
  robot_person,   ///< a robot link touched the person's body (CollisionEvent::other: the part)
  rod_hand_back,  ///< the rod touched the hand outside the palm region (back or side)
  rod_link,       ///< the rod touched another robot link
  robot_table,    ///< a robot link went below the table's top
  self,           ///< two non-adjacent robot links touched (CollisionEvent::other: the second)
};
constexpr int kCollisionKinds = 5;  ///< the number of CollisionKind values

/// Snake-case name ("robot_person", "rod_hand_back", ...).
std::string_view to_string(CollisionKind kind) noexcept;

/// One collision the world detected in a step (allocation-free: the names are views).
struct CollisionEvent {
  double time = 0.0;                                 ///< [s]
  CollisionKind kind = CollisionKind::robot_person;  ///< what touched what
  int capsule = -1;        ///< index into RobotModel::collision_capsules()
  std::string_view link;   ///< the robot link (a view of the model's link name)
  std::string_view other;  ///< the person's body part, the second link (self), or empty
  double depth = 0.0;      ///< penetration depth when detected [m]
};

}  // namespace baton::sim
