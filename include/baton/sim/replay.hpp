#pragma once
// A recorded object motion (e.g. motion capture of a person handing over a rod) that drives the
// simulated giver instead of the minimum-jerk reach (docs/campaign.md, "Replay"). The recording is
// a CSV file `t,x,y,z,qx,qy,qz,qw`: time [s] and the pose of the rod's {obj} frame (on its axis at
// the robot's grasp height, z = the axis) in the recording's frame, placed in {w} by an optional
// rigid transform. Loading allocates and throws baton::Error naming the file and the line;
// sampling (`MotionRecording::at`) allocates nothing and never throws.

#include <Eigen/Geometry>
#include <cstddef>
#include <filesystem>
#include <string_view>
#include <vector>

#include "baton/sim/geometry.hpp"

namespace baton::sim {

/// A recorded motion of the rod's {obj} frame: samples of time and pose in {w}.
class MotionRecording {
 public:
  /// At least one sample; times strictly increasing [s]; poses in {w}.
  MotionRecording(std::vector<double> times, std::vector<Frame> poses);

  /// The number of samples (≥ 1).
  std::size_t size() const noexcept { return t_.size(); }
  double start_time() const noexcept { return t_.front(); }            ///< first sample's time [s]
  double end_time() const noexcept { return t_.back(); }               ///< last sample's time [s]
  double duration() const noexcept { return t_.back() - t_.front(); }  ///< [s]
  const Frame& front() const noexcept { return poses_.front(); }       ///< the first pose, {w}
  const Frame& back() const noexcept { return poses_.back(); }         ///< the last pose, {w}
  double time(std::size_t i) const noexcept { return t_[i]; }          ///< sample i's time [s]
  const Frame& pose(std::size_t i) const noexcept { return poses_[i]; }  ///< sample i's pose, {w}

  /// The pose at recording time t [s]: linear in position, slerp in orientation between the two
  /// samples around t; the first (last) pose before (after) the recording. `cursor` is a sample
  /// index the caller keeps between calls (start at 0): a search from it is O(1) for increasing t.
  Frame at(double t, std::size_t& cursor) const noexcept;

 private:
  std::vector<double> t_;
  std::vector<Frame> poses_;
  std::vector<Eigen::Quaterniond> q_;
};

/// Reads a recording. Lines: an optional header `t,x,y,z,qx,qy,qz,qw`, then one sample per line
/// (8 numbers, comma-separated); blank lines and lines starting with '#' are skipped. Each pose is
/// mapped to {w} as `transform * pose`. Throws baton::Error naming the file and line for a wrong
/// column count, a non-number, a non-increasing time or a zero quaternion.
MotionRecording load_recording(const std::filesystem::path& file, const Frame& transform = Frame{});
/// The same from a CSV text; `source` names it in error messages.
MotionRecording recording_from_string(std::string_view csv, std::string_view source = "<string>",
                                      const Frame& transform = Frame{});

}  // namespace baton::sim
