#include "baton/sim/wrench_sensor.hpp"

#include <cmath>

namespace baton::sim {

namespace {
Vector3 random_direction(Random& rng) noexcept {
  Vector3 v(rng.gaussian(), rng.gaussian(), rng.gaussian());
  const double n = v.norm();
  return n > 1e-12 ? Vector3(v / n) : Vector3(Vector3::UnitX());
}
}  // namespace

WrenchSensor::WrenchSensor(const WrenchParams& params, double dt, std::uint64_t seed) noexcept
    : params_(params),
      dt_(dt),
      rng_(seed),
      a_(std::exp(-kDriftSteps * dt / params.drift_time_constant)),
      b_(std::sqrt(1.0 - a_ * a_)) {
  bias0_.force = params.bias_force * random_direction(rng_);
  bias0_.moment = params.bias_moment * random_direction(rng_);
  bias_ = bias0_;
}

void WrenchSensor::step(const Wrench& w) noexcept {
  // Exact discretisation of an Ornstein–Uhlenbeck process around the initial bias, updated every
  // kDriftSteps steps (the drift's time constant is tens of seconds).
  if (++steps_ % kDriftSteps == 0) {
    for (int i = 0; i < 3; ++i) {
      bias_.force[i] = bias0_.force[i] + a_ * (bias_.force[i] - bias0_.force[i]) +
                       b_ * params_.drift_force * rng_.gaussian();
      bias_.moment[i] = bias0_.moment[i] + a_ * (bias_.moment[i] - bias0_.moment[i]) +
                        b_ * params_.drift_moment * rng_.gaussian();
    }
  }
  for (int i = 0; i < 3; ++i) {
    out_.force[i] = w.force[i] + bias_.force[i] + params_.force_noise * rng_.gaussian();
    out_.moment[i] = w.moment[i] + bias_.moment[i] + params_.moment_noise * rng_.gaussian();
  }
}

}  // namespace baton::sim
