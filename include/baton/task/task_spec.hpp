#pragma once
// Task specifications (paper §3.1): named constraints on expressions of the joint, feature and
// time variables, monitors that raise events, and groups that switch both on and off at run time.
// A TaskSpec is setup-time data: building it allocates and throws baton::Error naming the
// constraint at fault. The controller (baton::control::Controller) compiles it once.

#include <array>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "baton/expr/expression.hpp"
#include "baton/model/robot_model.hpp"

namespace baton::task {

/// The one value for "no bound on this side", across layers: +inf (qp::kUnbounded is the same
/// value, and the QP accepts it on every side).
inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

/// Ranges the add_* functions accept (docs/control.md, "Ranges"); beyond them they throw
/// baton::Error naming the constraint. No task means more, and beyond them the QP's data overflow.
inline constexpr double kMaxGain = 1e4;    ///< gains k in [0, kMaxGain] [1/s]
inline constexpr double kMaxWeight = 1e9;  ///< weights in (0, kMaxWeight] (slack, feature)
/// |target|, finite bound sides, feature velocity bounds and initial values, joint boxes and
/// monitor thresholds [the expression's unit].
inline constexpr double kMaxValue = 1e9;

/// Settings shared by all constraint forms.
struct ConstraintOptions {
  double gain = 1.0;    ///< k [1/s] of de/dt = −k e (eq. 2–3), in [0, kMaxGain]
  double weight = 1.0;  ///< slack weight w_i of eq. 4a (soft constraints), in (0, kMaxWeight]
  bool hard = false;    ///< hard: no slack (an equality or inequality row of the QP)
  std::string group;    ///< the group that switches it (see add_group); empty: always active
  /// A cheap pre-check the rows declare, e.g. a bounding-sphere distance that is a lower bound of
  /// a capsule distance e: while guard > guard_threshold the constraint's rows take no part in the
  /// cycle and the controller evaluates only the guard's value, not the rows' expressions and
  /// Jacobians. Empty: no pre-check.
  std::optional<expr::ScalarExpr> guard;
  double guard_threshold = 0.0;  ///< [the guard's unit]
};

/// How a row enters the QP of eq. 4.
enum class RowForm {
  /// e → target:  J q̇ = −k (e − target) − ∂e/∂t                          (eq. 3)
  target,
  /// lower ≤ e ≤ upper: −k (e − lower) ≤ J q̇ + ∂e/∂t ≤ −k (e − upper); inactive far from the
  /// bounds, so a side acts only when it is approached or violated
  bounds,
  /// model/measurement: J_model q̇ + ∂model/∂t = −k · measured                (eq. 11–12)
  measurement,
};

/// The Jacobian source of a measurement row: a scalar model expression, or one component of the
/// angular velocity of a rotation-valued model (the left side of eq. 12).
struct AngularComponent {
  expr::RotationExpr rotation;  ///< the rotation-valued model, e.g. R_tf(q) in {w}
  int axis = 0;                 ///< 0, 1, 2: x, y, z in the rotation's reference frame
};
/// What a row's Jacobian is taken of: a scalar expression, or an angular velocity component.
using ModelSource = std::variant<expr::ScalarExpr, AngularComponent>;

/// One scalar row of a constraint; what the controller compiles.
struct Row {
  std::string name;                ///< "<constraint>" or "<constraint>.<x|y|z>"
  int constraint = -1;             ///< index in TaskSpec::constraints()
  RowForm form = RowForm::target;  ///< how the row enters the QP
  ModelSource expression;          ///< target/bounds: e; measurement: the model (Jacobian source)
  expr::ScalarExpr measured;       ///< measurement: the measured error (its derivative is not used)
  double target = 0.0;             ///< target form
  double lower = -kUnbounded;      ///< bounds form: the lower bound (−inf: none) [e's unit]
  double upper = kUnbounded;       ///< bounds form: the upper bound (+inf: none) [e's unit]
};

/// A named constraint (one or more rows).
struct Constraint {
  std::string name;                ///< unique among constraints, monitors, boxes; in diagnostics
  RowForm form = RowForm::target;  ///< the form of all its rows
  ConstraintOptions options;       ///< gain, weight, hard, group, guard
  int group = -1;                  ///< index in groups(), −1: always active
  int first_row = 0;               ///< its rows are rows()[first_row, first_row + num_rows)
  int num_rows = 0;                ///< 1 (scalar) to 3 (vector, rotation)
};

/// A feature variable: an extra free coordinate solved for with the joints (e.g. the rotation
/// about a rod's axis, as an alternative to leaving a row out of eq. 7–8).
struct Feature {
  std::string name;           ///< unique among the spec's features
  expr::ScalarExpr variable;  ///< the feature's expression variable (VariableKind::feature)
  double weight = 1.0;        ///< regularisation weight (relative to the joints' Wq = 1)
  double velocity_lower = -kUnbounded;  ///< lowest feature velocity [unit/s]
  double velocity_upper = kUnbounded;   ///< highest feature velocity [unit/s]
  double initial = 0.0;                 ///< value at the start [unit]
};

/// Which crossing of a monitor's threshold raises its event.
enum class Crossing {
  rising,   ///< from below the threshold to at or above it
  falling,  ///< from at or above the threshold to below it
  either    ///< both
};

/// A monitor: an event raised once each time `expression` crosses `threshold` (edge-triggered).
struct Monitor {
  std::string name;                      ///< the event's name (Diagnostics::event_names)
  expr::ScalarExpr expression;           ///< the watched value
  double threshold = 0.0;                ///< [the expression's unit]
  Crossing crossing = Crossing::rising;  ///< which crossing raises the event
  int group = -1;                        ///< index in TaskSpec::groups(); −1: always active
};

/// A named group of constraints and monitors, switched on and off at run time.
struct Group {
  std::string name;              ///< unique among the spec's groups
  bool initially_active = true;  ///< active after Controller::reset()
};

/// Extra velocity bounds on the joints, beyond the robot's own limits (joint-space box).
struct JointBox {
  std::string name;       ///< unique among the spec's constraints, monitors and boxes
  Eigen::VectorXd lower;  ///< lowest joint velocities, dim q [rad/s] or [m/s]
  Eigen::VectorXd upper;  ///< highest joint velocities, dim q [rad/s] or [m/s]
  int group = -1;         ///< index in TaskSpec::groups(); −1: always active
};

/// A task specification (§3.1): constraints on expressions of the robot's joint variables, the
/// spec's feature variables and time, with monitors and groups. Setup-time data: each add_*
/// checks its arguments and throws baton::Error naming the constraint; control::Controller
/// compiles it once into the per-cycle QP of eq. 4.
class TaskSpec {
 public:
  /// A specification for `robot`: its joint variables are the first columns, then the features.
  /// The spec shares the model (copies of the spec, and the controllers compiled from it, keep it
  /// alive). Throws baton::Error if `robot` is null.
  explicit TaskSpec(std::shared_ptr<const model::RobotModel> robot);
  /// The same with a copy of `robot` (its joint variables are the same expressions as the
  /// original's, so expressions built from either fit the spec).
  explicit TaskSpec(const model::RobotModel& robot);

