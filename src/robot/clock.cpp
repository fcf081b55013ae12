#include "baton/robot/clock.hpp"

#include <cerrno>
#include <cmath>
#include <ctime>

namespace baton::robot {

double SteadyClock::now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void SteadyClock::sleep_until(double t) noexcept {
  if (!(t > 0.0)) return;
  timespec ts{};
  const double whole = std::floor(t);
  ts.tv_sec = static_cast<time_t>(whole);
  ts.tv_nsec = static_cast<long>((t - whole) * 1e9);
  if (ts.tv_nsec >= 1000000000L) {
    ts.tv_sec += 1;
    ts.tv_nsec -= 1000000000L;
  }
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void ManualClock::sleep_until(double t) noexcept {
  double now = t_.load(std::memory_order_acquire);
  while (now < t && !t_.compare_exchange_weak(now, t, std::memory_order_acq_rel)) {
  }
}

void ManualClock::advance(double dt) noexcept {
  double now = t_.load(std::memory_order_acquire);
  while (!t_.compare_exchange_weak(now, now + dt, std::memory_order_acq_rel)) {
  }
}

}  // namespace baton::robot
