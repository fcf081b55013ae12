#pragma once
// Collision avoidance of the handover skill: inequality rows on capsule distances with
// a velocity damper (the eTaSL/Faverjon–Tournassoud form)
//
//   ḋ ≥ −ξ (d − d_s) / (d_i − d_s)
//
// d the distance between two capsules' surfaces [m] (expr::segment_distance less the radii), d_s
// the distance kept, d_i the influence distance and ξ the approach speed the damper allows at
// d_i [m/s]. Each pair is a `bounds` row d ≥ d_s with gain ξ/(d_i − d_s) (docs/control.md), soft
// (an elastic row of the QP: it never makes a hard conflict with the joint limits) at a high
// weight, with a guard — a lower bound of d: the distance from the robot capsule's centre to the
// other segment less the capsule's half length and the radii — so that it takes part only once
// the pair may be within d_i and costs one point–segment value otherwise.
//
// The rows (constraint names):
//   avoid.<link>.person_hand      every robot capsule from link 3 to the hand against the
//   avoid.<link>.person_forearm   person's hand and forearm, capsules given as inputs
//   avoid.<link>.person_torso     the same capsules against the person's torso (pelvis to head)
//                                 and, with `upper_arm`, upper arm (elbow to shoulder), from a
//   avoid.<link>.person_upper_arm tracked body
//   avoid.<link>.rod              the same capsules but the hand's against the offered rod (the
//                                 palm must touch it), from the tracked rod pose
//   avoid.<link>.table.a, .b      every robot capsule from link 3 on, the fingers' too, against
//                                 the table's top plane: each end of its segment kept above it
//   avoid.held_rod.table.a, .b    the rod the robot carries alone: its two ends (held_below and
//                                 held_above along its axis from the grasp) above the table,
//                                 switched on by the skill while it retracts with the rod
//   self.<link>.<link>            the self-collision pairs that a reach can bring together
// The capsules of the robot description's `fingers` (enclosing the fingers) get no person or rod
// rows, only the table's: see docs/handover.md, "Collision avoidance", for what keeping them from
// the person measured.
// <link> is the URDF link name less its robot prefix ("panda_link5" → "link5"); a link's second
// capsule gets a "b" ("link5b"), its third a "c". The person is known only from the skill's inputs:
// a tracked arm (RobotState::person_hand, person_wrist, person_elbow) or, without it, the tracked
// rod's held end, and a tracked body (person_shoulder, person_pelvis, person_head) or, without
// it, not at all (docs/handover.md, "Collision avoidance").

#include <string>
#include <utility>
#include <vector>

#include "baton/expr/types.hpp"
#include "baton/task/task_spec.hpp"

namespace baton::handover {

/// The person's arm as a tracker reports it (e.g. a skeleton tracker, or markers on the wrist and
/// the elbow of the same tracking system as the rod's), in {w} [m].
struct TrackedArm {
  expr::Vector3 hand = expr::Vector3::Zero();   ///< the hand's centre (where it grips a rod)
  expr::Vector3 wrist = expr::Vector3::Zero();  ///< the wrist
  expr::Vector3 elbow = expr::Vector3::Zero();  ///< the elbow
  bool valid = false;                           ///< a sample is available
};

/// The rest of the person's body as a skeleton tracker reports it, in {w} [m].
struct TrackedBody {
  expr::Vector3 shoulder = expr::Vector3::Zero();  ///< the shoulder of the arm with the rod
  expr::Vector3 pelvis = expr::Vector3::Zero();    ///< the pelvis (the torso's lower end)
  expr::Vector3 head = expr::Vector3::Zero();      ///< the head's centre (the torso's upper end)
  bool valid = false;                              ///< a sample is available
};

/// The collision avoidance rows' parameters (docs/handover.md).
struct AvoidanceParameters {
  bool enabled = true;  ///< add the rows (off: the skill without avoidance)
  /// Robot–person: d_s kept from the person's hand and forearm [m], d_i [m], ξ [m/s].
  double safe_distance = 0.005;
  double influence_distance = 0.15;  ///< d_i robot–person [m]: see safe_distance
  double approach_speed = 0.3;       ///< ξ [m/s]: see safe_distance
  /// Self-collision pairs: d_s [m] and d_i [m] (ξ as above).
  double self_safe_distance = 0.01;
  double self_influence_distance = 0.10;  ///< d_i of the self-collision pairs [m]
  /// Slack weight of the (soft, elastic) rows: well above the reach's weights (1), so a reach
  /// yields to them.
  double weight = 1000.0;
  /// Radii of the person's hand (hand centre → wrist) and forearm (wrist → elbow) capsules [m]
  /// (an adult's hand 4 cm, forearm 3.5 cm, with 5 mm for the tracker's error).
  double person_hand_radius = 0.045;
  double person_forearm_radius = 0.04;  ///< [m]: see person_hand_radius
  /// Radii of the person's upper arm (elbow → shoulder) and torso capsules (pelvis → head: an
  /// adult's chest, 15 cm, encloses the head's 10 cm about its centre), with 5–10 mm for the
  /// tracker's error [m].
  double person_upper_arm_radius = 0.05;
  double person_torso_radius = 0.16;  ///< [m]: see person_upper_arm_radius
  /// Rows against the person's upper arm too. Off by default: measured, they turned a failing
  /// `workspace` trial into a robot–person collision, by way of the kinematic world's finger
  /// contact (docs/handover.md, "The person's body"), and they add 7 rows to the reach's cycle.
  bool upper_arm = false;
  /// Without a tracked arm, the person's hand is taken to lie on the rod's axis between these
  /// distances below the grasp ({obj} origin, along −z of {obj}) [m]: where a person holds a rod
  /// offered to this robot (the held end).
  double grip_near = 0.09;
  double grip_far = 0.19;  ///< [m]: see grip_near
  /// The rod as the avoidance rows see it: its axis from grip_far below to `rod_top` above the
  /// grasp, with radius `rod_radius` (the longest and thickest rod the skill expects) [m].
  double rod_top = 0.20;
  double rod_radius = 0.025;  ///< [m]: see rod_top
  /// Robot–table rows (d_i and ξ as robot–person); off: none.
  bool table = true;
  /// The table's top plane z = table_height in {w} [m] (the simulated trials give the world's).
  double table_height = 0.0;
  double table_safe_distance = 0.01;  ///< the distance kept above the table's top [m]
  /// The rod the robot holds alone (retracting with it) keeps its two ends above the table as the
  /// links do (rows "avoid.held_rod.table.a/.b", switched on by the skill while it carries the
  /// rod): the ends lie held_below below the grasp along the rod's axis (towards its held end)
  /// and held_above above it [m]. The campaigns' rods reach up to 22 cm below the grasp: carried
  /// away, `workspace-0006`'s struck the table in the physics world (36 N), which the skill took
  /// for the person holding on (docs/handover.md, "The held rod and the table").
  double held_below = 0.25;
  double held_above = 0.20;  ///< [m]: see held_below

