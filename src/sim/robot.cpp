#include "baton/sim/robot.hpp"

#include <cmath>

#include "baton/error.hpp"

namespace baton::sim {

Robot::Robot(std::shared_ptr<const model::RobotModel> model_ptr, const Eigen::VectorXd& q0,
             std::string_view tool_link)
    : model_(model_ptr ? std::move(model_ptr) : throw Error("sim::Robot: no robot model")),
      tool_index_(model_->link_index(
          tool_link.empty() ? std::string_view(model_->description().tool) : tool_link)) {
  const model::RobotModel& model = *model_;
  const int n = model.num_joints();
  if (q0.size() != n) {
    throw Error("sim::Robot: q0 has " + std::to_string(q0.size()) + " entries, the model " +
                std::to_string(n) + " joints");
  }
  q_ = q0;
  qdot_ = Eigen::VectorXd::Zero(n);
  qddot_ = Eigen::VectorXd::Zero(n);
  lower_ = model.position_lower();
  upper_ = model.position_upper();
  vmax_ = model.velocity_limits();
  amax_ = model.acceleration_limits();
  jmax_ = model.jerk_limits();
  poses_.resize(static_cast<std::size_t>(model.num_links()));
  for (const auto& c : model.collision_capsules()) {
    capsule_links_.push_back(model.link_index(c.link));
  }
  capsules_.resize(capsule_links_.size());
  update_poses();
}

void Robot::set_motion(const Eigen::VectorXd& qdot, const Eigen::VectorXd& qddot) noexcept {
  if (qdot.size() != q_.size() || qddot.size() != q_.size() || !qdot.allFinite() ||
      !qddot.allFinite()) {
    return;
  }
  qdot_ = qdot;
  qddot_ = qddot;
}

void Robot::reset(const Eigen::VectorXd& q0) noexcept {
  if (q0.size() != q_.size()) return;
  q_ = q0;
  qdot_.setZero();
  qddot_.setZero();
  tool_velocity_.setZero();
  status_ = RobotStatus{};
  update_poses();
}

void Robot::update_poses() noexcept {
  model_->forward_kinematics(q_, poses_);
  const auto& defs = model_->collision_capsules();
  for (std::size_t i = 0; i < capsules_.size(); ++i) {
    const Frame& T = poses_[static_cast<std::size_t>(capsule_links_[i])];
    capsules_[i].a = T.R * defs[i].a + T.p;
    capsules_[i].b = T.R * defs[i].b + T.p;
    capsules_[i].radius = defs[i].radius;
  }
}

void Robot::set_state(const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& qdot, double dt) noexcept {
  if (q.size() != q_.size() || qdot.size() != q_.size()) return;
  const Vector3 p_before = tool().p;
  qddot_ = (qdot - qdot_) / dt;
  qdot_ = qdot;
  q_ = q;
  update_poses();
  tool_velocity_ = (tool().p - p_before) / dt;
}

void Robot::step(const Eigen::Ref<const Eigen::VectorXd>& qdot, double dt) noexcept {
  const Eigen::Index n = q_.size();
  bool ok = qdot.size() == n;
  for (Eigen::Index i = 0; ok && i < n; ++i)
    ok = std::isfinite(qdot[i]);
  const Vector3 p_before = tool().p;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double v = ok ? qdot[i] : 0.0;
    const double a = (v - qdot_[i]) / dt;
    const double j = (a - qddot_[i]) / dt;
    if (std::abs(v) > vmax_[i] * (1.0 + 1e-9)) ++status_.velocity_violations;
    if (std::abs(a) > amax_[i] * (1.0 + 1e-6)) ++status_.acceleration_violations;
    if (std::abs(j) > jmax_[i] * (1.0 + 1e-6)) ++status_.jerk_violations;
    qddot_[i] = a;
    qdot_[i] = v;
    double qi = q_[i] + v * dt;
    if (qi < lower_[i] || qi > upper_[i]) {
      ++status_.position_violations;
      qi = qi < lower_[i] ? lower_[i] : upper_[i];
    }
    q_[i] = qi;
  }
  if (!ok) ++status_.rejected_commands;
  update_poses();
  tool_velocity_ = (tool().p - p_before) / dt;
}

}  // namespace baton::sim
