#pragma once
// What the simulation and the handover skill need to know about a robot beyond its URDF and
// limits: which links are the flange, the hand and the tool frame, which links stand on the
// table, which link pairs never collide, which pairs the skill keeps apart, and the ready
// configuration. Read from a YAML file next to the URDF (docs/model.md, "Robot description");
// every link and joint it names is checked against the model.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace baton::model {

class RobotModel;

/// Two link names (unordered where it is a collision pair).
using LinkPair = std::pair<std::string, std::string>;

/// A robot's description (docs/model.md, "Robot description"). Setup-time object.
struct RobotDescription {
  /// The arm's mounting flange, where a tool is fitted (the Panda's `panda_link8`).
  std::string flange;
  /// The link carrying the hand: its collision capsule is the palm, the wrist's F/T sensor and
  /// the hand's mass sit on it (the Panda's `panda_hand`). At or below the flange, with a capsule.
  std::string hand;
  /// The tool frame {tf}, the grasp centre the skill controls (the Panda's
  /// `panda_grasp_centre`). At or below the hand.
  std::string tool;
  /// The link whose collision capsules enclose the hand's fingers, open and closed (docs/model.md,
  /// "The fingers' envelope"); empty: none. Below the hand, carrying a capsule. The worlds check
  /// the fingers in its place against the person, the table and the other links, never against
  /// the rod (the fingers wrap it); the skill gives it no avoidance rows. Optional.
  std::string fingers;
  /// Links standing on the table: their capsules are not checked against it (the Panda's base
  /// and first link, whose capsule reaches down to the mounting plate).
  std::vector<std::string> on_table;
  /// Link pairs left out of the self-collision check: adjacent links (consecutive in the chain
  /// of links that carry capsules) and pairs whose coarse capsules overlap where the real links
  /// never touch. Every other pair of capsule-carrying links is checked.
  std::vector<LinkPair> never_collide;
  /// Link pairs the skill keeps apart with self-collision avoidance rows (both carry capsules;
  /// none of them in never_collide).
  std::vector<LinkPair> avoid_self;
  /// The ready configuration, dim q in the model's column order [rad] or [m]: where the
  /// simulated robot starts unless a scenario sets q0. Within the position limits.
  Eigen::VectorXd ready;

  /// Whether {a, b} (either order) is one of the never_collide pairs.
  bool never_collides(std::string_view a, std::string_view b) const noexcept;

  /// Whether `link` is the hand or the fingers' link: the links holding the rod, which the rod
  /// checks and the rod's avoidance rows leave out (or judge by the palm's grasp zone).
  bool grasps(std::string_view link) const noexcept {
    return link == hand || (!fingers.empty() && link == fingers);
  }

  /// Checks the description against `model` (every link a link of the model, the hand at or
  /// below the flange and carrying a capsule, the tool at or below the hand, the fingers below
  /// the hand and carrying a capsule, pairs of two different links, avoid_self pairs carrying
  /// capsules and not in never_collide, ready within the limits); throws baton::Error naming
  /// `source` and the key.
  void validate(const RobotModel& model, std::string_view source) const;

  /// Reads a description (YAML) for `model` and validates it; `source` names it in messages.
  /// Throws baton::Error "SOURCE:LINE: key 'K': ..." for a missing or unknown key, a wrong type,
  /// or a link or joint the model lacks.
  static RobotDescription parse(std::string_view yaml, const RobotModel& model,
                                std::string_view source);
  /// The same from a file.
  static RobotDescription load(const std::filesystem::path& file, const RobotModel& model);
};

}  // namespace baton::model
