#pragma once
// Adversarial inputs for Controller::update(): a Panda spec with soft and hard targets,
// soft and hard bounds, a measurement row and input channels that scale rows, driven through
// cases that each stress one path — huge and tiny inputs, NaN/Inf, magnitudes that cannot be
// meant, joint positions far outside the range, a singular configuration with a degenerate hard
// row (conflict resolution), every bound active. Shared by bench/bench_control_adversarial.cpp
// (worst-case time) and tests/control/test_controller_bounded.cpp (bounds on time and iterations).

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>

#include "baton/control/controller.hpp"

namespace baton::control::adversarial {

inline const char* const kCaseNames[] = {
    "nominal",
    "huge_inputs",
    "tiny_inputs",
    "nan_input",
    "inf_input",
    "absurd_input",
    "huge_q",
    "nan_q",
    "huge_t",
    "singular_conflict",
    "all_bounds_active",
    "products_overflow",
};
inline constexpr int kNumCases = static_cast<int>(std::size(kCaseNames));

class Rig {
 public:
  explicit Rig(const std::filesystem::path& models)
      : robot_(model::RobotModel::panda(models)), spec_(robot_) {
    const expr::FrameExpr tool = robot_.pose(model::kPandaToolLink);
    const expr::VectorExpr p = expr::origin(tool);
    const expr::ScalarExpr k = expr::input_scalar("k");
    spec_.add_target("position", k * (p - expr::input_vector("goal")), {.gain = 2.0});
    spec_.add_target(
        "orientation",
        expr::log(expr::inverse(expr::input_rotation("R_goal")) * expr::rotation(tool)),
        {.gain = 1.0, .weight = 0.5});
    spec_.add_bounds("floor", expr::z(p), 0.05, task::kUnbounded, {.gain = 5.0, .hard = true});
    spec_.add_bounds("reach", expr::norm(p), -task::kUnbounded, 0.9, {.gain = 5.0});
    spec_.add_measurement("push", expr::x(p), expr::input_scalar("force") * k,
                          {.gain = 1.0, .weight = 0.1});
    spec_.add_target("degenerate", expr::input_scalar("d") * expr::y(p),
                     {.gain = 3.0, .hard = true}, 0.0);
    // s¹⁷·z(p) with the largest weight: for s near 6e8 its Jacobian is within the QP's range but
    // w·‖j‖² overflows (numerical_failure); beyond, its value leaves the range (invalid_input).
    const expr::ScalarExpr s = expr::input_scalar("s");
    expr::ScalarExpr power = s;
    for (int i = 1; i < 17; ++i)
      power = power * s;
    spec_.add_target("blowup", power * expr::z(p), {.gain = 1.0, .weight = task::kMaxWeight});
    controller_ = std::make_unique<Controller>(spec_);
    k_ = controller_->input_scalar("k");
    d_ = controller_->input_scalar("d");
    force_ = controller_->input_scalar("force");
    s_ = controller_->input_scalar("s");
    goal_ = controller_->input_vector("goal");
    R_goal_ = controller_->input_rotation("R_goal");
    q_ = model::panda_ready_configuration();
    q_measured_ = q_;
  }

  Controller& controller() { return *controller_; }
  const model::RobotModel& robot() const { return robot_; }
  const task::TaskSpec& spec() const { return spec_; }
  /// The measured joint positions of this cycle (faulty in some cases).
  const Eigen::VectorXd& q() const { return q_measured_; }
  /// The robot's true joint positions.
  const Eigen::VectorXd& state() const { return q_; }
  double t() const { return t_; }

  /// Starts case c from rest at the ready configuration.
  void start(int c) {
    case_ = c;
    cycle_ = 0;
    q_ = model::panda_ready_configuration();
    if (c == 9) {  // stretched out upright, elbow straight: near the Panda's singularity
      q_.setZero();
      q_[3] = -0.1;
    }
    controller_->reset();
    set_nominal();
  }

  /// Cycles of one case in which every fault has come and gone (case 11 sweeps its input).
  static constexpr int kCycles = 200;

  /// Sets the inputs, q and t of this cycle of the current case (call, then update(q(), t())).
  void prepare() {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    t_ = 1e-3 * cycle_;
    const bool odd = cycle_ % 2 == 1;  // the faults come and go, so recovery is exercised too
    q_measured_ = q_;
    switch (case_) {
      case 1:  // the largest accepted magnitudes
        controller_->set_input(k_, odd ? 1e9 : -1e9);
        controller_->set_input(goal_, expr::Vector3(1e9, -1e9, 1e9));
        controller_->set_input(force_, 1e9);
        break;
      case 2:
        controller_->set_input(k_, 1e-300);
        controller_->set_input(goal_, expr::Vector3(1e-300, 0, 5e-324));
        controller_->set_input(force_, 1e-300);
        break;
      case 3:
        controller_->set_input(goal_, odd ? expr::Vector3(nan, 0, 0) : expr::Vector3(0.5, 0, 0.4));
        break;
      case 4:
        controller_->set_input(force_, odd ? inf : 0.0);
        break;
      case 5:  // the reproducer: a gain input of 1e200
        controller_->set_input(k_, odd ? 1e200 : 1.0);
        break;
      case 6:
        if (odd) q_measured_[3] = 1e300;
        break;
      case 7:
        if (odd) q_measured_[1] = nan;
        break;
      case 8:
        t_ = odd ? 1e300 : t_;
        break;
      case 9:  // hard y(p)·d = 0 with d ≠ 0 fights the hard floor at the singularity
        controller_->set_input(d_, 1.0);
        controller_->set_input(goal_, expr::Vector3(5.0, 3.0, -2.0));
        break;
      case 10:  // far goal, large gain input: every joint at its velocity box
        controller_->set_input(k_, 1e4);
        controller_->set_input(goal_, expr::Vector3(-3.0, 4.0, -2.0));
        controller_->set_input(d_, 1e3);
        break;
      case 11:  // accepted inputs whose products exceed the QP's range: s from 10^8.7 up
        controller_->set_input(s_, std::pow(10.0, 8.7 + 0.002 * (cycle_ % 200)));
        break;
      default:
        break;
    }
    ++cycle_;
  }

  /// Integrates the command (q += q̇·dt), as the robot does.
  void advance() { q_ += controller_->command() * 1e-3; }

 private:
  void set_nominal() {
    controller_->set_input(k_, 1.0);
    controller_->set_input(d_, 0.0);
    controller_->set_input(force_, 0.0);
    controller_->set_input(s_, 0.0);
    controller_->set_input(goal_, expr::Vector3(0.5, 0.1, 0.4));
    controller_->set_input(R_goal_, expr::Matrix3::Identity());
  }

  model::RobotModel robot_;
  task::TaskSpec spec_;
  std::unique_ptr<Controller> controller_;
  expr::Input<double> k_, d_, force_, s_;
  expr::Input<expr::Vector3> goal_;
  expr::Input<expr::Matrix3> R_goal_;
  Eigen::VectorXd q_, q_measured_;
  double t_ = 0.0;
  int case_ = 0;
  int cycle_ = 0;
};

}  // namespace baton::control::adversarial
