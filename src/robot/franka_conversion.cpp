#include "baton/robot/franka_conversion.hpp"

#include <algorithm>
#include <cmath>

namespace baton::robot::franka {

void to_robot_state(const StateFields& in, handover::RobotState& state) noexcept {
  state.time = in.time;
  for (Eigen::Index i = 0; i < 7 && i < state.q.size() && i < state.qdot.size(); ++i) {
    state.q[i] = in.q[static_cast<std::size_t>(i)];
    state.qdot[i] = in.dq[static_cast<std::size_t>(i)];
  }
  for (int i = 0; i < 3; ++i) {
    state.wrench.force[i] = -in.O_F_ext_hat_K[static_cast<std::size_t>(i)];
    state.wrench.moment[i] = -in.O_F_ext_hat_K[static_cast<std::size_t>(i + 3)];
  }
}

handover::HandState hand_state(const GripperFields& g) noexcept {
  using handover::HandState;
  switch (g.commanded) {
    case handover::HandCommand::close:
      // Closed: grasped, or closed on nothing.
      return g.busy ? HandState::closing : HandState::closed;
    case handover::HandCommand::open:
      return g.busy ? HandState::opening : HandState::open;
    case handover::HandCommand::hold:
      if (g.is_grasped) return HandState::closed;
      if (!g.busy && g.max_width > 0.0 && g.width >= g.max_width) return HandState::open;
      return HandState::stopped;
  }
  return HandState::stopped;
}

double hand_closure(const GripperFields& g) noexcept {
  if (!(g.max_width > 0.0) || !std::isfinite(g.width)) return 0.0;
  return std::clamp(1.0 - g.width / g.max_width, 0.0, 1.0);
}

void CommandStream::offer(const CycleCommand& command) noexcept {
  if (command.final) {
    // The last command (a zero velocity after the runner's stop): applied at the next cycle.
    slots_[0] = command;
    slots_[0].cycle = cycle_ + 1;
    used_.fill(false);
    used_[0] = true;
    return;
  }
  if (command.cycle <= cycle_ && cycle_ > 0) {
    ++late_;  // its cycle has passed: the motion went on without it
    return;
  }
  const std::size_t slot = command.cycle % kSlots;
  slots_[slot] = command;
  used_[slot] = true;
}

const std::array<double, 7>& CommandStream::next(std::uint64_t cycle) noexcept {
  cycle_ = cycle;
  for (std::size_t s = 0; s < kSlots; ++s) {
    if (used_[s] && slots_[s].final) {
      finished_ = true;
      for (std::size_t i = 0; i < 7; ++i) {
        a_[i] = (slots_[s].qdot[i] - v_[i]) / dt_;
        v_[i] = slots_[s].qdot[i];
      }
      return v_;
    }
  }
  const std::size_t slot = cycle % kSlots;
  if (used_[slot] && slots_[slot].cycle == cycle) {
    used_[slot] = false;
    started_ = true;
    for (std::size_t i = 0; i < 7; ++i) {
      a_[i] = (slots_[slot].qdot[i] - v_[i]) / dt_;
      v_[i] = slots_[slot].qdot[i];
    }
    return v_;
  }
  if (started_) {
    ++missed_;
    for (std::size_t i = 0; i < 7; ++i)
      v_[i] += dt_ * a_[i];  // constant acceleration
  }
  return v_;  // before baton's first command: at rest
}

std::array<double, 7> joint_velocities(const handover::RobotCommand& command) noexcept {
  std::array<double, 7> v{};
  for (Eigen::Index i = 0; i < 7 && i < command.joint_velocity.size(); ++i) {
    const double x = command.joint_velocity[i];
    v[static_cast<std::size_t>(i)] = std::isfinite(x) ? x : 0.0;
  }
  return v;
}

}  // namespace baton::robot::franka
