#pragma once
// The hand's two fingers as both worlds have them (private to src/sim; docs/physics.md, "The
// model"; docs/sim.md, "Collisions"): the MuJoCo world's finger geoms and the capsules the
// kinematic world checks against the person, the table and the links in their place.

#include <array>

#include "baton/model/robot_model.hpp"
#include "baton/sim/geometry.hpp"

namespace baton::sim {

/// The two fingers, in {tf}: capsules parallel to z_tf that slide along y_tf (the closing
/// direction), on the line x_tf = finger_x(model, rod radius).
struct FingerGeometry {
  static constexpr double travel = 0.07;       ///< open: at y_tf = ±travel; closed on nothing: 0
  static constexpr double radius = 0.01;       ///< [m]
  static constexpr double half_length = 0.03;  ///< along z_tf [m]
  static constexpr double mass = 0.03;         ///< [kg]
  static constexpr double damping = 20.0;      ///< slide joint damping [N·s/m]
  /// The fingers' line lies this far in front of the axis of a rod against the palm [m].
  static constexpr double wrap = 0.005;
};

/// The front of the hand's capsule (the palm) along x_tf, in {tf} [m] (0 without one).
double palm_front(const model::RobotModel& model);

/// The fingers' line along x_tf in {tf} for a rod of radius `rod_radius` [m]: just in front of
/// the axis of a rod lying against the palm, so that their squeeze presses it into the palm.
double finger_x(const model::RobotModel& model, double rod_radius);

/// The two finger capsules in {w}: `tool` is {tf} in {w}, `finger_x` their line [m], `y` each
/// finger's distance from the grasp centre along ±y_tf [m] (travel open, rod radius + finger
/// radius closed on a rod). No allocation.
std::array<WorldCapsule, 2> finger_capsules(const Frame& tool, double finger_x, double y) noexcept;

}  // namespace baton::sim
