#pragma once
// Collision events between the robot, the rod and the person's hand/forearm, from capsules:
// (a) any robot capsule touching the person's hand/forearm capsule;
// (b) the rod (its cylinder, as a capsule) touching the robot anywhere outside the palm's
//     capture/approach region: the back or side of the hand, or another link.
// An event is recorded when a pair starts touching (rising edge); every event ends the trial as
// a failure. Storage is reserved at setup; events beyond the capacity are counted only.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "baton/sim/geometry.hpp"

namespace baton::sim {

enum class CollisionKind {
  robot_human,    ///< a robot link touched the person's hand/forearm
  rod_hand_back,  ///< the rod touched the hand outside the palm region (back or side)
  rod_link,       ///< the rod touched another robot link
};

const char* to_string(CollisionKind kind) noexcept;

struct CollisionEvent {
  double time = 0.0;  ///< [s]
  CollisionKind kind = CollisionKind::robot_human;
  int capsule = -1;       ///< index into RobotModel::collision_capsules()
  std::string_view link;  ///< the robot link (a view of the model's link name)
  double depth = 0.0;     ///< penetration depth when detected [m]
};

}  // namespace baton::sim
