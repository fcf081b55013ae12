#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <mutex>
#include <string>

#include "baton/error.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/robot/clock.hpp"
#include "baton/robot/runner.hpp"
#include "baton/robot/sim_driver.hpp"
#include "baton/sim/trial.hpp"
#include "support/allocation_counter.hpp"
#include "support/lock_counter.hpp"
#include "support/panda_checker.hpp"

#ifdef BATON_HAVE_MUJOCO
#include "baton/sim/mujoco_world.hpp"
#include "support/mujoco_allocations.hpp"
#endif

namespace baton::robot {
namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";
constexpr double kDt = 1e-3;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const model::RobotModel& panda() {
  static const model::RobotModel model = model::RobotModel::panda(kModels);
  return model;
}

handover::Parameters parameters(bool robot_to_human) {
  handover::Parameters p;
  p.robot_to_human = robot_to_human;
  return p;
}

sim::TrialSpec scenario(const std::string& file) {
  return sim::load_trial(kModels / "scenarios" / file);
}

RunnerOptions manual_options() {
  RunnerOptions o;
  o.realtime = false;  // unit tests: no priority, no locked memory (deterministic anyway)
  o.lock_memory = false;
  o.until_done = false;  // the simulated trial decides when it is over
  return o;
}

enum class Fault {
  none,
  nan_q,
  read_error,
  write_error,
  silent_robot,
  overrun,
  silent_tracker,
  nan_object,
  flaky,  // every 4th state missing
};

// The sim driver with a fault injected `after` seconds into the first reach, and the Panda's
// checks on every command it is sent (the robot's backward differences, the next position).
class FaultyDriver final : public RobotDriver, public ObjectPoseSource {
 public:
  FaultyDriver(SimDriver& inner, ManualClock& clock, Fault fault, double after)
      : inner_(inner), clock_(clock), fault_(fault), after_(after), checker_(panda(), kDt) {}

  using ObjectPoseSource::start;
  void start(RobotState& state) override { inner_.start(state); }
  DriverStatus read(RobotState& state) noexcept override {
    const double t = inner_.trial().time();
    if (fault_at_ < 0.0 && inner_.skill().state() == handover::State::reaching) {
      fault_at_ = t + after_;
    }
    if (faulted(t) && fault_ == Fault::silent_robot) return DriverStatus::no_new_state;
    if (faulted(t) && fault_ == Fault::flaky && ++reads_ % 4 == 0) {
      return DriverStatus::no_new_state;
    }
    if (faulted(t) && fault_ == Fault::read_error) return DriverStatus::error;
    const DriverStatus s = inner_.read(state);
    if (s == DriverStatus::ok && faulted(t) && fault_ == Fault::nan_q) state.q[3] = kNaN;
    if (s == DriverStatus::ok && faulted(t) && fault_ == Fault::overrun && !overran_) {
      clock_.advance(0.025);  // this cycle takes 25 ms: the next one starts 25 ms late
      overran_ = true;
    }
    return s;
  }
  DriverStatus write(const RobotCommand& command) noexcept override {
    const Eigen::VectorXd& q = inner_.trial().world().measurements().q;
    const std::string what =
        checker_.check(q + kDt * command.joint_velocity, command.joint_velocity);
    if (!what.empty() && violations_.empty()) violations_ = what;
    last_ = command.joint_velocity;
    const DriverStatus s = inner_.write(command);
    if (fault_ == Fault::write_error && faulted(inner_.trial().time())) return DriverStatus::error;
    return s;
  }
  std::string_view name() const noexcept override { return "faulty sim"; }
  std::string_view error() const noexcept override { return "injected"; }

  // The object as its own stream.
  SourceStatus read(ObjectPose& pose) noexcept override {
    const double t = inner_.trial().time();
    if (faulted(t) && fault_ == Fault::silent_tracker) return SourceStatus::no_news;
    pose = inner_.trial().robot_state().object;
    if (faulted(t) && fault_ == Fault::nan_object) {
      pose.valid = true;
      pose.pose.p.x() = kNaN;
    }
    return SourceStatus::fresh;
  }

  bool faulted(double t) const noexcept { return fault_at_ >= 0.0 && t >= fault_at_; }
  double fault_at() const noexcept { return fault_at_; }
  const std::string& violations() const noexcept { return violations_; }
  const Eigen::VectorXd& last() const noexcept { return last_; }

