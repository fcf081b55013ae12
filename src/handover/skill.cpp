#include "baton/handover/skill.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "baton/error.hpp"
#include "baton/expr/geometry.hpp"
#include "baton/handover/grasp_choice.hpp"
#include "baton/handover/perception.hpp"

namespace baton::handover {

std::string_view to_string(State state) noexcept {
  switch (state) {
    case State::idle:
      return "idle";
    case State::reaching:
      return "reaching";
    case State::passing_receive:
      return "passing (receive)";
    case State::retracting_full:
      return "retracting (with object)";
    case State::presenting:
      return "presenting";
    case State::passing_give:
      return "passing (give)";
    case State::retracting_empty:
      return "retracting (empty)";
  }
  return "unknown";
}

std::string_view to_string(HandState state) noexcept {
  switch (state) {
    case HandState::open:
      return "open";
    case HandState::closing:
      return "closing";
    case HandState::closed:
      return "closed";
    case HandState::opening:
      return "opening";
    case HandState::stopped:
      return "stopped";
  }
  return "?";
}

std::string_view to_string(HandCommand command) noexcept {
  switch (command) {
    case HandCommand::open:
      return "open";
    case HandCommand::close:
      return "close";
    case HandCommand::hold:
      return "hold";
  }
  return "?";
}

std::string_view to_string(Reason reason) noexcept {
  switch (reason) {
    case Reason::object_entered_workspace:
      return "object entered the workspace";
    case Reason::object_left_workspace:
      return "object left the workspace";
    case Reason::object_lost:
      return "object lost by the tracker";
    case Reason::contact:
      return "contact force above threshold";
    case Reason::released:
      return "hand closed and force below threshold";
    case Reason::retracted:
      return "retraction finished";
    case Reason::taken:
      return "hand open and force below threshold";
    case Reason::timeout:
      return "passing timed out: the object did not change hands";
    case Reason::resisted:
      return "the person still held on as the retraction started";
    case Reason::object_withdrawn:
      return "the object went away from the hand";
    case Reason::object_dropped:
      return "the object fell";
    case Reason::missed_grasp:
      return "the hand closed without the object in it";
    case Reason::grasped:
      return "the hand closed on the object before the contact force rose";
    case Reason::pushed:
      return "the hand pushed the object beside the grasp";
    case Reason::backed_off:
      return "backed away from the rod: reaching again";
  }
  return "unknown";
}

namespace {
constexpr std::size_t kTransitionCapacity = 1024;
constexpr double kRetractTolerance = 2e-3;  // [rad] joint error at which a retraction is done
constexpr double kBackOffTime = 1.5;        // [s] backing away from the rod after a timeout
// Two retractions whose rod ends within this of each other in uprightness (the z of its axis in
// {w}) are as upright; the shorter turn of the last joint then decides [-].
constexpr double kUprightTie = 0.5;
constexpr double kNoPreference = std::numbers::pi;  // approach cone of a present [rad]
// Low-pass cut-off of the tracked obstacles' velocities (the avoidance rows' feed-forward) [Hz].
constexpr double kObstacleVelocityCutoff = 5.0;
constexpr double kPredictionStep = 0.005;  // [s] of the time-to-contact prediction
// A reach at its goal within this (plus the search's own lag) may search deeper [m].
constexpr double kSearchSettled = 0.003;
// A robot–person row within this of its distance kept holds the reach back [m].
constexpr double kBindingMargin = 0.002;
// A finger this near the tracked rod (the largest rod's capsule) stops the tare and lowers the
// push force to finger_push_force [m].
constexpr double kFingerNearRod = 0.01;
// Secant steps of finger_slide().
constexpr int kFingerSlideSteps = 3;

// The fingers' capsules about the tool `tool` at `closure` (0 open … 1 closed on nothing), as
// GraspParameters describes them, in {w}.
std::array<expr::Capsule, 2> finger_capsules(const GraspParameters& g, const expr::Frame& tool,
                                             double closure) noexcept {
  const double across = g.finger_travel * (1.0 - closure);
  std::array<expr::Capsule, 2> fingers;
  for (std::size_t k = 0; k < fingers.size(); ++k) {
    const double side = k == 0 ? 1.0 : -1.0;
    const expr::Vector3 c = tool.p + g.finger_ahead * tool.R.col(0) + side * across * tool.R.col(1);
    fingers[k] = {c - g.finger_half_length * tool.R.col(2),
                  c + g.finger_half_length * tool.R.col(2), g.finger_radius};
  }
  return fingers;
}
// The grasp is not re-chosen within the standoff plus this of the rod (the final approach) [m].
constexpr double kRechooseDistance = 0.05;

// s(x) of the trajectory's time profile and ds/dx, x the share of a segment's time.
double profile_value(Profile profile, double x) noexcept {
  x = std::clamp(x, 0.0, 1.0);
  if (profile == Profile::linear) return x;
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}
double profile_slope(Profile profile, double x) noexcept {
  if (x <= 0.0 || x >= 1.0) return 0.0;
  if (profile == Profile::linear) return 1.0;
  return 30.0 * x * x * (1.0 - x) * (1.0 - x);
}
}  // namespace

class HandoverSkill::Impl {
 public:
  Impl(const model::RobotModel& robot, const Parameters& parameters, std::string_view tool_link,
       double dt);

  const model::RobotModel* robot;
  Parameters params;
  task::TaskSpec spec;
  std::unique_ptr<control::Controller> controller;
  int reach_group = 0, pass_group = 0, retract_group = 0;
  int axis_group = -1;  // "reach.axis" (absent with weight_axis_rotation = 0)
  int tool_link = 0;
  std::vector<expr::Frame> poses;
  std::vector<int> capsule_links;  // the link index of each of the model's collision capsules

  // Inputs of the phases.
  expr::Input<expr::Frame> reach_start, reach_goal;
  expr::Input<expr::Matrix3> reach_object;
  expr::Input<double> reach_t0, reach_duration;
  expr::Input<expr::Vector3> pass_position, pass_force, pass_moment;
  expr::Input<double> pass_share;
  expr::Input<expr::Matrix3> pass_rotation;
  std::vector<expr::Input<double>> retract_start, retract_goal;
  expr::Input<double> retract_t0, retract_duration;
  // Collision avoidance (absent with avoidance.enabled = false).
  bool avoiding = false;
  expr::Input<expr::Vector3> avoid_hand_a, avoid_hand_b, avoid_forearm_a, avoid_forearm_b;
  expr::Input<expr::Vector3> avoid_rod_a, avoid_rod_b;
  // The held rod's ends above the table (avoidance.table), on while retracting with the rod.
  expr::Input<expr::Vector3> held_axis;
  std::vector<int> held_rod_rows;
  expr::Input<expr::Vector3> avoid_upper_arm_a, avoid_upper_arm_b, avoid_torso_a, avoid_torso_b;
  // The points' velocities (the same order: hand a, b, forearm a, b, rod a, b, upper arm a, b,
  // torso a, b) and the time of the positions; the velocities from the tracked points,
  // differenced and low-passed.
  std::array<expr::Input<expr::Vector3>, 10> avoid_velocity;
  expr::Input<double> avoid_t0;
  // The arm's hand, wrist, elbow; the rod; the body's shoulder, pelvis, head.
  std::array<LowPass, 7> arm_velocity;
  std::array<expr::Vector3, 7> arm_previous{};
  bool arm_primed = false, rod_primed = false, body_primed = false;
  // The body's shoulder, pelvis and head where it was last seen, in {w} (a person's body moves
  // little during a handover): kept through the body tracker's dropouts.
  std::array<expr::Vector3, 3> body_last{};
  bool body_remembered = false;
  // The arm's hand, wrist and elbow where it was last seen, in the tracked rod's frame (the hand
  // holds the rod): carried with the rod through the arm tracker's dropouts.
  std::array<expr::Vector3, 3> arm_on_rod{};
  bool arm_remembered = false;
  // The person's hand and forearm as the rows last took them (known: their rows are on).
  std::array<expr::Capsule, 2> person_capsules{};
  std::array<bool, 2> person_known{};
  // The clearance of the robot's capsules and the fingers to the person's hand as last taken
  // (+inf: not known) [m]: the near-hand limit's (hand_clearance()).
  double near_hand = std::numeric_limits<double>::infinity();
  std::vector<int> person_hand_rows, person_forearm_rows, rod_rows;  // constraint indices
  std::vector<int> person_upper_arm_rows, person_torso_rows;         // constraint indices
  std::vector<int> person_distance_rows;  // the rows of person_hand_rows and person_forearm_rows
  bool person_hand_on = true, person_forearm_on = true, rod_on = true;
  bool held_rod_on = true;
  bool person_upper_arm_on = true, person_torso_on = true;

  // Perception.
  LowPass force_filter, moment_filter;
  ToolAcceleration tool_acceleration;
  LowPass intent_filter;    // tracked position for the intent decisions
  LowPass tracker_filter;   // tracked position the reach aims at
  LowPass object_velocity;  // tracker_filter's rate, low-passed; kept while the object is unseen
  TransferPointPredictor predictor;  // where the person's reach brings the object
  // The anticipated grasp: the hand's closure as the skill's commands drive it (0 open … 1
  // closed, at 1/closing_time per second).
  double closure = 0.0;
  double hand_switched_at = -1.0;  // when the anticipated grasp last changed the command [s]
  LoadMonitor load_monitor;
  DropDetector drop_detector;
  Sustained entering, leaving, withdrawn, steady, missed, pushing, pressing, pressing_beside,
      stalled, hand_gone, resisting;

