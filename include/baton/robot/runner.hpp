#pragma once
// The real-time runner (docs/realtime.md): steps the handover skill once per cycle against a
// RobotDriver, on a thread with SCHED_FIFO priority when the system grants it, memory locked, with
// watchdogs that end in a controlled stop (StopRamp) and a lock-free ring that carries one record
// per cycle to a writer thread (trial.csv).
//
//   robot::SteadyClock clock;
//   robot::Runner runner(panda, skill, driver, &tracker, clock, options);   // setup: allocates
//   const robot::RunReport& report = runner.run(csv_stream);               // blocks until the end
//   write the summary: robot::report_json(report)
//
// The cycle (Runner::cycle, also callable from a robot's own callback, e.g. libfranka's) never
// allocates, locks, throws or does I/O.

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "baton/control/joint_limits.hpp"
#include "baton/handover/skill.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/robot/clock.hpp"
#include "baton/robot/cycle_statistics.hpp"
#include "baton/robot/driver.hpp"
#include "baton/robot/ring_buffer.hpp"
#include "baton/robot/stop_ramp.hpp"

namespace baton::robot {

/// Why a run ended.
enum class StopCause : std::uint8_t {
  none,            ///< still running
  finished,        ///< the driver's robot or simulation ended
  duration,        ///< the run's time limit (controlled stop)
  sequence_done,   ///< the skill went back to idle after a handover (controlled stop)
  requested,       ///< request_stop() (controlled stop)
  overrun,         ///< a cycle started more than overrun_limit late (controlled stop)
  stale_state,     ///< no new robot state for stale_state_limit (controlled stop)
  silent_tracker,  ///< no tracker message for tracker_silence_limit (controlled stop)
  nan_state,       ///< a non-finite number in the robot state or a valid object pose
  nan_command,     ///< the skill returned a non-finite command
  driver_error,    ///< the driver or the object source reported an error
  /// the robot carried on by itself (RobotDriver::commanded: a command came too late, a stall of
  /// this side or the network) for longer than command_gap_limit, or its state after the gap is
  /// not viable within its limits: a controlled stop from the robot's own commanded state
  command_gap,
};
/// "none", "finished", "duration", ... (the enumerator's name).
std::string_view to_string(StopCause cause) noexcept;
/// Whether the cause is a fault (a watchdog), not a normal end.
bool is_fault(StopCause cause) noexcept;

/// The runner's period, limits, watchdogs and priorities (docs/realtime.md).
struct RunnerOptions {
  double period = 1e-3;              ///< cycle period dt [s] (the skill's dt)
  double duration = 0.0;             ///< run time limit [s], robot time (0: none)
  bool until_done = true;            ///< end after the handover (the skill back in idle, retracted)
  double overrun_limit = 0.010;      ///< [s] a cycle this late ⇒ stop
  double stale_state_limit = 0.010;  ///< [s] no new state this long ⇒ stop
  double tracker_silence_limit = 0.5;  ///< [s] no tracker message this long ⇒ stop
  /// [s] robot time the robot may carry on by itself (commands it did not get in time, one after
  /// the other) before a controlled stop; a shorter gap is ridden: the commands are re-based on
  /// the robot's commanded state (docs/realtime.md, "Across a gap").
  double command_gap_limit = 0.010;
  bool realtime = true;     ///< ask for SCHED_FIFO (fall back with a warning)
  int priority = 80;        ///< SCHED_FIFO priority
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) for the run
  std::size_t ring_capacity = std::size_t{1} << 15;  ///< records (32768: 32 s at 1 kHz)
  /// Called on the cycle thread before the first and after the last cycle (tests count the
  /// thread's allocations in between).
  std::function<void()> on_cycle_thread_start;
  std::function<void()> on_cycle_thread_end;  ///< see on_cycle_thread_start
};

