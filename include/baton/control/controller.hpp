#pragma once
// The constraint-based controller (paper §3.1, eq. 1–4): compiles a task specification once, then
// every cycle sets the joint positions, the time and the input channels, evaluates all task
// functions with their exact Jacobians, assembles the QP of eq. 4 with the joint-limit box, solves
// it and returns the joint velocities with diagnostics.
//
//   Controller controller(spec, ControllerSettings{});   // setup: compiles, allocates
//   auto object = controller.input_frame("object");      // setup: input handles
//   controller.reset();                                  // at rest
//   every cycle (noexcept, no allocation, no locks, no I/O):
//     controller.set_input(object, measured_pose);
//     Status s = controller.update(q, t);
//     send(controller.command());                        // q̇ [rad/s], always safe

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "baton/expr/plan.hpp"
#include "baton/qp/result.hpp"
#include "baton/qp/solver.hpp"
#include "baton/task/task_spec.hpp"

namespace baton::control {

/// Largest magnitude update() accepts in t [s], a scalar input, a vector input's components and a
/// frame input's position; beyond it (or NaN/Inf) the cycle is invalid_input naming the input.
inline constexpr double kMaxInputMagnitude = 1e9;
/// Largest |entry| accepted in a rotation input (or a frame input's rotation): a rotation's
/// entries lie in [−1, 1]; this leaves room for round-off, not for a scaled matrix.
inline constexpr double kMaxRotationEntry = 1.001;
/// Joint positions are accepted within [q_min − s, q_max + s], s = max(1, q_max − q_min) [rad or
/// m]; joints without position limits within ±kMaxInputMagnitude. A measurement outside cannot be
/// meant: update() returns invalid_input naming the joint, with the braking command.
inline constexpr double kMinJointRangeSlack = 1.0;
/// Accepted control periods [s] (ControllerSettings::dt).
inline constexpr double kMinDt = 1e-5;  ///< shortest control period [s]
inline constexpr double kMaxDt = 0.1;   ///< longest control period [s]

/// Controller settings; the defaults suit a Panda at 1 kHz.
struct ControllerSettings {
  /// Control period [s], in [kMinDt, kMaxDt]: the joint-limit box (acceleration and jerk relative
  /// to the previous command, positions one step ahead) and the feature integration use it. It
  /// must be the period at which update() is really called and the command applied.
  double dt = 1e-3;
  /// Regularisation μ of eq. 4a: small, so that it does not bend the task constraints, but enough
  /// to damp motion near singularities. With Wq = I it is in units of the slack weights. In
  /// [0, task::kMaxWeight].
  double mu = 1e-3;
  /// Per-joint regularisation weights Wq (dim q), each in [0, task::kMaxWeight]; empty: all 1.
  Eigen::VectorXd joint_weights;
  /// Distance kept from the URDF position limits [rad or m].
  double position_margin = 1e-3;
  /// The joint-limit box bounds the position the robot integrates its commands into (a Panda's
  /// q_d), which a servoed robot's measured q lags or leads: the controller keeps that integral
  /// itself, q_c ← q_c + q̇·dt after every command, anchored to the measured q at the first
  /// update() after a reset and re-anchored, per joint, when |q_c − q| exceeds this [rad or m]
  /// (the robot did not integrate the commands it was sent: it was moved or restarted without a
  /// reset). ≥ 0; 0 bounds the measured q itself (right for a robot whose measured position is its
  /// commanded one). docs/control.md, "The commanded position".
  double anchor_tolerance = 0.02;
  /// Start each cycle's QP from the last cycle's working set, matched by row identity (a row that
  /// was switched off keeps its state for when it returns). Off: every cycle solves cold.
  bool warm_start = true;
  qp::Settings qp;  ///< the QP solver's tolerances and limits (docs/qp.md)
};

/// Hard conflicts: at most this many rows the QP names are given up one by one before all hard
/// rows are (docs/control.md, "Hard conflicts").
inline constexpr int kMaxConflictDrops = 2;
/// Worst case of Diagnostics::qp_solves: the first solve, one after moving the rows no velocity in
/// the box can satisfy, and one per dropped row.
inline constexpr int kMaxQpSolves = 2 + kMaxConflictDrops;

/// Outcome of one control cycle.
enum class Status : std::uint8_t {
  ok,                 ///< solved: the command is the QP's optimum
  hard_conflict,      ///< hard constraints conflict: command = the joint limits' best compromise;
                      ///< Diagnostics::fault_row names the constraint
  iteration_limit,    ///< the QP stopped early: command = its last iterate, within the limits
  invalid_input,      ///< NaN/Inf or a magnitude that cannot be meant in q, t or an input channel
                      ///< (Diagnostics::fault_input names it), or NaN/Inf or a magnitude beyond
                      ///< qp::kMaxMagnitude in a task function (fault_row names the row): braking
                      ///< command
  numerical_failure,  ///< the QP overflowed or could not be factorised (fault_row names the row
                      ///< when one is at fault): braking command
};
/// Readable message ("ok", "hard constraints conflict", "invalid input", ...).
std::string_view to_string(Status status) noexcept;

/// What a cycle reports. The spans are views into the controller, overwritten by the next
/// update() (copy what must outlive the cycle); they stay valid while the controller lives and is
/// not moved from.
struct Diagnostics {
  Status status = Status::ok;                            ///< the cycle's status (update()'s return)
  qp::SolveStatus qp_status = qp::SolveStatus::optimal;  ///< the last QP solve's status
  int qp_iterations = 0;  ///< working-set changes of the last solve (≤ qp_iteration_bound())
  /// QP solves in this cycle: 1; up to max_qp_solves() while resolving a hard conflict; 0 when
  /// the cycle stopped before the QP.
  int qp_solves = 0;
  /// The row (index into TaskSpec::rows()) at fault, −1 if none or not a row.
  int fault_row = -1;
  /// invalid_input: the input at fault — "q" (fault_joint names the joint), "t", or an input
  /// channel's name; empty otherwise. Valid while the controller lives.
  std::string_view fault_input;
  int fault_joint = -1;  ///< the joint index when fault_input is "q", else −1
  /// Task function value e_i of every row (target/bounds: e; measurement: the measured error),
  /// indexed like TaskSpec::rows(); a row that did not take part keeps its last value.
  std::span<const double> error;
  /// Slack ε_i = J_i q̇ − b_i of every active row (0 for inactive rows); for bounds rows the
  /// amount by which the velocity bound is missed.
  std::span<const double> slack;
  /// Whether each row took part in this cycle (switched on and its group, if any, active).
  std::span<const std::uint8_t> row_active;
  /// Per joint: the lower side of this cycle's velocity box [rad/s] (JointLimitShaper).
  std::span<const double> box_lower;
  std::span<const double> box_upper;       ///< per joint: the upper side [rad/s]
  std::span<const std::uint8_t> at_limit;  ///< per joint: the command sits at a side of the box
  /// Per joint: the position the box bounded this cycle [rad or m], the controller's integral of
  /// its commands since it was last anchored to the measured q (ControllerSettings::
  /// anchor_tolerance); NaN for a joint whose measurement was invalid.
  std::span<const double> commanded_position;
  /// Joints re-anchored to the measured q in this cycle (all of them at the first update() after a
  /// reset).
  int anchored_joints = 0;
  /// Monitors (indices into TaskSpec::monitors()) that fired in this cycle.
  std::span<const int> events;
  /// Wall time of update() [ns].
  std::int64_t time_ns = 0;
};

/// The controller (§3.1, eq. 1–4): compiles a TaskSpec once, then every cycle evaluates the task
/// functions and their Jacobians, solves one weighted-slack QP within the joint-limit box and
/// gives the joint velocity command. Construction allocates and throws baton::Error; reset(),
/// set_input(), update() and the accessors never allocate, throw, lock or do I/O.
class Controller {
 public:
  /// Compiles `spec`. The controller keeps its own copy of the spec (sharing the spec's robot
  /// model), so `spec` may go out of scope or change afterwards. Throws baton::Error naming the
  /// constraint or setting at fault.
  Controller(const task::TaskSpec& spec, const ControllerSettings& settings = {});
  ~Controller();
  Controller(Controller&&) noexcept;             ///< takes over the other's compiled spec
  Controller& operator=(Controller&&) noexcept;  ///< takes over the other's compiled spec