 private:
  SimDriver& inner_;
  ManualClock& clock_;
  Fault fault_;
  double after_;
  double fault_at_ = -1.0;
  bool overran_ = false;
  std::uint64_t reads_ = 0;
  testing::PandaChecker checker_;
  std::string violations_;
  Eigen::VectorXd last_;
};

TEST(Runner, RunsTheDemoLikeTheSimulatorOnAManualClock) {
  const sim::TrialSummary expected =
      sim::run_trial(panda(), scenario("demo_fig7.yaml"), parameters(true));
  ASSERT_TRUE(expected.success) << expected.failure.value_or("");
  SimDriver driver(panda(), scenario("demo_fig7.yaml"), parameters(true));
  ManualClock clock;
  Runner runner(panda(), driver.skill(), driver, nullptr, clock, manual_options());
  const RunReport& report = runner.run();
  EXPECT_EQ(report.cause, StopCause::finished) << report.detail;
  const sim::TrialSummary& s = driver.finish();
  ASSERT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_EQ(s.cycles, expected.cycles);
  ASSERT_EQ(s.transitions.size(), expected.transitions.size());
  for (std::size_t i = 0; i < s.transitions.size(); ++i) {
    EXPECT_EQ(s.transitions[i].t, expected.transitions[i].t);
    EXPECT_EQ(s.transitions[i].to, expected.transitions[i].to);
  }
  EXPECT_EQ(s.violations.total(), 0u);
  // One record per cycle (the last cycle reads "finished" and records nothing).
  EXPECT_EQ(report.records_written + 1, report.cycles.cycles);
  EXPECT_EQ(report.records_dropped, 0u);
  EXPECT_EQ(report.cycles.overruns, 0u);  // the manual clock does not move while computing
  EXPECT_NEAR(report.wall_time, s.duration_s, 2 * kDt);
}

// A two-stage trial (the demo: the person gives the rod, then takes it back) run by the runner's
// cycle thread: no allocation on the thread from its start to its end, so none on any cycle, the
// switch to the receiver stage included (sim::Trial builds that stage's world at setup).
TEST(Runner, NoAllocationOnTheCycleThreadAfterStart) {
  SimDriver driver(panda(), scenario("demo_fig7.yaml"), parameters(true));
  ManualClock clock;
  std::uint64_t at_start = 0, at_end = 0, locks_at_start = 0, locks_at_end = 0;
  RunnerOptions o = manual_options();
  o.on_cycle_thread_start = [&] {
    at_start = testing::allocations_on_this_thread();
    locks_at_start = testing::locks_on_this_thread();
  };
  o.on_cycle_thread_end = [&] {
    at_end = testing::allocations_on_this_thread();
    locks_at_end = testing::locks_on_this_thread();
  };
  Runner runner(panda(), driver.skill(), driver, nullptr, clock, o);
  std::FILE* csv = std::tmpfile();
  ASSERT_NE(csv, nullptr);
  const RunReport& report = runner.run(csv);
  std::fclose(csv);
  ASSERT_EQ(report.cause, StopCause::finished);
  const sim::TrialSummary& s = driver.finish();
  EXPECT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_TRUE(s.bidirectional);
  EXPECT_EQ(driver.trial().stage(), 1u);  // the receiver stage ran
  EXPECT_TRUE(s.taken);
  EXPECT_GT(report.cycles.cycles, 10000u);
  EXPECT_EQ(at_end - at_start, 0u);
  EXPECT_EQ(locks_at_end - locks_at_start, 0u);  // no lock either (tests/support/lock_counter)
}

// The lock counter sees a lock: a std::mutex taken on this thread counts (so the cycle thread's
// zero above is a measurement, not a counter that never moves).
TEST(Runner, TheLockCounterCountsAMutexTakenOnThisThread) {
  std::mutex mutex;
  const std::uint64_t before = testing::locks_on_this_thread();
  { const std::lock_guard<std::mutex> guard(mutex); }
  EXPECT_EQ(testing::locks_on_this_thread() - before, 1u);
}

// The same in the MuJoCo world (`baton run --driver sim --world mujoco` on the demo): no
// allocation on the cycle thread from its start to its end, MuJoCo's own (mju_malloc) counted
// too; the receiver stage's world is built at setup and restarted at the switch.
TEST(Runner, NoAllocationOnTheCycleThreadAfterStartInTheMujocoWorld) {
#ifndef BATON_HAVE_MUJOCO
  GTEST_SKIP() << "MuJoCo was not found when this build was configured";
#else
  SimDriver driver(panda(), scenario("demo_fig7.yaml"), parameters(true),
                   sim::mujoco_world_factory(kModels / "panda" / "panda.urdf"));
  ManualClock clock;
  const testing::MujocoAllocationHook hook;
  std::uint64_t at_start = 0, at_end = 0, mujoco_at_start = 0, mujoco_at_end = 0;
  RunnerOptions o = manual_options();
  o.on_cycle_thread_start = [&] {
    at_start = testing::allocations_on_this_thread();
    mujoco_at_start = testing::mujoco_allocations_on_this_thread();
  };
  o.on_cycle_thread_end = [&] {
    at_end = testing::allocations_on_this_thread();
    mujoco_at_end = testing::mujoco_allocations_on_this_thread();
  };
  Runner runner(panda(), driver.skill(), driver, nullptr, clock, o);
  std::FILE* csv = std::tmpfile();
  ASSERT_NE(csv, nullptr);
  const RunReport& report = runner.run(csv);
  std::fclose(csv);
  ASSERT_EQ(report.cause, StopCause::finished);
  const sim::TrialSummary& s = driver.finish();
  EXPECT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_EQ(driver.trial().world().name(), "mujoco");
  EXPECT_EQ(driver.trial().stage(), 1u);  // the receiver stage ran
  EXPECT_TRUE(s.taken);
  EXPECT_GT(report.cycles.cycles, 10000u);
  EXPECT_EQ(at_end - at_start, 0u);
  EXPECT_EQ(mujoco_at_end - mujoco_at_start, 0u);
#endif
}

// The same trial stepped, counted cycle by cycle: none allocates, the stage switch's included.
TEST(Runner, ATwoStageTrialAllocatesOnNoCycle) {
  SimDriver driver(panda(), scenario("demo_fig7.yaml"), parameters(true));
  ManualClock clock;
  Runner runner(panda(), driver.skill(), driver, nullptr, clock, manual_options());
  runner.begin();
  std::uint64_t cycles = 0, allocating = 0, switches = 0;
  for (bool on = true; on;) {
    clock.advance(kDt);
    const std::size_t stage = driver.trial().stage();
    const std::uint64_t before = testing::allocations_on_this_thread();
    on = runner.step(clock.now());
    if (testing::allocations_on_this_thread() != before) ++allocating;
    if (driver.trial().stage() != stage) ++switches;
    ++cycles;
  }
  runner.end();
  const sim::TrialSummary& s = driver.finish();
  ASSERT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_EQ(switches, 1u);  // the receiver stage ran
  EXPECT_GT(cycles, 10000u);
  EXPECT_EQ(allocating, 0u);
}

TEST(Runner, WritesOneCsvRowPerCycle) {
  SimDriver driver(panda(), scenario("giver_default.yaml"), parameters(false));
  ManualClock clock;
  RunnerOptions o = manual_options();
  o.duration = 0.5;
  Runner runner(panda(), driver.skill(), driver, nullptr, clock, o);
  std::FILE* csv = std::tmpfile();
  ASSERT_NE(csv, nullptr);
  const RunReport& report = runner.run(csv);
  EXPECT_EQ(report.cause, StopCause::duration);
  std::rewind(csv);
  int lines = 0, c = 0, commas = 0;
  while ((c = std::fgetc(csv)) != EOF) {
    if (c == '\n') ++lines;
    if (c == ',' && lines == 0) ++commas;
  }
  std::fclose(csv);
  EXPECT_EQ(static_cast<std::size_t>(commas + 1), run_csv_columns().size());
  EXPECT_EQ(static_cast<std::uint64_t>(lines), report.records_written + 1);  // + the header
  EXPECT_GE(report.records_written, 500u);
}

struct FaultCase {
  Fault fault;
  StopCause cause;
  bool with_source;
};

class RunnerFault : public ::testing::TestWithParam<FaultCase> {};

// Each fault during the first reach (the robot moving fast) ends in a controlled stop: the cause
// reported, the command continuous within the Panda's velocity, acceleration, jerk and position
// limits (no jump), zero at the end, and the simulated robot saw no limit violation.
TEST_P(RunnerFault, EndsInAControlledStopWithinTheLimits) {
  const FaultCase& c = GetParam();
  SimDriver sim(panda(), scenario("demo_fig7.yaml"), parameters(true));
  ManualClock clock;
  FaultyDriver driver(sim, clock, c.fault, 0.4);
  Runner runner(panda(), sim.skill(), driver, c.with_source ? &driver : nullptr, clock,
                manual_options());
  const RunReport& report = runner.run();
  EXPECT_EQ(report.cause, c.cause) << report.detail;
  EXPECT_TRUE(is_fault(report.cause));
  ASSERT_GE(driver.fault_at(), 0.0);
  ASSERT_GE(report.stop_time, driver.fault_at() - 1.5 * kDt);
  const double delay = c.fault == Fault::silent_robot     ? 0.011
                       : c.fault == Fault::silent_tracker ? 0.501
                                                          : 0.0021;
  EXPECT_LE(report.stop_time, driver.fault_at() + delay);
  if (c.fault != Fault::silent_tracker) {
    EXPECT_EQ(report.stop_state, handover::State::reaching);
  }
  EXPECT_GT(report.stop_duration, 0.0);
  EXPECT_EQ(driver.violations(), "");
  ASSERT_EQ(driver.last().size(), 7);
  EXPECT_TRUE(driver.last().isZero(0.0)) << driver.last().transpose();
  const sim::TrialSummary& s = sim.finish();
  EXPECT_EQ(s.violations.total(), 0u);
  EXPECT_TRUE(s.collisions.empty());
  // The robot was moving when the fault came (the stop had work to do).
  EXPECT_GT(report.stop_duration, 0.05);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, RunnerFault,
    ::testing::Values(FaultCase{Fault::nan_q, StopCause::nan_state, false},
                      FaultCase{Fault::read_error, StopCause::driver_error, false},
                      FaultCase{Fault::write_error, StopCause::driver_error, false},
                      FaultCase{Fault::silent_robot, StopCause::stale_state, false},
                      FaultCase{Fault::overrun, StopCause::overrun, false},
                      FaultCase{Fault::silent_tracker, StopCause::silent_tracker, true},
                      FaultCase{Fault::nan_object, StopCause::nan_state, true}));

// Missing states (every 4th from the first reach on) are predicted: the handover completes, no
// fault, no limit violation.
TEST(Runner, MissingStatesArePredictedAndTheTrialStillSucceeds) {
  SimDriver sim(panda(), scenario("demo_fig7.yaml"), parameters(true));
  ManualClock clock;
  FaultyDriver driver(sim, clock, Fault::flaky, 0.0);
  Runner runner(panda(), sim.skill(), driver, nullptr, clock, manual_options());
  const RunReport& report = runner.run();
  EXPECT_EQ(report.cause, StopCause::finished) << report.detail;
  EXPECT_GT(report.stale_cycles, 1000u);
  EXPECT_EQ(driver.violations(), "");
  const sim::TrialSummary& s = sim.finish();
  EXPECT_TRUE(s.success) << s.failure.value_or("");
  EXPECT_EQ(s.violations.total(), 0u);
}

// The sim driver with the robot's states held back for a while 0.4 s into the first reach, then
// delivered late: while held, the runner reads nothing new and runs its cycles on predictions
// (the commands still reach the simulated robot, as over a network where only the state
// datagrams are delayed); then the newest held state arrives, after the cycle it belongs to has
// run. Counts the commands, and checks each with the Panda's backward differences.
class LateDriver final : public RobotDriver {
 public:
  LateDriver(SimDriver& inner, int hold_cycles)
      : inner_(inner), hold_(hold_cycles), checker_(panda(), kDt) {}
  void start(RobotState& state) override {
    inner_.start(state);
    held_ = state;
  }
  DriverStatus read(RobotState& state) noexcept override {
    // 0.4 s into the first reach (the robot moving fast).
    const double t = inner_.trial().time();
    if (reach_at_ < 0.0 && inner_.skill().state() == handover::State::reaching) reach_at_ = t;
    if (!armed_ && reach_at_ >= 0.0 && t >= reach_at_ + 0.4) armed_ = true;
    if (armed_ && held_cycles_ < hold_) {
      const DriverStatus s = inner_.read(held_);  // the robot's state of this cycle, held back
      if (s != DriverStatus::ok) return s;
      if (held_cycles_++ == 0) held_from_ = held_.time;
      return DriverStatus::no_new_state;
    }
    return inner_.read(state);
  }
  /// The newest held state arrives now (after its cycle ran on a prediction).
  bool deliver_late(RobotState& state) noexcept {
    if (!armed_ || delivered_ || held_cycles_ < hold_) return false;
    delivered_ = true;
    state = held_;
    return true;
  }
  DriverStatus write(const RobotCommand& command) noexcept override {
    const Eigen::VectorXd& q = inner_.trial().world().measurements().q;
    const std::string what =
        checker_.check(q + kDt * command.joint_velocity, command.joint_velocity);
    if (!what.empty() && violations_.empty()) violations_ = what;
    ++writes_;
    return inner_.write(command);
  }
  std::string_view name() const noexcept override { return "late sim"; }

