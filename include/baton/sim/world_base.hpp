#pragma once
// The part of a world both backends share (docs/physics.md, "The seam"): the person, the soft
// hand's timing, the rod's tracker and the tracked arm, the wrench sensor and the hand motion it
// includes, what the controller measures, the ground truth the judge reads, the outcome flags and
// the collision events. The kinematic World and the MujocoWorld derive from it and add the robot,
// the rod and the contacts; the per-step code here is noexcept and allocation-free.

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "baton/sim/world_backend.hpp"

namespace baton::sim {

/// The shared part of the worlds: the person, the sensors, the measurements, the truth, the
/// status and the collision events (see the file comment). Setup allocates and throws
/// baton::Error; everything else is noexcept and allocation-free.
class WorldBase : public WorldBackend {
 public:
  const Measurements& measurements() const noexcept final { return meas_; }
  const Truth& truth() const noexcept final { return truth_; }
  const WorldStatus& status() const noexcept final { return status_; }
  std::span<const CollisionEvent> collisions() const noexcept final {
    return {events_.data(), event_count_};
  }
  const Scenario& scenario() const noexcept final { return scenario_; }
  const model::RobotModel& model() const noexcept final { return *model_; }
  const Human& human() const noexcept final { return human_; }
  const SoftHand& hand() const noexcept { return hand_; }                 ///< the hand's timing
  const Tracker& tracker() const noexcept { return tracker_; }            ///< the rod's tracker
  const WrenchSensor& wrench_sensor() const noexcept { return wrench_; }  ///< the wrist's sensor
  /// The hand's motion the wrench includes (backward differences of {tf}).
  const HandMotion& hand_motion() const noexcept { return hand_motion_.motion(); }
  /// The person's body capsules in {w} (BodyPart order) after the last step.
  const Body& human_body() const noexcept { return body_; }

 protected:
  /// Validates the scenario (throws baton::Error naming it) and sets up the person and the
  /// sensors from its seed; `who` names the world in errors ("sim::World").
  WorldBase(std::shared_ptr<const model::RobotModel> model, const Scenario& scenario,
            const char* who);
  WorldBase(WorldBase&&) noexcept = default;             ///< for the worlds
  WorldBase& operator=(WorldBase&&) noexcept = default;  ///< for the worlds

  /// The rod's cylinder axis end points (bottom, top) in {w} for the rod at `rod`.
  void rod_axis(const Frame& rod, Vector3& bottom, Vector3& top) const noexcept;
  /// The next step: counts it, sets the time; returns the step's index.
  std::uint64_t begin_step() noexcept;
  /// What the person perceives of the previous step: the rod (pose, velocity), whether the robot
  /// holds it, the load the person carries, the robot's hand.
  HumanPerception perception(const Frame& rod, const Vector3& rod_velocity,
                             bool robot_holds) const noexcept;
  /// Before the first step: the trackers capture the rod (`visible`: not occluded) and the arm,
  /// the measurements are the robot's state and the noiseless wrench of truth_. `again`: the
  /// sensors were primed before (a restart, WorldBackend::restart): their random draws are kept.
  void prime_sensors(const Frame& rod, bool visible, bool again = false) noexcept;
  /// After the step's physics: the judge's force limit and let-go checks (`reached`: the robot's
  /// hand had reached the rod, WorldLimits::reach_distance), the trackers and the wrench sensor,
  /// the measurements, the command status and the time limit. `rod` is the true rod, `robot` the
  /// measured robot, `commanded` the robot whose command checks count.
  void sense(std::uint64_t k, const Frame& rod, bool robot_holds, bool reached, const Robot& robot,
             const Robot& commanded) noexcept;
  /// The ground truth of poses, holder, person and rod for the rod at `rod`, the tool at `tool`.
  void fill_truth(const Frame& rod, const Frame& tool, bool robot_holds) noexcept;
  /// A collision event (ends the trial); beyond the capacity counted as dropped.
  void record(CollisionKind kind, int capsule, std::string_view other, double depth) noexcept;
  /// The rod's top end is hidden from the tracker by a robot capsule (if occlusion is on).
  bool rod_occluded(const Frame& rod, std::span<const WorldCapsule> capsules) const noexcept;

  std::shared_ptr<const model::RobotModel> model_;  ///< the robot both backends simulate
  Scenario scenario_;                               ///< the stage's scenario, as given
  SoftHand hand_;                                   ///< the robot's hand (closing, grip)
  Human human_;                                     ///< the person
  Tracker tracker_;                                 ///< the rod's tracker
  /// The person's hand centre, wrist, elbow (the arm), shoulder, pelvis and head (the body).
  std::array<Tracker, 6> arm_trackers_;
  WrenchSensor wrench_;                 ///< the wrist's force/torque sensor
  HandMotionEstimator hand_motion_;     ///< the flange's motion, for the sensor's inertial load
  Measurements meas_;                   ///< what the skill receives this step
  Truth truth_;                         ///< the judge's ground truth this step
  WorldStatus status_;                  ///< the trial's status (time limit, failures)
  std::vector<CollisionEvent> events_;  ///< the collision events (fixed capacity)
  std::size_t event_count_ = 0;         ///< collision events recorded, dropped ones included
  Body body_{};  ///< the person's body capsules in {w}, set by the backend every step

 private:
  Vector3 arm_point(std::size_t i) const noexcept;
  void track_arm() noexcept;
  void check_limits(bool robot_holds, bool reached) noexcept;

  double force_over_since_ = -1.0;
  bool human_held_ = false;  // the person held the rod after the previous step
};

/// The sub-seed of stream `stream` of a scenario's seed (the person 1, the tracker 2, the wrench
/// sensor 3, the tracked arm 4–6).
std::uint64_t sub_seed(std::uint64_t seed, std::uint64_t stream) noexcept;

}  // namespace baton::sim