  /// Throws baton::Error naming the key (`source` the file) for an out-of-range value.
  void validate(const std::string& source) const;
};

/// Input channels of the avoidance rows: the end points of the person's hand capsule a–b, forearm
/// capsule a–b, upper arm a–b, torso a–b and the rod's a–b (vectors in {w} [m]) as measured at
/// time `t0` [s], and each point's velocity (the same name + ".velocity", [m/s] in {w}). A point
/// is p + v (t − t0) in the rows, so that ∂d/∂t — the obstacle's own approach — enters the damper
/// as eq. 3's feed-forward:
/// J q̇ ≥ −ξ (d − d_s)/(d_i − d_s) − ∂d/∂t, and the robot gives way to a person moving towards it.
struct AvoidanceInputs {
  static constexpr const char* hand_a = "avoid.person_hand.a";        ///< hand capsule, one end
  static constexpr const char* hand_b = "avoid.person_hand.b";        ///< hand capsule, other end
  static constexpr const char* forearm_a = "avoid.person_forearm.a";  ///< forearm, one end
  static constexpr const char* forearm_b = "avoid.person_forearm.b";  ///< forearm, other end
  static constexpr const char* upper_arm_a = "avoid.person_upper_arm.a";  ///< upper arm, one end
  static constexpr const char* upper_arm_b = "avoid.person_upper_arm.b";  ///< upper arm, other end
  static constexpr const char* torso_a = "avoid.person_torso.a";          ///< torso, one end
  static constexpr const char* torso_b = "avoid.person_torso.b";          ///< torso, other end
  static constexpr const char* rod_a = "avoid.rod.a";                     ///< rod axis, one end
  static constexpr const char* rod_b = "avoid.rod.b";                     ///< rod axis, other end
  static constexpr const char* t0 = "avoid.t0";                           ///< the points' time [s]
  /// The held rod's axis in {tf} (vector, unit; the held end towards −axis): the rows
  /// "avoid.held_rod.table.*".
  static constexpr const char* held_axis = "avoid.held_rod.axis";
  /// The velocity input of point `point` (one of the names above).
  static std::string velocity(const char* point) { return std::string(point) + ".velocity"; }
};

/// The constraints add_avoidance added, by kind (names, as in TaskSpec::constraints()).
struct AvoidanceConstraints {
  std::vector<std::string> person_hand;       ///< robot links vs the person's hand
  std::vector<std::string> person_forearm;    ///< robot links vs the person's forearm
  std::vector<std::string> person_upper_arm;  ///< robot links vs the upper arm (with upper_arm)
  std::vector<std::string> person_torso;      ///< robot links vs the person's torso
  std::vector<std::string> rod;               ///< robot links but the hand vs the rod
  std::vector<std::string> self;              ///< the self-collision pairs
  std::vector<std::string> table;             ///< robot capsules' ends vs the table's top
  std::vector<std::string> held_rod;          ///< the held rod's ends vs the table's top
};

/// Adds the avoidance rows for the robot of `spec` (its collision capsules) to `spec`, always
/// active (no group). `self_pairs`: pairs of link names; a pair whose link has no capsule is an
/// error. Throws baton::Error for bad parameters.
AvoidanceConstraints add_avoidance(
    task::TaskSpec& spec, const AvoidanceParameters& parameters,
    const std::vector<std::pair<std::string, std::string>>& self_pairs);

/// The same with the self-collision pairs of the robot's description (`avoid_self`, docs/model.md;
/// the Panda's: its wrist folding onto the forearm, link 5 – hand, and the folded elbow bringing
/// the forearm to the shoulder, link 2 – link 5, and the wrist to it, link 2 – link 7). Throws
/// baton::Error if the robot has no description.
AvoidanceConstraints add_avoidance(task::TaskSpec& spec, const AvoidanceParameters& parameters);

/// "panda_link5" → "link5": the link's name after its first '_' (the whole name without one).
std::string short_link_name(const std::string& link);

}  // namespace baton::handover