  bool late_pending() const noexcept { return armed_ && !delivered_ && held_cycles_ >= hold_; }
  double held_from() const noexcept { return held_from_; }
  std::uint64_t writes() const noexcept { return writes_; }
  const std::string& violations() const noexcept { return violations_; }

 private:
  SimDriver& inner_;
  int hold_;
  int held_cycles_ = 0;
  bool armed_ = false, delivered_ = false;
  double held_from_ = -1.0, reach_at_ = -1.0;
  RobotState held_;
  std::uint64_t writes_ = 0;
  testing::PandaChecker checker_;
  std::string violations_;
};

// The late state reaches the runner as a read between two robot cycles.
class LateStateDriver final : public RobotDriver {
 public:
  explicit LateStateDriver(LateDriver& inner) : inner_(inner) {}
  void start(RobotState& state) override { inner_.start(state); }
  DriverStatus read(RobotState& state) noexcept override {
    if (late_now_) {
      late_now_ = false;
      return inner_.deliver_late(state) ? DriverStatus::ok : DriverStatus::no_new_state;
    }
    return inner_.read(state);
  }
  DriverStatus write(const RobotCommand& command) noexcept override {
    return inner_.write(command);
  }
  std::string_view name() const noexcept override { return "late sim"; }
  void late_now() noexcept { late_now_ = true; }

