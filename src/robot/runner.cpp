#include "baton/robot/runner.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <nlohmann/json.hpp>
#include <thread>

#include "baton/error.hpp"

namespace baton::robot {

namespace {

constexpr std::size_t kStackPrefault = 64 * 1024;
// [rad/s] the robot's commanded velocity differs from the runner's last command by more than
// this: the robot did not apply it (the datagrams carry the doubles exactly).
constexpr double kGapTolerance = 1e-9;
// Re-basing after a gap: the error between the command sent and the skill's decays as a double
// root of this factor per cycle (critically damped: no overshoot while the box does not bind),
// and is set to zero below kRebaseSnap [rad/s] so that the stream joins the skill's exactly.
constexpr double kRebaseRoot = 0.8;
constexpr double kRebaseSnap = 1e-9;

control::JointLimitSet limit_set(const model::RobotModel& robot) {
  return {robot.position_lower(), robot.position_upper(), robot.velocity_limits(),
          robot.acceleration_limits(), robot.jerk_limits()};
}

bool finite(const Eigen::VectorXd& v) noexcept {
  return v.allFinite();
}

void prefault_stack() noexcept {
  unsigned char stack[kStackPrefault];
  std::memset(stack, 0, sizeof stack);
  asm volatile("" : : "r"(stack) : "memory");  // the pages are touched, not optimised away
}

void sleep_ms() noexcept {
  timespec ts{0, 1000000L};
  nanosleep(&ts, nullptr);
}

std::vector<std::string> make_columns() {
  std::vector<std::string> c = {"t", "wall_t", "state"};
  const auto joints = [&c](const char* prefix) {
    for (int i = 1; i <= kRecordJoints; ++i)
      c.push_back(prefix + std::to_string(i));
  };
  joints("q");
  joints("qd");
  joints("qd_cmd");
  for (const char* a : {"x", "y", "z", "qw", "qx", "qy", "qz"})
    c.push_back(std::string("obj_meas_") + a);
  c.emplace_back("obj_valid");
  for (const char* a : {"fx", "fy", "fz", "mx", "my", "mz"})
    c.push_back(std::string("raw_") + a);
  for (const char* a : {"fx", "fy", "fz", "mx", "my", "mz"})
    c.push_back(std::string("contact_") + a);
  for (const char* n : {"hand_state", "hand_command", "new_state", "stopping", "period_error_us",
                        "compute_us", "event"}) {
    c.emplace_back(n);
  }
  return c;
}

void write_row(std::FILE* f, const CycleRecord& r) noexcept {
  std::fprintf(f, "%.4f,%.6f,%s", r.t, r.wall, handover::to_string(r.state).data());
  for (const auto* a : {&r.q, &r.qdot, &r.command}) {
    for (const double v : *a)
      std::fprintf(f, ",%.6f", v);
  }
  for (const double v : r.object)
    std::fprintf(f, ",%.5f", v);
  std::fprintf(f, ",%d", r.object_valid ? 1 : 0);
  for (const auto* a : {&r.wrench, &r.contact}) {
    for (const double v : *a)
      std::fprintf(f, ",%.4f", v);
  }
  std::fprintf(f, ",%s,%s,%d,%d,%.1f,%.1f,%s\n", handover::to_string(r.hand).data(),
               handover::to_string(r.hand_command).data(), r.new_state ? 1 : 0, r.stopping ? 1 : 0,
               r.period_error * 1e6, r.compute * 1e6, r.transition ? "transition" : "");
}

template <std::size_t N>
void copy_to(std::array<double, N>& out, const Eigen::VectorXd& v) noexcept {
  for (std::size_t i = 0; i < N; ++i)
    out[i] = static_cast<Eigen::Index>(i) < v.size() ? v[static_cast<Eigen::Index>(i)] : 0.0;
}

}  // namespace

std::string_view to_string(StopCause cause) noexcept {
  switch (cause) {
    case StopCause::none:
      return "none";
    case StopCause::finished:
      return "finished";
    case StopCause::duration:
      return "duration";
    case StopCause::sequence_done:
      return "sequence_done";
    case StopCause::requested:
      return "requested";
    case StopCause::overrun:
      return "overrun";
    case StopCause::stale_state:
      return "stale_state";
    case StopCause::silent_tracker:
      return "silent_tracker";
    case StopCause::nan_state:
      return "nan_state";
    case StopCause::nan_command:
      return "nan_command";
    case StopCause::driver_error:
      return "driver_error";
    case StopCause::command_gap:
      return "command_gap";
  }
  return "none";
}

bool is_fault(StopCause cause) noexcept {
  switch (cause) {
    case StopCause::overrun:
    case StopCause::stale_state:
    case StopCause::silent_tracker:
    case StopCause::nan_state:
    case StopCause::nan_command:
    case StopCause::driver_error:
    case StopCause::command_gap:
      return true;
    default:
      return false;
  }
}

std::string_view to_string(DriverStatus status) noexcept {
  switch (status) {
    case DriverStatus::ok:
      return "ok";
    case DriverStatus::no_new_state:
      return "no_new_state";
    case DriverStatus::finished:
      return "finished";
    case DriverStatus::error:
      return "error";
  }
  return "error";
}

const std::vector<std::string>& run_csv_columns() {
  static const std::vector<std::string> columns = make_columns();
  return columns;
}

std::string report_json(const RunReport& r, std::string_view driver) {
  nlohmann::ordered_json j;
  j["driver"] = driver;
  j["stop_cause"] = to_string(r.cause);
  j["fault"] = is_fault(r.cause);
  j["detail"] = r.detail;
  if (r.stop_time >= 0.0) {
    j["stop_time_s"] = r.stop_time;
    j["stop_state"] = handover::to_string(r.stop_state);
    j["stop_duration_s"] = r.stop_duration;
  }
  j["robot_time_s"] = r.end_time - r.start_time;
  j["wall_time_s"] = r.wall_time;
  j["realtime_priority"] = r.realtime;
  j["memory_locked"] = r.memory_locked;
  const CycleStatistics& c = r.cycles;
  j["cycles"] = c.cycles;
  j["overruns"] = c.overruns;
  j["period_error_us"] = {{"median", c.period_error_median * 1e6},
                          {"p99", c.period_error_p99 * 1e6},
                          {"max", c.period_error_max * 1e6}};
  j["compute_us"] = {{"median", c.compute_median * 1e6},
                     {"p99", c.compute_p99 * 1e6},
                     {"max", c.compute_max * 1e6}};
  j["stale_cycles"] = r.stale_cycles;
  j["late_states"] = r.late_states;
  j["command_gaps"] = r.command_gaps;
  j["rebased_cycles"] = r.rebased_cycles;
  j["longest_gap_s"] = r.longest_gap;
  j["tracker_messages"] = r.tracker_messages;
  j["records_written"] = r.records_written;
  j["records_dropped"] = r.records_dropped;
  j["warnings"] = r.warnings;
  return j.dump(2);
}

Runner::Runner(const model::RobotModel& robot, handover::HandoverSkill& skill, RobotDriver& driver,
               ObjectPoseSource* source, Clock& clock, RunnerOptions options)
    : skill_(skill),
      driver_(driver),
      source_(source),
      clock_(clock),
      options_(std::move(options)),
      ramp_(robot, options_.period),
      ring_(std::max<std::size_t>(options_.ring_capacity, 2)),
      rebase_shaper_(limit_set(robot), options_.period) {
  const RunnerOptions& o = options_;
  if (!(o.period > 0.0) || !(o.duration >= 0.0) || !(o.overrun_limit > 0.0) ||
      !(o.stale_state_limit > 0.0) || !(o.tracker_silence_limit > 0.0) ||
      !(o.command_gap_limit >= 0.0)) {
    throw Error("robot::Runner: the period, the limits and the duration must be positive");
  }
  const Eigen::Index n = robot.num_joints();
  command_.joint_velocity = Eigen::VectorXd::Zero(n);
  previous_velocity_ = Eigen::VectorXd::Zero(n);
  previous_acceleration_ = Eigen::VectorXd::Zero(n);
  robot_velocity_ = Eigen::VectorXd::Zero(n);
  robot_acceleration_ = Eigen::VectorXd::Zero(n);
  skill_last_ = skill_before_ = error_last_ = error_before_ = Eigen::VectorXd::Zero(n);
  target_ = box_lower_ = box_upper_ = Eigen::VectorXd::Zero(n);
  vmax_ = robot.velocity_limits();
  amax_ = robot.acceleration_limits();
  jmax_ = robot.jerk_limits();
}

Runner::~Runner() {
  if (writer_.joinable()) {  // a stepped run without end()
    cycles_over_.store(true, std::memory_order_release);
    writer_.join();
  }
}

bool Runner::state_finite() const noexcept {
  const RobotState& s = state_;
  if (!std::isfinite(s.time) || !finite(s.q) || !finite(s.qdot)) return false;
  if (!s.wrench.force.allFinite() || !s.wrench.moment.allFinite()) return false;
  if (s.object.valid && (!s.object.pose.p.allFinite() || !s.object.pose.R.allFinite())) {
    return false;
  }
  return true;
}

void Runner::check_commanded() noexcept {
  // The robot's commanded state of its previous cycle is the runner's last command unless that
  // command did not reach the robot in time (the robot then carried on by itself, at constant
  // acceleration on a Panda). The next command must continue from what the robot has, not from
  // what the runner sent: the runner's stream is re-based on the robot's (rebase()), or, after a
  // gap longer than command_gap_limit or during the stop, goes on from there in a controlled stop.
  if (!driver_.commanded(robot_velocity_, robot_acceleration_)) return;
  if (!robot_velocity_.allFinite() || !robot_acceleration_.allFinite()) {
    trigger(StopCause::nan_state, "a non-finite commanded state from the robot");
    return;
  }
  if ((robot_velocity_ - previous_velocity_).cwiseAbs().maxCoeff() <= kGapTolerance) return;
  previous_velocity_ = robot_velocity_;
  previous_acceleration_ = robot_acceleration_;
  ++command_gaps_;
  // How long the robot carried on by itself, at most: from the state the last command answered
  // (the robot's cycle it was for) to this one (states in between that the runner did not see,
  // a stall of this side, count in).
  const double gap = state_.time - answered_time_;
  longest_gap_ = std::max(longest_gap_, gap);
  if (stopping_) {
    ramp_.start(previous_velocity_, previous_acceleration_);
    return;
  }
  if (gap > options_.command_gap_limit + 0.5 * options_.period) {
    trigger(StopCause::command_gap,
            "the robot carried on by itself (commands that came too late) for longer than "
            "command_gap_limit");
    return;
  }
  // Re-base: the robot's box from its commanded state, the errors of its last two cycles against
  // the skill's last two commands (the skill continues from its own).
  const double dt = options_.period;
  rebase_shaper_.reset(robot_velocity_, robot_acceleration_);
  error_last_ = robot_velocity_ - skill_last_;
  error_before_ = robot_velocity_ - dt * robot_acceleration_ - skill_before_;
  rebasing_ = true;
}

void Runner::rebase(const Eigen::VectorXd& u) noexcept {
  // The command closest to the skill's plus an error that decays critically damped
  // (e_k+1 = 2ρ e_k − ρ² e_k−1), clamped into the robot's limit box from the robot's commanded
  // state (control::JointLimitShaper: velocity, acceleration and jerk now, and a state from which
  // the joint can still brake within its position and velocity limits). The stream is within the
  // robot's limits by construction and joins the skill's once the error is zero two cycles running.
  constexpr double r = kRebaseRoot;
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    const double e = 2.0 * r * error_last_[i] - r * r * error_before_[i];
    target_[i] = u[i] + (std::abs(e) < kRebaseSnap ? 0.0 : e);
  }
  // Right after a gap the robot's state need not be robust to a further gap (the box gives that
  // up first, limit::missed_cycles); any other relaxed limit: not viable.
  const control::BoxStatus box = rebase_shaper_.compute_box(state_.q, box_lower_, box_upper_);
  bool viable = box == control::BoxStatus::ok;
  if (box == control::BoxStatus::relaxed) {
    viable = true;
    for (const control::JointBoxFlags& f : rebase_shaper_.flags())
      viable = viable && (f.relaxed & ~control::limit::missed_cycles) == 0;
  }
  if (!viable) {
    trigger(StopCause::command_gap,
            "the robot's commanded state after a gap is not viable within its limits");
    return;
  }
  rebase_shaper_.commit(target_);
  const Eigen::VectorXd& c = rebase_shaper_.previous_velocity();
  if (!within_limits(c)) {
    trigger(StopCause::command_gap, "no command within the robot's limits after a gap");
    return;
  }
  command_.joint_velocity = c;
  error_before_ = error_last_;
  error_last_ = c - u;
  ++rebased_cycles_;
  if (error_last_.isZero(0.0) && error_before_.isZero(0.0)) rebasing_ = false;
}