  /// The robot whose joint variables the expressions use.
  const model::RobotModel& robot() const { return *robot_; }
  /// The same, shared (a controller compiled from the spec keeps it alive).
  const std::shared_ptr<const model::RobotModel>& shared_robot() const { return robot_; }
  /// The time variable t [s] (∂e/∂t is the feed-forward of eq. 3).
  const expr::ScalarExpr& time() const { return time_; }
  /// The joint variables q, dim q (the robot's, column order).
  const std::vector<expr::ScalarExpr>& joints() const { return robot_->joint_variables(); }

  /// Declares a group (before the constraints that use it).
  void add_group(std::string name, bool initially_active = true);

  /// Adds a feature variable with its regularisation weight (> 0) and optional velocity bounds.
  expr::ScalarExpr add_feature(std::string name, double weight = 1.0,
                               double velocity_lower = -kUnbounded,
                               double velocity_upper = kUnbounded, double initial = 0.0);

  /// e → target with first-order dynamics (eq. 1–3).
  void add_target(std::string name, const expr::ScalarExpr& e, const ConstraintOptions& options,
                  double target = 0.0);
  /// A vector e → 0, one row per selected component (rows "<name>.x", ".y", ".z").
  void add_target(std::string name, const expr::VectorExpr& e, const ConstraintOptions& options,
                  std::array<bool, 3> components = {true, true, true});

