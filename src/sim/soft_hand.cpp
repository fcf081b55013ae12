#include "baton/sim/soft_hand.hpp"

#include <algorithm>

namespace baton::sim {

bool SoftHand::step(HandCommand command, double dt) noexcept {
  if (command == HandCommand::hold) {
    // The actuator stopped: the fingers stay; a hand already open or closed stays so.
    if (closure_ > 0.0 && closure_ < 1.0) state_ = HandState::stopped;
    return false;
  }
  if (command == HandCommand::close) {
    if (closure_ >= 1.0) {
      state_ = HandState::closed;
      return false;
    }
    closure_ = std::min(1.0, closure_ + dt / params_.closing_time);
    // Guard against rounding: finish within half a step.
    if (closure_ > 1.0 - 0.5 * dt / params_.closing_time) closure_ = 1.0;
    state_ = closure_ >= 1.0 ? HandState::closed : HandState::closing;
    return state_ == HandState::closed;
  }
  if (closure_ <= 0.0) {
    state_ = HandState::open;
    return false;
  }
  closure_ = std::max(0.0, closure_ - dt / params_.opening_time);
  if (closure_ < 0.5 * dt / params_.opening_time) closure_ = 0.0;
  state_ = closure_ <= 0.0 ? HandState::open : HandState::opening;
  return false;
}

}  // namespace baton::sim
