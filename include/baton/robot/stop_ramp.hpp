#pragma once
// The controlled stop (docs/realtime.md): from the last command's joint velocity v₀ and its
// backward-difference acceleration a₀, every joint is brought to rest by the time-optimal
// jerk-limited stop, in discrete time: each cycle the acceleration moves by at most `share` × the
// jerk limit × dt towards −sign(v_s)·min(share × a_max, √(2·j·|v_s|)), where v_s = v + a·|a|/(2j)
// is the velocity at which the acceleration would reach zero; a last step lands on v = 0 when the
// jerk allows it and the next. An acceleration that still drives a joint towards its velocity
// limit, and would pass it with the share of the jerk, is released with the full jerk limit. The
// acceleration stays continuous from a₀ and the jerk within the limit by construction, so the
// stream the robot differentiates stays within its limits (tests/robot). The hand command is the
// caller's (held).
//
// Setup allocates; start() and step() are noexcept and allocation-free.

#include <Eigen/Core>

#include "baton/model/robot_model.hpp"

namespace baton::robot {

/// The controlled stop's velocity commands, cycle by cycle.
class StopRamp {
 public:
  /// Per joint: velocity [rad/s], acceleration [rad/s²] and jerk [rad/s³] limits; `dt` [s].
  StopRamp(Eigen::VectorXd velocity_limits, Eigen::VectorXd acceleration_limits,
           Eigen::VectorXd jerk_limits, double dt, double share = 0.5);
  /// With the robot model's limits.
  StopRamp(const model::RobotModel& robot, double dt, double share = 0.5);

  /// Plans the stop from velocity v0 [rad/s] and acceleration a0 [rad/s²].
  void start(const Eigen::Ref<const Eigen::VectorXd>& v0,
             const Eigen::Ref<const Eigen::VectorXd>& a0) noexcept;
  /// The next cycle's velocity command into `v` (zero once done).
  void step(Eigen::Ref<Eigen::VectorXd> v) noexcept;
  /// Every joint at rest (velocity and acceleration zero).
  bool done() const noexcept { return k_ >= steps_; }
  /// The stop's duration [s] (computed by start()).
  double duration() const noexcept { return static_cast<double>(steps_) * dt_; }

 private:
  // One cycle of the stop on (v, a); true when every joint is at rest.
  bool advance(Eigen::VectorXd& v, Eigen::VectorXd& a) const noexcept;
  Eigen::VectorXd vmax_, amax_, jmax_, v_, a_, v_scratch_, a_scratch_;
  double dt_;
  double share_;
  long steps_ = 0;
  long k_ = 0;
};

}  // namespace baton::robot