bool Runner::within_limits(const Eigen::VectorXd& v) const noexcept {
  // What the robot checks on the command after (previous_velocity_, previous_acceleration_),
  // its own commanded state: backward differences at dt.
  const double dt = options_.period;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double a = (v[i] - previous_velocity_[i]) / dt;
    const double j = (a - previous_acceleration_[i]) / dt;
    if (!(std::abs(v[i]) <= vmax_[i] && std::abs(a) <= amax_[i] && std::abs(j) <= jmax_[i])) {
      return false;
    }
  }
  return true;
}

void Runner::trigger(StopCause cause, const char* detail) noexcept {
  if (stopping_) return;
  stopping_ = true;
  cause_ = cause;
  detail_ = detail;
  report_.stop_time = state_.time;
  report_.stop_state = skill_.state();
  ramp_.start(previous_velocity_, previous_acceleration_);
  report_.stop_duration = ramp_.duration();
}

bool Runner::cycle(double now, double late, double overrun) noexcept {
  const double previous_time = state_.time;
  if (predicted_) predicted_state_ = state_;  // the same sizes: no allocation
  const DriverStatus read = driver_.read(state_);
  if (read == DriverStatus::finished) {
    if (!stopping_) cause_ = StopCause::finished;
    return false;
  }
  absorbed_ = false;
  if (read == DriverStatus::ok && predicted_ &&
      state_.time <= previous_time + 0.5 * options_.period) {
    // A late state, for a robot cycle already run on a prediction: the robot is alive and
    // already has that cycle's command, so the skill is not stepped a second time (two steps per
    // robot cycle would skip one of them at the robot). Nor is the late measurement the skill's:
    // it is of a past cycle (after a robot stall of N cycles, up to N cycles old), and a cycle
    // that ran on a prediction next would give it to the skill under the present time — a jump
    // of q back by the stall's motion, which the skill reads as a blow on the wrist (the tool's
    // acceleration in its inertia compensation): the contact or the person's resistance it
    // reacts to. The skill's state stays the prediction until a state that is not late comes.
    state_ = predicted_state_;
    last_state_ = now;
    absorbed_ = true;
    ++absorbed_states_;
    return true;
  }
  record_.new_state = read == DriverStatus::ok;
  predicted_ = read != DriverStatus::ok;
  if (read == DriverStatus::ok) {
    last_state_ = now;
    check_commanded();
  } else {
    // Degraded mode (until stale_state_limit): the missing state is predicted from the last one
    // and the command sent, so the skill keeps its period and the command stream stays smooth.
    state_.time += options_.period;
    if (state_.q.size() == command_.joint_velocity.size()) {
      state_.q.noalias() += options_.period * command_.joint_velocity;
    }
    if (state_.qdot.size() == command_.joint_velocity.size()) {
      state_.qdot = command_.joint_velocity;
    }
    ++stale_cycles_;
    if (read == DriverStatus::error) trigger(StopCause::driver_error, "the driver's read failed");
    if (now - last_state_ > options_.stale_state_limit) {
      trigger(StopCause::stale_state, "no new robot state within stale_state_limit");
    }
  }
  if (source_) {
    const SourceStatus s = source_->read(object_);
    if (s == SourceStatus::fresh) {
      last_tracker_ = now;
      ++tracker_messages_;
    } else if (s == SourceStatus::error) {
      trigger(StopCause::driver_error, "the object-pose source failed");
    }
    state_.object = object_;
    if (now - last_tracker_ > options_.tracker_silence_limit) {
      trigger(StopCause::silent_tracker, "no tracker message within tracker_silence_limit");
    }
  }
  if (overrun > options_.overrun_limit) trigger(StopCause::overrun, "a cycle started too late");
  if (!state_finite()) trigger(StopCause::nan_state, "a non-finite number in the robot state");
  if (stop_requested_.load(std::memory_order_relaxed)) {
    trigger(StopCause::requested, "stop requested");
  }
  if (options_.duration > 0.0 && state_.time - report_.start_time >= options_.duration - 1e-9) {
    trigger(StopCause::duration, "the run's time limit");
  }

  record_.transition = false;
  if (!stopping_) {
    const handover::SkillOutput& out = skill_.step(state_);
    const auto transitions = skill_.transitions();
    for (std::size_t i = seen_transitions_; i < transitions.size(); ++i) {
      record_.transition = true;
      if (options_.until_done && transitions[i].to == handover::State::idle &&
          transitions[i].reason == handover::Reason::retracted) {
        trigger(StopCause::sequence_done, "the handover is done");
      }
    }
    seen_transitions_ = transitions.size();
    if (!out.joint_velocity.allFinite() ||
        out.joint_velocity.size() != command_.joint_velocity.size()) {
      trigger(StopCause::nan_command, "the skill's command is not finite");
    } else {
      if (!stopping_) {
        // After a gap the skill continues from its own last command, which the robot did not
        // apply: the command sent is re-based on the robot's until the two streams are one.
        if (rebasing_) {
          rebase(out.joint_velocity);
        } else {
          command_.joint_velocity = out.joint_velocity;
        }
        if (!stopping_) command_.hand = out.hand;
      }
      skill_before_ = skill_last_;
      skill_last_ = out.joint_velocity;
    }
    for (int i = 0; i < 3; ++i) {
      record_.contact[static_cast<std::size_t>(i)] = out.contact_force[i];
      record_.contact[static_cast<std::size_t>(i + 3)] = out.contact_moment[i];
    }
  }
  if (stopping_) ramp_.step(command_.joint_velocity);  // the hand command is held
  const DriverStatus written = driver_.write(command_);
  answered_time_ = state_.time;
  previous_acceleration_ = (command_.joint_velocity - previous_velocity_) / options_.period;
  previous_velocity_ = command_.joint_velocity;  // the stop continues from the command sent
  if (written == DriverStatus::error) trigger(StopCause::driver_error, "the driver's write failed");

  CycleRecord& r = record_;
  r.t = state_.time;
  r.wall = now - t0_;
  r.period_error = late;
  r.compute = compute_last_;
  copy_to(r.q, state_.q);
  copy_to(r.qdot, state_.qdot);
  copy_to(r.command, command_.joint_velocity);
  const Eigen::Quaterniond rq(state_.object.pose.R);
  r.object = {state_.object.pose.p.x(),
              state_.object.pose.p.y(),
              state_.object.pose.p.z(),
              rq.w(),
              rq.x(),
              rq.y(),
              rq.z()};
  r.object_valid = state_.object.valid;
  for (int i = 0; i < 3; ++i) {
    r.wrench[static_cast<std::size_t>(i)] = state_.wrench.force[i];
    r.wrench[static_cast<std::size_t>(i + 3)] = state_.wrench.moment[i];
  }
  r.state = skill_.state();
  r.hand = state_.hand;
  r.hand_command = command_.hand;
  r.stopping = stopping_;
  if (!ring_.push(r)) ++dropped_;
  report_.end_time = state_.time;
  return !(stopping_ && ramp_.done());
}

