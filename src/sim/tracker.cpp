#include "baton/sim/tracker.hpp"

#include <algorithm>
#include <cmath>

namespace baton::sim {

bool line_of_sight_blocked(const Vector3& eye, const Vector3& target,
                           std::span<const WorldCapsule> capsules, double clearance) noexcept {
  const Vector3 d = target - eye;
  const double length = d.norm();
  if (!(length > clearance)) return false;
  const Vector3 end = eye + (1.0 - clearance / length) * d;
  for (const WorldCapsule& c : capsules) {
    if (closest_segments(eye, end, c.a, c.b).distance < c.radius) return true;
  }
  return false;
}

Frame apply_calibration_error(const TrackerParams& params, const Frame& pose) noexcept {
  const Matrix3 E = rotation_from_vector(params.calibration_rotation);
  const Vector3& c = params.calibration_centre;
  return {E * pose.R, c + E * (pose.p - c) + params.calibration_position};
}

Tracker::Tracker(const TrackerParams& params, double dt, std::uint64_t seed)
    : params_(params),
      dt_(dt),
      period_(std::max(1, static_cast<int>(std::lround(1.0 / (params.rate * dt))))),
      latency_(static_cast<int>(std::lround(params.latency / dt))),
      jitter_(std::min(latency_, static_cast<int>(std::floor(params.latency_jitter / dt + 1e-9)))),
      rng_(seed),
      pending_(static_cast<std::size_t>((latency_ + jitter_) / period_ + 2)) {}

bool Tracker::scheduled_dropout(double t) const noexcept {
  for (const Dropout& d : params_.dropouts) {
    if (t >= d.start && t < d.start + d.duration) return true;
  }
  return false;
}

void Tracker::prime(const Frame& initial_pose, bool visible) noexcept {
  head_ = count_ = 0;
  captured_any_ = false;
  capture(0, initial_pose, visible);
}

void Tracker::reprime(const Frame& initial_pose, bool visible) noexcept {
  if (captured_any_ && last_capture_ == 0 && count_ > 0) {
    capture(0, initial_pose, visible);  // the same capture step: the pose is replaced
  } else {
    prime(initial_pose, visible);
  }
}

void Tracker::capture(std::uint64_t k, const Frame& pose, bool visible) noexcept {
  const std::size_t n = pending_.size();
  if (captured_any_ && k == last_capture_ && count_ > 0) {
    // The same capture step again (prime, then step 0): the later call's pose counts.
    Capture& last = pending_[(head_ + count_ - 1) % n];
    last.pose = pose;
    last.visible = visible;
    return;
  }
  // Uniform over the whole steps −jitter … +jitter (drawn only with a jitter, so that a tracker
  // without one keeps the random stream of one without the feature).
  const int jitter =
      jitter_ > 0 ? static_cast<int>(rng_.uniform() * (2 * jitter_ + 1)) - jitter_ : 0;
  if (count_ == n) {  // cannot happen with the capacity of the constructor; keep the newest
    head_ = (head_ + 1) % n;
    --count_;
  }
  Capture& c = pending_[(head_ + count_) % n];
  ++count_;
  c.step = k;
  c.deliver = k + static_cast<std::uint64_t>(latency_ + jitter);
  c.pose = pose;
  c.visible = visible;
  captured_any_ = true;
  last_capture_ = k;
}

void Tracker::step(std::uint64_t k, const Frame& true_pose, bool visible) noexcept {
  if (k % static_cast<std::uint64_t>(period_) == 0) capture(k, true_pose, visible);
  // Deliver the newest capture that is due; older ones still pending are stale and skipped (the
  // tracker's driver hands out the latest sample).
  const std::size_t n = pending_.size();
  std::size_t due = count_;
  for (std::size_t i = 0; i < count_; ++i) {
    if (pending_[(head_ + i) % n].deliver <= k) due = i;
  }
  if (due == count_) return;
  const Capture c = pending_[(head_ + due) % n];
  head_ = (head_ + due + 1) % n;
  count_ -= due + 1;
  deliver(k, c);
}

void Tracker::deliver(std::uint64_t k, const Capture& c) noexcept {
  const double t = static_cast<double>(k) * dt_;
  // Dropouts are decided at delivery times.
  const double sample_period = static_cast<double>(period_) * dt_;
  const bool random_start = params_.dropout_rate > 0.0 && t >= random_dropout_end_ &&
                            rng_.uniform() < params_.dropout_rate * sample_period;
  if (random_start) random_dropout_end_ = t + params_.dropout_duration;
  if (!c.visible) ++occluded_;
  const bool drop = t < random_dropout_end_ || scheduled_dropout(t) || !c.visible;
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
  const Frame T = apply_calibration_error(params_, c.pose);
  out_.pose.p = T.p + offset_p_ + params_.position_noise * np;
  out_.pose.R = rotation_from_vector(params_.angle_noise * nr) * offset_R_ * T.R;
  out_.stamp = static_cast<double>(c.step) * dt_;
  out_.valid = true;
  last_latency_ = static_cast<double>(k - c.step) * dt_;
  ++out_.sequence;
}

}  // namespace baton::sim