  // State.
  State state = State::idle;
  bool holding = false;
  bool transferred = false;  // the load has transferred (mass estimated) in passing(receive)
  bool backing_off = false;  // retracting(empty) backs away from the rod first
  double back_off_until = 0.0;
  bool awaiting_open = false;       // retracting(empty) waits for the hand to open
  bool dropped = false;             // the object fell; cleared once it is lifted again
  bool awaiting_new_offer = false;  // after a passing timeout: until the object leaves
  bool reach_again = false;         // after backing off a push or a missed grasp: still offered
  // After a missed grasp: the back-off ends once the hand is clear of the rod.
  bool clear_ends_back_off = false;
  // After backing off a push or a missed grasp: the next reach's grasp slid along the rod away
  // from the held end (reach_search.slide_length) [m].
  double retry_slide = 0.0;
  // Intent: the object has been outside the workspace, or moved from where it was first seen.
  bool seen_outside = false;
  bool anchored = false;
  expr::Vector3 intent_anchor = expr::Vector3::Zero();  // [m] in {w}
  double watch_since = 0.0;     // the tracker first saw the object, or idle began [s]
  double dropped_lowest = 0.0;  // lowest height seen since the drop [m]
  double mass = 0.0;            // the object's mass in use [kg]
  double t_previous = 0.0;
  double phase_start = 0.0;
  double passing_since = 0.0;  // first entry into passing(receive) of this handover [s]
  double last_seen = 0.0;
  double retract_end = 0.0;
  double closed_at = 0.0;  // when the hand reported closed in passing(receive) [s]
  expr::Vector3 closed_position = expr::Vector3::Zero();      // the tool then [m] in {w}
  expr::Matrix3 closed_rotation = expr::Matrix3::Identity();  // ... and its orientation
  // Where the person's hand may hold the rod (avoidance.grip_near and grip_far below the grasp
  // along the tracked rod's axis) as the hand closed, in {tf} then [m]: the held rod turns with
  // the hand, and their hand with it.
  std::array<expr::Vector3, 2> closed_grips{expr::Vector3::Zero(), expr::Vector3::Zero()};
  // The tracked object's extent from the final approach (release.closing_watch_distance) until
  // the hand closed (its bounding box, in {w} [m]) and, once closed, the farthest it was from
  // where it then is [m]: the palm's push and the closing, which pulls the rod into the palm,
  // had already moved the person's hand that far.
  expr::Vector3 closing_low = expr::Vector3::Zero(), closing_high = expr::Vector3::Zero();
  double closing_spread = 0.0;
  double previous_height = 0.0;  // the tool's height the cycle before [m]
  double rise_rate = 0.0;        // its rate, low-passed [m/s]
  expr::Frame release_pose;      // the tool where the retraction with the object started
  expr::Vector3 capture_position = expr::Vector3::Zero();  // the passing target [m] in {w}
  double probe_t0 = -1.0;  // when the lift's probe started [s] (< 0: none under way)
  // The release check (release.check_*): when its leg started (< 0: none under way), and the
  // vertical load and the tool's height then [s], [N], [m]; the leg: down (sinking), then back up.
  double check_t0 = -1.0, check_load = 0.0, check_height = 0.0;
  bool check_rising = false;
  Eigen::VectorXd retract_target;
  // The retract configuration with the last joint turned by π (the rod upside down: the same
  // hold of a symmetric rod), when within the joint's limits; used when it is the shorter turn.
  Eigen::VectorXd retract_turned;
  bool has_retract_turned = false;
  bool retract_is_turned = false;
  // The tool's orientation in {w} at the retract configuration and at it turned.
  expr::Matrix3 retract_rotation = expr::Matrix3::Identity();
  expr::Matrix3 retract_turned_rotation = expr::Matrix3::Identity();
  expr::Matrix3 reach_start_rotation = expr::Matrix3::Identity();
  // The reaching trajectory as the skill drives it (the shaped approach): its start and goal, the
  // progress τ ∈ [0, 1] along it and its rate [1/s], the nominal duration [s].
  expr::Frame reach_from, reach_to;
  double reach_tau = 0.0, reach_rate = 1.0, reach_nominal = 1.0;
  // A stalled reach's search (reaching.search_*, slide_*): the goal this much deeper along the
  // approach than contact_depth, and the grasp point this far along the rod's axis (+z of {obj},
  // away from the held end) from the tracked one [m].
  double reach_search = 0.0, grasp_slide = 0.0;
  // The grasp's shift along the rod's axis away from its held end [m]: the stalled search's
  // grasp_slide, or finger_slide() when it is more.
  double grasp_shift = 0.0;
  bool reach_shaped = false;
  expr::Vector3 reach_direction = expr::Vector3::Zero();  // preferred approach [m], in {w}
  double reach_cone = 0.0;                                // [rad]
  std::unique_ptr<GraspChooser> chooser;  // the grasp choice (absent with grasp_choice.enabled off)
  // The sensor's bias, fixed in {tf} (it turns with the flange), from the last tare [N], [N·m].
  expr::Vector3 force_bias = expr::Vector3::Zero(), moment_bias = expr::Vector3::Zero();
  expr::Vector3 resist_reference = expr::Vector3::Zero();  // contact as the retraction started
  std::vector<Transition> transitions;
  std::size_t dropped_count = 0;
  SkillOutput output;

  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, double t) noexcept;
  const SkillOutput& step(const RobotState& in) noexcept;