void Runner::cycle_thread() {
  sched_param param{};
  param.sched_priority = options_.priority;
  realtime_error_ =
      options_.realtime ? pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) : EPERM;
  prefault_stack();
  if (options_.on_cycle_thread_start) options_.on_cycle_thread_start();
  const double dt = options_.period;
  t0_ = clock_.now();
  last_state_ = t0_;
  last_tracker_ = t0_;
  // Clock-paced: deadlines t₀ + k·dt, the period error is the start's lateness. Driver-paced
  // (a state stream): a cycle per state, the period error is how much longer than dt the
  // interval since the previous cycle was, and the overrun watchdog watches the compute time
  // (the robot waits for the answer).
  // Driver-paced, a cycle waits for the next state until 1.25·dt after the last cycle with a new
  // state, then dt after each cycle without one: with the state stream gone (a lost datagram, a
  // silent robot) the commands keep the robot's period, on absolute times (no drift).
  const bool paced = driver_.paces();
  double deadline = t0_, previous = t0_, wait_until = t0_ + 1.25 * dt;
  for (std::uint64_t k = 0;; ++k) {
    if (paced) {
      driver_.wait_for_state(std::max(0.0, wait_until - clock_.now()));
    } else {
      clock_.sleep_until(deadline);
    }
    const double start = clock_.now();
    const double late =
        paced ? (k == 0 ? 0.0 : std::max(0.0, start - previous - dt)) : start - deadline;
    const bool go_on = cycle(start, late, paced ? compute_last_ : late);
    if (absorbed_) {
      // No cycle: wait for the next robot cycle's state, in phase with the stream again (else
      // every later cycle would run on a prediction just before its state arrives).
      wait_until = start + 1.25 * dt;
      continue;
    }
    previous = start;
    // (After a stall the next wait starts half a period on, not in the past: no burst of
    // commands.)
    wait_until =
        record_.new_state ? start + 1.25 * dt : std::max(wait_until + dt, start + 0.5 * dt);
    const double end = clock_.now();
    compute_last_ = end - start;
    period_error_.add(late);
    compute_.add(compute_last_);
    deadline += dt;
    if (paced ? compute_last_ > dt : end > deadline) ++overruns_;
    if (!go_on) break;
  }
  report_.wall_time = clock_.now() - t0_;
  if (options_.on_cycle_thread_end) options_.on_cycle_thread_end();
  cycles_over_.store(true, std::memory_order_release);
}

