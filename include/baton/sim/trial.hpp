#pragma once
// One simulated handover trial: the handover skill (baton::handover) driving the simulated world
// (World), cycle by cycle at the scenario's dt, with the metrics of docs/conventions.md §6
// (docs/sim.md, "Trials, recording and the demo").
//
//   const TrialSpec spec = load_trial("models/scenarios/demo_fig7.yaml");
//   Trial trial(panda, spec, parameters);        // setup: compiles the skill, builds the world
//   trial.run(&recorder);                        // or nullptr: no recording, no allocation
//   const TrialSummary& s = trial.summary();
//
// A trial has one or more stages (scenarios). The simulated person is a giver or a receiver, so a
// bidirectional handover has two: the giver's, and the receiver's, which starts when the skill
// starts presenting — from the robot's configuration at that moment, with the rod in its hand.
// A giver scenario alone, with the skill's robot_to_human on, gets the default receiver (same
// rod, hand, contact and sensors) as its second stage. Every stage uses the trial's seed (the
// same wrench bias: the skill tared it while idle).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "baton/handover/parameters.hpp"
#include "baton/handover/skill.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/scenario.hpp"
#include "baton/sim/world.hpp"

namespace baton::sim {

class Recorder;

/// Pulled from the person (docs/sim.md, "Outcomes"): while both hold the rod, the robot has moved
/// the person's hand farther than this from where their arm holds it (Truth::human_offset) [m],
/// or retracts, ...
inline constexpr double kPullDistance = 0.02;
/// ... while the person holds the rod with more than this force [N].
inline constexpr double kPullForce = 2.0;

/// A trial's stages: one scenario, or a `stages:` list of scenarios (bidirectional handovers).
struct TrialSpec {
  std::string name = "default";  ///< the trial's name (summary.json `scenario`)
  std::uint64_t seed = 1;        ///< the trial's seed (each stage's, see set_seed)
  double duration = 20.0;        ///< time limit of the whole trial [s]
  std::vector<Scenario> stages;  ///< ≥ 1; stage k > 0 starts when the skill starts presenting
};

/// Loads a trial file: a scenario file (one stage), or top-level `name`, `seed`, `duration` and
/// `stages: [scenario, ...]`. Throws baton::Error naming the file and the key.
TrialSpec load_trial(const std::filesystem::path& file);
/// The same from a YAML text; `source` names it in errors.
TrialSpec trial_from_string(std::string_view yaml, std::string_view source = "<string>");
/// The same trial with every stage's seed set to `seed`.
void set_seed(TrialSpec& spec, std::uint64_t seed) noexcept;

/// One transition of the skill's state machine during a trial.
struct TransitionRecord {
  double t = 0.0;                                       ///< trial time [s]
  handover::State from = handover::State::idle;         ///< the state left
  handover::State to = handover::State::idle;           ///< the state entered
  handover::Reason reason = handover::Reason::contact;  ///< why
};

/// One collision event of a trial (the world's CollisionEvent, kept with owned names).
struct CollisionRecord {
  double t = 0.0;      ///< [s], trial time
  std::string kind;    ///< to_string(type): "robot_person", "rod_link", ...
  std::string link;    ///< the robot link
  std::string other;   ///< the person's body part, or the second link of a self-collision
  double depth = 0.0;  ///< penetration depth when detected [m]
  CollisionKind type = CollisionKind::rod_link;  ///< what touched what
};

/// Joint limit violations of a trial, counted in cycles × joints.
struct Violations {
  std::uint64_t position = 0;      ///< q clamped at a position limit
  std::uint64_t velocity = 0;      ///< |q̇| above the velocity limit
  std::uint64_t acceleration = 0;  ///< |q̈| above the acceleration limit
  std::uint64_t jerk = 0;          ///< |jerk| above the jerk limit
  std::uint64_t rejected = 0;      ///< commands the robot would reject (NaN/Inf, wrong size)
  /// The sum of all counts.
  std::uint64_t total() const noexcept {
    return position + velocity + acceleration + jerk + rejected;
  }
};

/// What ended a trial as a failure (docs/conventions.md §6), decided from the world's truth.
enum class FailureKind {
  none,                     ///< success
  collision_robot_person,   ///< a robot link touched the person (link, body part)
  collision_rod_hand_back,  ///< the rod struck the back or side of the hand (link)
  collision_rod_link,       ///< the rod struck another link (link)
  collision_robot_table,    ///< a robot link went into the table (link)
  collision_self,           ///< two non-adjacent links touched (link, other link)
  dropped,                  ///< the rod fell and landed on the table
  dropped_by_person,        ///< the person let go before the robot's hand reached the rod
  pulled_from_person,       ///< the robot moved the held rod away / retracted while held
  contact_force,            ///< true contact force above 20 N for more than 50 ms
  person_withdrew,          ///< the person withdrew reacting to the robot's approach
  limit_violation,          ///< a command a Panda would reject or a limit exceeded
  not_grasped,              ///< the hand closed without capturing the rod
  passing_timeout,          ///< passing ran out (state)
  not_released,             ///< the retraction ended with the person holding
  timeout,                  ///< the time limit, the skill still in `state`
  not_retracted,            ///< grasped, but the robot never retracted with the rod
  not_taken,                ///< bidirectional: the person did not take the rod back
  incomplete,               ///< everything done, but the skill's sequence did not end
  diverged,                 ///< the physics world blew up (NaN or runaway state)
};
/// Snake-case name ("collision_robot_person", "dropped_by_person", ...).
std::string_view to_string(FailureKind kind) noexcept;
/// The kind of a name from to_string; nullopt if none.
std::optional<FailureKind> failure_kind_from_string(std::string_view name) noexcept;
/// Whether no robot could have won the trial (left out of success rates; reported apart).
inline bool excluded(FailureKind kind) noexcept {
  return kind == FailureKind::dropped_by_person;
}

/// A trial's outcome: the kind and its detail; the failure message and the campaign's reason
/// are written from it.
struct Outcome {
  FailureKind kind = FailureKind::none;  ///< none on success
  double time = -1.0;                    ///< when it happened, trial time [s] (< 0: not one moment)
  std::string link;                      ///< robot link (collisions)
  std::string other;        ///< body part or second link (collisions), skill state (timeouts)
  double value = 0.0;       ///< force [N] (pulled, contact force), depth [m] (collisions)
  std::uint64_t count = 0;  ///< failed grasps
  Violations violations;    ///< limit_violation
  std::string detail;       ///< timeout: the person's phase and who held the rod
};
/// A failure kind's category without its detail ("collision: robot_person", "dropped by the
/// person", "timeout", ...): the keys of a campaign's failures by kind and by region.
const char* category(FailureKind kind) noexcept;
/// The campaign's failure category: "collision: robot_person (panda_link7, forearm)",
/// "collision: self (panda_link2, panda_link7)", "timeout: passing (receive)", "dropped by the
/// person", "pulled from the person", "contact force above 20 N", ...; empty for success.
std::string reason(const Outcome& outcome);
/// The full message: the reason with the time and detail.
std::string message(const Outcome& outcome);

/// The paper's handover time split where the time goes: from the start of the last approach to
/// the palm's contact (the skill's contact transition), to the hand closed on the rod, to the
/// person letting go (both held it), to the start of the retraction with the object. The four sum
/// to TrialSummary::handover_time_s [s].
struct HandoverPhases {
  double reach_s = 0.0;    ///< last approach start → contact
  double closing_s = 0.0;  ///< contact → the hand closed (0 when it closed before contact)
  double holding_s = 0.0;  ///< closed → the person let go (both hold the rod)
  double release_s = 0.0;  ///< let go → the retraction starts (the robot detects the release)
  /// Field by field.
  bool operator==(const HandoverPhases&) const = default;
};

/// A trial's outcome and metrics: summary.json of `baton simulate` (docs/sim.md).
struct TrialSummary {
  std::string scenario;        ///< TrialSpec::name
  std::uint64_t seed = 0;      ///< TrialSpec::seed
  bool bidirectional = false;  ///< robot_to_human on (a receiver stage runs after presenting)
  bool success = false;        ///< the handover (and, bidirectional, the give) succeeded
  Outcome outcome;             ///< the failure kind and its detail (none on success)
  std::optional<std::string> failure;  ///< message(outcome) on failure
  double duration_s = 0.0;             ///< simulated time until the trial ended [s]
  std::uint64_t cycles = 0;            ///< control cycles run
  bool grasped = false;                ///< the robot's hand captured the rod
  bool retracted = false;              ///< ... and retracted with it
  bool taken = false;                  ///< the person took it back (bidirectional)
  /// Paper: from the start of the last approach (the last transition into reaching before the
  /// grasp) to the start of the retraction with the object [s]; nullopt without one.
  std::optional<double> handover_time_s;
  /// handover_time_s by phase (with it).
  std::optional<HandoverPhases> handover_phases;
  /// Robot-to-human: from the start of presenting to the start of the empty retraction [s].
  std::optional<double> give_time_s;
  std::vector<TransitionRecord> transitions;  ///< the skill's transitions, in time order
  /// Transitions beyond the skill's fixed log capacity (not in `transitions`).
  std::size_t dropped_transitions = 0;
  double max_contact_force_n = 0.0;         ///< max of Truth::contact_force [N]
  double mean_contact_force_n = 0.0;        ///< mean of Truth::contact_force while > 0.1 N [N]
  Violations violations;                    ///< joint limit violations
  std::vector<CollisionRecord> collisions;  ///< the collision events, in time order
  double peak_approach_speed_mps = 0.0;     ///< max tool speed while reaching [m/s]
  /// ... while the robot is within 10 cm of the person's hand/forearm capsule [m/s]
  double peak_speed_near_hand_mps = 0.0;
  /// Tool speed when the palm first touches the rod (the true palm contact force rising above
  /// 0.1 N while only the person holds it), the largest over the trial's approaches [m/s].
  double speed_at_contact_mps = 0.0;
  double both_hold_time_s = 0.0;    ///< time both hold the rod [s]
  std::uint64_t failed_grasps = 0;  ///< grasps that missed the rod (and were retried)
  /// How often the hand command changed (open / close / hold): a pre-shaped grasp is close, hold,
  /// close; more is the hand stopping and starting, which a Panda's gripper does with a
  /// latency per command.
  std::uint64_t hand_command_changes = 0;
};

/// One simulated handover: the skill (handover::HandoverSkill) driving a simulated world stage by
/// stage at the scenario's control period, with the outcome decided from the world's truth.
class Trial {
 public:
  /// Builds the skill and the first stage's world with `world` (the kinematic world if empty),
  /// and, where the world can be restarted (WorldBackend::restartable: the kinematic world), the
  /// later stages' worlds too, so that no stage switch allocates. Throws baton::Error on bad input.
  Trial(const model::RobotModel& model, TrialSpec spec, const handover::Parameters& parameters,
        WorldFactory world = {});
  ~Trial();
  Trial(const Trial&) = delete;
  Trial& operator=(const Trial&) = delete;