 private:
  void enter(State to, Reason reason, double t) noexcept;
  void activate(int group) noexcept;
  void plan_reach(double t, const expr::Frame& tool, const expr::Frame& target,
                  const expr::Matrix3& R_obj, double depth, double cone, bool shaped) noexcept;
  expr::Frame reach_goal_for(const expr::Frame& object, double depth) const noexcept;
  bool choose_grasp(const expr::Frame& aim, const expr::Frame& tool, const TrackedArm& arm,
                    const Eigen::Ref<const Eigen::VectorXd>& q, bool fresh) noexcept;
  double approach_time(double standoff) const noexcept;
  expr::Vector3 setpoint(double tau) const noexcept;
  double path_speed(double tau) const noexcept;
  double progress_rate(double tau, double distance) const noexcept;
  double hand_clearance() const noexcept;
  void shape_reach(double t, double dt, const expr::Vector3& object,
                   const expr::Vector3& tool) noexcept;
  double grasp_offset(const expr::Vector3& grasp, const expr::Vector3& object,
                      const expr::Vector3& axis) const noexcept;
  bool person_rows_binding() const noexcept;
  double finger_clearance(const expr::Frame& goal, const expr::Vector3& shift) const noexcept;
  double finger_slide(const expr::Frame& aim) const noexcept;
  double time_to_contact(const expr::Frame& object, const expr::Vector3& tool,
                         double horizon) const noexcept;
  void start_passing(const expr::Frame& tool, Reason reason, double t) noexcept;
  void plan_joint(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                  const Eigen::VectorXd& goal) noexcept;
  void capture_passing_target(const expr::Frame& tool) noexcept;
  // Distance of p from the segment where the person held the rod as the hand closed
  // (closed_grips, in {tf}) [m], in {w}.
  double grip_distance(const expr::Frame& tool, const expr::Vector3& p) const noexcept;
  void start_back_off(const expr::Frame& tool, double t) noexcept;
  void miss_grasp(const expr::Frame& tool, double t) noexcept;
  void update_lift(double t, double dt, const expr::Vector3& load,
                   const expr::Frame& tool) noexcept;
  void go_idle(Reason reason, double t, const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;
  void update_avoidance(double t, double dt, const TrackedArm& arm, const TrackedBody& body,
                        const expr::Frame& aim, bool tracked) noexcept;
  // Switches the constraints `rows` on or off when `on` differs from `current` (updated).
  void switch_rows(const std::vector<int>& rows, bool on, bool& current) noexcept;
  void set_held_axis(const expr::Vector3& axis_in_tool) noexcept;
  void free_wrench(const expr::Frame& tool, double mass_held, expr::Vector3& force,
                   expr::Vector3& moment) const noexcept;
  void tare(const expr::Frame& tool, double mass_held, const expr::Vector3& force,
            const expr::Vector3& moment) noexcept;
};

// The wrench the wrist feels from what it carries at rest, holding `mass_held` [kg] at the grasp
// centre: the hand's weight (+m g along z of {w}, at its centre of mass `hand_com` in {tf}), the
// held object's weight, and the bias fixed in {tf}, in {w} [N], [N·m].
void HandoverSkill::Impl::free_wrench(const expr::Frame& tool, double mass_held,
                                      expr::Vector3& force, expr::Vector3& moment) const noexcept {
  const expr::Vector3 hand_weight = params.hand_mass * params.gravity * expr::Vector3::UnitZ();
  force = hand_weight + mass_held * params.gravity * expr::Vector3::UnitZ() + tool.R * force_bias;
  moment = (tool.R * params.hand_com).cross(hand_weight) + tool.R * moment_bias;
}

// Takes the bias from a wrench measured at rest holding `mass_held` [kg] (nobody touching).
void HandoverSkill::Impl::tare(const expr::Frame& tool, double mass_held,
                               const expr::Vector3& force, const expr::Vector3& moment) noexcept {
  const expr::Vector3 hand_weight = params.hand_mass * params.gravity * expr::Vector3::UnitZ();
  force_bias = tool.R.transpose() *
               (force - hand_weight - mass_held * params.gravity * expr::Vector3::UnitZ());
  moment_bias = tool.R.transpose() * (moment - (tool.R * params.hand_com).cross(hand_weight));
}

HandoverSkill::Impl::Impl(const model::RobotModel& r, const Parameters& p,
                          std::string_view tool_link_name, double dt)
    : robot(&r),
      params(p),
      spec(r),
      force_filter(p.filter_cutoff),
      moment_filter(p.filter_cutoff),
      intent_filter(p.intent_filter_cutoff),
      tracker_filter(p.tracker_filter_cutoff),
      object_velocity(kObstacleVelocityCutoff),
      predictor(p.prediction),
      load_monitor(p.release, p.gravity),
      drop_detector(p.drop) {
  params.validate();
  if (r.num_joints() != params.rest_configuration.size()) {
    throw Error("handover: the robot has " + std::to_string(r.num_joints()) +
                " joints, the parameters' configurations " +
                std::to_string(params.rest_configuration.size()));
  }
  const std::string_view tool_name =
      tool_link_name.empty() ? std::string_view(r.description().tool) : tool_link_name;
  tool_link = r.link_index(tool_name);
  const expr::FrameExpr tool = r.pose(tool_name);
  spec.add_group("reach", false);
  spec.add_group("pass", false);
  spec.add_group("retract", true);
  add_reaching(spec, tool, params.reaching, "reach");
  add_passing(spec, tool, params.passing, "pass");
  add_retracting(spec, params.retracting, "retract");
  AvoidanceConstraints avoidance;
  if (params.avoidance.enabled) avoidance = add_avoidance(spec, params.avoidance);
  controller = std::make_unique<control::Controller>(spec, control::ControllerSettings{.dt = dt});
  if (params.avoidance.enabled) {
    avoiding = true;
    avoid_hand_a = controller->input_vector(AvoidanceInputs::hand_a);
    avoid_hand_b = controller->input_vector(AvoidanceInputs::hand_b);
    avoid_forearm_a = controller->input_vector(AvoidanceInputs::forearm_a);
    avoid_forearm_b = controller->input_vector(AvoidanceInputs::forearm_b);
    for (const std::string& name : avoidance.person_hand) {
      person_hand_rows.push_back(controller->constraint(name));
      person_distance_rows.push_back(controller->row(name));
    }
    for (const std::string& name : avoidance.person_forearm) {
      person_forearm_rows.push_back(controller->constraint(name));
      person_distance_rows.push_back(controller->row(name));
    }
    for (const std::string& name : avoidance.person_upper_arm)
      person_upper_arm_rows.push_back(controller->constraint(name));
    for (const std::string& name : avoidance.person_torso)
      person_torso_rows.push_back(controller->constraint(name));
    avoid_rod_a = controller->input_vector(AvoidanceInputs::rod_a);
    avoid_rod_b = controller->input_vector(AvoidanceInputs::rod_b);
    if (params.avoidance.upper_arm) {
      avoid_upper_arm_a = controller->input_vector(AvoidanceInputs::upper_arm_a);
      avoid_upper_arm_b = controller->input_vector(AvoidanceInputs::upper_arm_b);
    }
    avoid_torso_a = controller->input_vector(AvoidanceInputs::torso_a);
    avoid_torso_b = controller->input_vector(AvoidanceInputs::torso_b);
    const char* points[] = {AvoidanceInputs::hand_a,      AvoidanceInputs::hand_b,
                            AvoidanceInputs::forearm_a,   AvoidanceInputs::forearm_b,
                            AvoidanceInputs::rod_a,       AvoidanceInputs::rod_b,
                            AvoidanceInputs::upper_arm_a, AvoidanceInputs::upper_arm_b,
                            AvoidanceInputs::torso_a,     AvoidanceInputs::torso_b};
    for (std::size_t i = 0; i < avoid_velocity.size(); ++i) {
      if ((i == 6 || i == 7) && !params.avoidance.upper_arm) continue;  // no upper-arm rows
      avoid_velocity[i] = controller->input_vector(AvoidanceInputs::velocity(points[i]));
    }
    avoid_t0 = controller->input_scalar(AvoidanceInputs::t0);
    for (LowPass& f : arm_velocity)
      f = LowPass(kObstacleVelocityCutoff);
    for (const std::string& name : avoidance.rod)
      rod_rows.push_back(controller->constraint(name));
    if (!avoidance.held_rod.empty()) {
      held_axis = controller->input_vector(AvoidanceInputs::held_axis);
      controller->set_input(held_axis, expr::Vector3::UnitZ());
      for (const std::string& name : avoidance.held_rod)
        held_rod_rows.push_back(controller->constraint(name));
      switch_rows(held_rod_rows, false, held_rod_on);
    }
  }
  reach_group = controller->group("reach");
  if (params.reaching.weight_axis_rotation > 0.0) axis_group = controller->group("reach.axis");
  pass_group = controller->group("pass");
  retract_group = controller->group("retract");

  reach_start = controller->input_frame(ReachingInputs::start);
  reach_goal = controller->input_frame(ReachingInputs::goal);
  reach_object = controller->input_rotation(ReachingInputs::object);
  reach_t0 = controller->input_scalar(ReachingInputs::t0);
  reach_duration = controller->input_scalar(ReachingInputs::duration);
  pass_position = controller->input_vector(PassingInputs::target_position);
  pass_rotation = controller->input_rotation(PassingInputs::target_rotation);
  pass_force = controller->input_vector(PassingInputs::force);
  pass_moment = controller->input_vector(PassingInputs::moment);
  pass_share = controller->input_scalar(PassingInputs::desired_share);
  for (int i = 0; i < r.num_joints(); ++i) {
    retract_start.push_back(controller->input_scalar(RetractingInputs::q_start(i)));
    retract_goal.push_back(controller->input_scalar(RetractingInputs::q_goal(i)));
  }
  retract_t0 = controller->input_scalar(RetractingInputs::t0);
  retract_duration = controller->input_scalar(RetractingInputs::duration);

  poses.resize(static_cast<std::size_t>(r.num_links()));
  for (const model::Capsule& c : r.collision_capsules())
    capsule_links.push_back(r.link_index(c.link));
  if (params.grasp_choice.enabled) {
    chooser = std::make_unique<GraspChooser>(r, tool_link, params.grasp_choice);
  }
  {
    const int last = r.num_joints() - 1;
    const double lower = r.position_lower()[last], upper = r.position_upper()[last];
    retract_turned = params.retract_configuration;
    const double q = retract_turned[last];
    retract_turned[last] =
        q + std::numbers::pi <= upper ? q + std::numbers::pi : q - std::numbers::pi;
    has_retract_turned = retract_turned[last] >= lower && retract_turned[last] <= upper;
    r.forward_kinematics(params.retract_configuration, poses);
    retract_rotation = poses[static_cast<std::size_t>(tool_link)].R;
    r.forward_kinematics(retract_turned, poses);
    retract_turned_rotation = poses[static_cast<std::size_t>(tool_link)].R;
  }
  transitions.reserve(kTransitionCapacity);
  retract_target = Eigen::VectorXd::Zero(r.num_joints());
  output.joint_velocity = Eigen::VectorXd::Zero(r.num_joints());
  controller->set_input(reach_duration, 1.0);
  controller->set_input(retract_duration, 1.0);
  update_avoidance(0.0, 0.0, TrackedArm{}, TrackedBody{}, expr::Frame{}, false);
}

// The person as the avoidance rows see them: the tracked arm's hand (hand centre → wrist) and
// forearm (wrist → elbow); while the arm is lost after it was seen, the arm as last seen, carried
// with the tracked rod; without a tracked arm, the hand on the tracked rod's axis between
// grip_near and grip_far below the grasp, and no forearm; with neither, no person rows. The rod:
// its axis from grip_far below to rod_top above the tracked grasp, while it is tracked.
void HandoverSkill::Impl::update_avoidance(double t, double dt, const TrackedArm& arm,
                                           const TrackedBody& body, const expr::Frame& aim,
                                           bool tracked) noexcept {
  if (!avoiding) return;
  const bool arm_seen =
      arm.valid && arm.hand.allFinite() && arm.wrist.allFinite() && arm.elbow.allFinite();
  // The rod's held end stands for the person's hand only while the robot does not hold the rod
  // (held, it moves with the robot's hand). While both hold it, the person's hand and forearm
  // move with the robot's hand through the rod: their distance is the grasp's, and rows fed
  // their velocity read the lift carrying them as the arm approaching — they moved the robot's
  // hand away from it, pulling the rod from the person (`workspace-0716`: the hand's rows, up
  // 2.3 cm in 0.9 s; `random-0609`: the forearm's, 1.5 cm back along the approach; docs/
  // handover.md, "The anticipated grasp"): both off until the robot retracts.
  const bool joined = holding && state == State::passing_receive;
  // While the arm tracker has lost the arm (a dropout of any of its three points, the robot's
  // hand in the line of sight), the arm stays where it was last seen on the rod the person holds.
  // The rod's held end with the generic grip (below) lies along the rod's axis, while the hand
  // reaches across it to the wrist, and the forearm's rows went off: in `workspace-0016`, `-0337`
  // and `-0856` the reaching hand touched the person's hand or forearm 0.06–0.25 s into such a
  // dropout.
  if (arm_seen && tracked) {
    const std::array<expr::Vector3, 3> points{arm.hand, arm.wrist, arm.elbow};
    for (std::size_t i = 0; i < points.size(); ++i)
      arm_on_rod[i] = aim.R.transpose() * (points[i] - aim.p);
    arm_remembered = true;
  }
  const bool carried = !arm_seen && tracked && arm_remembered && !holding;
  const bool hand_on = ((arm_seen || carried) && !joined) || (tracked && !holding);
  const bool forearm_on = (arm_seen || carried) && !joined;
  // Velocities: backward differences of the tracked points, low-passed (zero until primed).
  const auto velocity = [&](std::size_t i, const expr::Vector3& p, bool primed) {
    if (primed && dt > 0.0) arm_velocity[i].update((p - arm_previous[i]) / dt, dt);
    if (!primed) arm_velocity[i].reset(expr::Vector3::Zero());
    arm_previous[i] = p;
    return arm_velocity[i].value();
  };
  controller->set_input(avoid_t0, t);
  if (arm_seen) {
    const expr::Vector3 v_hand = velocity(0, arm.hand, arm_primed);
    const expr::Vector3 v_wrist = velocity(1, arm.wrist, arm_primed);
    const expr::Vector3 v_elbow = velocity(2, arm.elbow, arm_primed);
    arm_primed = true;
    controller->set_input(avoid_hand_a, arm.hand);
    controller->set_input(avoid_hand_b, arm.wrist);
    controller->set_input(avoid_forearm_a, arm.wrist);
    controller->set_input(avoid_forearm_b, arm.elbow);
    controller->set_input(avoid_velocity[0], v_hand);
    controller->set_input(avoid_velocity[1], v_wrist);
    controller->set_input(avoid_velocity[2], v_wrist);
    controller->set_input(avoid_velocity[3], v_elbow);
    if (params.avoidance.upper_arm) controller->set_input(avoid_velocity[6], v_elbow);
  } else {
    arm_primed = false;
  }
  const expr::Vector3 axis = aim.R.col(2);
  const AvoidanceParameters& a = params.avoidance;
  const expr::Vector3 v_rod = tracked ? velocity(3, aim.p, rod_primed) : expr::Vector3::Zero();
  rod_primed = tracked;
  const double hand_r = a.person_hand_radius, forearm_r = a.person_forearm_radius;
  if (arm_seen) {
    person_capsules = {expr::Capsule{arm.hand, arm.wrist, hand_r},
                       expr::Capsule{arm.wrist, arm.elbow, forearm_r}};
  } else if (carried) {
    const auto on_rod = [&](std::size_t i) { return expr::Vector3(aim.p + aim.R * arm_on_rod[i]); };
    person_capsules = {expr::Capsule{on_rod(0), on_rod(1), hand_r},
                       expr::Capsule{on_rod(1), on_rod(2), forearm_r}};
    controller->set_input(avoid_hand_a, person_capsules[0].a);
    controller->set_input(avoid_hand_b, person_capsules[0].b);
    controller->set_input(avoid_forearm_a, person_capsules[1].a);
    controller->set_input(avoid_forearm_b, person_capsules[1].b);
    for (std::size_t i = 0; i < 4; ++i)
      controller->set_input(avoid_velocity[i], v_rod);
    if (params.avoidance.upper_arm) controller->set_input(avoid_velocity[6], v_rod);
  } else if (tracked) {
    person_capsules[0] = {aim.p - a.grip_near * axis, aim.p - a.grip_far * axis, hand_r};
    controller->set_input(avoid_hand_a, person_capsules[0].a);
    controller->set_input(avoid_hand_b, person_capsules[0].b);
    for (std::size_t i = 0; i < 2; ++i)
      controller->set_input(avoid_velocity[i], v_rod);
  }
  person_known = {hand_on, forearm_on};
  if (tracked) {
    controller->set_input(avoid_rod_a, expr::Vector3(aim.p - a.grip_far * axis));
    controller->set_input(avoid_rod_b, expr::Vector3(aim.p + a.rod_top * axis));
    controller->set_input(avoid_velocity[4], v_rod);
    controller->set_input(avoid_velocity[5], v_rod);
  }
  // A held rod moves with the hand; its true length is not known, and the rows would hold the
  // retraction back on the longest rod's.
  const bool rod = tracked && !holding;
  switch_rows(rod_rows, rod, rod_on);
  switch_rows(person_hand_rows, hand_on, person_hand_on);
  switch_rows(person_forearm_rows, forearm_on, person_forearm_on);
  // The body: the upper arm from the elbow as the forearm's rows take it (off with them) to the
  // tracked shoulder, and the torso from the pelvis to the head, each where last seen through a
  // dropout (still). The torso stays on while both hold the rod and while the robot retracts
  // with it: it does not move with the robot's hand (`workspace-0933` with the shaped approach,
  // the hand retracting with the rod into the chest of a person standing 0.2 m from the base's
  // axis, before the body was tracked).
  const bool body_seen =
      body.valid && body.shoulder.allFinite() && body.pelvis.allFinite() && body.head.allFinite();
  if (body_seen) {
    const std::array<expr::Vector3, 3> points{body.shoulder, body.pelvis, body.head};
    for (std::size_t i = 0; i < points.size(); ++i) {
      body_last[i] = points[i];
      if (i == 0 && !params.avoidance.upper_arm) continue;  // the shoulder: no rows read it
      controller->set_input(avoid_velocity[7 + i], velocity(4 + i, points[i], body_primed));
    }
    body_primed = body_remembered = true;
  } else if (body_primed) {
    body_primed = false;
    for (std::size_t i = params.avoidance.upper_arm ? 7 : 8; i < 10; ++i)
      controller->set_input(avoid_velocity[i], expr::Vector3::Zero());
  }
  const bool upper_arm_on = params.avoidance.upper_arm && body_remembered && forearm_on;
  const bool torso_on = body_remembered;
  if (upper_arm_on) {
    controller->set_input(avoid_upper_arm_a, person_capsules[1].b);
    controller->set_input(avoid_upper_arm_b, body_last[0]);
  }
  if (torso_on) {
    controller->set_input(avoid_torso_a, body_last[1]);
    controller->set_input(avoid_torso_b, body_last[2]);
  }
  switch_rows(person_upper_arm_rows, upper_arm_on, person_upper_arm_on);
  switch_rows(person_torso_rows, torso_on, person_torso_on);
}

void HandoverSkill::Impl::switch_rows(const std::vector<int>& rows, bool on,
                                      bool& current) noexcept {
  if (on == current) return;
  for (const int c : rows)
    controller->set_constraint_active(c, on);
  current = on;
}

// The rod's axis in {tf} as the robot starts to carry it alone (the rows avoid.held_rod.table.*
// keep its ends above the table while it retracts with it).
void HandoverSkill::Impl::set_held_axis(const expr::Vector3& axis_in_tool) noexcept {
  if (!held_rod_rows.empty()) controller->set_input(held_axis, axis_in_tool);
}

void HandoverSkill::Impl::activate(int group) noexcept {
  controller->set_group_active(reach_group, group == reach_group);
  // The axis rotation is tracked when reaching for the rod; presenting leaves it free (eq. 7–8).
  if (axis_group >= 0) {
    controller->set_group_active(axis_group, group == reach_group && state == State::reaching);
  }
  controller->set_group_active(pass_group, group == pass_group);
  controller->set_group_active(retract_group, group == retract_group);
  switch_rows(held_rod_rows, group == retract_group && state == State::retracting_full,
              held_rod_on);
}

void HandoverSkill::Impl::reset(const Eigen::Ref<const Eigen::VectorXd>& q, double t) noexcept {
  controller->reset();
  state = State::idle;
  holding = false;
  transferred = false;
  awaiting_open = false;
  backing_off = false;
  dropped = false;
  awaiting_new_offer = false;
  reach_again = clear_ends_back_off = false;
  retry_slide = 0.0;
  seen_outside = false;
  anchored = false;
  watch_since = t;
  mass = params.object_mass;
  force_filter.reset();
  moment_filter.reset();
  tool_acceleration.reset();
  closure = 0.0;
  hand_switched_at = -1.0;
  intent_filter.reset();
  tracker_filter.reset();
  object_velocity.reset();
  predictor.reset();
  drop_detector.reset();
  entering.reset();
  leaving.reset();
  withdrawn.reset();
  pushing.reset();
  pressing.reset();
  pressing_beside.reset();
  arm_primed = rod_primed = body_primed = false;
  arm_remembered = body_remembered = false;
  t_previous = t;
  phase_start = t;
  passing_since = t;
  last_seen = t;
  transitions.clear();
  dropped_count = 0;
  output = SkillOutput{};
  output.joint_velocity = Eigen::VectorXd::Zero(robot->num_joints());
  // Idle at the start: hold the current configuration.
  retract_target = q;
  retract_is_turned = false;
  plan_joint(t, q, retract_target);
  activate(retract_group);
}

void HandoverSkill::Impl::enter(State to, Reason reason, double t) noexcept {
  if (transitions.size() < transitions.capacity()) {
    transitions.push_back({t, state, to, reason});
  } else {
    ++dropped_count;
  }
  state = to;
  phase_start = t;
}

// The end of a reach: the member of the rod's symmetric family closest to the tool's orientation
// when the reach started whose approach direction is within the cone around the direction of
// travel, `depth` past the rod's axis along that approach direction (x of {tf}).
// Reaching for an offer with the grasp choice on, the chosen grasp (grasp_choice.hpp) instead.
expr::Frame HandoverSkill::Impl::reach_goal_for(const expr::Frame& object,
                                                double depth) const noexcept {
  expr::Frame goal{
      chooser && chooser->has_choice() && state == State::reaching
          ? chooser->goal_rotation(object.R)
          : closest_symmetric_rotation(object.R, reach_start_rotation, reach_direction, reach_cone),
      object.p};
  goal.p += depth * goal.R.col(0);
  return goal;
}

// The grasp choice for the offer at `aim` (`fresh`: a new reach, no choice held) from what the
// skill knows of the person (the tracked arm, else the rod's held end) and of the rod (its axis
// as the avoidance rows take it). Returns whether the choice changed.
bool HandoverSkill::Impl::choose_grasp(const expr::Frame& aim, const expr::Frame& tool,
                                       const TrackedArm& arm,
                                       const Eigen::Ref<const Eigen::VectorXd>& q,
                                       bool fresh) noexcept {
  if (!chooser) return false;
  if (fresh) chooser->reset();
  // Without a valid measurement of q (or of the rod), the approach-cone rule.
  if (q.size() != robot->num_joints() || !q.allFinite() || !aim.p.allFinite() ||
      !aim.R.allFinite()) {
    return false;
  }
  const AvoidanceParameters& a = params.avoidance;
  const expr::Vector3 axis = aim.R.col(2);
  GraspScene scene;
  scene.object = aim;
  scene.tool = tool;
  scene.depth = params.reach_contact_depth;
  scene.standoff = params.reaching.standoff;
  scene.rod_a = aim.p - a.grip_far * axis;
  scene.rod_b = aim.p + a.rod_top * axis;
  scene.rod_radius = a.rod_radius;
  const bool arm_seen =
      arm.valid && arm.hand.allFinite() && arm.wrist.allFinite() && arm.elbow.allFinite();
  scene.person_direction = true;
  if (arm_seen) {
    scene.hand_a = arm.hand;
    scene.hand_b = arm.wrist;
    scene.forearm = true;
    scene.forearm_a = arm.wrist;
    scene.forearm_b = arm.elbow;
    scene.forearm_radius = a.person_forearm_radius;
    scene.towards_person = arm.elbow;
  } else {
    scene.hand_a = aim.p - a.grip_near * axis;
    scene.hand_b = aim.p - a.grip_far * axis;
    // The person stands beyond the offer, away from the robot's base axis.
    scene.towards_person = aim.p + expr::Vector3(aim.p.x(), aim.p.y(), 0.0);
  }
  scene.hand_radius = a.person_hand_radius;
  scene.preferred = closest_symmetric_rotation(aim.R, tool.R, expr::Vector3(aim.p - tool.p),
                                               params.reaching.approach_cone);
  return chooser->choose(scene, q);
}

// The shortest reach whose final straight approach (approach_share of the duration, over the
// standoff) keeps to the mean approach speed [s].
double HandoverSkill::Impl::approach_time(double standoff) const noexcept {
  if (standoff <= 0.0) return 0.0;
  return standoff / (params.reaching.approach_share * params.reach_approach_speed);
}

void HandoverSkill::Impl::plan_reach(double t, const expr::Frame& tool, const expr::Frame& target,
                                     const expr::Matrix3& R_obj, double depth, double cone,
                                     bool shaped) noexcept {
  reach_start_rotation = tool.R;
  reach_direction = target.p - tool.p;
  reach_cone = cone;
  const expr::Frame goal = reach_goal_for(expr::Frame{R_obj, target.p}, depth);
  const double standoff = params.reaching.standoff;
  const double distance = (goal.p - standoff * goal.R.col(0) - tool.p).norm() + standoff;
  reach_from = tool;
  reach_to = goal;
  reach_shaped = shaped;
  reach_tau = 0.0;
  reach_search = grasp_slide = grasp_shift = 0.0;
  stalled.reset();
  // Shaped, the proximity limit replaces the standoff's approach time (shape_reach()).
  reach_nominal =
      shaped ? std::max(params.approach.min_duration, distance / params.approach.mean_speed)
             : std::max({params.reach_min_duration, distance / params.reach_speed,
                         approach_time(standoff)});
  reach_rate = 1.0 / reach_nominal;
  controller->set_input(reach_start, tool);
  controller->set_input(reach_goal, goal);
  controller->set_input(reach_object, R_obj);
  controller->set_input(reach_t0, t);
  controller->set_input(reach_duration, reach_nominal);
}

// The set point of add_reaching's trajectory at progress τ (phases.cpp: with a standoff, to the
// pre-grasp point in the first 1 − approach_share, then along the goal's approach direction) [m].
expr::Vector3 HandoverSkill::Impl::setpoint(double tau) const noexcept {
  const ReachingParameters& r = params.reaching;
  if (r.standoff > 0.0) {
    const double share = r.approach_share;
    const expr::Vector3 approach = r.standoff * reach_to.R.col(0);
    const double s1 = profile_value(r.profile, tau / (1.0 - share));
    const double s2 = profile_value(r.profile, (tau - (1.0 - share)) / share);
    return reach_from.p + s1 * (reach_to.p - approach - reach_from.p) + s2 * approach;
  }
  return reach_from.p + profile_value(r.profile, tau) * (reach_to.p - reach_from.p);
}

// |dp/dτ| of the set point [m].
double HandoverSkill::Impl::path_speed(double tau) const noexcept {
  const ReachingParameters& r = params.reaching;
  if (r.standoff > 0.0) {
    const double share = r.approach_share;
    const expr::Vector3 approach = r.standoff * reach_to.R.col(0);
    const double d1 = profile_slope(r.profile, tau / (1.0 - share)) / (1.0 - share);
    const double d2 = profile_slope(r.profile, (tau - (1.0 - share)) / share) / share;
    return (d1 * (reach_to.p - approach - reach_from.p) + d2 * approach).norm();
  }
  return profile_slope(r.profile, tau) * (reach_to.p - reach_from.p).norm();
}

// dτ/dt: the nominal 1/duration, or slower where the set point would move faster than the
// proximity limits: at `distance` [m] from the object, and at the robot's clearance to the
// person's hand (near_hand) [1/s].
double HandoverSkill::Impl::progress_rate(double tau, double distance) const noexcept {
  const double nominal = 1.0 / reach_nominal;
  const double g = path_speed(tau);
  const double hand = params.approach.limit_near_hand(near_hand);
  const double v = reach_shaped ? std::min(params.approach.limit(distance), hand) : hand;
  return g * nominal > v ? v / g : nominal;
}

// The smallest clearance of the robot's collision capsules and the fingers (at the present
// closure) to the person's hand as the rows take it, at the configuration of `poses` [m]
// (+inf while the hand is not known).
double HandoverSkill::Impl::hand_clearance() const noexcept {
  if (!person_known[0]) return std::numeric_limits<double>::infinity();
  const expr::Capsule& hand = person_capsules[0];
  double clearance = std::numeric_limits<double>::infinity();
  const auto& capsules = robot->collision_capsules();
  for (std::size_t k = 0; k < capsules.size(); ++k) {
    const expr::Frame& pose = poses[static_cast<std::size_t>(capsule_links[k])];
    const expr::Capsule c{pose.R * capsules[k].a + pose.p, pose.R * capsules[k].b + pose.p,
                          capsules[k].radius};
    clearance = std::min(clearance, expr::capsule_distance(c, hand));
  }
  for (const expr::Capsule& finger :
       finger_capsules(params.grasp, poses[static_cast<std::size_t>(tool_link)], closure)) {
    clearance = std::min(clearance, expr::capsule_distance(finger, hand));
  }
  return clearance;
}

// The shaped approach, and the default one with approach.hand_limit (a bound on the reaching
// dynamics, docs/handover.md): the progress τ advances at progress_rate(), and the trajectory's t0
// and duration inputs are set so that the spec's set point is at τ now and moves at dτ/dt = rate
// (its velocity feed-forward ∂p/∂t is the slowed one).
void HandoverSkill::Impl::shape_reach(double t, double dt, const expr::Vector3& object,
                                      const expr::Vector3& tool) noexcept {
  if (dt > 0.0) reach_tau = std::min(reach_tau + reach_rate * dt, 1.0);
  if (!reach_shaped && !params.approach.hand_limit) return;  // the nominal timing, followed
  near_hand = hand_clearance();
  // The distance to the object limits the shaped approach only (progress_rate()).
  const double distance =
      reach_shaped ? std::min((setpoint(reach_tau) - object).norm(), (tool - object).norm()) : 0.0;
  reach_rate = std::max(progress_rate(reach_tau, distance), 1e-6);
  const double duration = 1.0 / reach_rate;
  controller->set_input(reach_t0, t - reach_tau * duration);
  controller->set_input(reach_duration, duration);
}

// How far the grasp centre `grasp` is from taking the rod whose tracked grasp point is `object`
// and axis `axis` (unit, in {w}): its distance to the axis, with the offset along the axis counted
// only beyond grasp.axial_tolerance [m].
double HandoverSkill::Impl::grasp_offset(const expr::Vector3& grasp, const expr::Vector3& object,
                                         const expr::Vector3& axis) const noexcept {
  const expr::Vector3 r = grasp - object;
  const double along = r.dot(axis);
  const double beyond = std::max(std::abs(along) - params.grasp.axial_tolerance, 0.0);
  return std::hypot((r - along * axis).norm(), beyond);
}

// Whether a robot–person distance row held the last cycle's motion at its distance kept: taking
// part, within kBindingMargin of avoidance.safe_distance.
bool HandoverSkill::Impl::person_rows_binding() const noexcept {
  const control::Diagnostics& d = controller->diagnostics();
  if (d.error.empty()) return false;
  for (const int row : person_distance_rows) {
    const auto i = static_cast<std::size_t>(row);
    if (d.row_active[i] && d.error[i] <= params.avoidance.safe_distance + kBindingMargin) {
      return true;
    }
  }
  return false;
}

// The smallest clearance between the fingers, pre-shaped (open when the hand closes on contact)
// about the tool at the reach's goal `goal` moved by `shift` [m] in {w} (their line
// grasp.finger_ahead in front of it), and the person's hand and forearm as the rows take them,
// less safe_distance [m] (+inf with neither known).
double HandoverSkill::Impl::finger_clearance(const expr::Frame& goal,
                                             const expr::Vector3& shift) const noexcept {
  const GraspParameters& g = params.grasp;
  const double shaped = g.anticipate ? g.entry_closure(params.avoidance.rod_radius, 0.0) : 0.0;
  double clearance = std::numeric_limits<double>::infinity();
  for (const expr::Capsule& finger : finger_capsules(g, {goal.R, goal.p + shift}, shaped)) {
    for (std::size_t i = 0; i < person_capsules.size(); ++i) {
      if (person_known[i]) {
        clearance = std::min(clearance, expr::capsule_distance(finger, person_capsules[i]));
      }
    }
  }
  return clearance - params.avoidance.safe_distance;
}

// The shift of the grasp along the tracked rod's axis away from its held end, in [0,
// reach_search.slide_length] [m], that keeps the fingers about the grasp safe_distance from the
// person's hand and forearm: the robot's capsules keep it by their rows, the fingers have none
// (docs/handover.md, "The fingers get no rows"), and they reach finger_half_length along the rod
// towards the hand that holds it. Without it, 14 of 200 `workspace` offers in the MuJoCo world
// ended with a finger touching the person's hand or forearm as the palm arrived, 13 of them where
// the person held the rod less than 12.5 cm below the grasp. A few secant steps: the clearance
// grows about one for one with the shift for a hand below the grasp.
double HandoverSkill::Impl::finger_slide(const expr::Frame& aim) const noexcept {
  const expr::Frame goal = reach_goal_for(aim, params.reach_contact_depth + reach_search);
  const expr::Vector3 axis = aim.R.col(2);
  const double most = params.reach_search.slide_length;
  double shift = 0.0;
  for (int k = 0; k < kFingerSlideSteps; ++k) {
    const double c = finger_clearance(goal, shift * axis);
    if (!(c < 0.0) || shift >= most) break;  // clear, or NaN (a bad input): no further shift
    shift = std::min(shift - c, most);
  }
  return shift;
}

// The predicted time until the palm reaches the object — the tool within capture_distance of its
// axis (grasp_offset()) [s] (at most a little beyond `horizon`): the set point's progress
// integrated as shape_reach() drives it (near the person the proximity limit binds), in steps of
// kPredictionStep, with the tool's present lag behind it (a tool held back by the avoidance rows or
// a joint limit lags its set point, and arrives later).
double HandoverSkill::Impl::time_to_contact(const expr::Frame& object, const expr::Vector3& tool,
                                            double horizon) const noexcept {
  const expr::Vector3 axis = object.R.col(2);
  if (grasp_offset(tool, object.p, axis) <= params.grasp.capture_distance) return 0.0;
  // The tool's lag behind the set point: it keeps it while the set point moves, and it decays at
  // the reaching gain once the set point has stopped.
  const expr::Vector3 lag = tool - setpoint(reach_tau);
  const double decay = std::exp(-params.reaching.gain_translation * kPredictionStep);
  double tau = reach_tau, elapsed = 0.0, share = 1.0;
  for (;;) {
    const expr::Vector3 p = setpoint(tau);
    const expr::Vector3 at = p + share * lag;
    if (grasp_offset(at, object.p, axis) <= params.grasp.capture_distance) break;
    if (elapsed > horizon) return horizon + kPredictionStep;
    // The proximity limit's distance, as shape_reach() takes it.
    const double limiting = std::min((at - object.p).norm(), (p - object.p).norm());
    tau = std::min(tau + progress_rate(tau, limiting) * kPredictionStep, 1.0);
    if (tau >= 1.0) share *= decay;
    elapsed += kPredictionStep;
  }
  return elapsed;
}

// Backing away from the rod along the approach direction (x of {tf}) with the passing
// admittance (its target moved back), for kBackOffTime, before the retraction to rest.
void HandoverSkill::Impl::start_back_off(const expr::Frame& tool, double t) noexcept {
  backing_off = true;
  back_off_until = t + kBackOffTime;
  expr::Frame away = tool;
  away.p -= 2.0 * params.reaching.standoff * tool.R.col(0);
  capture_passing_target(away);
}

// The hand closed without the object in its palm: it opens where it is (closed beside the rod,
// its fingers may hold the rod the person holds: moving away at once pulled the person's hand
// 2 cm with 14.5 N in the physics world, `workspace-0011` with the shaped approach), backs away
// along the approach once it is open until it is clear of the rod, and reaches again from idle
// (the object is still offered) with the grasp slid along the rod, as after a push: a retry from
// where the miss happened repeated it (`workspace-0462`: three misses alike).
void HandoverSkill::Impl::miss_grasp(const expr::Frame& tool, double t) noexcept {
  enter(State::retracting_empty, Reason::missed_grasp, t);
  output.hand = HandCommand::open;
  holding = false;
  capture_passing_target(tool);
  activate(pass_group);
  awaiting_open = true;
  reach_again = clear_ends_back_off = true;
  retry_slide = params.reach_search.slide_length;
}

// Contact (or a grasp closed ahead of it): passing(receive) holds the tool where it is.
void HandoverSkill::Impl::start_passing(const expr::Frame& tool, Reason reason, double t) noexcept {
  enter(State::passing_receive, reason, t);
  passing_since = t;
  transferred = false;
  mass = params.object_mass;
  withdrawn.reset();
  missed.reset();
  hand_gone.reset();
  closing_spread = 0.0;
  capture_passing_target(tool);
  activate(pass_group);
  output.hand = HandCommand::close;
}

void HandoverSkill::Impl::plan_joint(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                                     const Eigen::VectorXd& goal) noexcept {
  double duration = params.retract_min_duration;
  const int last = static_cast<int>(q.size()) - 1;
  for (int i = 0; i < q.size(); ++i) {
    controller->set_input(retract_start[static_cast<std::size_t>(i)], q[i]);
    controller->set_input(retract_goal[static_cast<std::size_t>(i)], goal[i]);
    const double speed = i == last ? params.retract_wrist_speed : params.retract_speed;
    duration = std::max(duration, std::abs(goal[i] - q[i]) / speed);
  }
  controller->set_input(retract_t0, t);
  controller->set_input(retract_duration, duration);
  retract_target = goal;
  retract_end = t + duration;
}

double HandoverSkill::Impl::grip_distance(const expr::Frame& tool,
                                          const expr::Vector3& p) const noexcept {
  const expr::Vector3 a = tool.p + tool.R * closed_grips[0];
  const expr::Vector3 b = tool.p + tool.R * closed_grips[1];
  return (p - (a + expr::closest_on_segment(a, b, p) * (b - a))).norm();
}

void HandoverSkill::Impl::capture_passing_target(const expr::Frame& tool) noexcept {
  capture_position = tool.p;
  probe_t0 = -1.0;
  check_t0 = -1.0;
  controller->set_input(pass_position, tool.p);
  controller->set_input(pass_rotation, tool.R);
}

// The lift: until the load has transferred, the weight the robot expects to carry grows at
// `release.lift_rate`, so the robot takes more and more of the load (a person lets go once they
// carry little enough: a heavy object needs the robot to carry most of it), while the hand's rise
// from where it closed, predicted `lift_lead` ahead, stays below `lift_rise`: a person holding
// on is a spring, and the robot never lifts their hand farther than that. Above it the expected
// weight shrinks again. A free object under a growing expected weight rises with a steady load:
// the load has transferred, and its weight is the estimate. A hand that has not moved for
// `probe_time` (at the rise limit, or a free object that balances the expected weight) tells
// nothing about who holds it: the probe lowers the passing target by `probe_lift` and raises it
// back over `probe_duration` (towards where the hand closed, never away from the person). A free
// object follows with a steady load (transferred); a person holding on is a spring that keeps the
// hand back and whose load changes with it (held), and their hand moves by less than probe_lift
// and back.
void HandoverSkill::Impl::update_lift(double t, double dt, const expr::Vector3& load,
                                      const expr::Frame& tool) noexcept {
  const double tool_height = tool.p.z();
  if (dt > 0.0) {
    const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * params.filter_cutoff * dt);
    rise_rate += alpha * ((tool_height - previous_height) / dt - rise_rate);
  }
  previous_height = tool_height;
  if (t - closed_at < params.load_time || !(dt > 0.0)) return;
  const ReleaseParameters& r = params.release;
  // How far the hand has moved the person's hand from where both began to hold the object: the
  // farthest a point of the rod between the grasp and the person's farthest grip moved since the
  // hand closed (up, sideways as the admittance yields to the person's pull or the wrench model's
  // error, and turned with the hand: a point's displacement is convex along the rod, so the
  // farthest is an end), plus how far the closing had moved the rod.
  const expr::Vector3 shift = tool.p - closed_position;
  const expr::Matrix3 turn = tool.R - closed_rotation;
  double moved = shift.norm();
  for (const expr::Vector3& grip : closed_grips)
    moved = std::max(moved, (shift + turn * grip).norm());
  const double rise = moved + closing_spread;
  const double ceiling = r.probe_load / params.gravity;
  if (probe_t0 >= 0.0 && t - probe_t0 >= r.probe_duration) {
    probe_t0 = -1.0;
    steady.reset();
  }
  if (probe_t0 < 0.0 && r.probe_lift > 0.0 &&
      steady.update(load_monitor.still(), t, r.probe_time)) {
    probe_t0 = t;
  }
  const double s =
      probe_t0 >= 0.0 ? std::sin(std::numbers::pi * (t - probe_t0) / r.probe_duration) : 0.0;
  controller->set_input(
      pass_position,
      expr::Vector3(capture_position - r.probe_lift * s * s * expr::Vector3::UnitZ()));
  if (rise + std::max(rise_rate, 0.0) * r.lift_lead < r.lift_rise && load.z() < r.probe_load) {
    mass = std::min(mass + r.lift_rate * dt, ceiling);
  } else if (rise > r.lift_rise) {
    mass = std::max(mass - r.lift_rate * dt, 0.0);
  }
}