void Runner::writer_thread(std::FILE* csv) {
  if (csv) {
    const auto& columns = run_csv_columns();
    for (std::size_t i = 0; i < columns.size(); ++i) {
      std::fputs(columns[i].c_str(), csv);
      std::fputc(i + 1 < columns.size() ? ',' : '\n', csv);
    }
  }
  CycleRecord r;
  for (;;) {
    const bool over = cycles_over_.load(std::memory_order_acquire);
    bool any = false;
    while (ring_.pop(r)) {
      any = true;
      if (csv) write_row(csv, r);
      ++written_;
    }
    if (over) break;
    if (!any) sleep_ms();
  }
}

void Runner::start_run() {
  report_ = RunReport{};
  driver_.start(state_);
  if (state_.q.size() != command_.joint_velocity.size()) {
    throw Error("robot::Runner: the driver '" + std::string(driver_.name()) + "' reports " +
                std::to_string(state_.q.size()) + " joints, the robot has " +
                std::to_string(command_.joint_velocity.size()));
  }
  if (source_) {
    source_->start();
    object_ = state_.object;
  }
  predicted_state_ = state_;  // sized like the driver's state
  report_.start_time = state_.time;
  report_.end_time = state_.time;
  skill_.reset(state_.q, state_.time);
  seen_transitions_ = skill_.transitions().size();
  stopping_ = false;
  ended_ = false;
  cause_ = StopCause::none;
  detail_ = "";
  overruns_ = stale_cycles_ = tracker_messages_ = dropped_ = written_ = absorbed_states_ = 0;
  command_gaps_ = rebased_cycles_ = 0;
  longest_gap_ = 0.0;
  rebasing_ = false;
  answered_time_ = state_.time;
  skill_last_.setZero();
  skill_before_.setZero();
  steps_ = 0;
  predicted_ = false;
  compute_last_ = 0.0;
  previous_velocity_.setZero();
  previous_acceleration_.setZero();
  command_.joint_velocity.setZero();
  command_.hand = handover::HandCommand::open;
  cycles_over_.store(false);
  stop_requested_.store(false);
  period_error_ = Histogram();
  compute_ = Histogram();
}