  // --- setup-time lookups (throw baton::Error when the name is unknown) ----------------------
  /// The handle of a scalar input channel of the spec (for set_input()).
  expr::Input<double> input_scalar(std::string_view name) const;
  /// The handle of a vector input channel.
  expr::Input<expr::Vector3> input_vector(std::string_view name) const;
  /// The handle of a rotation input channel.
  expr::Input<expr::Matrix3> input_rotation(std::string_view name) const;
  /// The handle of a frame input channel.
  expr::Input<expr::Frame> input_frame(std::string_view name) const;
  /// Index of a group (TaskSpec::groups()).
  int group(std::string_view name) const;
  /// Index of a monitor (TaskSpec::monitors(); Diagnostics::events).
  int monitor(std::string_view name) const;
  /// Index of a row (TaskSpec::rows(), e.g. "position.x") by name.
  int row(std::string_view name) const;
  /// Index of a constraint (TaskSpec::constraints()) by name.
  int constraint(std::string_view name) const;
  /// Number of rows (TaskSpec::rows().size()); a row's index is fixed from compile time.
  int num_rows() const noexcept;
  /// Number of joints (dim q of update() and command()).
  int num_joints() const noexcept;
  /// Worst case of Diagnostics::qp_iterations (qp::Solver::iteration_bound()).
  int qp_iteration_bound() const noexcept;
  /// Worst case of Diagnostics::qp_solves: kMaxQpSolves, whatever the spec.
  int max_qp_solves() const noexcept;
  /// The controller's own copy of the spec it compiled.
  const task::TaskSpec& spec() const noexcept;

