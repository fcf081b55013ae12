// baton_udp_robot: the reference robot side of baton's UDP bridge (docs/realtime.md). Plays the
// simulated robot of a scenario at 1 kHz: sends state datagrams to baton, the tracked object as
// its own stream, applies each cycle's command (a missed one: the motion carried on at constant
// acceleration, as a Panda does); ends on baton's final command, the duration or 20 missed
// commands in a row. Faults (--drop, --reorder, --silent-after, ...) for testing the bridge.
//
//   baton_udp_robot --scenario models/scenarios/giver_default.yaml &
//   baton run --driver udp

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>

#include "baton/error.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/robot/clock.hpp"
#include "baton/robot/udp_sim_robot.hpp"
#include "baton/sim/trial.hpp"

namespace {

std::atomic<baton::robot::UdpSimRobot*> g_robot{nullptr};

void on_interrupt(int) {
  if (auto* r = g_robot.load()) r->request_stop();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace baton;
  CLI::App app{"baton_udp_robot: the simulated robot behind baton's UDP bridge"};
  std::string scenario, baton_address = "127.0.0.1:30200", tracker_address = "127.0.0.1:30202";
  robot::UdpSimRobotOptions o;
  app.add_option("--scenario", scenario,
                 "Scenario file (the first stage of a trial file is played)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--baton", baton_address, "Where state datagrams go (HOST:PORT)");
  app.add_option("--tracker", tracker_address, "Where object datagrams go (HOST:PORT)");
  app.add_option("--listen", o.command_port, "The command port");
  app.add_option("--duration", o.duration, "Robot time limit [s]")->check(CLI::PositiveNumber);
  app.add_option("--max-missed", o.max_missed, "Missed commands in a row that stop the robot")
      ->check(CLI::Range(1, 100000));
  app.add_option("--seed", o.seed, "Seed of the faults' random draws");
  app.add_option("--drop", o.drop, "Probability a state datagram is dropped")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--reorder", o.reorder, "Probability a state datagram is sent after the next")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--silent-after", o.silent_after, "[s] stop sending state datagrams");
  app.add_option("--tracker-silent-after", o.tracker_silent_after, "[s] stop the object stream");
  app.add_option("--nan-after", o.nan_after, "[s] send q4 as NaN");
  app.add_option("--error-after", o.error_after, "[s] set the robot's error flag");
  std::string record;
  app.add_option("--record", record,
                 "Write every cycle's applied command and the world's truth (the person, who holds "
                 "the rod) to this CSV at the end");
  CLI11_PARSE(app, argc, argv);
  try {
    o.baton = robot::parse_endpoint(baton_address, "--baton");
    o.tracker = robot::parse_endpoint(tracker_address, "--tracker");
    const model::RobotModel panda = model::RobotModel::panda(BATON_SOURCE_MODELS_DIR);
    const sim::TrialSpec spec = sim::load_trial(scenario);
    if (!record.empty()) {
      o.record_cycles = static_cast<std::size_t>(o.duration / spec.stages.front().dt) + 2;
    }
    robot::UdpSimRobot sim_robot(panda, spec.stages.front(), o);
    g_robot.store(&sim_robot);
    std::signal(SIGINT, on_interrupt);
    std::printf("baton_udp_robot: %s, commands on port %u, state to %s, object to %s\n",
                scenario.c_str(), sim_robot.command_port(), baton_address.c_str(),
                tracker_address.c_str());
    std::fflush(stdout);
    robot::SteadyClock clock;
    const robot::UdpSimRobotReport& r = sim_robot.run(clock);
    g_robot.store(nullptr);
    if (!record.empty()) {
      robot::write_records(sim_robot.records(), record);
      std::printf("wrote %s (%zu cycles)\n", record.c_str(), sim_robot.records().size());
    }
    const sim::RobotStatus& rs = r.status.robot;
    std::printf(
        "end: %s at %.3f s\ncycles %llu, commands %llu, missed %llu (at most %llu in a row), "
        "commands lost %llu, stale %llu, late %llu\nstate datagrams sent %llu, object datagrams "
        "%llu\n"
        "stalls (a cycle more than 1 ms late) %llu, the longest %.1f ms, SCHED_FIFO %s\n"
        "limit violations: position %llu, velocity %llu, acceleration %llu, jerk %llu, "
        "rejected %llu\ngrasps %llu, collisions %s, rod dropped %s\n",
        std::string(r.end).c_str(), r.time, static_cast<unsigned long long>(r.cycles),
        static_cast<unsigned long long>(r.commands), static_cast<unsigned long long>(r.missed),
        static_cast<unsigned long long>(r.max_missed_in_a_row),
        static_cast<unsigned long long>(r.command_stream.lost),
        static_cast<unsigned long long>(r.command_stream.stale),
        static_cast<unsigned long long>(r.late_commands),
        static_cast<unsigned long long>(r.states_sent),
        static_cast<unsigned long long>(r.objects_sent), static_cast<unsigned long long>(r.stalls),
        r.max_stall * 1e3, r.realtime ? "yes" : "no",
        static_cast<unsigned long long>(rs.position_violations),
        static_cast<unsigned long long>(rs.velocity_violations),
        static_cast<unsigned long long>(rs.acceleration_violations),
        static_cast<unsigned long long>(rs.jerk_violations),
        static_cast<unsigned long long>(rs.rejected_commands),
        static_cast<unsigned long long>(r.status.grasps), r.status.failed ? "yes" : "no",
        r.status.rod_dropped ? "yes" : "no");
    return r.communication_error ? 2 : 0;
  } catch (const Error& e) {
    std::cerr << e.what() << '\n';
    return 1;
  }
}
