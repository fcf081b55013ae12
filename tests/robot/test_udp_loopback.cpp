#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "baton/error.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/handover/skill.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/robot/clock.hpp"
#include "baton/robot/runner.hpp"
#include "baton/robot/udp_driver.hpp"
#include "baton/robot/udp_sim_robot.hpp"
#include "baton/sim/trial.hpp"
#include "support/allocation_counter.hpp"

namespace baton::robot {
namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";
constexpr double kDt = 1e-3;
// [s, wall clock] how long the lockstep waits for a datagram it knows was sent. Loopback
// delivers in microseconds; only a datagram the kernel lost (never on loopback with these
// rates) or a broken socket path waits this long, and the test then fails on `undelivered`.
constexpr double kWait = 5.0;

const model::RobotModel& panda() {
  static const model::RobotModel model = model::RobotModel::panda(kModels);
  return model;
}

// The reference robot and baton's UDP driver, object source and runner on loopback, in lockstep
// on one thread and a virtual 1 kHz clock: each cycle the robot sends its datagrams (with the
// faults it injects), the test waits until every datagram sent has arrived, baton runs one
// cycle at the virtual time, the robot waits for baton's command and steps its world. The
// datagrams, their order, the faults and the virtual times are the same on every run, however
// loaded the machine is: these tests check the protocol and the watchdogs, not the machine's
// timing (the 1 kHz wall-clock run is measured with baton_udp_robot and baton run: README,
// docs/realtime.md).
struct Lockstep {
  RunReport report;
  UdpSimRobotReport robot;
  UdpCounters state, object;
  std::vector<handover::Transition> transitions;
  std::vector<UdpSimRobotRecord> records;  // the robot's, if UdpSimRobotOptions::record_cycles
  std::uint64_t undelivered = 0;       // cycles where a datagram sent did not arrive within kWait
  std::uint64_t step_allocations = 0;  // allocations inside Runner::step, summed
};

// A machine stall injected into the lockstep (the 100 ms vCPU stops of docs/realtime.md): from
// the first cycle at robot time `at` on, for `cycles` cycles of the virtual clock, only one side
// runs. `robot`: the reference robot's thread is not run (it sends nothing, applies nothing; its
// clock pauses, as baton_udp_robot's does) while baton's cycles go on; else baton is not run while
// the robot goes on sending states and, without commands, misses its cycles.
struct Stall {
  double at = -1.0;  // [s] robot time (< 0: no stall)
  int cycles = 0;
  bool robot = true;
};

Lockstep lockstep(UdpSimRobotOptions faults, RunnerOptions options,
                  const std::vector<Stall>& stalls = {}) {
  UdpDriver driver(0, UdpEndpoint{"127.0.0.1", 1}, kWait);
  UdpObjectSource source(0);
  faults.baton = {"127.0.0.1", driver.port()};
  faults.tracker = {"127.0.0.1", source.port()};
  faults.command_port = 0;
  faults.realtime = false;
  const sim::TrialSpec spec = sim::load_trial(kModels / "scenarios" / "demo_fig7.yaml");
  UdpSimRobot robot(panda(), spec.stages.front(), faults);
  driver.set_robot({"127.0.0.1", robot.command_port()});
  handover::Parameters parameters;
  parameters.robot_to_human = false;  // the reference robot plays the giver stage only
  handover::HandoverSkill skill(panda(), parameters);
  ManualClock clock;
  options.realtime = false;
  options.lock_memory = false;
  Runner runner(panda(), skill, driver, &source, clock, options);
  Lockstep out;

  SteadyClock wall;
  const auto delivered = [&] {
    const double until = wall.now() + kWait;
    const auto all = [&] {
      return driver.datagrams() == robot.report().states_sent &&
             source.datagrams() == robot.report().objects_sent;
    };
    for (driver.receive(), source.receive(); !all() && wall.now() < until;) {
      driver.wait_for_state(1e-3);
      driver.receive();
      source.receive();
    }
    return all();
  };

  robot.send_cycle();
  runner.begin();  // takes the first state
  bool robot_on = robot.apply_cycle(false);
  bool baton_on = true, ended = false;
  const auto step_baton = [&] {
    clock.advance(kDt);
    const std::uint64_t before = testing::allocations_on_this_thread();
    baton_on = runner.step(clock.now());
    out.step_allocations += testing::allocations_on_this_thread() - before;
  };
  std::size_t next_stall = 0;  // stalls in time order
  while (robot_on) {
    if (next_stall < stalls.size() && robot.world().time() >= stalls[next_stall].at - 1e-9) {
      const Stall& stall = stalls[next_stall++];
      for (int i = 0; i < stall.cycles && baton_on && robot_on; ++i) {
        if (stall.robot) {
          step_baton();
        } else {
          robot.send_cycle();
          clock.advance(kDt);  // baton's clock goes on while it is not run
          robot_on = robot.apply_cycle(robot.wait_command(0.0));
        }
      }
      if (!robot_on) break;
    }
    robot.send_cycle();
    if (!delivered()) ++out.undelivered;
    const std::uint64_t sent = driver.counters().sent;
    if (baton_on) {
      step_baton();
    } else if (!ended) {
      out.report = runner.end();  // sends the final command
      ended = true;
    }
    // Baton answers every state it has not answered before (a state it had already answered on
    // a prediction gets no second command): a missing answer then is a failure.
    const bool answered = driver.counters().sent > sent;
    const bool fresh = robot.wait_command(answered ? kWait : 0.0);
    if (answered && !fresh) ++out.undelivered;
    robot_on = robot.apply_cycle(fresh);
  }
  if (!ended) out.report = runner.end();
  out.robot = robot.report();
  out.state = driver.counters();
  out.object = source.counters();
  out.transitions.assign(skill.transitions().begin(), skill.transitions().end());
  out.records.assign(robot.records().begin(), robot.records().end());
  return out;
}

RunnerOptions options(double duration) {
  RunnerOptions o;
  o.duration = duration;
  return o;
}

std::string describe(const Lockstep& l) {
  std::ostringstream o;
  o << "robot: cycles " << l.robot.cycles << ", commands " << l.robot.commands << ", missed "
    << l.robot.missed << ", end '" << l.robot.end << "'; baton: " << to_string(l.report.cause)
    << " (" << l.report.detail << "), states " << l.state.received << ", lost " << l.state.lost
    << ", stale " << l.state.stale << ", stale cycles " << l.report.stale_cycles
    << ", command gaps " << l.report.command_gaps << " (longest " << l.report.longest_gap
    << " s), re-based cycles " << l.report.rebased_cycles << "; transitions:";
  for (const handover::Transition& tr : l.transitions)
    o << " " << tr.t << " " << handover::to_string(tr.to) << " (" << handover::to_string(tr.reason)
      << ")";
  return o.str();
}

// The simulated robot's own limit checks (those of `baton simulate`) saw every command baton sent:
// no jump in the command, whatever the fault.
void expect_within_limits(const Lockstep& l) {
  SCOPED_TRACE(describe(l));
  const sim::RobotStatus& r = l.robot.status.robot;
  EXPECT_EQ(r.position_violations, 0u);
  EXPECT_EQ(r.velocity_violations, 0u);
  EXPECT_EQ(r.acceleration_violations, 0u);
  EXPECT_EQ(r.jerk_violations, 0u);
  EXPECT_EQ(r.rejected_commands, 0u);
  EXPECT_FALSE(l.robot.status.failed);
  EXPECT_FALSE(l.robot.communication_error);
  EXPECT_TRUE(l.robot.final_command) << l.robot.end;
  EXPECT_EQ(l.robot.missed, 0u);  // in lockstep baton answers every state
  EXPECT_EQ(l.undelivered, 0u);
  EXPECT_EQ(l.step_allocations, 0u);
}

bool grasped(const Lockstep& l) {
  for (const handover::Transition& tr : l.transitions) {
    if (tr.to == handover::State::retracting_full) return true;
  }
  return false;
}

TEST(UdpLockstep, TheHandoverCompletesOverTheBridge) {
  const Lockstep l = lockstep({}, options(30.0));
  EXPECT_EQ(l.report.cause, StopCause::sequence_done) << describe(l);
  expect_within_limits(l);
  EXPECT_TRUE(grasped(l));
  EXPECT_EQ(l.robot.status.grasps, 1u);
  EXPECT_EQ(l.state.lost, 0u);
  EXPECT_EQ(l.state.stale, 0u);
  EXPECT_EQ(l.report.stale_cycles, 0u);
  // One command per state: the robot's cycles are baton's cycles and its first and last.
  EXPECT_EQ(l.robot.commands, l.report.cycles.cycles + 1);  // + the final command
  EXPECT_GT(l.object.received, 100u);
}

TEST(UdpLockstep, IsDeterministic) {
  UdpSimRobotOptions loss;
  loss.drop = 0.05;
  const Lockstep a = lockstep(loss, options(3.0));
  const Lockstep b = lockstep(loss, options(3.0));
  EXPECT_EQ(a.report.cycles.cycles, b.report.cycles.cycles);
  EXPECT_EQ(a.state.lost, b.state.lost);
  EXPECT_EQ(a.report.stale_cycles, b.report.stale_cycles);
  ASSERT_EQ(a.transitions.size(), b.transitions.size());
  for (std::size_t i = 0; i < a.transitions.size(); ++i) {
    EXPECT_EQ(a.transitions[i].t, b.transitions[i].t);
    EXPECT_EQ(a.transitions[i].to, b.transitions[i].to);
  }
}

struct UdpFault {
  const char* name;
  UdpSimRobotOptions robot;
  StopCause cause;  // none: a degraded mode, the handover completes
  double delay;     // [s] the stop's latest start after the fault (virtual time)
};

void PrintTo(const UdpFault& f, std::ostream* os) {
  *os << f.name;
}

UdpSimRobotOptions fault(double UdpSimRobotOptions::*member, double value) {
  UdpSimRobotOptions o;
  o.*member = value;
  return o;
}

constexpr double kFaultAt = 1.2;  // [s] robot time: the robot reaches for the first offer

class UdpLockstepFault : public ::testing::TestWithParam<UdpFault> {};

TEST_P(UdpLockstepFault, EndsInAControlledStopOrCompletesDegradedWithinTheLimits) {
  const UdpFault& f = GetParam();
  RunnerOptions o = options(f.cause == StopCause::none ? 30.0 : 3.0);
  o.stale_state_limit = 0.02;
  const Lockstep l = lockstep(f.robot, o);
  expect_within_limits(l);
  if (f.cause == StopCause::none) {
    EXPECT_EQ(l.report.cause, StopCause::sequence_done) << describe(l);
    EXPECT_TRUE(grasped(l));
    EXPECT_GT(l.report.stale_cycles, 100u);  // the degraded mode did run
    return;
  }
  EXPECT_EQ(l.report.cause, f.cause) << describe(l);
  EXPECT_GE(l.report.stop_time, kFaultAt - kDt);
  EXPECT_LE(l.report.stop_time, kFaultAt + f.delay);
  EXPECT_EQ(l.report.stop_state, handover::State::reaching);
  EXPECT_GT(l.report.stop_duration, 0.05);  // the robot was moving: the stop had work to do
}

INSTANTIATE_TEST_SUITE_P(
    Faults, UdpLockstepFault,
    ::testing::Values(
        UdpFault{"loss", fault(&UdpSimRobotOptions::drop, 0.2), StopCause::none, 0.0},
        UdpFault{"reorder", fault(&UdpSimRobotOptions::reorder, 0.2), StopCause::none, 0.0},
        UdpFault{"silent_robot", fault(&UdpSimRobotOptions::silent_after, kFaultAt),
                 StopCause::stale_state, 0.02 + 2 * kDt},
        UdpFault{"silent_tracker", fault(&UdpSimRobotOptions::tracker_silent_after, kFaultAt),
                 StopCause::silent_tracker, 0.5 + 0.02},
        UdpFault{"nan", fault(&UdpSimRobotOptions::nan_after, kFaultAt), StopCause::nan_state,
                 2 * kDt},
        UdpFault{"robot_error", fault(&UdpSimRobotOptions::error_after, kFaultAt),
                 StopCause::driver_error, 2 * kDt}),
    [](const auto& test) { return std::string(test.param.name); });

// The robot's own limit checks, across an injected stall.
void expect_no_violation(const Lockstep& l) {
  SCOPED_TRACE(describe(l));
  const sim::RobotStatus& r = l.robot.status.robot;
  EXPECT_EQ(r.position_violations, 0u);
  EXPECT_EQ(r.velocity_violations, 0u);
  EXPECT_EQ(r.acceleration_violations, 0u);
  EXPECT_EQ(r.jerk_violations, 0u);
  EXPECT_EQ(r.rejected_commands, 0u);
  EXPECT_FALSE(l.robot.status.failed);
  EXPECT_FALSE(l.robot.communication_error);
  EXPECT_TRUE(l.robot.final_command) << l.robot.end;
  EXPECT_EQ(l.undelivered, 0u);
  EXPECT_EQ(l.step_allocations, 0u);
}

// The robot side stops for 100 ms while it reaches (its clock pauses; baton's runs on and
// predicts): with the stale-state limit above the stall, the robot then applies baton's
// commands in the order of its own cycles and the handover goes on.
TEST(UdpLockstepStall, ARobotStallIsCaughtUpWithinTheLimits) {
  RunnerOptions o = options(30.0);
  o.stale_state_limit = 1.0;
  const Lockstep l = lockstep({}, o, {Stall{kFaultAt, 100, true}});
  expect_no_violation(l);
  EXPECT_EQ(l.report.cause, StopCause::sequence_done) << describe(l);
  EXPECT_TRUE(grasped(l));
  EXPECT_EQ(l.robot.missed, 0u);
  EXPECT_GE(l.report.stale_cycles, 100u);
  EXPECT_GE(l.report.late_states, 99u);
}

// The same stall with the default stale-state limit (10 ms): a controlled stop, which the robot
// receives in the order of its cycles, within its limits.
TEST(UdpLockstepStall, ARobotStallPastTheStaleLimitEndsInAControlledStop) {
  RunnerOptions o = options(3.0);
  const Lockstep l = lockstep({}, o, {Stall{kFaultAt, 100, true}});
  expect_no_violation(l);
  EXPECT_EQ(l.report.cause, StopCause::stale_state) << describe(l);
  EXPECT_GE(l.report.stop_time, kFaultAt);
  EXPECT_LE(l.report.stop_time, kFaultAt + o.stale_state_limit + 2 * kDt);
  EXPECT_GT(l.report.stop_duration, 0.05);
  EXPECT_EQ(l.robot.missed, 0u);
}

// Baton misses one cycle at 2.0 s, the robot reaching fast: the robot goes on at constant
// acceleration for that cycle (as a Panda's FCI does on a lost command); baton's next state shows
// it, and the runner re-bases its commands on the robot's commanded state (the skill's own next
// command would need about three times the skill's jerk there: before the re-basing this run
// ended in command_gap), converging back onto the skill's stream within the robot's limits; the
// handover completes.
TEST(UdpLockstepStall, AnIsolatedMissedCycleInAFastMotionIsRidden) {
  const Lockstep l = lockstep({}, options(30.0), {Stall{2.0, 1, false}});
  expect_no_violation(l);
  EXPECT_EQ(l.report.cause, StopCause::sequence_done) << describe(l);
  EXPECT_TRUE(grasped(l));
  EXPECT_EQ(l.report.command_gaps, 1u);
  EXPECT_EQ(l.robot.missed, 1u);
  EXPECT_GT(l.report.rebased_cycles, 1u);     // the stream had to be re-based ...
  EXPECT_LT(l.report.rebased_cycles, 1000u);  // ... and joined the skill's again
  // The gap's bound: from the state baton answered last to the first one after the stall (baton
  // did not run for the state between).
  EXPECT_NEAR(l.report.longest_gap, 2 * kDt, 1e-9);
  std::printf("one missed cycle at 2.0 s: %llu re-based cycles\n",
              static_cast<unsigned long long>(l.report.rebased_cycles));
}

// A missed cycle every 0.25 s through the whole handover (reaching, passing, retracting): each
// ridden, the handover completes, no limit violation at the robot.
TEST(UdpLockstepStall, IsolatedMissedCyclesThroughoutTheHandoverAreRidden) {
  std::vector<Stall> stalls;
  for (double t = 0.5; t < 14.0; t += 0.25)
    stalls.push_back(Stall{t, 1, false});
  const Lockstep l = lockstep({}, options(30.0), stalls);
  expect_no_violation(l);
  EXPECT_EQ(l.report.cause, StopCause::sequence_done) << describe(l);
  EXPECT_TRUE(grasped(l));
  EXPECT_EQ(l.robot.status.grasps, 1u);
  EXPECT_GE(l.robot.missed, 40u);
  // A miss at rest (the skill idle) is not a gap: the robot's own zero acceleration is baton's.
  EXPECT_LE(l.report.command_gaps, l.robot.missed);
  EXPECT_GE(l.report.command_gaps, l.robot.missed - 5);
}

// Baton stops for 5 ms as the robot reaches fast (within command_gap_limit, 10 ms): the robot
// misses 5 cycles, baton re-bases on its state, the handover completes within the limits.
TEST(UdpLockstepStall, AShortBatonStallIsRidden) {
  const Lockstep l = lockstep({}, options(30.0), {Stall{2.0, 5, false}});
  expect_no_violation(l);
  EXPECT_EQ(l.report.cause, StopCause::sequence_done) << describe(l);
  EXPECT_TRUE(grasped(l));
  EXPECT_EQ(l.robot.missed, 5u);
  EXPECT_EQ(l.report.command_gaps, 1u);
}

// Baton stops for 15 ms while the robot reaches (beyond command_gap_limit, 10 ms; a Panda stops
// by itself after 20 missed commands): the robot misses 15 commands, carrying its motion on at
// constant acceleration; baton's first state after the stall shows it, and the run ends in a
// controlled stop from the robot's own commanded state.
TEST(UdpLockstepStall, ABatonStallBeyondTheGapLimitEndsInAControlledStopFromTheRobotsState) {
  RunnerOptions o = options(3.0);
  const Lockstep l = lockstep({}, o, {Stall{kFaultAt, 15, false}});
  expect_no_violation(l);
  EXPECT_EQ(l.report.cause, StopCause::command_gap) << describe(l);
  EXPECT_EQ(l.report.command_gaps, 1u);
  EXPECT_GE(l.report.stop_time, kFaultAt + 15 * kDt);
  EXPECT_LE(l.report.stop_time, kFaultAt + 17 * kDt);
  EXPECT_GT(l.report.stop_duration, 0.05);
  EXPECT_EQ(l.robot.missed, 15u);
  EXPECT_EQ(l.report.rebased_cycles, 0u);
}

// The same stall with a gap limit above it: ridden (re-based), the handover completes.
TEST(UdpLockstepStall, ABatonStallWithinALargerGapLimitIsRidden) {
  RunnerOptions o = options(30.0);
  o.command_gap_limit = 0.02;
  const Lockstep l = lockstep({}, o, {Stall{kFaultAt, 15, false}});
  expect_no_violation(l);
  EXPECT_EQ(l.report.cause, StopCause::sequence_done) << describe(l);
  EXPECT_TRUE(grasped(l));
  EXPECT_EQ(l.robot.missed, 15u);
  EXPECT_EQ(l.report.command_gaps, 1u);
  EXPECT_GT(l.report.rebased_cycles, 1u);
}

// Baton misses one cycle 10 ms into the first reach (the robot still accelerating gently): ridden.
TEST(UdpLockstepStall, AOneCycleBatonStallIsRidden) {
  const Lockstep l = lockstep({}, options(30.0), {Stall{0.95, 1, false}});
  expect_no_violation(l);
  EXPECT_EQ(l.report.cause, StopCause::sequence_done) << describe(l);
  EXPECT_TRUE(grasped(l));
  EXPECT_EQ(l.report.command_gaps, 1u);
  EXPECT_EQ(l.robot.missed, 1u);
}

// After a robot stall the robot catches up through the commands baton sent meanwhile, and its
// states come late: each is absorbed (no second skill step). A cycle that runs on a prediction in
// the middle of that catch-up (a state that comes a little too late: on this machine the
// scheduling jitter after a stall) once gave the skill the last absorbed, older state under the
// present time — a jump of q back by up to the stall's motion, which the skill's inertia
// compensation read as a blow on the wrist. That was the failed 60 s pair (docs/realtime.md): a
// "resistance" as the retraction with the rod started although the person had let go (twice,
// then the passing timed out and the hand opened: the rod dropped), and a "contact" before the
// hand reached the rod. Reproduced here by a 100 ms robot stall and a one-cycle stall 50 ms into
// the catch-up, in the final approach and 50 ms into the retraction: the handover goes as without
// any stall (the same transitions within 20 ms), within the limits. Without the fix both fail
// (tried: "the person still held on" at 9.40 s; the contact at 7.00 s instead of 7.26 s).
TEST(UdpLockstepStall, ACycleOnAPredictionDuringTheCatchUpAfterARobotStallGivesTheSkillNoOldState) {
  RunnerOptions o = options(30.0);
  o.stale_state_limit = 1.0;
  UdpSimRobotOptions f;
  f.max_missed = 100000;
  const Lockstep reference = lockstep(f, o);
  ASSERT_EQ(reference.report.cause, StopCause::sequence_done) << describe(reference);
  const auto retraction = std::find_if(
      reference.transitions.begin(), reference.transitions.end(),
      [](const handover::Transition& tr) { return tr.to == handover::State::retracting_full; });
  ASSERT_NE(retraction, reference.transitions.end()) << describe(reference);
  for (const double at : {6.9, retraction->t + 0.05}) {
    SCOPED_TRACE("robot stall at " + std::to_string(at) + " s");
    const Lockstep l = lockstep(f, o, {Stall{at, 100, true}, Stall{at + 0.05, 1, true}});
    expect_no_violation(l);
    EXPECT_EQ(l.report.cause, StopCause::sequence_done) << describe(l);
    EXPECT_GE(l.report.late_states, 99u);
    ASSERT_EQ(l.transitions.size(), reference.transitions.size()) << describe(l);
    for (std::size_t i = 0; i < l.transitions.size(); ++i) {
      EXPECT_EQ(l.transitions[i].to, reference.transitions[i].to) << describe(l);
      EXPECT_EQ(l.transitions[i].reason, reference.transitions[i].reason) << describe(l);
      EXPECT_NEAR(l.transitions[i].t, reference.transitions[i].t, 0.02) << describe(l);
    }
    EXPECT_EQ(l.robot.status.grasps, 1u);
    EXPECT_FALSE(l.robot.status.rod_dropped);
  }
}

// The reference robot records every cycle (baton_udp_robot --record): what it applied and the
// world's truth. Over the handover: one record per stepped cycle, fresh exactly when a command
// was applied, the rod going from the person to both to the robot, and the CSV written.
// A command datagram's hand byte beyond 2 (hold) is not a command: the robot keeps its last one.
TEST(UdpLockstep, AnUnknownHandCommandKeepsTheLastOne) {
  UdpDriver driver(0, UdpEndpoint{"127.0.0.1", 1}, kWait);
  UdpObjectSource source(0);
  UdpSimRobotOptions o;
  o.baton = {"127.0.0.1", driver.port()};
  o.tracker = {"127.0.0.1", source.port()};
  o.command_port = 0;
  o.realtime = false;
  o.record_cycles = 10;
  const sim::TrialSpec spec = sim::load_trial(kModels / "scenarios" / "demo_fig7.yaml");
  UdpSimRobot robot(panda(), spec.stages.front(), o);
  driver.set_robot({"127.0.0.1", robot.command_port()});
  handover::RobotState state;
  state.q = Eigen::VectorXd::Zero(7);
  state.qdot = Eigen::VectorXd::Zero(7);
  handover::RobotCommand command;
  command.joint_velocity = Eigen::VectorXd::Zero(7);
  using handover::HandCommand;
  const HandCommand sent[] = {HandCommand::close, static_cast<HandCommand>(7), HandCommand::hold,
                              static_cast<HandCommand>(200), HandCommand::open};
  for (const HandCommand hand : sent) {
    robot.send_cycle();
    driver.wait_for_state(kWait);
    ASSERT_EQ(driver.read(state), DriverStatus::ok);
    command.hand = hand;
    ASSERT_EQ(driver.write(command), DriverStatus::ok);
    ASSERT_TRUE(robot.wait_command(kWait));
    ASSERT_TRUE(robot.apply_cycle(true));
  }
  ASSERT_EQ(robot.records().size(), 5u);
  const HandCommand applied[] = {HandCommand::close, HandCommand::close, HandCommand::hold,
                                 HandCommand::hold, HandCommand::open};
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_EQ(robot.records()[i].hand, applied[i]) << "cycle " << i;
}

TEST(UdpLockstep, TheReferenceRobotRecordsEveryCycle) {
  UdpSimRobotOptions f;
  f.record_cycles = 30000;
  const Lockstep l = lockstep(f, options(30.0));
  ASSERT_EQ(l.report.cause, StopCause::sequence_done) << describe(l);
  ASSERT_FALSE(l.records.empty());
  EXPECT_EQ(l.records.size(), l.robot.cycles - 1);  // the last cycle ends on the final command
  std::uint64_t fresh = 0, held = 0;
  std::vector<sim::RodHolder> holders{l.records.front().holder};
  for (std::size_t i = 0; i < l.records.size(); ++i) {
    const UdpSimRobotRecord& r = l.records[i];
    if (r.fresh) ++fresh;
    // The pre-shape's hold crosses the bridge (command 2) and stops the robot's hand.
    if (r.hand == handover::HandCommand::hold && r.hand_state == handover::HandState::stopped) {
      ++held;
    }
    if (r.holder != holders.back()) holders.push_back(r.holder);
    if (i > 0) {
      EXPECT_EQ(r.state, l.records[i - 1].state + 1);
    }
  }
  EXPECT_EQ(fresh, l.robot.commands - 1);  // the final command is applied by no step
  EXPECT_GT(held, 100u);
  const std::vector<sim::RodHolder> expected{sim::RodHolder::human, sim::RodHolder::both,
                                             sim::RodHolder::robot};
  EXPECT_TRUE(holders == expected) << holders.size();
  const auto file = std::filesystem::temp_directory_path() / "baton_udp_robot_record.csv";
  write_records(l.records, file.string());
  std::FILE* in = std::fopen(file.string().c_str(), "r");
  ASSERT_NE(in, nullptr);
  std::size_t lines = 0;
  for (int c = 0; (c = std::fgetc(in)) != EOF;) {
    if (c == '\n') ++lines;
  }
  std::fclose(in);
  std::filesystem::remove(file);
  EXPECT_EQ(lines, l.records.size() + 1);
  EXPECT_THROW(write_records(l.records, "/nonexistent/dir/robot.csv"), Error);
}

}  // namespace
}  // namespace baton::robot