  // --- per cycle: noexcept, no allocation ---------------------------------------------------
  /// Starts from rest (or from the robot's current commanded velocity [rad/s] and acceleration
  /// [rad/s²], dim q each): clears the QP's warm start and the monitors' memory, sets the
  /// features to their initial values and the groups to their initial activity. Row switches
  /// (set_row_active) are the application's and stay as they are.
  void reset() noexcept;
  /// reset() from a moving robot: `velocity` [rad/s] and `acceleration` [rad/s²], dim q.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& velocity,
             const Eigen::Ref<const Eigen::VectorXd>& acceleration) noexcept;

  /// Writes a scalar input channel, read by the next update() (checked there: a NaN or a
  /// magnitude beyond kMaxInputMagnitude is invalid_input naming the channel).
  void set_input(expr::Input<double> input, double value) noexcept;
  /// Writes a vector input channel (checked by update()).
  void set_input(expr::Input<expr::Vector3> input, const expr::Vector3& value) noexcept;
  /// Writes a rotation input channel (checked by update(): entries within kMaxRotationEntry).
  void set_input(expr::Input<expr::Matrix3> input, const expr::Matrix3& value) noexcept;
  /// Writes a frame input channel (checked by update()).
  void set_input(expr::Input<expr::Frame> input, const expr::Frame& value) noexcept;

  /// Switches a group on or off; takes effect at the next update(). Activated monitors re-arm.
  void set_group_active(int group, bool active) noexcept;
  /// Whether a group is active.
  bool group_active(int group) const noexcept;
  /// Switches one row on or off (O(1); takes effect at the next update(); every row starts on). A
  /// row takes part in a cycle when it is switched on, its group, if any, is active and its
  /// constraint's guard, if any, is at or below its threshold (ConstraintOptions::guard); a row
  /// that does not costs no QP work and its expression is not evaluated. Unknown indices are
  /// ignored.
  void set_row_active(int row, bool active) noexcept;
  /// Whether a row is switched on (set_row_active()).
  bool row_switched_on(int row) const noexcept;
  /// Switches all rows of a constraint (TaskSpec::constraints() index).
  void set_constraint_active(int constraint, bool active) noexcept;

  /// One control cycle at measured joint positions q [rad] (dim q) and time t [s].
  Status update(const Eigen::Ref<const Eigen::VectorXd>& q, double t) noexcept;

  // Views into the controller, overwritten by the next update() (or reset()): copy what must
  // outlive the cycle.
  /// The joint velocity command of the last update [rad/s]: within the velocity, acceleration,
  /// jerk and position limits whatever the status.
  const Eigen::VectorXd& command() const noexcept;
  /// Feature variables' current values and velocities (TaskSpec::features() order).
  const Eigen::VectorXd& feature_values() const noexcept;
  /// The feature variables' velocities of the last update [unit/s].
  const Eigen::VectorXd& feature_velocities() const noexcept;
  /// What the last update reports (status, the row or input at fault, errors, slacks, the box).
  const Diagnostics& diagnostics() const noexcept;
  /// The QP result of the last solve (working set, multipliers, residuals), in the QP's row order
  /// of that cycle (only the rows that took part, packed).
  const qp::Result& qp_result() const noexcept;
  /// The QP of the last solve (spans into the controller's buffers), e.g. to check or record it.
  qp::ProblemView qp_problem() const noexcept;
  /// The QP solver's capacity (n = joints + features; every row of the spec).
  const qp::Dimensions& qp_dimensions() const noexcept;
  /// Expression instructions evaluated since construction (expr::Plan::instructions_executed():
  /// a cycle evaluates only what its rows taking part, their guards and the active monitors need).
  std::uint64_t instructions_evaluated() const noexcept;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace baton::control