void Runner::finish_run() {
  driver_.stop();
  report_.cause = cause_;
  report_.detail = detail_;
  if (cause_ == StopCause::driver_error && !driver_.error().empty()) {
    report_.detail += ": " + std::string(driver_.error());
  }
  CycleStatistics& c = report_.cycles;
  c.cycles = period_error_.count();
  c.overruns = overruns_;
  c.period_error_median = period_error_.quantile(0.5);
  c.period_error_p99 = period_error_.quantile(0.99);
  c.period_error_max = period_error_.max();
  c.compute_median = compute_.quantile(0.5);
  c.compute_p99 = compute_.quantile(0.99);
  c.compute_max = compute_.max();
  report_.stale_cycles = stale_cycles_;
  report_.late_states = absorbed_states_;
  report_.command_gaps = command_gaps_;
  report_.rebased_cycles = rebased_cycles_;
  report_.longest_gap = longest_gap_;
  report_.tracker_messages = tracker_messages_;
  report_.records_written = written_;
  report_.records_dropped = dropped_;
}

const RunReport& Runner::run(std::FILE* csv) {
  start_run();
  bool locked = false;
  if (options_.lock_memory) {
    locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (!locked) {
      report_.warnings.push_back(std::string("mlockall failed (") + std::strerror(errno) +
                                 "): memory is not locked");
    }
  }
  std::thread writer([this, csv] { writer_thread(csv); });
  std::thread cycles([this] { cycle_thread(); });
  cycles.join();
  writer.join();
  if (locked) munlockall();
  report_.memory_locked = locked;
  report_.realtime = realtime_error_ == 0;
  if (options_.realtime && realtime_error_ != 0) {
    report_.warnings.push_back("SCHED_FIFO priority " + std::to_string(options_.priority) +
                               " was refused (" + std::strerror(realtime_error_) +
                               "): the cycle thread ran at normal priority");
  }
  finish_run();
  return report_;
}