void HandoverSkill::Impl::go_idle(Reason reason, double t,
                                  const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  enter(State::idle, reason, t);
  output.hand = HandCommand::open;
  holding = false;
  entering.reset();
  pushing.reset();
  pressing.reset();
  pressing_beside.reset();
  stalled.reset();
  reach_search = grasp_slide = grasp_shift = 0.0;
  seen_outside = false;
  anchored = false;
  watch_since = t;
  plan_joint(t, q, params.rest_configuration);
  activate(retract_group);
}

const SkillOutput& HandoverSkill::Impl::step(const RobotState& in) noexcept {
  const double t = in.time;
  const double dt = t - t_previous;
  if (in.q.size() == robot->num_joints() && in.q.allFinite()) {
    robot->forward_kinematics(in.q, poses);
  }
  const expr::Frame& tool = poses[static_cast<std::size_t>(tool_link)];
  // The wrench less the inertial force of what the wrist carries (the hand, and the object once
  // held): the weights are tared, the inertia is predicted from the tool's acceleration.
  const double carried = params.hand_mass + (holding ? mass : 0.0);
  force_filter.update(in.wrench.force - carried * tool_acceleration.update(t, tool.p), dt);
  // The hand's closure as the last command drives it (the anticipated grasp's timing; the hand's
  // reported open and closed states correct it).
  if (in.hand == HandState::open) {
    closure = 0.0;
  } else if (in.hand == HandState::closed) {
    closure = 1.0;
  } else if (dt > 0.0 && output.hand != HandCommand::hold) {
    const double rate = (output.hand == HandCommand::close ? dt : -dt) / params.grasp.closing_time;
    closure = std::clamp(closure + rate, 0.0, 1.0);
  }
  moment_filter.update(in.wrench.moment, dt);
  const bool seen = in.object.valid && in.object.pose.p.allFinite();
  if (seen) {
    if (!intent_filter.primed()) watch_since = t;
    intent_filter.update(in.object.pose.p, t - last_seen);
    const bool aimed = tracker_filter.primed();
    const expr::Vector3 aimed_at = tracker_filter.value();
    tracker_filter.update(in.object.pose.p, t - last_seen);
    if (aimed && t > last_seen) {
      object_velocity.update((tracker_filter.value() - aimed_at) / (t - last_seen), t - last_seen);
    } else {
      object_velocity.reset(expr::Vector3::Zero());
    }
    last_seen = t;
  }
  drop_detector.update(t, in.object.pose.p, seen);
  // The reach's aim leads the tracked object towards where the person's reach brings it; the
  // grip is the person's tracked hand, else the middle of the rod's held end.
  expr::Vector3 lead = expr::Vector3::Zero();
  if (params.prediction.enabled) {
    const double held_end = 0.5 * (params.avoidance.grip_near + params.avoidance.grip_far);
    lead = predictor.update(
        t, in.object.pose,
        in.person_hand.valid ? in.person_hand.pose.p
                             : expr::Vector3(in.object.pose.p - held_end * in.object.pose.R.col(2)),
        seen);
  }
  output.aim_lead = lead;
  t_previous = t;
  const expr::Vector3& force_filtered = force_filter.value();
  const expr::Vector3& moment_filtered = moment_filter.value();
  // The tracked object as the skill decides on it: its position low-passed (intent, and the
  // reach's aim), its orientation as measured.
  const expr::Vector3& object_at = intent_filter.value();
  const expr::Frame aim{in.object.pose.R, tracker_filter.value()};
  const bool tracked = intent_filter.primed();
  const TrackedArm arm{in.person_hand.pose.p, in.person_wrist.pose.p, in.person_elbow.pose.p,
                       in.person_hand.valid && in.person_wrist.valid && in.person_elbow.valid};

  // The sensor's bias is tared (in {tf}: it turns with the flange) from the free hand's wrench,
  // less the hand's known weight, while the robot holds nothing and the hand is away from the
  // object: in idle, and while reaching until the final approach (the bias drifts slowly) or a
  // touch of the rod beside the grasp (the palm met it 8 cm along the rod in workspace-0011, and
  // the tare took the push for the bias), or a finger near the rod (the open fingers reach 8 cm
  // across the palm: in `random-0774` a finger pushed the rod, and the person's arm with it, at up
  // to 14 N, while the tare kept the contact read at 0).
  // Only reaching reads it (the tare's `far`, the push).
  const bool finger_at_rod = tracked && state == State::reaching && [&] {
    const expr::Vector3 axis = aim.R.col(2);
    const expr::Capsule rod{object_at - params.avoidance.grip_far * axis,
                            object_at + params.avoidance.rod_top * axis,
                            params.avoidance.rod_radius};
    for (const expr::Capsule& finger : finger_capsules(params.grasp, tool, closure)) {
      if (expr::capsule_distance(finger, rod) <= kFingerNearRod) return true;
    }
    return false;
  }();
  const bool far = !tracked || (away_from_rod(tool.p, object_at, aim.R.col(2), params.tare_distance,
                                              params.tare_axis_distance, params.avoidance.grip_far,
                                              params.avoidance.rod_top) &&
                                !finger_at_rod);
  if (!holding && (state == State::idle || (state == State::reaching && far))) {
    tare(tool, 0.0, force_filtered, moment_filtered);
  }
  // The load the robot carries beyond its own hand, and the contact with the person: the load
  // less the held object's weight (+m g along z: the robot holds it up), which is the prior mass
  // until the load has transferred and the estimate after. While the hand opens to give the
  // object, the person takes its weight.
  expr::Vector3 free_force, free_moment;
  free_wrench(tool, 0.0, free_force, free_moment);
  const expr::Vector3 load = force_filtered - free_force;
  const bool giving_up = state == State::passing_give && output.hand == HandCommand::open;
  expr::Vector3 contact = load;
  if (holding && !giving_up) contact.z() -= mass * params.gravity;
  const expr::Vector3 contact_moment = moment_filtered - free_moment;
  const double contact_norm = contact.norm();
  const bool inside = tracked && params.workspace.contains(object_at);
  const bool outside =
      tracked && !params.workspace.contains(object_at, params.workspace.hysteresis);

  // A dropped object, seen while the hand does not hold it; it counts again once lifted.
  if (dropped) {
    dropped_lowest = std::min(dropped_lowest, object_at.z());
    if (object_at.z() > dropped_lowest + params.drop.fall) dropped = false;
  }
  const bool unheld = state == State::reaching || (state == State::passing_receive && !holding);
  if (unheld && drop_detector.dropped()) {
    dropped = true;
    dropped_lowest = object_at.z();
    go_idle(Reason::object_dropped, t, in.q);
  }

  switch (state) {
    case State::idle:
      // Reach once the object has been inside the workspace for a while, the hand is open and
      // the object has not just fallen.
      if (awaiting_new_offer && leaving.update(outside, t, params.intent_leave_time)) {
        awaiting_new_offer = false;
      }
      // An offer: inside, and either brought in from outside or moved from where it was first
      // seen once the filter had settled (not a rod merely held within reach).
      if (outside) seen_outside = true;
      if (tracked && !anchored && t - watch_since >= params.intent_settle_time) {
        intent_anchor = object_at;
        anchored = true;
      }
      // The object seen lately (not the filter's last value of a rod lost from view: reaching
      // for it would give up again at once, object_lost_timeout being already past).
      if (entering.update(inside && t - last_seen <= params.object_lost_timeout && !holding &&
                              !dropped && !awaiting_new_offer && in.hand == HandState::open &&
                              (seen_outside || (anchored && (object_at - intent_anchor).norm() >=
                                                                params.intent_motion)),
                          t, params.intent_enter_time)) {
        enter(State::reaching, Reason::object_entered_workspace, t);
        leaving.reset();
        pressing.reset();
        closing_low = closing_high = aim.p;
        drop_detector.reset();
        choose_grasp(aim, tool, arm, in.q, true);
        plan_reach(t, tool, expr::Frame{aim.R, aim.p + lead}, aim.R, params.reach_contact_depth,
                   params.reaching.approach_cone, params.approach.shaped);
        grasp_slide = retry_slide;
        retry_slide = 0.0;
        activate(reach_group);
      }
      break;
    case State::reaching: {
      // The grasp re-chosen once the rod has moved or turned much, before the final approach; a
      // new choice (by more than the hysteresis) starts the reach again from the tool.
      if (seen && chooser && chooser->due(aim) &&
          (tool.p - aim.p).norm() > params.reaching.standoff + kRechooseDistance &&
          choose_grasp(aim, tool, arm, in.q, false)) {
        plan_reach(t, tool, expr::Frame{aim.R, aim.p + lead}, aim.R, params.reach_contact_depth,
                   params.reaching.approach_cone, params.approach.shaped);
      }
      // A stalled reach searches (the trajectory at its end, no contact felt, for search_time):
      // held back by a person row (the grasp too close to the person's hand for the distance
      // kept), the grasp point slides along the rod away from the held end; at its goal without
      // touching (the tracker's calibration error puts the rod beyond it), the goal goes deeper.
      const bool blocked = person_rows_binding();
      const double settled =
          kSearchSettled +
          (reach_search > 0.0 ? params.reach_search.speed / params.reaching.gain_translation : 0.0);
      const bool at_goal = (tool.p - reach_to.p).norm() <= settled;
      // A rod the palm meets resists the approach: the force the robot exerts does not point
      // back along it (its component along x of {tf} is not negative). A reading of the
      // wrench's error (the hand's model, the bias turning with the flange) past the threshold
      // against the approach is not a contact: it closed the fingers on a rod still in front of
      // their line and pushed it out of the hand with up to 23 N (`workspace-0555`, `-0856`:
      // −1.1 to −1.3 N along x, the true force 0). A narrower cone (60° about x) delayed real
      // contacts in the physics world, read mostly along z of {tf}, by up to 0.27 s.
      const bool in_palm =
          contact_norm > params.contact_threshold && tracked && contact.dot(tool.R.col(0)) >= 0.0;
      if (stalled.update(seen && reach_tau >= 1.0 && !in_palm && (blocked || at_goal), t,
                         params.reach_search.time)) {
        if (blocked) {
          grasp_slide = std::min(grasp_slide + params.reach_search.slide_speed * dt,
                                 params.reach_search.slide_length);
        } else {
          reach_search =
              std::min(reach_search + params.reach_search.speed * dt, params.reach_search.depth);
        }
      }
      if (seen) grasp_shift = std::max(grasp_slide, finger_slide(aim));
      const expr::Frame grasp_at{aim.R, aim.p + grasp_shift * aim.R.col(2)};
      if (seen) {
        // Re-planned whenever the object moves: the trajectory's end follows the measured pose;
        // its start and timing stay, so the set point moves continuously.
        reach_to = reach_goal_for(expr::Frame{grasp_at.R, grasp_at.p + lead},
                                  params.reach_contact_depth + reach_search);
        controller->set_input(reach_goal, reach_to);
        controller->set_input(reach_object, aim.R);
      }
      shape_reach(t, dt, aim.p, tool.p);
      if (seen && (tool.p - aim.p).norm() > params.release.closing_watch_distance) {
        closing_low = closing_high = aim.p;
      } else if (seen) {
        closing_low = closing_low.cwiseMin(aim.p);
        closing_high = closing_high.cwiseMax(aim.p);
      }
      // The grasp zone's distance: to the tracked rod's axis (GraspParameters::axial_tolerance).
      const double off_centre = grasp_offset(tool.p, grasp_at.p, aim.R.col(2));
      // Anticipating the contact, the hand pre-shapes (GraspParameters): it starts closing when
      // it would reach its entry closure as the palm arrives, goes on to it and holds there (a
      // held hand closes on only once the entry closure is hold_band beyond it, and never within
      // after_contact of its last change), opens back to the entry closure when it is more than
      // hold_band beyond it (the rod drawn across the palm), and closes on the object once it is
      // within contact_distance (or on the contact force: start_passing). It never opens to wait:
      // the fingers close and stop, as a Panda's gripper can (hold: Gripper::stop()).
      if (params.grasp.anticipate && tracked && in.hand != HandState::closed) {
        const GraspParameters& g = params.grasp;
        const double entry =
            g.entry_closure(params.avoidance.rod_radius, tool.R.col(1).dot(aim.p - tool.p));
        const double needed = (entry - closure) * g.closing_time;
        const bool opening_back = output.hand == HandCommand::open && closure > 0.0;
        // Staying where it is: held, or open (the same for an open hand).
        const HandCommand stay = closure > 0.0 ? HandCommand::hold : HandCommand::open;
        HandCommand command = output.hand;
        if (off_centre <= params.contact_distance) {
          command = HandCommand::close;
        } else if (closure > entry + (opening_back ? 0.0 : g.hold_band)) {
          command = HandCommand::open;
        } else if (closure >= entry || opening_back) {
          command = stay;
        } else if (output.hand != HandCommand::close && t - hand_switched_at >= g.after_contact &&
                   !(output.hand == HandCommand::hold && entry - closure < g.hold_band)) {
          // Started on time, the closing goes on to the entry closure (it stops there, above);
          // early, an open hand stays open and a held one stays where it is.
          command = needed >= time_to_contact(grasp_at, tool.p, needed + g.after_contact)
                        ? HandCommand::close
                        : stay;
        }
        if (command != output.hand) {
          output.hand = command;
          hand_switched_at = t;
        }
      }
      const bool touching = contact_norm > params.contact_threshold && tracked;
      const bool pressed = pressing.update(in_palm && off_centre <= params.grasp.capture_distance,
                                           t, params.press_time);
      const bool pressed_beside = pressing_beside.update(
          touching && off_centre > params.grasp.capture_distance, t, params.press_beside_time);
      if (in_palm && (off_centre <= params.contact_distance || pressed)) {
        start_passing(tool, Reason::contact, t);
      } else if (pushing.update(
                     contact_norm > (finger_at_rod && off_centre > params.grasp.capture_distance
                                         ? params.finger_push_force
                                         : params.push_force),
                     t, params.push_time) ||
                 pressed_beside) {
        // Pushing the object where the palm cannot take it, or pressing it beside the palm's
        // centre for press_beside_time: back away along the approach direction (the passing
        // admittance yields to the push meanwhile), then reach again from idle (the object is
        // still offered).
        enter(State::retracting_empty, Reason::pushed, t);
        output.hand = HandCommand::open;  // a hand closing ahead of the contact would catch it
        start_back_off(tool, t);
        activate(pass_group);
        reach_again = true;
        retry_slide = params.reach_search.slide_length;
      } else if (output.hand == HandCommand::close && in.hand == HandState::closed) {
        // Closed ahead of the contact force: on the object if it is within the capture distance
        // of the grasp centre (passing then holds it), else missed: open, and reach again.
        if (tracked && off_centre <= params.grasp.capture_distance) {
          start_passing(tool, Reason::grasped, t);
        } else {
          miss_grasp(tool, t);
        }
      } else if (leaving.update(outside, t, params.intent_leave_time)) {
        go_idle(Reason::object_left_workspace, t, in.q);
      } else if (!in.object.valid &&
                 t - last_seen >
                     ((tool.p - aim.p).norm() < params.object_lost_near_distance &&
                              object_velocity.value().norm() <= params.object_lost_near_speed
                          ? params.object_lost_near_timeout
                          : params.object_lost_timeout)) {
        // Lost while reaching (occluded by the robot itself, a dropout): still an offer once seen
        // again, as it was before the loss, not a rod merely held within reach. Reached for
        // blind only if it was held still when last seen.
        go_idle(Reason::object_lost, t, in.q);
        seen_outside = true;
      }
      break;
    }
    case State::passing_receive: {
      if (!holding && seen) {
        closing_low = closing_low.cwiseMin(aim.p);
        closing_high = closing_high.cwiseMax(aim.p);
      }
      if (in.hand == HandState::closed && !holding) {
        holding = true;
        closed_at = t;
        closed_position = tool.p;
        closed_rotation = tool.R;
        closed_grips = {
            tool.R.transpose() * (aim.p - params.avoidance.grip_near * aim.R.col(2) - tool.p),
            tool.R.transpose() * (aim.p - params.avoidance.grip_far * aim.R.col(2) - tool.p)};
        closing_spread =
            std::min((closing_high - aim.p).cwiseMax(aim.p - closing_low).cwiseMax(0.0).norm(),
                     params.release.closing_spread_cap);
        previous_height = tool.p.z();
        rise_rate = 0.0;
        load_monitor.start(t, closed_grips);
        steady.reset();
      }
      // The load looks transferred (LoadMonitor: the person let go, or the robot carries a
      // plausible weight that does not change as the hand moves, nobody pushes sideways,
      // sustained): the release check pushes the object down until it has sunk check_sink; a
      // free object sinks with the same load, under a person who still holds it the load changes
      // with the sink like a spring (a person whose support yielded gives up the weight without
      // letting go, and both rules can take that for a release: docs/handover.md, "The release
      // check"). Free: retract with the estimate; held: the lift goes on and the monitor starts
      // again.
      if (holding) load_monitor.update(t, load, tool);
      // The person's tracked hand gone from where they held the rod (farther than
      // withdraw_distance from the grip segment for withdraw_time) has let go, whatever the load
      // says: a light rod's load is within the wrench's error (0.00–0.03 kg measured of a 0.1 kg
      // rod in workspace-0155) and neither rule fires. It starts the check like them.
      const bool gone = hand_gone.update(
          holding && arm.valid && grip_distance(tool, arm.hand) > params.withdraw_distance, t,
          params.withdraw_time);
      if (holding && check_t0 < 0.0 && (load_monitor.transferred() || gone)) {
        check_t0 = t;
        check_load = load.z();
        check_height = tool.p.z();
        check_rising = false;
        mass = std::max(load.z() / params.gravity, 0.0);         // what it carries: no contact
        controller->set_input(pass_position, capture_position);  // the lift's probe undone
      }
      if (holding && check_t0 < 0.0) {
        update_lift(t, dt, load, tool);
      }
      bool released = false;
      if (holding && check_t0 >= 0.0) {
        const ReleaseParameters& r = params.release;
        const double moved = check_rising ? tool.p.z() - check_height : check_height - tool.p.z();
        if (moved >= r.check_sink || t - check_t0 >= r.check_timeout - 1e-12) {
          const bool free =
              moved >= r.check_sink && std::abs(load.z() - check_load) <= r.max_stiffness * moved;
          if (free && !check_rising) {
            // The leg back up to where the check started (the target there, so that the passing
            // spring helps the push): a support that yields as the lift takes the weight can
            // offset a spring pushed down, never one pulled up.
            check_rising = true;
            check_t0 = t;
            check_load = load.z();
            controller->set_input(pass_position, expr::Vector3(capture_position.x(),
                                                               capture_position.y(), check_height));
            check_height = tool.p.z();
          } else {
            released = free;
            check_t0 = -1.0;
            if (!released) load_monitor.start(t, closed_grips);
          }
        }
      }
      if (released) {
        transferred = true;
        mass = load_monitor.mass();
        resist_reference = load;
        resist_reference.z() -= mass * params.gravity;
        resisting.reset();
        enter(State::retracting_full, Reason::released, t);
        release_pose = tool;
        // The retraction that ends with the rod upright (its held end down): a rod held upside
        // down in a two-finger grip hangs from the fingers' contact line and pivots out of them
        // under its weight's moment (the MuJoCo world's heavy rods). With the rod as upright
        // either way (within kUprightTie), or one to present to a person next, the shorter turn
        // of the last joint: the simulated receiver's grasp meets the fingers of a rod presented
        // upright (the demo's give: 38.9 N).
        const int last = static_cast<int>(in.q.size()) - 1;
        const expr::Vector3 axis_in_tool = tool.R.transpose() * in.object.pose.R.col(2);
        set_held_axis(axis_in_tool);
        const double upright = (retract_rotation * axis_in_tool).z();
        const double turned_upright = (retract_turned_rotation * axis_in_tool).z();
        retract_is_turned = has_retract_turned &&
                            (params.retract_upright && !params.robot_to_human &&
                                     std::abs(turned_upright - upright) > kUprightTie
                                 ? turned_upright > upright
                                 : std::abs(in.q[last] - retract_turned[last]) <
                                       std::abs(in.q[last] - params.retract_configuration[last]));
        plan_joint(t, in.q, retract_is_turned ? retract_turned : params.retract_configuration);
        activate(retract_group);
      } else if (withdrawn.update(tracked && (tool.p - object_at).norm() > params.withdraw_distance,
                                  t, params.withdraw_time)) {
        // The person took the object away (it is not in the hand): open, and start over.
        go_idle(Reason::object_withdrawn, t, in.q);
      } else if (missed.update(
                     holding && tracked &&
                         grasp_offset(
                             tool.p,
                             expr::Vector3(object_at + grasp_shift * in.object.pose.R.col(2)),
                             in.object.pose.R.col(2)) > params.grasp_check_distance,
                     t, params.withdraw_time)) {
        // The hand closed beside the object (a held object moves with the hand, within the
        // hand's capture radius of its grasp centre): open, and reach again once it is open; the
        // object is still offered.
        miss_grasp(tool, t);
      } else if (t - passing_since > params.passing_timeout) {
        // Open the hand where it is (the lift released, so the pull relaxes), and retract only
        // once it is open: never move away while the hand may still hold the object.
        enter(State::retracting_empty, Reason::timeout, t);
        output.hand = HandCommand::open;
        holding = false;
        awaiting_open = true;
        awaiting_new_offer = true;  // the same offer is not reached for again
        leaving.reset();
      }
      break;
    }
    case State::retracting_full:
      // The retraction's start is watched: a person who still holds on resists it, and the
      // contact force (the load less the estimated weight) rises: stop and hold again.
      // The contact is compared with what it was as the retraction started (the wrench model's
      // residual error then cancels), the change sustained for resist_time (a transient is not
      // a person holding on).
      if (resisting.update((tool.p - release_pose.p).norm() < params.release.watch_distance &&
                               (contact - resist_reference).norm() > params.release.resist_force,
                           t, params.release.resist_time)) {
        enter(State::passing_receive, Reason::resisted, t);
        capture_passing_target(release_pose);
        activate(pass_group);
        load_monitor.start(t, closed_grips);
        transferred = false;
        mass = params.object_mass;
        steady.reset();
        withdrawn.reset();
      } else if (t >= retract_end &&
                 (in.q - retract_target).cwiseAbs().maxCoeff() < kRetractTolerance) {
        if (params.robot_to_human) {
          enter(State::presenting, Reason::retracted, t);
          // Re-tare with the object held and nobody touching it: the estimate's bias has drifted
          // since idle (on a Panda, the external-wrench estimate drifts by ~1 N over seconds).
          tare(tool, mass, force_filtered, moment_filtered);
          // Upside down after a turned retraction: presented so (a half turn about x).
          expr::Frame present = params.present_pose;
          if (retract_is_turned) {
            present.R =
                present.R *
                Eigen::AngleAxisd(std::numbers::pi, expr::Vector3::UnitX()).toRotationMatrix();
          }
          plan_reach(t, tool, present, present.R, 0.0, kNoPreference, false);
          activate(reach_group);
        } else {
          enter(State::idle, Reason::retracted, t);
        }
      }
      break;
    case State::presenting:
      if (contact_norm > params.contact_threshold) {
        enter(State::passing_give, Reason::contact, t);
        capture_passing_target(tool);
        activate(pass_group);
      }
      break;
    case State::passing_give:
      if (output.hand == HandCommand::close && contact_norm > params.give_release_threshold) {
        output.hand = HandCommand::open;  // the person takes the load
      }
      if (output.hand == HandCommand::open && in.hand == HandState::open) holding = false;
      if (!holding && contact_norm < params.release_threshold) {
        enter(State::retracting_empty, Reason::taken, t);
        plan_joint(t, in.q, params.rest_configuration);
        activate(retract_group);
      } else if (t - phase_start > params.passing_timeout) {
        enter(State::retracting_full, Reason::timeout, t);  // keep it; the person did not take it
        set_held_axis(tool.R.transpose() * in.object.pose.R.col(2));
        plan_joint(t, in.q, params.retract_configuration);
        activate(retract_group);
      }
      break;
    case State::retracting_empty:
      if (awaiting_open) {
        // The hand is open: back away from the rod along the approach direction first (the open
        // hand is still around it), then retract.
        if (in.hand == HandState::open) {
          awaiting_open = false;
          start_back_off(tool, t);
        }
      } else if (backing_off) {
        if (reach_again && (t >= back_off_until || (clear_ends_back_off && far))) {
          // Backed away from a push (for kBackOffTime), or from a missed grasp until the hand is
          // clear of the rod (as far from it as the free hand is tared; a push's shorter back-off
          // brought the rod against the back of the hand on the next reach): idle (towards rest)
          // and reach again for the offer.
          backing_off = false;
          reach_again = clear_ends_back_off = false;
          go_idle(Reason::backed_off, t, in.q);
          seen_outside = true;
        } else if (t >= back_off_until) {
          backing_off = false;
          plan_joint(t, in.q, params.rest_configuration);
          activate(retract_group);
        }
      } else if (t >= retract_end &&
                 (in.q - retract_target).cwiseAbs().maxCoeff() < kRetractTolerance) {
        enter(State::idle, Reason::retracted, t);
        mass = params.object_mass;
        transferred = false;
        seen_outside = false;
        anchored = false;
        watch_since = t;
      }
      break;
  }

  // F_des lifts only once the hand has closed on the object, ramped in over load_time: while the
  // hand closes the palm stays where contact was made (eq. 11 with s = 0).
  double share = 0.0;
  if (state == State::passing_receive && holding && check_t0 < 0.0) {
    share = params.load_time > 0.0 ? std::clamp((t - closed_at) / params.load_time, 0.0, 1.0) : 1.0;
  }
  controller->set_input(pass_share, share);
  // The release check pushes down, then up: the admittance yields to check_push (check_rise_push)
  // more than the contact.
  const bool checking = state == State::passing_receive && holding && check_t0 >= 0.0;
  const double check_push =
      checking ? (check_rising ? -params.release.check_rise_push : params.release.check_push) : 0.0;
  controller->set_input(pass_force, expr::Vector3(contact + check_push * expr::Vector3::UnitZ()));
  // During the lift the hand yields to only lift_turn of the moment: a held rod that turned
  // with the hand would swing the person's hand, below the grasp, farther than the lift.
  const bool lifting = state == State::passing_receive && holding && !load_monitor.transferred();
  controller->set_input(pass_moment,
                        expr::Vector3((lifting ? params.release.lift_turn : 1.0) * contact_moment));
  const TrackedBody body{
      in.person_shoulder.pose.p, in.person_pelvis.pose.p, in.person_head.pose.p,
      in.person_shoulder.valid && in.person_pelvis.valid && in.person_head.valid};
  update_avoidance(t, dt, arm, body, aim, tracked);
  output.control_status = controller->update(in.q, t);
  output.joint_velocity = controller->command();
  output.state = state;
  output.contact_force = contact;
  output.contact_moment = contact_moment;
  output.desired_force = share * params.passing.desired_force;
  return output;
}

