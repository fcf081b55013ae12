#pragma once
// Private to the library (src/, not installed). Reference workloads for timing one control cycle:
// the paper's reaching spec (eq. 5–8) and passing spec (eq. 9–12), each with the joint-limit box,
// on a robot with a description (the shipped Panda by default), driven along a realistic
// closed-loop motion (q += q̇·dt). Every link and the start configuration come from the robot's
// description, none by name. Used by bench/bench_handover_phases.cpp, bench_handover_scaling.cpp,
// bench_handover_reach_avoid.cpp and `baton bench control`.

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "baton/control/controller.hpp"
#include "baton/handover/phases.hpp"
#include "baton/model/robot_model.hpp"

namespace baton::handover {

/// One of the workloads. Setup allocates; step() only writes inputs and calls update().
class PhaseBenchmark {
 public:
  /// `reaching_avoid` (issue 13's reach_avoid): the reaching spec with the skill's collision-
  /// avoidance rows (add_avoidance with the default AvoidanceParameters and the description's
  /// self pairs: every robot capsule from link 3 on against the person's hand and forearm and the
  /// table, those but the hand's against the rod, the self-collision pairs), the person's hand
  /// 10–18 cm below the reach's rod and their forearm going down and out towards where they
  /// stand — near contact, so that the person rows come within their influence distance.
  enum class Phase { reaching, passing, reaching_avoid };
  /// Adds rows to the phase's spec before it is compiled (the scaling benchmark's extra rows).
  using Extend = std::function<void(task::TaskSpec& spec, const expr::FrameExpr& tool)>;

  /// On the shipped Panda (models_dir/panda).
  PhaseBenchmark(const std::filesystem::path& models_dir, Phase phase, const Extend& extend = {});
  /// On `robot`, which must carry a robot description (its tool controlled, its ready
  /// configuration the start); throws baton::Error if it has none.
  PhaseBenchmark(model::RobotModel robot, Phase phase, const Extend& extend = {});
  /// The scaling workload's extra rows: `registered` soft inequality rows "clearance<k>", planes
  /// n·p ≥ level on the origins of the tool, the wrist (the child link of the last actuated joint;
  /// the Panda's link 7) and the elbow (the child link of actuated joint ⌊n/2⌋ + 1 of n; the
  /// Panda's link 4), each plane 2–8 cm from its point at the ready configuration (seed 7; gain
  /// 10 1/s, weight 100), so that the reach moves towards many of them and the rows that take
  /// part bind or come close.
  static Extend clearance_rows(int registered);
  ~PhaseBenchmark();

  /// Restarts the motion at the ready pose.
  void reset() noexcept;
  /// Writes this cycle's inputs: the object's motion and the re-planning for reaching, a person's
  /// varying pull for passing (the application's work, not timed as part of update()).
  void prepare() noexcept;
  /// Runs Controller::update() and integrates q. Returns its status.
  control::Status update() noexcept;
  /// prepare() and update().
  control::Status step() noexcept {
    prepare();
    return update();
  }

  const control::Controller& controller() const noexcept { return *controller_; }
  /// For switching rows between cycles.
  control::Controller& controller() noexcept { return *controller_; }
  const Eigen::VectorXd& q() const noexcept { return q_; }
  /// reaching_avoid: the controller's indices of the person, rod and self rows (the table's are
  /// in the spec too, far below the reach); empty otherwise.
  const std::vector<int>& avoidance_rows() const noexcept { return avoidance_rows_; }

 private:
  struct Inputs;
  Phase phase_;
  model::RobotModel robot_;
  std::unique_ptr<task::TaskSpec> spec_;
  std::unique_ptr<control::Controller> controller_;
  std::unique_ptr<Inputs> inputs_;
  Eigen::VectorXd ready_;  // the description's ready configuration, where the motion starts
  Eigen::VectorXd q_;
  std::vector<expr::Frame> poses_;
  std::vector<int> avoidance_rows_;
  int tool_link_ = 0;
  long step_ = 0;
};

}  // namespace baton::handover
