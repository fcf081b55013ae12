#pragma once
// The object tracker (an HTC Vive-like pose tracker): samples the true {obj} pose at its own rate,
// adds white noise and a persistent offset, and delivers each sample `latency` later; dropouts
// (random and scheduled) make it invalid, and each re-acquisition jumps the offset.

#include <cstdint>
#include <vector>

#include "baton/sim/geometry.hpp"
#include "baton/sim/random.hpp"
#include "baton/sim/scenario.hpp"

namespace baton::sim {

/// What the skill sees of the object.
struct TrackedPose {
  Frame pose;                  ///< measured {obj} in {w}
  double stamp = -1.0;         ///< capture time of the sample [s] (< 0: no sample yet)
  bool valid = false;          ///< false before the first sample and during a dropout
  std::uint64_t sequence = 0;  ///< increments with every delivered sample
};

class Tracker {
 public:
  /// Allocates the delay line. `dt`: the world's step [s].
  Tracker(const TrackerParams& params, double dt, std::uint64_t seed);

  /// The pose at time 0, before the first step: fills the delay line, so the first samples
  /// delivered (after the latency) are of the pose the world started with.
  void prime(const Frame& initial_pose) noexcept;
  /// Records the true pose at step `step_index` (time step_index·dt) and delivers what is due.
  void step(std::uint64_t step_index, const Frame& true_pose) noexcept;

  const TrackedPose& output() const noexcept { return out_; }
  bool in_dropout() const noexcept { return dropped_; }
  std::uint64_t dropouts() const noexcept { return dropout_count_; }
  int period_steps() const noexcept { return period_; }
  int latency_steps() const noexcept { return latency_; }

 private:
  bool scheduled_dropout(double t) const noexcept;

  TrackerParams params_;
  double dt_;
  int period_;
  int latency_;
  Random rng_;
  std::vector<Frame> history_;  // ring buffer of true poses, latency_ + 1 long
  TrackedPose out_;
  Vector3 offset_p_ = Vector3::Zero();
  Matrix3 offset_R_ = Matrix3::Identity();
  bool dropped_ = false;
  double random_dropout_end_ = -1.0;
  std::uint64_t dropout_count_ = 0;
};

}  // namespace baton::sim