HandoverSkill::HandoverSkill(const model::RobotModel& robot, const Parameters& parameters,
                             std::string_view tool_link, double dt)
    : impl_(std::make_unique<Impl>(robot, parameters, tool_link, dt)) {}
HandoverSkill::~HandoverSkill() = default;
void HandoverSkill::reset(const Eigen::Ref<const Eigen::VectorXd>& q, double t) noexcept {
  impl_->reset(q, t);
}
const SkillOutput& HandoverSkill::step(const RobotState& input) noexcept {
  return impl_->step(input);
}
const SkillOutput& HandoverSkill::output() const noexcept {
  return impl_->output;
}
State HandoverSkill::state() const noexcept {
  return impl_->state;
}
std::span<const Transition> HandoverSkill::transitions() const noexcept {
  return impl_->transitions;
}
std::size_t HandoverSkill::dropped_transitions() const noexcept {
  return impl_->dropped_count;
}
bool HandoverSkill::holding() const noexcept {
  return impl_->holding;
}
double HandoverSkill::object_mass() const noexcept {
  return impl_->mass;
}
bool HandoverSkill::object_dropped() const noexcept {
  return impl_->dropped;
}
const control::Controller& HandoverSkill::controller() const noexcept {
  return *impl_->controller;
}
const Parameters& HandoverSkill::parameters() const noexcept {
  return impl_->params;
}

}  // namespace baton::handover
