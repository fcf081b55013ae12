#include "baton/sim/sensor_variation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace baton::sim {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// Uniform on the unit sphere.
Vector3 random_direction(Random& rng) noexcept {
  const double z = rng.uniform(-1.0, 1.0);
  const double a = rng.uniform(0.0, 2.0 * std::numbers::pi);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(a), r * std::sin(a), z};
}
}  // namespace

void vary_sensors(Scenario& s, Random& rng) {
  const HumanParams& h = s.human;
  TrackerParams& t = s.tracker;
  t.position_noise *= rng.uniform(0.5, 2.0);
  t.angle_noise *= rng.uniform(0.5, 2.0);
  t.latency = rng.uniform(0.015, 0.035);
  t.dropout_rate = rng.uniform(0.0, 0.2);
  t.dropout_duration = rng.uniform(0.1, 0.5);
  if (rng.uniform() < 0.25) {
    // A dropout scheduled during the person's reach or the robot's approach.
    t.dropouts.push_back(
        {h.start_time + rng.uniform(0.0, h.reach_duration + 2.0), rng.uniform(0.1, 0.4)});
  }
  WrenchParams& w = s.wrench;
  w.bias_force = rng.uniform(1.0, 5.0);
  w.bias_moment = rng.uniform(0.2, 1.0);
  w.force_noise = rng.uniform(0.3, 0.8);
  w.moment_noise = rng.uniform(0.03, 0.08);
  // The evaluation world's sensor errors (drawn after the earlier ones, which keep their values).
  t.calibration_position = rng.uniform(0.0, 0.005) * random_direction(rng);
  t.calibration_rotation = rng.uniform(0.0, 1.0 * kDeg) * random_direction(rng);
  w.model_error_mass = rng.uniform(-0.5, 0.5);
  w.model_error_damping = rng.uniform(0.0, 4.0);
}

}  // namespace baton::sim