  /// One cycle: skill().step(robot_state()), then apply(the skill's output). Returns false once
  /// the trial has ended. Does not allocate (except, in a world that cannot be restarted — the
  /// MuJoCo world —, when a later stage's world is built, once per stage) and does no I/O but the
  /// recorder's.
  bool step(Recorder* recorder = nullptr);
  /// The two halves of step() for a driver that runs the skill itself (baton::robot's sim
  /// driver): the world's measurements in trial time (time and the object's stamp offset by the
  /// earlier stages) ...
  const handover::RobotState& robot_state() noexcept;
  /// ... and one world step with `command` (the skill's, or a controlled stop's), the metrics,
  /// the events and the end conditions. Returns false once the trial has ended.
  bool apply(const handover::RobotCommand& command, Recorder* recorder = nullptr);
  /// Steps until the end and fills the summary.
  const TrialSummary& run(Recorder* recorder = nullptr);
  /// Fills the summary (also called by run()).
  const TrialSummary& finish();

  /// The summary as last filled by finish() (or run()).
  const TrialSummary& summary() const noexcept { return summary_; }
  /// Trial time [s] (0 at the start of the first stage).
  double time() const noexcept;
  /// Whether the trial has ended.
  bool done() const noexcept { return done_; }
  /// The current stage's world.
  const WorldBackend& world() const noexcept { return *world_; }
  /// The skill.
  const handover::HandoverSkill& skill() const noexcept { return *skill_; }
  /// The trial's skill, for a driver that steps it (robot_state(), apply()).
  handover::HandoverSkill& skill() noexcept { return *skill_; }
  /// The skill's last output (command, state, hand).
  const handover::SkillOutput& output() const noexcept { return *out_; }
  /// The trial's stages.
  const TrialSpec& spec() const noexcept { return spec_; }
  /// The index of the current stage in spec().stages.
  std::size_t stage() const noexcept { return stage_; }