/// What a run did.
struct RunReport {
  StopCause cause = StopCause::none;  ///< why the run ended
  std::string detail;                 ///< what the watchdog saw, or the driver's error
  double stop_time = -1.0;            ///< robot time [s] the controlled stop began (< 0: none)
  handover::State stop_state = handover::State::idle;  ///< the skill's state then
  double stop_duration = 0.0;                          ///< the ramp's duration [s]
  double start_time = 0.0;                             ///< robot time of the first state [s]
  double end_time = 0.0;                               ///< robot time of the last state [s]
  double wall_time = 0.0;          ///< the run's length by the runner's clock [s]
  CycleStatistics cycles;          ///< period error, compute time, overruns
  std::uint64_t stale_cycles = 0;  ///< cycles without a new robot state
  /// States that came after their cycle had run on a prediction (taken, no second cycle).
  std::uint64_t late_states = 0;
  /// States showing that the robot had not applied the last command (RobotDriver::commanded): the
  /// runner goes on from the robot's commanded state (re-based commands, or command_gap past
  /// command_gap_limit), and a gap during the stop restarts it from the robot's state.
  std::uint64_t command_gaps = 0;
  /// Cycles whose command was re-based (it differed from the skill's while the stream converged
  /// back onto the skill's after a gap).
  std::uint64_t rebased_cycles = 0;
  /// [s] the longest time the robot carried on by itself (at most: from the state the last command
  /// answered to the one showing the gap)
  double longest_gap = 0.0;
  std::uint64_t tracker_messages = 0;  ///< messages from the object-pose source
  std::uint64_t records_written = 0;   ///< trial.csv rows
  std::uint64_t records_dropped = 0;   ///< records lost to a full ring
  bool realtime = false;               ///< SCHED_FIFO was granted
  bool memory_locked = false;          ///< mlockall succeeded
  std::vector<std::string> warnings;   ///< what the system refused (priority, locked memory)
};

/// summary.json's "realtime" object for a report (2-space indent).
std::string report_json(const RunReport& report, std::string_view driver);

/// The trial.csv columns the runner writes (docs/realtime.md).
const std::vector<std::string>& run_csv_columns();

/// Joints a record holds (the Panda's 7).
inline constexpr int kRecordJoints = 7;

/// One cycle as the writer thread receives it.
struct CycleRecord {
  double t = 0.0;                                 ///< robot state time [s]
  double wall = 0.0;                              ///< runner clock since the start [s]
  double period_error = 0.0;                      ///< [s]
  double compute = 0.0;                           ///< the previous cycle's compute time [s]
  std::array<double, kRecordJoints> q{};          ///< measured [rad]
  std::array<double, kRecordJoints> qdot{};       ///< measured [rad/s]
  std::array<double, kRecordJoints> command{};    ///< sent [rad/s]
  std::array<double, 7> object{};                 ///< x y z qw qx qy qz
  std::array<double, 6> wrench{};                 ///< measured force [N], moment [N·m]
  std::array<double, 6> contact{};                ///< the skill's filtered contact force and moment
  handover::State state = handover::State::idle;  ///< the skill's
  handover::HandState hand = handover::HandState::open;              ///< measured
  handover::HandCommand hand_command = handover::HandCommand::open;  ///< sent
  bool object_valid = false;                                         ///< the object sample is valid
  bool new_state = false;   ///< the driver delivered a new state (else: predicted)
  bool stopping = false;    ///< the controlled stop runs
  bool transition = false;  ///< the skill changed state this cycle
};

/// Runs the skill against a driver (see the top of this file).
class Runner {
 public:
  /// `robot` supplies the stop's limits; every reference must outlive the runner. `source` may
  /// be null (the driver carries the object). Throws baton::Error on bad options.
  Runner(const model::RobotModel& robot, handover::HandoverSkill& skill, RobotDriver& driver,
         ObjectPoseSource* source, Clock& clock, RunnerOptions options = {});
  ~Runner();                       ///< joins the writer of a stepped run that end() did not end
  Runner(const Runner&) = delete;  ///< not copyable
  Runner& operator=(const Runner&) = delete;  ///< not copyable

  /// Starts the driver and the source, resets the skill at the first state, runs the cycle
  /// thread and the writer thread (rows to `csv` if not null) until the run ends, and reports.
  /// Throws baton::Error if the driver cannot start.
  const RunReport& run(std::FILE* csv = nullptr);

