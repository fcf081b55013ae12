// `baton run --driver sim|udp|franka`: the handover skill on a robot through the real-time runner
// (docs/realtime.md): trial.csv (the runner's columns), summary.json (the trial's summary with the
// driver sim, and the run's "realtime" object: stop cause, cycle statistics).

#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <nlohmann/json.hpp>

#include "baton/error.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/robot/clock.hpp"
#include "baton/robot/runner.hpp"
#include "baton/robot/sim_driver.hpp"
#include "baton/robot/udp_driver.hpp"
#ifdef BATON_HAVE_FRANKA
#include "baton/robot/franka_driver.hpp"
#endif
#include "baton/sim/output_file.hpp"
#include "baton/sim/recorder.hpp"
#include "baton/sim/trial.hpp"
#include "commands.hpp"

namespace baton::app {
namespace {

std::atomic<robot::Runner*> g_runner{nullptr};

void on_interrupt(int) {
  if (robot::Runner* r = g_runner.load()) r->request_stop();
}

// Ctrl-C asks the runner for a controlled stop while it runs.
class InterruptGuard {
 public:
  explicit InterruptGuard(robot::Runner& runner) {
    g_runner.store(&runner);
    previous_ = std::signal(SIGINT, on_interrupt);
  }
  ~InterruptGuard() {
    std::signal(SIGINT, previous_);
    g_runner.store(nullptr);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  void (*previous_)(int) = SIG_DFL;
};

void print_report(const robot::RunReport& r) {
  const robot::CycleStatistics& c = r.cycles;
  fmt::print("\nreal-time run:\n");
  fmt::print("  stop                    {}{}{}\n", robot::to_string(r.cause),
             robot::is_fault(r.cause) ? " (FAULT)" : "", r.detail.empty() ? "" : ": " + r.detail);
  if (r.stop_time >= 0.0) {
    fmt::print("  controlled stop         at {:.3f} s in {}, ramp {:.3f} s\n", r.stop_time,
               handover::to_string(r.stop_state), r.stop_duration);
  }
  fmt::print("  robot time / wall time  {:.3f} s / {:.3f} s\n", r.end_time - r.start_time,
             r.wall_time);
  fmt::print("  priority                {}, memory {}\n",
             r.realtime ? "SCHED_FIFO" : "normal (SCHED_OTHER)",
             r.memory_locked ? "locked" : "not locked");
  fmt::print(
      "  cycles                  {}, overruns {}, stale {}, late states {}, command gaps {}\n",
      c.cycles, c.overruns, r.stale_cycles, r.late_states, r.command_gaps);
  if (r.command_gaps > 0) {
    fmt::print("  command gaps            longest {:.1f} ms, {} re-based cycles\n",
               r.longest_gap * 1e3, r.rebased_cycles);
  }
  fmt::print("  period error            median {:.1f} µs, p99 {:.1f} µs, max {:.1f} µs\n",
             c.period_error_median * 1e6, c.period_error_p99 * 1e6, c.period_error_max * 1e6);
  fmt::print("  compute                 median {:.1f} µs, p99 {:.1f} µs, max {:.1f} µs\n",
             c.compute_median * 1e6, c.compute_p99 * 1e6, c.compute_max * 1e6);
  if (r.records_dropped > 0) fmt::print("  records dropped         {}\n", r.records_dropped);
  for (const std::string& w : r.warnings)
    fmt::print("  warning: {}\n", w);
}

// Runs `runner` to its end (Ctrl-C stops it in a controlled stop), its records written to `csv`
// (whole or absent: sim::OutputFile).
const robot::RunReport& run_logged(robot::Runner& runner, const std::filesystem::path& csv_file) {
  std::vector<char> buffer(std::size_t{1} << 20);  // outlives the stream, also on an error
  sim::OutputFile csv(csv_file);
  std::setvbuf(csv.stream(), buffer.data(), _IOFBF, buffer.size());
  const robot::RunReport* report = nullptr;
  {
    InterruptGuard guard(runner);
    report = &runner.run(csv.stream());
  }
  csv.commit();
  return *report;
}

robot::RunnerOptions runner_options(const RunCommandOptions& o) {
  robot::RunnerOptions r;
  r.duration = o.duration;
  r.until_done = o.duration <= 0.0;
  r.realtime = o.realtime;
  r.lock_memory = o.realtime;
  r.overrun_limit = o.overrun_limit;
  r.stale_state_limit = o.stale_state_limit;
  r.tracker_silence_limit = o.tracker_silence_limit;
  r.command_gap_limit = o.command_gap_limit;
  return r;
}

int run_sim(const RunCommandOptions& o) {
  const model::RobotModel panda = model::RobotModel::panda(models_dir());
  sim::TrialSpec spec = sim::load_trial(o.scenario);
  if (o.common.seed) sim::set_seed(spec, *o.common.seed);
  const handover::Parameters params = skill_parameters(o.common, true);
  const std::filesystem::path out = output_folder(o.common, "out/run");
  const sim::WorldKind kind = world_kind(o.common, spec.stages.front().world.kind);
  robot::SimDriver driver(panda, std::move(spec), params, world_factory(kind));
  robot::SteadyClock clock;
  robot::RunnerOptions options = runner_options(o);
  options.until_done = false;  // the trial ends itself when the sequence is done
  robot::Runner runner(panda, driver.skill(), driver, nullptr, clock, options);
  fmt::print("baton run --driver sim: {} in the {} world, paced by the wall clock at 1 kHz\n\n",
             o.scenario.string(), driver.trial().world().name());
  const robot::RunReport* report = &run_logged(runner, out / "trial.csv");
  const sim::TrialSummary& s = driver.finish();
  print_trial(s);
  print_report(*report);
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(sim::summary_json(s));
  j["realtime"] = nlohmann::ordered_json::parse(robot::report_json(*report, "sim"));
  sim::write_output_file(out / "summary.json", j.dump(2) + "\n");
  fmt::print("\nwrote {} ({} rows)\nwrote {}\n", (out / "trial.csv").string(),
             report->records_written, (out / "summary.json").string());
  return s.success && !robot::is_fault(report->cause) ? kExitOk : kExitFailed;
}

nlohmann::ordered_json counters_json(const robot::UdpCounters& c) {
  return {{"received", c.received}, {"lost", c.lost}, {"stale", c.stale},
          {"rejected", c.rejected}, {"sent", c.sent}, {"send_errors", c.send_errors}};
}

// A robot (udp, franka) with the tracker as its own UDP stream.
// `robot_to_human`: the default of the skill's parameter of that name.
int run_with_tracker(const RunCommandOptions& o, robot::RobotDriver& driver,
                     robot::UdpObjectSource& source, const robot::UdpCounters* state_counters,
                     bool robot_to_human) {
  const model::RobotModel panda = model::RobotModel::panda(models_dir());
  const handover::Parameters params = skill_parameters(o.common, robot_to_human);
  const std::filesystem::path out = output_folder(o.common, "out/run");
  handover::HandoverSkill skill(panda, params);
  robot::SteadyClock clock;
  robot::Runner runner(panda, skill, driver, &source, clock, runner_options(o));
  const robot::RunReport* report = &run_logged(runner, out / "trial.csv");
  fmt::print("\nphase transitions:\n");
  for (const handover::Transition& tr : skill.transitions()) {
    fmt::print("  {:>8.3f}  {} -> {}  {}\n", tr.t, handover::to_string(tr.from),
               handover::to_string(tr.to), handover::to_string(tr.reason));
  }
  print_report(*report);
  const robot::UdpCounters& ob = source.counters();
  if (state_counters) {
    const robot::UdpCounters& st = *state_counters;
    fmt::print("  state datagrams         {} received, {} lost, {} stale, {} rejected\n",
               st.received, st.lost, st.stale, st.rejected);
    fmt::print("  commands sent           {} ({} send errors)\n", st.sent, st.send_errors);
  }
  fmt::print("  object datagrams        {} received, {} lost, {} stale, {} rejected\n", ob.received,
             ob.lost, ob.stale, ob.rejected);
  nlohmann::ordered_json j;
  j["driver"] = driver.name();
  nlohmann::ordered_json transitions = nlohmann::ordered_json::array();
  for (const handover::Transition& tr : skill.transitions()) {
    transitions.push_back({{"t", tr.t},
                           {"from", handover::to_string(tr.from)},
                           {"to", handover::to_string(tr.to)},
                           {"reason", handover::to_string(tr.reason)}});
  }
  j["transitions"] = transitions;
  j["realtime"] = nlohmann::ordered_json::parse(robot::report_json(*report, driver.name()));
  j["udp"] = {{"object", counters_json(ob)}};
  if (state_counters) j["udp"]["state"] = counters_json(*state_counters);
  sim::write_output_file(out / "summary.json", j.dump(2) + "\n");
  fmt::print("\nwrote {} ({} rows)\nwrote {}\n", (out / "trial.csv").string(),
             report->records_written, (out / "summary.json").string());
  return robot::is_fault(report->cause) ? kExitFailed : kExitOk;
}

int run_udp(const RunCommandOptions& o) {
  const robot::UdpEndpoint robot_address = robot::parse_endpoint(o.robot, "--robot");
  const robot::UdpEndpoint listen = robot::parse_endpoint(o.listen, "--listen");
  const robot::UdpEndpoint tracker = robot::parse_endpoint(o.tracker, "--tracker-port");
  robot::UdpDriver driver(listen.port, robot_address);
  robot::UdpObjectSource source(tracker.port);
  fmt::print(
      "baton run --driver udp: state on port {}, tracker on port {}, commands to {}:{}\n"
      "waiting for the robot ...\n",
      driver.port(), source.port(), robot_address.host, robot_address.port);
  std::fflush(stdout);
  // The reference robot (baton_udp_robot) plays a giver only: the skill does not hand the rod
  // back unless the parameters file says robot_to_human: true.
  return run_with_tracker(o, driver, source, &driver.counters(), false);
}

}  // namespace

int run_robot(const RunCommandOptions& options) {
  if (options.driver == "sim") return run_sim(options);
  if (options.driver == "udp") return run_udp(options);
  if (options.driver == "franka") {
#ifdef BATON_HAVE_FRANKA
    const robot::UdpEndpoint tracker = robot::parse_endpoint(options.tracker, "--tracker-port");
    robot::FrankaDriver driver(options.robot.substr(0, options.robot.rfind(':')));  // the IP
    robot::UdpObjectSource source(tracker.port);
    return run_with_tracker(options, driver, source, nullptr, true);
#else
    throw Error(
        "baton run --driver franka: this build has no Franka adapter (libfranka was not found "
        "by find_package(Franka); docs/realtime.md)");
#endif
  }
  throw Error("baton run: unknown driver '" + options.driver + "' (sim, udp, franka)");
}

}  // namespace baton::app