 private:
  LateDriver& inner_;
  bool late_now_ = false;
};

struct LateRun {
  RunReport report;
  std::uint64_t robot_cycles = 0;  // steps that were robot cycles (not the late state's read)
  std::uint64_t writes = 0;
  std::uint64_t allocations = 0;
  double held_from = -1.0;
  std::string violations;
  sim::TrialSummary summary;
};

// A stepped run on a manual clock: one step per robot cycle, and the late state read 0.3 ms
// after the cycle that ran on its prediction.
LateRun run_late(int hold_cycles, double stale_limit) {
  SimDriver sim(panda(), scenario("giver_default.yaml"), parameters(false));
  LateDriver held(sim, hold_cycles);
  LateStateDriver driver(held);
  ManualClock clock;
  RunnerOptions o = manual_options();
  o.stale_state_limit = stale_limit;
  Runner runner(panda(), sim.skill(), driver, nullptr, clock, o);
  LateRun out;
  runner.begin();
  for (double t = clock.now();;) {
    t += kDt;
    clock.sleep_until(t);
    const std::uint64_t before = testing::allocations_on_this_thread();
    const bool on = runner.step(t);
    ++out.robot_cycles;
    if (on && held.late_pending()) {
      clock.sleep_until(t + 0.3 * kDt);
      driver.late_now();
      runner.step(t + 0.3 * kDt);
    }
    out.allocations += testing::allocations_on_this_thread() - before;
    if (!on) break;
  }
  out.report = runner.end();
  out.writes = held.writes();
  out.held_from = held.held_from();
  out.violations = held.violations();
  out.summary = sim.finish();
  return out;
}

// A state 5 ms late (below the 10 ms stale-state limit): counted once as late, taken without a
// second command for its cycle, and the trial goes on to its end within the limits.
TEST(RunnerLateState, AStateLateByLessThanTheLimitIsCountedAndTheRunGoesOn) {
  const LateRun r = run_late(5, 0.010);
  EXPECT_EQ(r.report.cause, StopCause::finished) << r.report.detail;
  EXPECT_GE(r.held_from, 0.0);
  EXPECT_EQ(r.report.late_states, 1u);
  EXPECT_EQ(r.report.stale_cycles, 5u);
  // One command per robot cycle: the late state's read wrote none (the last cycle reads
  // "finished" and writes nothing).
  EXPECT_EQ(r.writes + 1, r.robot_cycles);
  EXPECT_EQ(r.report.cycles.cycles, r.robot_cycles);
  EXPECT_EQ(r.violations, "");
  EXPECT_TRUE(r.summary.success) << r.summary.failure.value_or("");
  EXPECT_EQ(r.summary.violations.total(), 0u);
  EXPECT_EQ(r.allocations, 0u);
}

// States held back 30 ms (past the 10 ms limit): a controlled stop, `stale_state`, that starts
// at the limit and stays within the Panda's limits; the state that then comes late
// is counted and does not restart the skill.
TEST(RunnerLateState, PastTheLimitTheRunStopsInAControlledStop) {
  const LateRun r = run_late(30, 0.010);
  EXPECT_EQ(r.report.cause, StopCause::stale_state) << r.report.detail;
  ASSERT_GE(r.held_from, 0.0);
  // held_from: the first held state's time, one cycle after the last state the runner had; the
  // stop begins on the prediction 10 ms after that one.
  EXPECT_GE(r.report.stop_time, r.held_from + 0.010 - kDt - 1e-9);
  EXPECT_LE(r.report.stop_time, r.held_from + 0.010 + kDt);
  EXPECT_EQ(r.report.stop_state, handover::State::reaching);
  EXPECT_GT(r.report.stop_duration, 0.05);  // the robot was moving
  EXPECT_EQ(r.report.late_states, 1u);
  EXPECT_EQ(r.writes, r.report.cycles.cycles);
  EXPECT_EQ(r.violations, "");
  EXPECT_EQ(r.summary.violations.total(), 0u);
  EXPECT_EQ(r.allocations, 0u);
}

TEST(Runner, RequestedStopAndDurationAreControlledStops) {
  SimDriver driver(panda(), scenario("demo_fig7.yaml"), parameters(true));
  ManualClock clock;
  RunnerOptions o = manual_options();
  o.duration = 1.2;
  Runner runner(panda(), driver.skill(), driver, nullptr, clock, o);
  const RunReport& report = runner.run();
  EXPECT_EQ(report.cause, StopCause::duration);
  EXPECT_FALSE(is_fault(report.cause));
  EXPECT_NEAR(report.stop_time, 1.2, 1.5 * kDt);
  EXPECT_NEAR(report.end_time, report.stop_time + report.stop_duration, 2 * kDt);
  EXPECT_EQ(driver.finish().violations.total(), 0u);
}

TEST(Runner, ADriverWithAnotherJointCountIsRefused) {
  class Bad final : public RobotDriver {
   public:
    void start(RobotState& s) override { s.q = Eigen::VectorXd::Zero(6); }
    DriverStatus read(RobotState&) noexcept override { return DriverStatus::ok; }
    DriverStatus write(const RobotCommand&) noexcept override { return DriverStatus::ok; }
    std::string_view name() const noexcept override { return "bad"; }
  } bad;
  handover::HandoverSkill skill(panda(), handover::Parameters{});
  ManualClock clock;
  Runner runner(panda(), skill, bad, nullptr, clock, manual_options());
  EXPECT_THROW(runner.run(), Error);
}

// The wall clock (short, tolerant): the sim driver paced at 1 kHz for 0.3 s.
TEST(Runner, PacesTheSimulationByTheWallClock) {
  SimDriver driver(panda(), scenario("demo_fig7.yaml"), parameters(true));
  SteadyClock clock;
  RunnerOptions o;
  o.duration = 0.3;
  o.overrun_limit = 1.0;  // a shared test machine: no stop on a late cycle here
  Runner runner(panda(), driver.skill(), driver, nullptr, clock, o);
  const RunReport& report = runner.run();
  EXPECT_EQ(report.cause, StopCause::duration) << report.detail;
  EXPECT_GE(report.wall_time, 0.3);
  EXPECT_LT(report.wall_time, 3.0);
  if (!report.realtime) {
    bool warned = false;
    for (const std::string& w : report.warnings)
      warned = warned || w.find("SCHED_FIFO") != std::string::npos;
    EXPECT_TRUE(warned);
  }
}

}  // namespace
}  // namespace baton::robot
