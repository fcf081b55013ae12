#pragma once
// The object tracker (an HTC Vive-like pose tracker): captures the true {obj} pose at its own
// rate, applies the tracker-to-robot calibration error, adds white noise and a persistent offset,
// and delivers each capture `latency` ± jitter later; occlusion (a capture made while the line of
// sight is blocked), dropouts (random and scheduled) make it invalid, and each re-acquisition
// jumps the offset.
//
// Independent of the kinematic world: the inputs are the true pose and whether the rod is
// visible (line_of_sight_blocked computes that from capsules for any backend).

#include <cstdint>
#include <span>
#include <vector>

#include "baton/handover/robot_state.hpp"
#include "baton/sim/geometry.hpp"
#include "baton/sim/random.hpp"
#include "baton/sim/scenario.hpp"

namespace baton::sim {

/// What the skill sees of the object (baton/handover/robot_state.hpp).
using TrackedPose = handover::ObjectPose;

/// True if the segment from `eye` to `target` passes through one of `capsules` ({w}). The last
/// `clearance` [m] before the target are not checked (the tracker's own mount). noexcept.
bool line_of_sight_blocked(const Vector3& eye, const Vector3& target,
                           std::span<const WorldCapsule> capsules, double clearance) noexcept;

/// The tracker-to-robot calibration error of `params` applied to a pose in {w}.
Frame apply_calibration_error(const TrackerParams& params, const Frame& pose) noexcept;

/// The simulated object tracker: captures the rod's pose at its rate, delivers it after the
/// latency (with jitter), with noise, dropouts, occlusion and calibration error (TrackerParams).
class Tracker {
 public:
  /// Allocates the queue of pending captures. `dt`: the world's step [s].
  Tracker(const TrackerParams& params, double dt, std::uint64_t seed);

  /// The pose at time 0, before the first step: the capture at step 0, so the first sample
  /// delivered (after the latency) is of the pose the world started with.
  void prime(const Frame& initial_pose, bool visible = true) noexcept;
  /// prime() again before the first step (a world restarted with another initial pose): the
  /// initial capture keeps its random draws and takes this pose, as if prime() had been given
  /// it. Without an initial capture pending, prime().
  void reprime(const Frame& initial_pose, bool visible = true) noexcept;
  /// Records the true pose at step `step_index` (time step_index·dt), captured if the step is a
  /// capture step (`visible`: the line of sight is clear), and delivers what is due. noexcept,
  /// allocation-free.
  void step(std::uint64_t step_index, const Frame& true_pose, bool visible = true) noexcept;

  /// The last delivered sample (what the skill sees).
  const TrackedPose& output() const noexcept { return out_; }
  /// Whether the rod is lost (a dropout or an occlusion).
  bool in_dropout() const noexcept { return dropped_; }
  /// Losses of the rod (dropouts and occlusions, each counted once at its start).
  std::uint64_t dropouts() const noexcept { return dropout_count_; }
  /// Deliveries of a sample captured while the line of sight was blocked.
  std::uint64_t occluded_samples() const noexcept { return occluded_; }
  /// True if step `step_index` is a capture step (the visibility passed to step() then counts).
  bool captures_at(std::uint64_t step_index) const noexcept {
    return step_index % static_cast<std::uint64_t>(period_) == 0;
  }
  int period_steps() const noexcept { return period_; }    ///< world steps between captures
  int latency_steps() const noexcept { return latency_; }  ///< the latency in world steps
  int jitter_steps() const noexcept { return jitter_; }    ///< the jitter's bound in world steps
  /// The last delivered sample's latency [s] (delivery − capture).
  double last_latency() const noexcept { return last_latency_; }

 private:
  struct Capture {
    std::uint64_t step = 0;     // capture step
    std::uint64_t deliver = 0;  // delivery step
    Frame pose;                 // true pose at capture
    bool visible = true;
  };
  bool scheduled_dropout(double t) const noexcept;
  void capture(std::uint64_t step_index, const Frame& pose, bool visible) noexcept;
  void deliver(std::uint64_t step_index, const Capture& c) noexcept;

  TrackerParams params_;
  double dt_;
  int period_;
  int latency_;
  int jitter_;
  Random rng_;
  std::vector<Capture> pending_;  // ring buffer of captures not yet delivered
  std::size_t head_ = 0, count_ = 0;
  bool captured_any_ = false;
  std::uint64_t last_capture_ = 0;
  TrackedPose out_;
  Vector3 offset_p_ = Vector3::Zero();
  Matrix3 offset_R_ = Matrix3::Identity();
  bool dropped_ = false;
  double random_dropout_end_ = -1.0;
  std::uint64_t dropout_count_ = 0;
  std::uint64_t occluded_ = 0;
  double last_latency_ = 0.0;
};

}  // namespace baton::sim
