#pragma once
// The runner's time base (docs/realtime.md): now() and an absolute sleep. SteadyClock is the
// system's monotonic clock; ManualClock is a clock the caller moves (deterministic tests, replay).
// Both calls are noexcept and allocation-free.

#include <atomic>

namespace baton::robot {

/// A time base the runner reads and sleeps on.
class Clock {
 public:
  virtual ~Clock() = default;
  /// The time [s] (any fixed origin).
  virtual double now() noexcept = 0;
  /// Returns at time `t` [s] or later (at once if `t` has passed).
  virtual void sleep_until(double t) noexcept = 0;

 protected:
  Clock() = default;                         ///< for the clocks
  Clock(const Clock&) = default;             ///< for the clocks
  Clock& operator=(const Clock&) = default;  ///< for the clocks
};

/// CLOCK_MONOTONIC; sleep_until is clock_nanosleep with an absolute time (resumed on a signal).
class SteadyClock final : public Clock {
 public:
  double now() noexcept override;
  void sleep_until(double t) noexcept override;
};

/// A clock that only moves when told: sleep_until(t) sets the time to t (if later), advance(dt)
/// moves it on (a test's slow cycle). Safe to move from another thread.
class ManualClock final : public Clock {
 public:
  /// Starts at `t` [s].
  explicit ManualClock(double t = 0.0) noexcept : t_(t) {}
  double now() noexcept override { return t_.load(std::memory_order_acquire); }
  void sleep_until(double t) noexcept override;
  /// Moves the time on by `dt` [s].
  void advance(double dt) noexcept;

 private:
  std::atomic<double> t_;
};

}  // namespace baton::robot
