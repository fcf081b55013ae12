#pragma once
// Names and dimensions shared by the MJCF generator and the MuJoCo world (private to src/sim).

#include <cstddef>
#include <string>

#include "baton/model/robot_model.hpp"
#include "baton/sim/human.hpp"
#include "fingers.hpp"

namespace baton::sim {

inline constexpr const char* kFingerA = "finger_a";
inline constexpr const char* kFingerB = "finger_b";
inline constexpr const char* kHandActuator = "hand";
inline constexpr const char* kWristSite = "wrist_ft";
inline constexpr const char* kRod = "rod";
inline constexpr const char* kTable = "table";

inline std::string capsule_geom_name(std::size_t i) {
  return "capsule" + std::to_string(i);
}

inline std::string person_geom_name(std::size_t part) {
  return std::string("person_").append(to_string(static_cast<BodyPart>(part)));
}

}  // namespace baton::sim
