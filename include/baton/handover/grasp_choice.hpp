#pragma once
// The choice of the grasp for an offered rod (planning; docs/handover.md, "Approach"): among the
// members of the rod's symmetric family (the hand turned about the rod's axis, eq. 7–8) and the
// two hand orientations about the approach direction (the Panda hand is symmetric under a half
// turn about its approach axis: the fingers swap), the one of least cost
//
//   cost = w_reach · residual + w_limit · Σ_i shortfall_i² + w_person · intrusion_person²
//        + w_rod · intrusion_rod² + w_path · intrusion_path² + w_side · (1 − a·u)/2
//        + w_rotation · max_i |q*_i − q_i| / π
//
// - residual: the pose error left after `ik_iterations` damped least-squares steps from the
//   current q towards the grasp (|e_p| / 2 cm + |e_R| / 0.2 rad): reachability;
// - shortfall_i: how far joint i of that solution is inside `limit_margin` of a limit, as a share
//   of the margin (beyond the limit: more than 1);
// - intrusion_person: how far the robot's capsules at that solution, and the hand's at the
//   pre-grasp point, come within `clearance` of the person's hand region (the tracked hand and
//   forearm, or the rod's held end), as a share of `clearance`;
// - intrusion_rod: the same for the robot's links other than the hand and the fingers against the
//   rod (they must not touch it);
// - intrusion_path: how far the straight path from the tool to the pre-grasp point comes within
//   `path_clearance` of the rod's surface (reaching through the rod), as a share of it;
// - side: a the approach direction, u the horizontal direction from the grasp to the person
//   (their elbow when tracked, else away from the robot's base axis): approach from the side away
//   from the person;
// - the last: the rotation needed from the current hand pose, as the joints make it — the largest
//   joint travel from q to the solution q* (the flipped hand's last joint travels up to π more or
//   less than the member's; a Cartesian angle does not see that).
//
// The hand turned by π about its approach axis is joint 7 turned by π when the grasp centre lies on
// the last joint's axis (the Panda's does): its cost reuses the member's solution with the last
// joint shifted by ±π (the shift nearer the current position), so one solve serves both.
// Setup allocates; choose() and goal_rotation() do not (they run at the reach's start and when the
// rod has moved much, docs/handover.md gives the measured cost).

#include <Eigen/Core>
#include <array>
#include <string_view>
#include <vector>

#include "baton/expr/types.hpp"
#include "baton/model/robot_model.hpp"

namespace baton::handover {

/// The grasp choice's parameters (YAML section `grasp_choice`, docs/handover.md "Approach").
struct GraspChoiceParameters {
  bool enabled = true;  ///< false: the reach's approach-cone rule alone
  /// The members evaluated: the approach-cone rule's (ReachingParameters::approach_cone) and
  /// members − 1 more spread evenly over ±spread about the rod's axis from it [1, 15].
  int members = 5;
  double spread = 0.35;           ///< [rad] [0, π]
  int ik_iterations = 8;          ///< damped least-squares steps per member [1, 50]
  double ik_damping = 0.05;       ///< λ of the steps [m, rad]
  double limit_margin = 0.3;      ///< [rad] (or [m]) from a limit where a joint starts to cost
  double clearance = 0.08;        ///< [m] from the person or the rod where a capsule starts to cost
  double path_clearance = 0.05;   ///< [m] from the rod's surface for the path to the pre-grasp
  double weight_reach = 4.0;      ///< per unit of the solve's residual
  double weight_limit = 2.0;      ///< per squared shortfall (summed over the joints)
  double weight_person = 4.0;     ///< per squared intrusion into the person's clearance
  double weight_rod = 2.0;        ///< per squared intrusion of a link into the rod's clearance
  double weight_path = 1.0;       ///< per squared intrusion of the path into the rod's clearance
  double weight_side = 0.5;       ///< approaching from the person's side (1 when opposite)
  double weight_rotation = 0.5;   ///< per π of the largest joint travel to the grasp
  double hysteresis = 0.3;        ///< a new choice must cost this much less than the chosen one
  double replan_distance = 0.08;  ///< [m] the rod moves this far: the choice is re-evaluated
  double replan_angle = 0.5;      ///< [rad] or its axis turns this much

