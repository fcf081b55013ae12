#include "baton/robot/stop_ramp.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "baton/error.hpp"

namespace baton::robot {

namespace {

constexpr long kLongestStop = 30000;  // cycles

}  // namespace

StopRamp::StopRamp(Eigen::VectorXd velocity_limits, Eigen::VectorXd acceleration_limits,
                   Eigen::VectorXd jerk_limits, double dt, double share)
    : vmax_(std::move(velocity_limits)),
      amax_(std::move(acceleration_limits)),
      jmax_(std::move(jerk_limits)),
      dt_(dt),
      share_(share) {
  const Eigen::Index n = vmax_.size();
  if (amax_.size() != n || jmax_.size() != n) {
    throw Error("StopRamp: the velocity, acceleration and jerk limits differ in size");
  }
  if (!(dt > 0.0) || !(share > 0.0 && share <= 1.0)) {
    throw Error("StopRamp: dt must be > 0 and share in (0, 1]");
  }
  if (!(vmax_.array() > 0.0).all() || !(amax_.array() > 0.0).all() ||
      !(jmax_.array() > 0.0).all()) {
    throw Error("StopRamp: every joint needs positive velocity, acceleration and jerk limits");
  }
  v_ = Eigen::VectorXd::Zero(n);
  a_ = v_;
  v_scratch_ = v_;
  a_scratch_ = v_;
}

StopRamp::StopRamp(const model::RobotModel& robot, double dt, double share)
    : StopRamp(robot.velocity_limits(), robot.acceleration_limits(), robot.jerk_limits(), dt,
               share) {}

bool StopRamp::advance(Eigen::VectorXd& v, Eigen::VectorXd& a) const noexcept {
  bool rest = true;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double vi = v[i], ai = a[i];
    if (vi == 0.0 && ai == 0.0) continue;
    const double A = share_ * amax_[i];
    double J = share_ * jmax_[i];
    // Releasing an acceleration that still drives the joint towards its velocity limit: with the
    // share of the jerk the velocity would gain a²/(2·share·j) and could pass the limit (from a
    // state the joint-limit box left, which guarantees v + (a − j·dt/2)²/(2j) ≤ v_max only with
    // the full jerk): then the full jerk limit, less the round-off the box allows for too.
    if (vi * ai > 0.0 && std::abs(vi) + ai * ai / (2.0 * J) > vmax_[i]) {
      J = jmax_[i] * (1.0 - 1e-9);
    }
    const double dj = J * dt_;  // the most the acceleration may move in one cycle
    double next;
    const double land = -vi / dt_;  // the acceleration that lands on v = 0 now
    if (std::abs(land - ai) <= dj && std::abs(land) <= dj) {
      next = land;  // ... and the next cycle can take the acceleration to zero
    } else {
      const double vs = vi + ai * std::abs(ai) / (2.0 * J);
      const double target = -std::copysign(std::min(A, std::sqrt(2.0 * J * std::abs(vs))), vs);
      next = std::clamp(target, ai - dj, ai + dj);
    }
    a[i] = next;
    v[i] = next == land ? 0.0 : vi + next * dt_;
    rest = false;
  }
  return rest;
}

void StopRamp::start(const Eigen::Ref<const Eigen::VectorXd>& v0,
                     const Eigen::Ref<const Eigen::VectorXd>& a0) noexcept {
  k_ = 0;
  steps_ = 0;
  v_.setZero();
  a_.setZero();
  if (v0.size() != v_.size() || a0.size() != a_.size()) return;
  for (Eigen::Index i = 0; i < v_.size(); ++i) {
    // A non-finite start (it never should be) stops from rest.
    const bool finite = std::isfinite(v0[i]) && std::isfinite(a0[i]);
    v_[i] = finite ? v0[i] : 0.0;
    a_[i] = finite ? a0[i] : 0.0;
  }
  // The duration: the stop played once on copies.
  v_scratch_ = v_;
  a_scratch_ = a_;
  while (steps_ < kLongestStop && !advance(v_scratch_, a_scratch_))
    ++steps_;
}

void StopRamp::step(Eigen::Ref<Eigen::VectorXd> v) noexcept {
  if (k_ < steps_) {
    advance(v_, a_);
    ++k_;
    if (k_ == steps_) {
      v_.setZero();
      a_.setZero();
    }
  }
  v = v_;
}

}  // namespace baton::robot
