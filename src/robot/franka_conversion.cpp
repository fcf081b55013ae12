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
  if (g.busy) return g.commanded_close ? HandState::closing : HandState::opening;
  if (g.commanded_close) return HandState::closed;  // grasped, or closed on nothing
  return HandState::open;
}

double hand_closure(const GripperFields& g) noexcept {
  if (!(g.max_width > 0.0) || !std::isfinite(g.width)) return 0.0;
  return std::clamp(1.0 - g.width / g.max_width, 0.0, 1.0);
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
