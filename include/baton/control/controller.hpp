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

/// Controller settings; the defaults suit a Panda at 1 kHz.
struct ControllerSettings {
  double dt = 1e-3;  ///< control period [s]: the joint-limit box is computed for it
  /// Regularisation μ of eq. 4a: small, so that it does not bend the task constraints, but enough
  /// to damp motion near singularities. With Wq = I it is in units of the slack weights.
  double mu = 1e-3;
  /// Per-joint regularisation weights Wq (dim q); empty: all 1.
  Eigen::VectorXd joint_weights;
  /// Distance kept from the URDF position limits [rad or m].
  double position_margin = 1e-3;
  qp::Settings qp;
};

/// Outcome of one control cycle.
enum class Status : std::uint8_t {
  ok,               ///< solved: the command is the QP's optimum
  hard_conflict,    ///< hard constraints conflict: command = the joint limits' best compromise;
                    ///< Diagnostics::fault_row names the constraint
  iteration_limit,  ///< the QP stopped early: command = its last iterate, within the limits
  invalid_input,    ///< NaN/Inf in q, t, an input channel or a task function: braking command;
                    ///< fault_row names the row (−1: the joint state)
};
std::string_view to_string(Status status) noexcept;

/// What a cycle reports. Views stay valid until the next update().
struct Diagnostics {
  Status status = Status::ok;
  qp::Status qp_status = qp::Status::optimal;
  int qp_iterations = 0;
  /// The row (index into TaskSpec::rows()) at fault, −1 if none or not a row.
  int fault_row = -1;
  /// Task function value e_i of every row (target/bounds: e; measurement: the measured error).
  std::span<const double> error;
  /// Slack ε_i = J_i q̇ − b_i of every active row (0 for inactive rows); for bounds rows the
  /// amount by which the velocity bound is missed.
  std::span<const double> slack;
  /// Whether each row took part in this cycle (its group is active).
  std::span<const std::uint8_t> row_active;
  /// Per joint: the velocity box of this cycle [rad/s] and whether the command sits at it.
  std::span<const double> box_lower, box_upper;
  std::span<const std::uint8_t> at_limit;
  /// Monitors (indices into TaskSpec::monitors()) that fired in this cycle.
  std::span<const int> events;
  /// Wall time of update() [ns].
  std::int64_t time_ns = 0;
};

class Controller {
 public:
  /// Compiles `spec` (which must outlive the controller, with its robot). Throws baton::Error
  /// naming the constraint or setting at fault.
  Controller(const task::TaskSpec& spec, const ControllerSettings& settings = {});
  ~Controller();
  Controller(Controller&&) noexcept;
  Controller& operator=(Controller&&) noexcept;

  // --- setup-time lookups (throw baton::Error when the name is unknown) ----------------------
  expr::Input<double> input_scalar(std::string_view name) const;
  expr::Input<expr::Vector3> input_vector(std::string_view name) const;
  expr::Input<expr::Matrix3> input_rotation(std::string_view name) const;
  expr::Input<expr::Frame> input_frame(std::string_view name) const;
  int group(std::string_view name) const;
  int monitor(std::string_view name) const;
  int num_joints() const noexcept;
  const task::TaskSpec& spec() const noexcept;

  // --- per cycle: noexcept, no allocation ---------------------------------------------------
  /// Starts from rest (or from the robot's current commanded velocity [rad/s] and acceleration
  /// [rad/s²], dim q each): clears the QP's warm start and the monitors' memory, sets the
  /// features to their initial values and the groups to their initial activity.
  void reset() noexcept;
  void reset(const Eigen::Ref<const Eigen::VectorXd>& velocity,
             const Eigen::Ref<const Eigen::VectorXd>& acceleration) noexcept;

  void set_input(expr::Input<double> input, double value) noexcept;
  void set_input(expr::Input<expr::Vector3> input, const expr::Vector3& value) noexcept;
  void set_input(expr::Input<expr::Matrix3> input, const expr::Matrix3& value) noexcept;
  void set_input(expr::Input<expr::Frame> input, const expr::Frame& value) noexcept;

  /// Switches a group on or off; takes effect at the next update(). Activated monitors re-arm.
  void set_group_active(int group, bool active) noexcept;
  bool group_active(int group) const noexcept;

  /// One control cycle at measured joint positions q [rad] (dim q) and time t [s].
  Status update(const Eigen::Ref<const Eigen::VectorXd>& q, double t) noexcept;

  /// The joint velocity command of the last update [rad/s]: within the velocity, acceleration,
  /// jerk and position limits whatever the status.
  const Eigen::VectorXd& command() const noexcept;
  /// Feature variables' current values and velocities (TaskSpec::features() order).
  const Eigen::VectorXd& feature_values() const noexcept;
  const Eigen::VectorXd& feature_velocities() const noexcept;
  const Diagnostics& diagnostics() const noexcept;
  /// The QP result of the last update (working set, multipliers, residuals).
  const qp::Result& qp_result() const noexcept;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace baton::control