  /// The same run stepped by the caller instead of the cycle thread (a robot's own callback,
  /// a lockstep test on a ManualClock): begin() starts the driver, the source and the writer
  /// thread (setup: allocates, throws baton::Error like run()), step(now) is one cycle at clock
  /// time `now` [s] (noexcept, allocation-free; false: the run is over, later calls do nothing),
  /// end() joins the writer, stops the driver and reports. No priority or memory lock is asked
  /// for: the calling thread is the caller's.
  void begin(std::FILE* csv = nullptr);
  /// One cycle of a stepped run at clock time `now` [s] (see begin()).
  bool step(double now) noexcept;
  /// Ends a stepped run (see begin()); throws baton::Error without begin().
  const RunReport& end();

  /// Asks for a controlled stop (any thread, a signal handler).
  void request_stop() noexcept { stop_requested_.store(true, std::memory_order_relaxed); }

  /// The state of the last cycle.
  const RobotState& state() const noexcept { return state_; }
  /// The command of the last cycle.
  const RobotCommand& command() const noexcept { return command_; }
  /// The last run's report.
  const RunReport& report() const noexcept { return report_; }

 private:
  void start_run();
  void finish_run();
  void cycle_thread();
  void writer_thread(std::FILE* csv);
  /// One cycle at clock time `now`, `late` [s] after its deadline (the period error), with
  /// `overrun` [s] what the overrun watchdog compares with its limit. False: the run is over.
  bool cycle(double now, double late, double overrun) noexcept;
  void trigger(StopCause cause, const char* detail) noexcept;
  void check_commanded() noexcept;
  void rebase(const Eigen::VectorXd& skill_command) noexcept;
  bool within_limits(const Eigen::VectorXd& v) const noexcept;
  bool state_finite() const noexcept;

  handover::HandoverSkill& skill_;
  RobotDriver& driver_;
  ObjectPoseSource* source_;
  Clock& clock_;
  RunnerOptions options_;
  StopRamp ramp_;
  SpscRing<CycleRecord> ring_;
  Histogram period_error_, compute_;
  RobotState state_;
  // The predicted state a late state replaced in driver_.read (restored: a late state is not the
  // skill's measurement, see cycle()); sized at start, so copying it does not allocate.
  RobotState predicted_state_;
  ObjectPose object_;
  RobotCommand command_;
  Eigen::VectorXd previous_velocity_, previous_acceleration_;
  Eigen::VectorXd robot_velocity_, robot_acceleration_;  // RobotDriver::commanded
  Eigen::VectorXd vmax_, amax_, jmax_;                   // the robot's limits
  // Re-basing after a gap: the robot's limit box from its own commanded state, the skill's last
  // two commands, the last two errors (command sent − the skill's), the target, the box.
  control::JointLimitShaper rebase_shaper_;
  Eigen::VectorXd skill_last_, skill_before_, error_last_, error_before_;
  Eigen::VectorXd target_, box_lower_, box_upper_;
  bool rebasing_ = false;
  double answered_time_ = 0.0;  // robot time of the state (or prediction) the last command answered
  CycleRecord record_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> cycles_over_{false};
  // Cycle-thread state.
  StopCause cause_ = StopCause::none;
  const char* detail_ = "";
  bool stopping_ = false;
  bool ended_ = false;
  bool absorbed_ = false;   // the last cycle() took a late state and ran no cycle
  bool predicted_ = false;  // the last cycle ran on a predicted state
  std::uint64_t absorbed_states_ = 0;
  std::uint64_t command_gaps_ = 0, rebased_cycles_ = 0;
  double longest_gap_ = 0.0;
  std::uint64_t steps_ = 0;
  double previous_step_ = 0.0;
  std::thread writer_;
  double t0_ = 0.0;
  double last_state_ = 0.0, last_tracker_ = 0.0;  // clock times [s]
  double compute_last_ = 0.0;
  std::size_t seen_transitions_ = 0;
  std::uint64_t overruns_ = 0, stale_cycles_ = 0, tracker_messages_ = 0, dropped_ = 0;
  std::uint64_t written_ = 0;
  int realtime_error_ = 0;  // 0: SCHED_FIFO granted
  RunReport report_;
};

}  // namespace baton::robot
