#include "baton/sim/trial.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "baton/error.hpp"
#include "baton/sim/recorder.hpp"
#include "common/yaml_check.hpp"

namespace baton::sim {

namespace {

constexpr double kNearHand = 0.10;      // "within 10 cm of the person's hand" [m]
constexpr double kContactSample = 0.1;  // contact counted in the mean above this [N]
constexpr std::size_t kCollisionCapacity = 256;

std::string fmt_seconds(double t) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", t);
  return text;
}

std::string fmt_value(double v, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

constexpr FailureKind kKinds[] = {FailureKind::none,
                                  FailureKind::collision_robot_person,
                                  FailureKind::collision_rod_hand_back,
                                  FailureKind::collision_rod_link,
                                  FailureKind::collision_robot_table,
                                  FailureKind::collision_self,
                                  FailureKind::dropped,
                                  FailureKind::dropped_by_person,
                                  FailureKind::pulled_from_person,
                                  FailureKind::contact_force,
                                  FailureKind::person_withdrew,
                                  FailureKind::limit_violation,
                                  FailureKind::not_grasped,
                                  FailureKind::passing_timeout,
                                  FailureKind::not_released,
                                  FailureKind::timeout,
                                  FailureKind::not_retracted,
                                  FailureKind::not_taken,
                                  FailureKind::incomplete,
                                  FailureKind::diverged};

FailureKind collision_kind(CollisionKind kind) noexcept {
  switch (kind) {
    case CollisionKind::robot_person:
      return FailureKind::collision_robot_person;
    case CollisionKind::rod_hand_back:
      return FailureKind::collision_rod_hand_back;
    case CollisionKind::rod_link:
      return FailureKind::collision_rod_link;
    case CollisionKind::robot_table:
      return FailureKind::collision_robot_table;
    case CollisionKind::self:
      return FailureKind::collision_self;
  }
  return FailureKind::collision_rod_link;
}

}  // namespace

std::string_view to_string(FailureKind kind) noexcept {
  switch (kind) {
    case FailureKind::none:
      return "none";
    case FailureKind::collision_robot_person:
      return "collision_robot_person";
    case FailureKind::collision_rod_hand_back:
      return "collision_rod_hand_back";
    case FailureKind::collision_rod_link:
      return "collision_rod_link";
    case FailureKind::collision_robot_table:
      return "collision_robot_table";
    case FailureKind::collision_self:
      return "collision_self";
    case FailureKind::dropped:
      return "dropped";
    case FailureKind::dropped_by_person:
      return "dropped_by_person";
    case FailureKind::pulled_from_person:
      return "pulled_from_person";
    case FailureKind::contact_force:
      return "contact_force";
    case FailureKind::person_withdrew:
      return "person_withdrew";
    case FailureKind::limit_violation:
      return "limit_violation";
    case FailureKind::not_grasped:
      return "not_grasped";
    case FailureKind::passing_timeout:
      return "passing_timeout";
    case FailureKind::not_released:
      return "not_released";
    case FailureKind::timeout:
      return "timeout";
    case FailureKind::not_retracted:
      return "not_retracted";
    case FailureKind::not_taken:
      return "not_taken";
    case FailureKind::incomplete:
      return "incomplete";
    case FailureKind::diverged:
      return "diverged";
  }
  return "?";
}

std::optional<FailureKind> failure_kind_from_string(std::string_view name) noexcept {
  for (const FailureKind k : kKinds) {
    if (name == to_string(k)) return k;
  }
  return std::nullopt;
}

const char* category(FailureKind kind) noexcept {
  switch (kind) {
    case FailureKind::collision_robot_person:
      return "collision: robot_person";
    case FailureKind::collision_rod_hand_back:
      return "collision: rod_hand_back";
    case FailureKind::collision_rod_link:
      return "collision: rod_link";
    case FailureKind::collision_robot_table:
      return "collision: robot_table";
    case FailureKind::collision_self:
      return "collision: self";
    case FailureKind::dropped:
      return "dropped";
    case FailureKind::dropped_by_person:
      return "dropped by the person";
    case FailureKind::pulled_from_person:
      return "pulled from the person";
    case FailureKind::contact_force:
      return "contact force above 20 N";
    case FailureKind::person_withdrew:
      return "person withdrew";
    case FailureKind::limit_violation:
      return "limit violation";
    case FailureKind::not_grasped:
      return "not grasped";
    case FailureKind::passing_timeout:
      return "timeout: passing";
    case FailureKind::not_released:
      return "not released";
    case FailureKind::timeout:
      return "timeout";
    case FailureKind::not_retracted:
      return "not retracted";
    case FailureKind::not_taken:
      return "not taken";
    case FailureKind::diverged:
      return "simulation diverged";
    case FailureKind::incomplete:
      return "incomplete";
    case FailureKind::none:
      return "";
  }
  return "?";
}

std::string reason(const Outcome& o) {
  switch (o.kind) {
    case FailureKind::collision_robot_person:
    case FailureKind::collision_self:
      return std::string(category(o.kind)) + " (" + o.link + ", " + o.other + ")";
    case FailureKind::collision_rod_hand_back:
    case FailureKind::collision_rod_link:
    case FailureKind::collision_robot_table:
      return std::string(category(o.kind)) + " (" + o.link + ")";
    case FailureKind::passing_timeout:
      return "timeout: " + o.other;
    case FailureKind::timeout:
      return "timeout: still " + o.other;
    default:
      return category(o.kind);
  }
}

std::string message(const Outcome& o) {
  const std::string at = o.time >= 0.0 ? " at " + fmt_seconds(o.time) + " s" : std::string();
  switch (o.kind) {
    case FailureKind::none:
      return {};
    case FailureKind::collision_robot_person:
    case FailureKind::collision_rod_hand_back:
    case FailureKind::collision_rod_link:
    case FailureKind::collision_robot_table:
    case FailureKind::collision_self:
      return reason(o) + at + ", depth " + fmt_value(1e3 * o.value, 1) + " mm";
    case FailureKind::diverged:
      return "simulation diverged" + at + " (the physics produced a NaN or runaway state)";
    case FailureKind::dropped:
      return "dropped: the rod landed on the table" + at;
    case FailureKind::dropped_by_person:
      return "dropped by the person: let go before the robot's hand reached the rod; landed" + at;
    case FailureKind::pulled_from_person:
      return "pulled from the person" + at +
             (o.other == "retracting"
                  ? std::string(": the robot retracted while the person held the rod with ")
                  : std::string(": the robot moved the person's hand more than 2 cm from where "
                                "they held the rod, pulling with ")) +
             fmt_value(o.value, 1) + " N";
    case FailureKind::contact_force:
      return "contact force above 20 N for more than 50 ms" + at + " (peak " +
             fmt_value(o.value, 1) + " N)";
    case FailureKind::person_withdrew:
      return "person withdrew" + at + " (the robot's hand came close, fast)";
    case FailureKind::limit_violation: {
      const Violations& v = o.violations;
      return "limit violation: position " + std::to_string(v.position) + ", velocity " +
             std::to_string(v.velocity) + ", acceleration " + std::to_string(v.acceleration) +
             ", jerk " + std::to_string(v.jerk) + ", rejected " + std::to_string(v.rejected);
    }
    case FailureKind::not_grasped:
      return o.count > 0 ? "not grasped: the hand closed " + std::to_string(o.count) +
                               " time(s) without capturing the rod"
                         : std::string("not grasped");
    case FailureKind::passing_timeout:
      return "timeout: " + o.other + " ran out" + at + " (passing_timeout " + fmt_seconds(o.value) +
             " s; " +
             (o.other == handover::to_string(handover::State::passing_give)
                  ? "the person did not take the rod)"
                  : "the person did not let go)");
    case FailureKind::not_released:
      return "not released: the person still held the rod when the retraction ended (max "
             "contact force " +
             fmt_seconds(o.value) + " N)";
    case FailureKind::timeout:
      return "timeout: still " + o.other + at + " (" + o.detail + ")";
    case FailureKind::not_retracted:
      return "not retracted";
    case FailureKind::not_taken:
      return "not taken: the person did not take the rod back";
    case FailureKind::incomplete:
      return "incomplete";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Trial files

TrialSpec trial_from_string(std::string_view yaml, std::string_view source) {
  const std::string src(source);
  const YAML::Node root = common::load_yaml(yaml, source);
  TrialSpec spec;
  if (!root.IsMap() || !root["stages"]) {
    Scenario s = scenario_from_string(yaml, source);
    spec.name = s.name;
    spec.seed = s.seed;
    spec.duration = s.duration;
    spec.stages.push_back(std::move(s));
    return spec;
  }
  bool has_seed = false, has_duration = false;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    try {
      if (key == "name") {
        spec.name = kv.second.as<std::string>();
      } else if (key == "seed") {
        spec.seed = kv.second.as<std::uint64_t>();
        has_seed = true;
      } else if (key == "duration") {
        spec.duration = kv.second.as<double>();
        has_duration = true;
        if (!(spec.duration > 0.0 && spec.duration <= 1e5)) {
          throw Error(src + ": key 'duration': " + kv.second.as<std::string>() +
                      " is out of range (0, 100000]");
        }
      } else if (key == "stages") {
        if (!kv.second.IsSequence() || kv.second.size() == 0) {
          throw Error(src + ": key 'stages': expected a non-empty list of scenarios");
        }
        for (std::size_t i = 0; i < kv.second.size(); ++i) {
          YAML::Emitter out;
          out << kv.second[i];
          spec.stages.push_back(
              scenario_from_string(out.c_str(), src + " (stages[" + std::to_string(i) + "])"));
        }
      } else {
        throw Error(src + ": key '" + key + "': unknown key");
      }
    } catch (const YAML::Exception& e) {
      throw Error(src + ": key '" + key + "': " + e.what());
    }
  }
  if (!has_seed) spec.seed = spec.stages.front().seed;
  if (!has_duration) spec.duration = spec.stages.front().duration;
  if (spec.stages.front().human.role != HumanRole::giver) {
    throw Error(src + ": key 'stages': the first stage's person must be a giver (human.role)");
  }
  for (std::size_t i = 1; i < spec.stages.size(); ++i) {
    if (spec.stages[i].human.role != HumanRole::receiver) {
      throw Error(src + ": key 'stages': stage " + std::to_string(i + 1) +
                  " must be a receiver (the robot hands the rod back)");
    }
    const WorldKind first = spec.stages.front().world.kind, kind = spec.stages[i].world.kind;
    if (kind != first) {
      throw Error(src + ": key 'stages[" + std::to_string(i) +
                  "].world.kind': " + std::string(to_string(kind)) + ", but stage 1 runs in the " +
                  std::string(to_string(first)) + " world (a trial runs in one world)");
    }
  }
  set_seed(spec, spec.seed);
  return spec;
}

TrialSpec load_trial(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": cannot read the scenario file");
  std::stringstream text;
  text << in.rdbuf();
  return trial_from_string(text.str(), file.string());
}

void set_seed(TrialSpec& spec, std::uint64_t seed) noexcept {
  spec.seed = seed;
  for (Scenario& s : spec.stages)
    s.seed = seed;
}

// ---------------------------------------------------------------------------------------------
// Trial

Trial::Trial(const model::RobotModel& model, TrialSpec spec, const handover::Parameters& parameters,
             WorldFactory world)
    : model_(model),
      factory_(world ? std::move(world) : kinematic_world_factory()),
      spec_(std::move(spec)),
      params_(parameters) {
  if (spec_.stages.empty()) throw Error("trial '" + spec_.name + "': no scenario");
  if (spec_.stages.front().human.role != HumanRole::giver) {
    throw Error("trial '" + spec_.name +
                "': the first stage's person must be a giver (a receiver scenario, such as "
                "receiver_default.yaml, is a later stage of a trial file: see demo_fig7.yaml)");
  }
  params_.validate();
  // Configurations the robot starts at or moves to must be inside the joint limits.
  const auto check = [&](const Eigen::VectorXd& q, const std::string& key) {
    if (q.size() != model_.num_joints()) return;  // sizes are checked where they are used
    for (const model::Joint& j : model_.joints()) {
      const double v = q[j.index];
      if (j.type != model::JointType::continuous && (v < j.limits.lower || v > j.limits.upper)) {
        throw Error("trial '" + spec_.name + "': key '" + key + "': " + j.name + " = " +
                    std::to_string(v) + " [rad] is outside its limits [" +
                    std::to_string(j.limits.lower) + ", " + std::to_string(j.limits.upper) + "]");
      }
    }
  };
  for (std::size_t i = 0; i < spec_.stages.size(); ++i)
    check(spec_.stages[i].q0, i == 0 ? "q0" : "stages[" + std::to_string(i) + "].q0");
  check(params_.rest_configuration, "parameters: idle.rest_configuration");
  check(params_.retract_configuration, "parameters: retracting.configuration");
  if (params_.robot_to_human && spec_.stages.size() == 1) {
    // A giver scenario with the robot-to-human handover on: the person takes the rod back as
    // the default receiver, with the same rod, hand, contact, sensors and seed.
    Scenario receiver = spec_.stages.front();
    receiver.name += "/receiver";
    receiver.q0.resize(0);
    receiver.human = HumanParams{};
    receiver.human.role = HumanRole::receiver;
    receiver.human.start_time = 0.0;
    spec_.stages.push_back(std::move(receiver));
  }
  for (const Scenario& stage : spec_.stages) {
    if (stage.dt != spec_.stages.front().dt) {
      throw Error("trial '" + spec_.name + "': every stage must have the first stage's dt");
    }
  }
  // The simulated robot knows where its table is, as a real set-up's configuration would.
  params_.avoidance.table_height = spec_.stages.front().world.table_height;
  skill_ = std::make_unique<handover::HandoverSkill>(model_, params_, model_.description().tool,
                                                     spec_.stages.front().dt);
  collisions_.reserve(kCollisionCapacity);
  const Scenario& first = spec_.stages.front();
  // Without a q0 the robot starts where the skill rests, waiting for a handover.
  worlds_.resize(spec_.stages.size());
  start_stage(0, first.q0.size() > 0 ? first.q0 : params_.rest_configuration);
  switch_q_ = world_->measurements().q;
  if (world_->restartable()) {
    // The later stages' worlds now (setup), from the first stage's configuration: at the switch
    // they restart from the robot's configuration then without allocating.
    for (std::size_t k = 1; k < spec_.stages.size(); ++k) {
      worlds_[k] = factory_(shared_model_, stage_scenario(k, switch_q_));
      if (!worlds_[k]) throw Error("trial '" + spec_.name + "': the world factory built no world");
    }
  }
  skill_->reset(world_->measurements().q, 0.0);
  out_ = &skill_->output();
  input_ = world_->measurements();
}

Trial::~Trial() = default;

double Trial::time() const noexcept {
  return t_offset_ + world_->time();
}

// Stage k's scenario starting at q (if given), with the trial's time limit from t_offset_ on (the
// world stops at its own duration).
Scenario Trial::stage_scenario(std::size_t k, const Eigen::VectorXd& q) const {
  Scenario s = spec_.stages[k];
  if (q.size() > 0) s.q0 = q;
  s.duration = std::max(s.dt, spec_.duration - t_offset_) + s.dt;
  return s;
}

void Trial::start_stage(std::size_t k, const Eigen::VectorXd& q) {
  if (!shared_model_) shared_model_ = std::make_shared<const model::RobotModel>(model_);
  const double dt = spec_.stages[k].dt;
  std::unique_ptr<WorldBackend>& next = worlds_[k];
  // A world built at setup restarts here (no allocation); else it is built now.
  if (!next || !next->restart(q, std::max(dt, spec_.duration - t_offset_) + dt)) {
    next = factory_(shared_model_, stage_scenario(k, q));
    if (!next) throw Error("trial '" + spec_.name + "': the world factory built no world");
  }
  if (world_) next->continue_from(*world_);  // the robot and the wrench sensor carry on
  world_ = next.get();
  stage_ = k;
  seen_collisions_ = 0;
}

const handover::RobotState& Trial::robot_state() noexcept {
  const Measurements& m = world_->measurements();
  input_ = m;  // the same sizes: no allocation
  input_.time += t_offset_;
  if (input_.object.stamp >= 0.0) input_.object.stamp += t_offset_;
  return input_;
}

bool Trial::step(Recorder* recorder) {
  if (done_) return false;
  skill_->step(robot_state());
  return apply(*out_, recorder);
}

bool Trial::apply(const handover::RobotCommand& command, Recorder* recorder) {
  if (done_) return false;
  world_->step(command.joint_velocity, command.hand);
  if (cycles_ > 0 && command.hand != last_hand_) ++hand_command_changes_;
  last_hand_ = command.hand;
  ++cycles_;
  accumulate();

  // Events of this cycle (for the recorder) and the end conditions.
  const char* event = "";
  const auto transitions = skill_->transitions();
  bool entered_presenting = false, sequence_done = false;
  for (std::size_t i = seen_transitions_; i < transitions.size(); ++i) {
    const handover::Transition& tr = transitions[i];
    event = "transition";
    if (tr.to == handover::State::presenting) entered_presenting = true;
    if (stage_ == 0) note_phase(tr);
    if (tr.from == handover::State::retracting_full && tr.reason == handover::Reason::retracted) {
      // The retraction with the object is over: did the person let go?
      not_released_ = not_released_ || world_->truth().holder != RodHolder::robot;
    }
    if (tr.to == handover::State::idle && tr.reason == handover::Reason::retracted) {
      sequence_done = true;
    }
  }
  seen_transitions_ = transitions.size();
  const auto events = world_->collisions();
  for (std::size_t i = seen_collisions_; i < events.size(); ++i) {
    if (collisions_.size() < collisions_.capacity()) {
      // Strings built only on a collision (which ends the trial).
      collisions_.push_back({t_offset_ + events[i].time, std::string(to_string(events[i].kind)),
                             std::string(events[i].link), std::string(events[i].other),
                             events[i].depth, events[i].kind});
    }
    event = "collision";
  }
  seen_collisions_ = events.size();
  if (recorder) recorder->record(*this, event);

  const WorldStatus& st = world_->status();
  if (st.failed) {
    end_ = End::collision;
  } else if (st.rod_dropped || st.force_limit_time >= 0.0 || st.withdrew_time >= 0.0) {
    // (Pulled from the person fails the trial too, but it runs on: what the robot and the person
    // do next is part of the record.)
    end_ = End::world_failure;
  } else if (not_released_) {
    end_ = End::sequence_done;  // a failure (see finish()); nothing sensible follows
  } else if (sequence_done) {
    end_ = End::sequence_done;
  } else if (entered_presenting) {
    if (stage_ + 1 < spec_.stages.size()) {
      // The person who gave the rod is done; the receiver stage starts from here.
      failed_grasps_ += st.failed_grasps;
      violations_.position += st.robot.position_violations;
      violations_.velocity += st.robot.velocity_violations;
      violations_.acceleration += st.robot.acceleration_violations;
      violations_.jerk += st.robot.jerk_violations;
      violations_.rejected += st.robot.rejected_commands;
      switch_q_ = world_->measurements().q;  // the same size: no allocation
      t_offset_ += world_->time();
      start_stage(stage_ + 1, switch_q_);
    } else {
      end_ = End::sequence_done;  // nobody to hand it back to: the human-to-robot part is done
    }
  } else if (time() >= spec_.duration - 1e-9 || st.time_up) {
    end_ = End::time_up;
  }
  done_ = end_ != End::none;
  return !done_;
}

void Trial::accumulate() noexcept {
  const Truth& tr = world_->truth();
  const WorldStatus& st = world_->status();
  const double dt = world_->dt();
  max_force_ = std::max(max_force_, tr.contact_force);
  if (tr.contact_force > kContactSample) {
    force_sum_ += tr.contact_force;
    ++force_samples_;
  }
  if (tr.holder == RodHolder::both) both_hold_ += dt;
  // Pulled from the person (giver stage): while both hold the rod, the robot has moved the
  // person's hand more than 2 cm from where their arm holds it, or retracts, while the person
  // holds it with more than 2 N. The hand's offset, not the rod's motion: a person who moves
  // the rod themselves (their drift, their arm bringing back a rod the closing hand had moved)
  // is not pulled; a robot that lifts it against their arm is.
  if (stage_ == 0 && tr.holder == RodHolder::both) {
    const double f = tr.human_force.norm();
    const bool moved = tr.human_offset.norm() > kPullDistance;
    if (pulled_time_ < 0.0 && f > kPullForce &&
        (moved || out_->state == handover::State::retracting_full)) {
      pulled_time_ = time();
      pulled_force_ = f;
      pulled_retracting_ = !moved;
    }
  }
  const double v = world_->robot().tool_velocity().norm();
  if (out_->state == handover::State::reaching) {
    peak_approach_ = std::max(peak_approach_, v);
    if (tr.hand_robot_distance < kNearHand) peak_near_ = std::max(peak_near_, v);
  }
  if (stage_ == 0) {
    // The palm's first touch of the rod the person holds (the contact force rising through
    // kContactSample), the hand closing and the person letting go, for the handover's phases.
    const double palm = tr.holder == RodHolder::human ? tr.contact_force : 0.0;
    if (palm > kContactSample && palm_force_ <= kContactSample) {
      contact_speed_ = std::max(contact_speed_, v);
    }
    palm_force_ = palm;
    const bool closed = world_->measurements().hand == handover::HandState::closed;
    if (closed && !hand_closed_ && approach_at_ >= 0.0) closed_at_ = time();
    hand_closed_ = closed;
    if (holder_ == RodHolder::both && tr.holder == RodHolder::robot && approach_at_ >= 0.0) {
      let_go_at_ = time();
    }
    holder_ = tr.holder;
  }
  if (st.grasps > 0 && stage_ == 0) grasped_ = true;
  if (stage_ > 0 && st.robot_release_time >= 0.0 && tr.holder == RodHolder::human) taken_ = true;
}

// The phases of the paper's handover time (giver stage): an approach starts them afresh, the
// contact ends the reach, and each start of the retraction with the object splits the time since
// the approach at the contact, the hand closed and the let-go (each clamped into order; the last
// retraction's split is the handover's, as handover_time_s is).
void Trial::note_phase(const handover::Transition& tr) noexcept {
  using handover::State;
  if (tr.to == State::reaching) {
    approach_at_ = tr.t;
    contact_at_ = closed_at_ = let_go_at_ = -1.0;
  } else if (tr.from == State::reaching && tr.to == State::passing_receive) {
    contact_at_ = tr.t;
  } else if (tr.from == State::passing_receive && tr.to == State::retracting_full &&
             approach_at_ >= 0.0) {
    const double retract = tr.t;
    const double contact =
        std::clamp(contact_at_ >= 0.0 ? contact_at_ : retract, approach_at_, retract);
    const double closed = std::clamp(closed_at_ >= 0.0 ? closed_at_ : contact, contact, retract);
    const double let_go = std::clamp(let_go_at_ >= 0.0 ? let_go_at_ : retract, closed, retract);
    phases_ =
        HandoverPhases{contact - approach_at_, closed - contact, let_go - closed, retract - let_go};
  }
}

const TrialSummary& Trial::run(Recorder* recorder) {
  while (step(recorder)) {
  }
  return finish();
}

const TrialSummary& Trial::finish() {
  TrialSummary& s = summary_;
  s = TrialSummary{};
  s.scenario = spec_.name;
  s.seed = spec_.seed;
  s.bidirectional = params_.robot_to_human && spec_.stages.size() > 1;
  s.duration_s = time();
  s.cycles = cycles_;
  for (const handover::Transition& tr : skill_->transitions()) {
    s.transitions.push_back({tr.t, tr.from, tr.to, tr.reason});
  }
  s.dropped_transitions = skill_->dropped_transitions();
  const WorldStatus& st = world_->status();
  s.violations = violations_;
  s.violations.position += st.robot.position_violations;
  s.violations.velocity += st.robot.velocity_violations;
  s.violations.acceleration += st.robot.acceleration_violations;
  s.violations.jerk += st.robot.jerk_violations;
  s.violations.rejected += st.robot.rejected_commands;
  s.failed_grasps = failed_grasps_ + st.failed_grasps;
  s.collisions = collisions_;
  s.max_contact_force_n = max_force_;
  s.mean_contact_force_n = force_samples_ ? force_sum_ / static_cast<double>(force_samples_) : 0.0;
  s.peak_approach_speed_mps = peak_approach_;
  s.peak_speed_near_hand_mps = peak_near_;
  s.speed_at_contact_mps = contact_speed_;
  s.both_hold_time_s = both_hold_;
  s.hand_command_changes = hand_command_changes_;
  s.grasped = grasped_;

  // The paper's handover time: the last transition into reaching before the retraction with the
  // object starts, to that start (the last one: a retraction the person resisted and the skill
  // stopped is not the handover's end).
  using handover::State;
  double last_reach = -1.0, present_start = -1.0;
  for (const TransitionRecord& tr : s.transitions) {
    if (tr.to == State::reaching) last_reach = tr.t;
    if (tr.to == State::retracting_full && tr.from == State::passing_receive) {
      s.retracted = true;  // provisionally: retraction started with the object
      if (last_reach >= 0.0) {
        s.handover_time_s = tr.t - last_reach;
        s.handover_phases = phases_;
      }
    }
    if (tr.to == State::presenting && present_start < 0.0) present_start = tr.t;
    if (tr.to == State::retracting_empty && tr.reason == handover::Reason::taken &&
        present_start >= 0.0 && !s.give_time_s) {
      s.give_time_s = tr.t - present_start;
    }
  }
  // Retracted means the retraction with the object finished (into presenting or idle).
  bool retract_done = false;
  for (const TransitionRecord& tr : s.transitions) {
    if (tr.from == State::retracting_full && tr.reason == handover::Reason::retracted) {
      retract_done = true;
    }
  }
  s.retracted = s.retracted && retract_done && s.grasped;
  s.taken = taken_ && std::any_of(s.transitions.begin(), s.transitions.end(), [](const auto& tr) {
              return tr.to == State::retracting_empty && tr.reason == handover::Reason::taken;
            });

  const State state = skill_->state();
  const Truth& truth = world_->truth();
  Outcome& o = s.outcome;
  o = Outcome{};
  // Failures the world saw at a moment: the earliest decides.
  const double t0 = t_offset_;
  auto candidate = [&](FailureKind kind, double t) {
    if (t >= 0.0 && (o.kind == FailureKind::none || t < o.time)) {
      o.kind = kind;
      o.time = t;
    }
  };
  if (!s.collisions.empty()) {
    const CollisionRecord& c = s.collisions.front();
    candidate(FailureKind::collision_rod_link, c.t);
  }
  if (st.rod_dropped) {
    candidate(st.let_go_unreached ? FailureKind::dropped_by_person : FailureKind::dropped,
              t0 + st.drop_time);
  }
  candidate(FailureKind::pulled_from_person, pulled_time_);
  if (st.force_limit_time >= 0.0) {
    candidate(FailureKind::contact_force, t0 + st.force_limit_time);
  }
  if (st.withdrew_time >= 0.0) candidate(FailureKind::person_withdrew, t0 + st.withdrew_time);
  if (st.diverged_time >= 0.0) candidate(FailureKind::diverged, t0 + st.diverged_time);
  if (o.kind == FailureKind::collision_rod_link) {
    const CollisionRecord& c = s.collisions.front();
    o.kind = collision_kind(c.type);
    o.link = c.link;
    o.other = c.other;
    o.value = c.depth;
  } else if (o.kind == FailureKind::pulled_from_person) {
    o.value = pulled_force_;
    o.other = pulled_retracting_ ? "retracting" : "moved";
  } else if (o.kind == FailureKind::contact_force) {
    o.value = st.force_limit_peak;
  }
  const auto timed_out =
      std::find_if(s.transitions.begin(), s.transitions.end(),
                   [](const auto& tr) { return tr.reason == handover::Reason::timeout; });
  if (o.kind != FailureKind::none) {
    // A failure at a moment (above) rules.
  } else if (s.violations.total() > 0) {
    o.kind = FailureKind::limit_violation;
    o.violations = s.violations;
  } else if (!s.grasped && s.failed_grasps > 0) {
    o.kind = FailureKind::not_grasped;
    o.count = s.failed_grasps;
  } else if (timed_out != s.transitions.end()) {
    o.kind = FailureKind::passing_timeout;
    o.time = timed_out->t;
    o.other = handover::to_string(timed_out->from);
    o.value = params_.passing_timeout;
  } else if (not_released_) {
    o.kind = FailureKind::not_released;
    o.value = s.max_contact_force_n;
  } else if (end_ == End::time_up) {
    o.kind = FailureKind::timeout;
    o.time = s.duration_s;
    o.other = handover::to_string(state);
    o.detail = "person " + std::string(to_string(truth.human_phase)) + ", rod held by " +
               std::string(to_string(truth.holder));
  } else if (!s.grasped) {
    o.kind = FailureKind::not_grasped;
  } else if (!s.retracted) {
    o.kind = FailureKind::not_retracted;
  } else if (s.bidirectional && !s.taken) {
    o.kind = FailureKind::not_taken;
  } else if (end_ != End::sequence_done) {
    o.kind = FailureKind::incomplete;
  }
  s.success = o.kind == FailureKind::none;
  if (!s.success) s.failure = message(o);
  return s;
}

TrialSummary run_trial(const model::RobotModel& model, const TrialSpec& spec,
                       const handover::Parameters& parameters, Recorder* recorder,
                       WorldFactory world) {
  Trial trial(model, spec, parameters, std::move(world));
  return trial.run(recorder);
}

}  // namespace baton::sim