void Runner::begin(std::FILE* csv) {
  if (writer_.joinable()) throw Error("robot::Runner::begin: the stepped run has not ended");
  start_run();
  t0_ = clock_.now();
  last_state_ = t0_;
  last_tracker_ = t0_;
  previous_step_ = t0_;
  writer_ = std::thread([this, csv] { writer_thread(csv); });
}

bool Runner::step(double now) noexcept {
  if (ended_ || !writer_.joinable()) return false;
  const double dt = options_.period;
  const double late = steps_ == 0 ? 0.0 : std::max(0.0, now - previous_step_ - dt);
  previous_step_ = now;
  ++steps_;
  // As a driver-paced cycle: the overrun watchdog watches the previous cycle's compute time.
  const bool go_on = cycle(now, late, compute_last_);
  if (absorbed_) return true;
  compute_last_ = clock_.now() - now;
  period_error_.add(late);
  compute_.add(compute_last_);
  if (compute_last_ > dt) ++overruns_;
  ended_ = !go_on;
  return go_on;
}

const RunReport& Runner::end() {
  if (!writer_.joinable()) throw Error("robot::Runner::end: begin() was not called");
  report_.wall_time = clock_.now() - t0_;
  cycles_over_.store(true, std::memory_order_release);
  writer_.join();
  finish_run();
  return report_;
}

}  // namespace baton::robot
