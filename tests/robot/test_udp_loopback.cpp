#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <thread>

#include "baton/error.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/handover/skill.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/robot/clock.hpp"
#include "baton/robot/runner.hpp"
#include "baton/robot/udp_driver.hpp"
#include "baton/robot/udp_protocol.hpp"
#include "baton/robot/udp_sim_robot.hpp"
#include "baton/sim/trial.hpp"

namespace baton::robot {
namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

const model::RobotModel& panda() {
  static const model::RobotModel model = model::RobotModel::panda(kModels);
  return model;
}

// The reference robot and baton on loopback at 1 kHz (wall clock: short, and tolerant of this
// machine's noise where it must be).
struct Loopback {
  RunReport report;
  UdpSimRobotReport robot;
  UdpCounters state, object;
  std::vector<handover::Transition> transitions;
};

Loopback loopback(UdpSimRobotOptions faults, RunnerOptions options) {
  UdpDriver driver(0, UdpEndpoint{"127.0.0.1", 1});
  UdpObjectSource source(0);
  faults.baton = {"127.0.0.1", driver.port()};
  faults.tracker = {"127.0.0.1", source.port()};
  faults.command_port = 0;
  const sim::TrialSpec spec = sim::load_trial(kModels / "scenarios" / "demo_fig7.yaml");
  UdpSimRobot sim_robot(panda(), spec.stages.front(), faults);
  driver.set_robot({"127.0.0.1", sim_robot.command_port()});
  handover::HandoverSkill skill(panda(), handover::Parameters{});
  SteadyClock clock;
  std::thread robot_thread([&] {
    SteadyClock robot_clock;
    sim_robot.run(robot_clock);
  });
  Runner runner(panda(), skill, driver, &source, clock, options);
  Loopback out;
  try {
    out.report = runner.run();
  } catch (...) {
    sim_robot.request_stop();
    robot_thread.join();
    throw;
  }
  robot_thread.join();
  out.robot = sim_robot.report();
  out.state = driver.counters();
  out.object = source.counters();
  out.transitions.assign(skill.transitions().begin(), skill.transitions().end());
  return out;
}

RunnerOptions tolerant(double duration) {
  RunnerOptions o;
  o.duration = duration;
  o.until_done = false;
  o.stale_state_limit = 0.2;  // a shared 2-core machine: a late robot thread is not a fault here
  return o;
}

void expect_within_limits(const Loopback& l) {
  const sim::RobotStatus& r = l.robot.status.robot;
  SCOPED_TRACE(::testing::Message()
               << "robot: cycles " << l.robot.cycles << ", commands " << l.robot.commands
               << ", missed " << l.robot.missed << ", commands superseded "
               << l.robot.command_stream.lost << ", stale " << l.robot.command_stream.stale
               << "; baton: states " << l.state.received << ", lost " << l.state.lost << ", stale "
               << l.state.stale << ", stale cycles " << l.report.stale_cycles << ", overruns "
               << l.report.cycles.overruns << ", robot realtime " << l.robot.realtime
               << ", baton realtime " << l.report.realtime);
  EXPECT_EQ(r.position_violations, 0u);
  EXPECT_EQ(r.velocity_violations, 0u);
  EXPECT_EQ(r.acceleration_violations, 0u);
  EXPECT_EQ(r.jerk_violations, 0u);
  EXPECT_EQ(r.rejected_commands, 0u);
  EXPECT_FALSE(l.robot.communication_error) << l.robot.end;
  EXPECT_TRUE(l.robot.final_command) << l.robot.end;
}

TEST(UdpLoopback, RunsTheSkillAgainstTheReferenceRobot) {
  const Loopback l = loopback({}, tolerant(2.0));
  EXPECT_EQ(l.report.cause, StopCause::duration) << l.report.detail;
  expect_within_limits(l);
  EXPECT_GT(l.state.received, 1500u);
  EXPECT_GT(l.object.received, 50u);
  // The skill saw the offer and reached for it.
  bool reached = false;
  for (const handover::Transition& tr : l.transitions)
    reached = reached || tr.to == handover::State::reaching;
  EXPECT_TRUE(reached);
}

struct UdpFault {
  const char* name;
  UdpSimRobotOptions robot;
  StopCause cause;  // none: a degraded mode, the run goes on to its duration
};

UdpSimRobotOptions fault(double UdpSimRobotOptions::*member, double value) {
  UdpSimRobotOptions o;
  o.*member = value;
  return o;
}

class UdpLoopbackFault : public ::testing::TestWithParam<UdpFault> {};

TEST_P(UdpLoopbackFault, EndsInAControlledStopOrRunsDegradedWithinTheLimits) {
  const UdpFault& f = GetParam();
  RunnerOptions o = tolerant(2.5);
  o.stale_state_limit = 0.05;
  const Loopback l = loopback(f.robot, o);
  if (f.cause == StopCause::none) {
    EXPECT_EQ(l.report.cause, StopCause::duration) << l.report.detail;
  } else {
    EXPECT_EQ(l.report.cause, f.cause) << l.report.detail;
    EXPECT_GT(l.report.stop_time, 1.0);
    EXPECT_LT(l.report.stop_time, 2.3);
  }
  expect_within_limits(l);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, UdpLoopbackFault,
    ::testing::Values(
        UdpFault{"loss", fault(&UdpSimRobotOptions::drop, 0.05), StopCause::none},
        UdpFault{"reorder", fault(&UdpSimRobotOptions::reorder, 0.05), StopCause::none},
        UdpFault{"silent_robot", fault(&UdpSimRobotOptions::silent_after, 1.2),
                 StopCause::stale_state},
        UdpFault{"silent_tracker", fault(&UdpSimRobotOptions::tracker_silent_after, 1.2),
                 StopCause::silent_tracker},
        UdpFault{"nan", fault(&UdpSimRobotOptions::nan_after, 1.2), StopCause::nan_state},
        UdpFault{"robot_error", fault(&UdpSimRobotOptions::error_after, 1.2),
                 StopCause::driver_error}),
    [](const auto& test) { return std::string(test.param.name); });

}  // namespace
}  // namespace baton::robot
