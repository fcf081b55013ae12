#include "baton/sim/tracker.hpp"

#include <algorithm>
#include <cmath>

namespace baton::sim {

Tracker::Tracker(const TrackerParams& params, double dt, std::uint64_t seed)
    : params_(params),
      dt_(dt),
      period_(std::max(1, static_cast<int>(std::lround(1.0 / (params.rate * dt))))),
      latency_(static_cast<int>(std::lround(params.latency / dt))),
      rng_(seed),
      history_(static_cast<std::size_t>(latency_ + 1)) {}

bool Tracker::scheduled_dropout(double t) const noexcept {
  for (const Dropout& d : params_.dropouts) {
    if (t >= d.start && t < d.start + d.duration) return true;
  }
  return false;
}

void Tracker::prime(const Frame& initial_pose) noexcept {
  std::fill(history_.begin(), history_.end(), initial_pose);
}

void Tracker::step(std::uint64_t step_index, const Frame& true_pose) noexcept {
  const std::size_t n = history_.size();
  history_[step_index % n] = true_pose;
  // Samples are captured every period (t = 0, T, 2T, ...) and delivered `latency` later.
  if (step_index < static_cast<std::uint64_t>(latency_)) return;
  const std::uint64_t captured = step_index - static_cast<std::uint64_t>(latency_);
  if (captured % static_cast<std::uint64_t>(period_) != 0) return;
  const double t = static_cast<double>(step_index) * dt_;
  // Dropouts are decided at delivery times.
  const double sample_period = static_cast<double>(period_) * dt_;
  const bool random_start = params_.dropout_rate > 0.0 && t >= random_dropout_end_ &&
                            rng_.uniform() < params_.dropout_rate * sample_period;
  if (random_start) random_dropout_end_ = t + params_.dropout_duration;
  const bool drop = t < random_dropout_end_ || scheduled_dropout(t);
  // Noise draws are made at every sample so that the random stream does not depend on dropouts.
  Vector3 np(rng_.gaussian(), rng_.gaussian(), rng_.gaussian());
  Vector3 nr(rng_.gaussian(), rng_.gaussian(), rng_.gaussian());
  if (drop && !dropped_) ++dropout_count_;
  if (!drop && dropped_) {
    // Re-acquisition: the calibration offset jumps.
    offset_p_ += params_.jump_position * Vector3(rng_.gaussian(), rng_.gaussian(), rng_.gaussian());
    offset_R_ = rotation_from_vector(params_.jump_angle *
                                     Vector3(rng_.gaussian(), rng_.gaussian(), rng_.gaussian())) *
                offset_R_;
  }
  dropped_ = drop;
  if (drop) {
    out_.valid = false;
    return;
  }
  const Frame& T = history_[captured % n];
  out_.pose.p = T.p + offset_p_ + params_.position_noise * np;
  out_.pose.R = rotation_from_vector(params_.angle_noise * nr) * offset_R_ * T.R;
  out_.stamp = static_cast<double>(captured) * dt_;
  out_.valid = true;
  ++out_.sequence;
}

}  // namespace baton::sim