 private:
  enum class End { none, collision, world_failure, time_up, sequence_done };
  Scenario stage_scenario(std::size_t k, const Eigen::VectorXd& q) const;
  void start_stage(std::size_t k, const Eigen::VectorXd& q);
  void accumulate() noexcept;
  void note_phase(const handover::Transition& transition) noexcept;

  const model::RobotModel& model_;
  std::shared_ptr<const model::RobotModel> shared_model_;  // the worlds' (one copy per trial)
  WorldFactory factory_;
  TrialSpec spec_;
  handover::Parameters params_;
  std::unique_ptr<handover::HandoverSkill> skill_;
  // The stages' worlds: the first built at construction, each later one at construction too
  // where the world can be restarted (else when its stage starts); all kept until the trial ends.
  std::vector<std::unique_ptr<WorldBackend>> worlds_;
  WorldBackend* world_ = nullptr;  // the current stage's
  Eigen::VectorXd switch_q_;       // the configuration a later stage starts from
  std::size_t stage_ = 0;
  double t_offset_ = 0.0;
  handover::RobotState input_;  // the measurements in trial time
  const handover::SkillOutput* out_ = nullptr;
  std::size_t seen_transitions_ = 0;
  std::size_t seen_collisions_ = 0;
  bool done_ = false;
  End end_ = End::none;
  bool grasped_ = false;
  bool taken_ = false;
  bool not_released_ = false;  // the retraction with the rod ended with the person holding
  // Pulled from the person: the rod where it was when both first held it, and the verdict.
  double pulled_time_ = -1.0, pulled_force_ = 0.0;
  bool pulled_retracting_ = false;
  std::uint64_t failed_grasps_ = 0;
  std::uint64_t hand_command_changes_ = 0;
  handover::HandCommand last_hand_ = handover::HandCommand::open;
  Violations violations_;
  std::vector<CollisionRecord> collisions_;  // reserved
  double max_force_ = 0.0, force_sum_ = 0.0;
  std::uint64_t force_samples_ = 0, cycles_ = 0;
  double peak_approach_ = 0.0, peak_near_ = 0.0, both_hold_ = 0.0;
  // The handover's phases (giver stage): the last approach's start, the contact, the hand closed
  // and the person's let-go since it [s] (< 0: not yet), and the phases at the last retraction.
  double approach_at_ = -1.0, contact_at_ = -1.0, closed_at_ = -1.0, let_go_at_ = -1.0;
  bool hand_closed_ = false;
  RodHolder holder_ = RodHolder::human;
  double palm_force_ = 0.0, contact_speed_ = 0.0;
  std::optional<HandoverPhases> phases_;
  TrialSummary summary_;
};

/// Runs a whole trial.
TrialSummary run_trial(const model::RobotModel& model, const TrialSpec& spec,
                       const handover::Parameters& parameters, Recorder* recorder = nullptr,
                       WorldFactory world = {});

}  // namespace baton::sim