  /// lower ≤ e ≤ upper (either side may be ±inf, not both).
  void add_bounds(std::string name, const expr::ScalarExpr& e, double lower, double upper,
                  const ConstraintOptions& options);

  /// Model/measurement (eq. 11): J_model q̇ = −k · measured; `measured` is an expression of input
  /// channels, e.g. C_f (F_meas − F_des).
  void add_measurement(std::string name, const expr::ScalarExpr& model,
                       const expr::ScalarExpr& measured, const ConstraintOptions& options);
  /// The same, three rows, for a vector model (e.g. the tool position p_tf(q)).
  void add_measurement(std::string name, const expr::VectorExpr& model,
                       const expr::VectorExpr& measured, const ConstraintOptions& options);
  /// The same with the angular velocity of a rotation model (eq. 12: d log R_tf / dt = ω_tf).
  void add_measurement(std::string name, const expr::RotationExpr& model,
                       const expr::VectorExpr& measured, const ConstraintOptions& options);

  /// Extra joint velocity bounds (dim q each, lower ≤ upper) while `group` is active.
  void add_joint_box(std::string name, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                     std::string group = "");

  /// An edge-triggered event on `expression` crossing `threshold`.
  void add_monitor(std::string name, const expr::ScalarExpr& expression, double threshold,
                   Crossing crossing = Crossing::rising, std::string group = "");

  /// The constraints, in the order added.
  const std::vector<Constraint>& constraints() const { return constraints_; }
  /// The scalar rows of all constraints, constraint by constraint.
  const std::vector<Row>& rows() const { return rows_; }
  /// The feature variables, in the order added (QP columns after the joints).
  const std::vector<Feature>& features() const { return features_; }
  /// The monitors, in the order added.
  const std::vector<Monitor>& monitors() const { return monitors_; }
  /// The groups, in the order declared.
  const std::vector<Group>& groups() const { return groups_; }
  /// The extra joint velocity boxes, in the order added.
  const std::vector<JointBox>& joint_boxes() const { return joint_boxes_; }

  /// Index of a group; throws baton::Error if there is none of that name.
  int group_index(std::string_view name) const;
  /// Index of a constraint by name; throws baton::Error if there is none.
  int constraint_index(std::string_view name) const;
  /// Index of a monitor by name; throws baton::Error if there is none.
  int monitor_index(std::string_view name) const;

 private:
  int resolve_group(const std::string& owner, const std::string& group) const;
  void check_new_name(const std::string& name) const;
  Constraint make_constraint(std::string name, RowForm form,
                             const ConstraintOptions& options) const;
  void commit(Constraint constraint, std::vector<Row> rows);
  void add_measurement_rows(std::string name, const expr::VectorExpr& measured,
                            const ConstraintOptions& options,
                            const std::function<ModelSource(int)>& model_row);

  std::shared_ptr<const model::RobotModel> robot_;
  expr::ScalarExpr time_;
  std::vector<Constraint> constraints_;
  std::vector<Row> rows_;
  std::vector<Feature> features_;
  std::vector<Monitor> monitors_;
  std::vector<Group> groups_;
  std::vector<JointBox> joint_boxes_;
};

}  // namespace baton::task
