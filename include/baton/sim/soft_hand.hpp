#pragma once
// The one-actuator soft hand: one command (open / close / hold), a closure that moves linearly
// between 0 (open) and 1 (closed) in the configured closing/opening times, and stays where it is
// under hold.

#include "baton/handover/hand.hpp"
#include "baton/sim/scenario.hpp"

namespace baton::sim {

using handover::HandCommand;
using handover::HandState;

/// The simulated soft hand's actuator (its grasp is decided by the World from the rod's pose).
class SoftHand {
 public:
  /// An open hand with `params`' closing and opening times.
  explicit SoftHand(const HandParams& params) noexcept : params_(params) {}

  /// Advances the actuator by dt [s] under `command`. Returns true in the step in which the
  /// hand finishes closing (the moment the grasp is decided).
  bool step(HandCommand command, double dt) noexcept;

  /// open, closing, closed, opening or stopped (held between open and closed).
  HandState state() const noexcept { return state_; }
  /// Closure 0 (open) … 1 (closed).
  double closure() const noexcept { return closure_; }
  /// Forces the hand closed (a rod placed in the hand at the start).
  void set_closed() noexcept {
    closure_ = 1.0;
    state_ = HandState::closed;
  }

 private:
  HandParams params_;
  HandState state_ = HandState::open;
  double closure_ = 0.0;
};

}  // namespace baton::sim
