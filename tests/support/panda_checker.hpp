#pragma once
// What a Panda checks on the command stream at period dt (docs/panda.md), with the robot's own
// backward differences, plus the position limits of the next state. Shared by the control tests.

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "baton/model/robot_model.hpp"

namespace baton::testing {

class PandaChecker {
 public:
  PandaChecker(const model::RobotModel& robot, double dt)
      : dt_(dt),
        lo_(robot.position_lower()),
        hi_(robot.position_upper()),
        v_(robot.velocity_limits()),
        a_(robot.acceleration_limits()),
        j_(robot.jerk_limits()),
        v_prev_(Eigen::VectorXd::Zero(robot.num_joints())),
        a_prev_(Eigen::VectorXd::Zero(robot.num_joints())) {}

  /// Empty, or what was violated (by kind and joint index). Records v as the previous command.
  std::string check(const Eigen::VectorXd& q_next, const Eigen::VectorXd& v) {
    std::string what;
    const Eigen::VectorXd a = (v - v_prev_) / dt_;
    const Eigen::VectorXd j = (a - a_prev_) / dt_;
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      const std::string index = std::to_string(i);
      if (!std::isfinite(v[i])) what += " nan" + index;
      if (std::abs(v[i]) > v_[i]) what += " velocity" + index;
      if (std::abs(a[i]) > a_[i]) what += " acceleration" + index;
      if (std::abs(j[i]) > j_[i]) what += " jerk" + index;
      if (q_next[i] < lo_[i] || q_next[i] > hi_[i]) what += " position" + index;
    }
    v_prev_ = v;
    a_prev_ = a;
    return what;
  }

 private:
  double dt_;
  Eigen::VectorXd lo_, hi_, v_, a_, j_, v_prev_, a_prev_;
};

}  // namespace baton::testing