  /// Throws baton::Error naming the key (`source` the file) for an out-of-range value.
  void validate(std::string_view source) const;
};

/// What the choice sees of the offer, in {w} [m].
struct GraspScene {
  expr::Frame object;     ///< the tracked grasp {obj}: z the rod's axis
  expr::Frame tool;       ///< the tool {tf} now
  double depth = 0.0;     ///< the reach ends this far past the rod's axis [m]
  double standoff = 0.0;  ///< the pre-grasp point this far before the goal [m]
  expr::Vector3 rod_a = expr::Vector3::Zero();  ///< the rod's axis segment: one end [m]
  expr::Vector3 rod_b = expr::Vector3::Zero();  ///< the other end [m]
  double rod_radius = 0.0;                      ///< [m]
  expr::Vector3 hand_a =
      expr::Vector3::Zero();  ///< the person's hand region (a segment): one end [m]
  expr::Vector3 hand_b = expr::Vector3::Zero();          ///< the other end [m]
  double hand_radius = 0.0;                              ///< [m]
  bool forearm = false;                                  ///< the forearm is tracked
  expr::Vector3 forearm_a = expr::Vector3::Zero();       ///< the forearm's segment: the wrist [m]
  expr::Vector3 forearm_b = expr::Vector3::Zero();       ///< the elbow [m]
  double forearm_radius = 0.0;                           ///< [m]
  bool person_direction = false;                         ///< `towards_person` is known
  expr::Vector3 towards_person = expr::Vector3::Zero();  ///< a point on the person's side [m]
  /// A member the caller prefers (the approach-cone rule's): evaluated besides the sampled ones.
  expr::Matrix3 preferred = expr::Matrix3::Identity();
};

/// One evaluated grasp: a member of the family and a hand orientation, with its cost's terms.
struct GraspCandidate {
  double angle = 0.0;  ///< θ about the rod's axis from x of {obj} [rad]
  bool flipped = false;  ///< the hand turned by π about its approach axis (z of {tf} = −z of {obj})
  double cost = 0.0;     ///< the total
  double reach = 0.0;       ///< the solve's residual term (weighted)
  double limit = 0.0;       ///< the joint-limit term (weighted)
  double person = 0.0;      ///< the person's clearance term (weighted)
  double rod = 0.0;         ///< the links' clearance to the rod (weighted)
  double path = 0.0;        ///< the path's clearance to the rod (weighted)
  double side = 0.0;        ///< the approach side (weighted)
  double rotation = 0.0;    ///< the hand's rotation (weighted)
  double last_joint = 0.0;  ///< the last joint's position at the solution [rad]
};

/// Chooses the grasp by the cost above, with hysteresis.
class GraspChooser {
 public:
  /// The most joints a robot may have (the solver's fixed-size storage).
  static constexpr int kMaxJoints = 12;
  /// `robot` must outlive the chooser; `tool_link` is {tf}'s link index. Throws baton::Error for a
  /// robot of more than kMaxJoints joints or a parameter out of range.
  GraspChooser(const model::RobotModel& robot, int tool_link, const GraspChoiceParameters& p);

  /// Evaluates every candidate for `scene` from q (noexcept, no allocation) and returns the best.
  const GraspCandidate& evaluate(const GraspScene& scene,
                                 const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// Evaluates and chooses: the best candidate, unless a choice is held and its re-evaluated cost
  /// is within `hysteresis` of the best's. Returns whether the choice changed.
  bool choose(const GraspScene& scene, const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  /// Forgets the choice (the next choose() takes the best).
  void reset() noexcept;
  /// Whether a choice is held.
  bool has_choice() const noexcept { return has_choice_; }
  /// Whether the rod has moved or turned much (`replan_distance`, `replan_angle`) since the
  /// choice was last evaluated.
  bool due(const expr::Frame& object) const noexcept;
  /// The chosen grasp's rotation for the rod at R_obj: the member whose approach direction is the
  /// chosen one's (kept in {w}, so it does not turn with a rod turning about its axis), turned by
  /// π about its x axis if flipped.
  expr::Matrix3 goal_rotation(const expr::Matrix3& R_obj) const noexcept;
  /// The chosen candidate (as last evaluated).
  const GraspCandidate& chosen() const noexcept { return chosen_; }
  /// The candidates of the last evaluation.
  const std::vector<GraspCandidate>& candidates() const noexcept { return candidates_; }
  /// The parameters it was built with.
  const GraspChoiceParameters& parameters() const noexcept { return p_; }

 private:
  double solve(const expr::Frame& goal, const Eigen::Ref<const Eigen::VectorXd>& q0) noexcept;
  double limit_term(const Eigen::VectorXd& q) const noexcept;
  void score(GraspCandidate& c, const GraspScene& scene, const expr::Matrix3& R,
             const Eigen::Ref<const Eigen::VectorXd>& q0) noexcept;
  int find(double angle, bool turned) const noexcept;

  const model::RobotModel* robot_;
  int tool_link_;
  GraspChoiceParameters p_;
  int n_ = 0;
  Eigen::VectorXd lower_, upper_, q_, dq_;  // sized at setup
  Eigen::Matrix<double, 6, Eigen::Dynamic> J_;
  std::vector<int> joint_links_;  // the link each joint moves
  std::vector<expr::Frame> poses_;
  struct LinkCapsule {
    int link = 0;
    expr::Vector3 a, b;
    double radius = 0.0;
    bool hand = false;  // the hand's (checked at the pre-grasp point too, not against the rod)
  };
  std::vector<LinkCapsule> capsules_;
  std::vector<GraspCandidate> candidates_;
  GraspCandidate chosen_;
  bool has_choice_ = false;
  expr::Vector3 chosen_approach_ = expr::Vector3::UnitX();  // in {w}
  expr::Frame evaluated_at_;  // the rod when the choice was last evaluated
};

}  // namespace baton::handover
