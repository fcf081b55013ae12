#pragma once
// Names and dimensions shared by the MJCF generator and the MuJoCo world (private to src/sim).

#include <cstddef>
#include <string>

#include "baton/model/robot_model.hpp"
#include "baton/sim/human.hpp"

namespace baton::sim {

inline constexpr const char* kFingerA = "finger_a";
inline constexpr const char* kFingerB = "finger_b";
inline constexpr const char* kHandActuator = "hand";
inline constexpr const char* kWristSite = "wrist_ft";
inline constexpr const char* kRod = "rod";
inline constexpr const char* kTable = "table";

/// The two fingers (docs/physics.md, "The model"), in {tf}.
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

inline std::string capsule_geom_name(std::size_t i) {
  return "capsule" + std::to_string(i);
}

inline std::string person_geom_name(std::size_t part) {
  return std::string("person_").append(to_string(static_cast<BodyPart>(part)));
}

}  // namespace baton::sim
