// The `baton` command line: subcommands for the robot model, the demo, simulated trials and
// campaigns, and the benchmarks. Options shared by several subcommands (--out, --params, --seed,
// --json, --no-figures) are declared once (add_common) and mean the same everywhere; numbers are
// parsed here with their ranges, so a bad value exits with status 1 and a message naming the
// option and its range.

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <limits>
#include <new>
#include <stdexcept>

#include "baton/error.hpp"
#include "commands.hpp"

namespace baton::app {

std::filesystem::path models_dir() {
  if (const char* env = std::getenv("BATON_MODELS_DIR"); env && *env) return env;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / "share" / "baton" / "models";
    if (std::filesystem::exists(installed / "panda" / "panda.urdf", ec)) return installed;
  }
  return BATON_SOURCE_MODELS_DIR;
}

namespace {

// A command-line value outside what its option takes (exit status 1).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The text as typed, cut short: a 300-digit number is not echoed whole.
std::string shown(std::string_view text) {
  return text.size() <= 24 ? std::string(text) : std::string(text.substr(0, 20)) + "...";
}

std::uint64_t parse_integer(const char* option, const std::string& text, std::uint64_t min,
                            std::uint64_t max) {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || v < min || v > max) {
    const std::string range = max == std::numeric_limits<std::uint64_t>::max()
                                  ? fmt::format("≥ {}", min)
                                  : fmt::format("between {} and {}", min, max);
    throw UsageError(fmt::format("{} must be an integer {}, got '{}'", option, range, shown(text)));
  }
  return v;
}

double parse_real(const char* option, const std::string& text, double min, double max,
                  const char* unit) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v) || !(v > min) || v > max) {
    throw UsageError(fmt::format("{} must be a number > {} and ≤ {} {}, got '{}'", option, min, max,
                                 unit, shown(text)));
  }
  return v;
}

void require_finite(const char* option, const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw UsageError(fmt::format("{}: value {} is not a finite number", option, i + 1));
    }
  }
}

// The shared options, declared once each.
enum Common : unsigned {
  kOut = 1,
  kParams = 2,
  kSeed = 4,
  kJson = 8,
  kNoFigures = 16,
  kWorld = 32,
  kRender = 64
};

struct CommonText {
  std::string seed;  // parsed after CLI11 (its unsigned parsing wraps "-1")
};

void add_common(CLI::App* cmd, CommonOptions& o, CommonText& text, unsigned which,
                const char* default_out = nullptr) {
  if (which & kOut) {
    cmd->add_option("--out", o.out,
                    fmt::format("Output folder (default: {}); checked writable before any work",
                                default_out ? default_out : "out/<command>"));
  }
  if (which & kParams) {
    cmd->add_option("--params", o.params,
                    "Skill parameter file, YAML, taken as is (default: the paper's parameters)")
        ->check(CLI::ExistingFile);
  }
  if (which & kSeed) {
    cmd->add_option("--seed", text.seed,
                    "Seed of every random draw, replacing the input's (the scenario's `seed`; a "
                    "campaign's default 1); an integer ≥ 0");
  }
  if (which & kJson) cmd->add_flag("--json", o.json, "Print JSON");
  if (which & kWorld) {
    cmd->add_option("--world", o.world,
                    "The simulated world: kinematic or mujoco (physics, docs/physics.md); default: "
                    "the input file's `world`, else kinematic")
        ->check(CLI::IsMember({"kinematic", "mujoco"}));
  }
  if (which & kRender) {
    cmd->add_flag("--render", o.render,
                  "Film the trial offscreen (physics world): film_strip.png and trial.mp4 "
                  "(docs/physics.md)");
  }
  if (which & kNoFigures) {
    cmd->add_flag_callback(
        "--no-figures", [&o] { o.figures = false; }, "Skip the gnuplot figures");
  }
}

void finish_common(CommonOptions& o, const CommonText& text) {
  if (!text.seed.empty()) {
    o.seed = parse_integer("--seed", text.seed, 0, std::numeric_limits<std::uint64_t>::max());
  }
}

std::string command_list(const CLI::App& app) {
  std::string names;
  for (const CLI::App* sub : app.get_subcommands({})) {
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  return names;
}

// The message for a missing or unknown subcommand of a command that needs one, or "".
std::string check_commands(CLI::App& app, int argc, char** argv) {
  CLI::App* level = &app;
  std::string path = "baton";
  for (int i = 1; level->get_require_subcommand_min() > 0; ++i) {
    if (i >= argc) {
      return fmt::format("{}: a command is required: {}", path, command_list(*level));
    }
    const std::string arg = argv[i];
    if (arg.starts_with("-")) return "";  // --help, --version: CLI11 answers
    CLI::App* sub = nullptr;
    for (CLI::App* candidate : level->get_subcommands({}))
      if (candidate->check_name(arg)) sub = candidate;
    if (!sub) {
      return fmt::format("{}: unknown command '{}'; the commands are: {}", path, shown(arg),
                         command_list(*level));
    }
    path += " " + arg;
    level = sub;
  }
  return "";
}

}  // namespace
}  // namespace baton::app

int main(int argc, char** argv) {
  using namespace baton::app;
  CLI::App app{"baton: constraint-based robot control and reactive human-robot handovers"};
  app.set_version_flag("--version", std::string("baton ") + BATON_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Exit status: 0 success; 1 bad input (the option, file or key is named); 2 a trial, "
      "campaign or benchmark that ran and failed.");

  CommonOptions demo_common;
  CommonText demo_text;
  auto* demo_cmd = app.add_subcommand(
      "demo", "A simulated bidirectional handover (the paper's Fig. 7 sequence), with figures");
  add_common(demo_cmd, demo_common, demo_text, kOut | kSeed | kNoFigures | kWorld | kRender,
             "out/demo");

  CommonOptions sim_common;
  CommonText sim_text;
  std::filesystem::path sim_scenario;
  auto* sim_cmd = app.add_subcommand(
      "simulate", "Run one simulated handover trial with the skill; write CSV, summary, plot");
  sim_cmd
      ->add_option("scenario", sim_scenario,
                   "Scenario or trial file, YAML (models/scenarios/: giver_*.yaml, demo_fig7.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  add_common(sim_cmd, sim_common, sim_text, kOut | kParams | kSeed | kNoFigures | kWorld | kRender,
             "out/simulate");

  RunCommandOptions run_options;
  CommonText run_text;
  std::string run_duration;
  auto* run_cmd = app.add_subcommand(
      "run", "Run the skill on a robot at 1 kHz through the real-time runner (docs/realtime.md)");
  run_cmd->add_option("--driver", run_options.driver, "The robot: sim (default), udp or franka")
      ->check(CLI::IsMember({"sim", "udp", "franka"}));
  run_cmd
      ->add_option("--scenario", run_options.scenario,
                   "sim: the scenario or trial file, YAML (models/scenarios/)")
      ->check(CLI::ExistingFile);
  run_cmd->add_option("--duration", run_duration,
                      "Run time limit [s] (default: until the handover ends)");
  run_cmd->add_flag_callback(
      "--no-realtime", [&run_options] { run_options.realtime = false; },
      "Do not ask for SCHED_FIFO priority and locked memory");
  run_cmd
      ->add_option("--overrun-limit", run_options.overrun_limit,
                   "Watchdog: a cycle this late [s] stops the robot (default 0.010)")
      ->check(CLI::PositiveNumber);
  run_cmd
      ->add_option("--stale-limit", run_options.stale_state_limit,
                   "Watchdog: no new robot state for this long [s] stops it (default 0.010)")
      ->check(CLI::PositiveNumber);
  run_cmd
      ->add_option("--tracker-silence-limit", run_options.tracker_silence_limit,
                   "Watchdog: no tracker message for this long [s] stops it (default 0.5)")
      ->check(CLI::PositiveNumber);
  run_cmd
      ->add_option("--gap-limit", run_options.command_gap_limit,
                   "Watchdog: the robot carrying on by itself (commands too late) for longer than "
                   "this [s] stops it; shorter gaps are ridden (default 0.010)")
      ->check(CLI::NonNegativeNumber);
  run_cmd->add_option("--robot", run_options.robot,
                      "udp: the robot's command address HOST:PORT (default 127.0.0.1:30201)");
  run_cmd->add_option("--listen", run_options.listen,
                      "udp: the port state datagrams arrive on (default 30200)");
  run_cmd->add_option("--tracker-port", run_options.tracker,
                      "udp: the port object-pose datagrams arrive on (default 30202)");
  add_common(run_cmd, run_options.common, run_text, kOut | kParams | kSeed | kWorld, "out/run");

  CampaignCommandOptions campaign_options;
  CommonText campaign_text;
  std::string campaign_n, campaign_jobs = "1", campaign_duration;
  auto* campaign_cmd = app.add_subcommand(
      "campaign",
      "Run an evaluation campaign of simulated handovers (workspace, paper28, random, a file)");
  campaign_cmd->require_subcommand(0, 1);
  campaign_cmd->add_option("--protocol", campaign_options.protocol,
                           "paper28, random, workspace, or a protocol file (YAML)");
  campaign_cmd->add_option("--n", campaign_n,
                           "Offers of the random protocol (default 100; others: the first N)");
  campaign_cmd->add_option("--jobs", campaign_jobs, "Worker threads (default 1)");
  campaign_cmd->add_option("--shard", campaign_options.shard,
                           "Run the slice K/N: trials i with i mod N = K - 1");
  auto* replay_opt =
      campaign_cmd
          ->add_option("--replay", campaign_options.replay,
                       "Recorded object motion t,x,y,z,qx,qy,qz,qw (CSV) driving the giver")
          ->check(CLI::ExistingFile);
  campaign_cmd
      ->add_option("--replay-transform", campaign_options.replay_transform,
                   "Places the recording in {w}: X Y Z [ROLL PITCH YAW] ([m], [rad])")
      ->expected(3, 6)
      ->needs(replay_opt);
  campaign_cmd->add_flag("--linear", campaign_options.linear,
                         "The paper's reaching: linear profile, axis rotation free, no standoff");
  campaign_cmd->add_flag("--bidirectional", campaign_options.bidirectional,
                         "Also hand the rod back to the person (sets the parameters' "
                         "robot_to_human; default: human-to-robot only)");
  campaign_cmd->add_option("--duration", campaign_duration,
                           "Time limit per trial [s] (default: the protocol's, 15 s; twice that "
                           "for bidirectional trials)");
  campaign_cmd->add_option("--rerun", campaign_options.rerun,
                           "Re-run one trial (its label in trials.csv) with recording on: "
                           "trial.csv, summary.json, fig8.png in --out");
  campaign_cmd->add_flag("--render-failures", campaign_options.render_failures,
                         "Re-run every failed trial and write its film strip to "
                         "failures/<label>/film_strip.png (physics world)");
  add_common(campaign_cmd, campaign_options.common, campaign_text,
             kOut | kParams | kSeed | kNoFigures | kWorld, "out/campaign");

  std::vector<std::filesystem::path> merge_dirs;
  CommonOptions merge_common;
  CommonText merge_text;
  auto* merge_cmd = campaign_cmd->add_subcommand(
      "merge", "Combine shard outputs (trials.csv, summary.json) into one campaign report");
  merge_cmd->add_option("dirs", merge_dirs, "Shard output folders")
      ->required()
      ->check(CLI::ExistingDirectory);
  add_common(merge_cmd, merge_common, merge_text, kOut | kNoFigures, "out/campaign");

  ModelOptions model_options;
  CommonOptions model_common;
  CommonText model_text;
  auto* model_cmd = app.add_subcommand(
      "model", "Show a robot model: joints, limits, and a link's pose and Jacobian at q");
  auto* urdf_opt =
      model_cmd->add_option("--urdf", model_options.urdf, "URDF file (default: the shipped Panda)")
          ->check(CLI::ExistingFile);
  model_cmd
      ->add_option("--limits", model_options.limits,
                   "Acceleration and jerk limits (YAML; default: <urdf name>_limits.yaml beside "
                   "the URDF)")
      ->check(CLI::ExistingFile)
      ->needs(urdf_opt);
  model_cmd
      ->add_option("--description", model_options.description,
                   "Robot description (YAML: flange, hand, tool, collision pairs, ready "
                   "configuration; default: <urdf name>_description.yaml beside the URDF if there "
                   "is one)")
      ->check(CLI::ExistingFile)
      ->needs(urdf_opt);
  model_cmd->add_option("--link", model_options.link, "Link whose pose to show");
  model_cmd
      ->add_option("--q", model_options.q,
                   "Joint configuration [rad, m] (default: the robot description's ready "
                   "configuration, else zero within the limits)")
      ->expected(1, -1);
  add_common(model_cmd, model_common, model_text, kJson);

  auto* bench_cmd = app.add_subcommand("bench", "Benchmarks");
  bench_cmd->require_subcommand(1);
  std::vector<std::string> qp_files;
  std::string qp_repeats = "15";
  CommonOptions qp_common;
  CommonText qp_text;
  auto* bench_qp_cmd = bench_cmd->add_subcommand(
      "qp", "Solve QP instance files (gzip or plain) and report time and accuracy");
  bench_qp_cmd->add_option("files", qp_files, "Instance files (models/qp/*.txt.gz)")
      ->required()
      ->check(CLI::ExistingFile);
  bench_qp_cmd->add_option("--repeats", qp_repeats,
                           "Solves per instance; the minimum is kept (default 15)");
  add_common(bench_qp_cmd, qp_common, qp_text, kJson);

  std::string control_cycles = "100000";
  CommonOptions control_common;
  CommonText control_text;
  auto* bench_control_cmd = bench_cmd->add_subcommand(
      "control", "Time Controller::update() for the paper's reaching and passing specs");
  bench_control_cmd->add_option("--cycles", control_cycles, "Cycles per spec (default 100000)");
  add_common(bench_control_cmd, control_common, control_text, kJson);

  std::string generate_count = "100", generate_sequence = "100";
  CommonOptions generate_common;
  CommonText generate_text;
  auto* bench_generate_cmd = bench_cmd->add_subcommand(
      "qp-generate",
      "Write the QP instance files of `bench qp` (models/qp/), generated from the shipped Panda");
  bench_generate_cmd->add_option("--count", generate_count,
                                 "Instances per cold family (default 100)");
  bench_generate_cmd->add_option("--sequence-count", generate_sequence,
                                 "Cycles per *_seq family (default 100)");
  add_common(bench_generate_cmd, generate_common, generate_text, kOut | kSeed, "out/qp");

  if (const std::string message = check_commands(app, argc, argv); !message.empty()) {
    std::cerr << message << '\n';
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "baton: " << e.what() << "\n(run with --help for the options)\n";
    return kExitBadInput;
  }

  try {
    if (demo_cmd->parsed()) {
      finish_common(demo_common, demo_text);
      return demo(demo_common);
    }
    if (sim_cmd->parsed()) {
      finish_common(sim_common, sim_text);
      return simulate(sim_scenario, sim_common);
    }
    if (run_cmd->parsed()) {
      finish_common(run_options.common, run_text);
      if (!run_duration.empty()) {
        run_options.duration = parse_real("--duration", run_duration, 0.0, 86400.0, "[s]");
      }
      if (run_options.driver == "sim" && run_options.scenario.empty()) {
        throw UsageError("run --driver sim: --scenario FILE is required");
      }
      return run_robot(run_options);
    }
    if (merge_cmd->parsed()) return campaign_merge(merge_dirs, merge_common);
    if (campaign_cmd->parsed()) {
      CampaignCommandOptions& o = campaign_options;
      finish_common(o.common, campaign_text);
      if (o.protocol.empty()) {
        throw UsageError("--protocol NAME|FILE is required (workspace, paper28, random, a file)");
      }
      if (!campaign_n.empty()) {
        o.n = parse_integer("--n", campaign_n, 1, 10'000'000);
        o.n_given = true;
      }
      o.jobs = parse_integer("--jobs", campaign_jobs, 1, 1024);
      if (!campaign_duration.empty()) {
        o.duration = parse_real("--duration", campaign_duration, 0.0, 3600.0, "[s]");
      }
      require_finite("--replay-transform", o.replay_transform);
      return campaign(o);
    }
    if (model_cmd->parsed()) {
      model_options.json = model_common.json;
      require_finite("--q", model_options.q);
      return model(model_options);
    }
    if (bench_qp_cmd->parsed()) {
      const auto repeats = static_cast<int>(parse_integer("--repeats", qp_repeats, 1, 1'000'000));
      return bench_qp(qp_files, repeats, qp_common.json);
    }
    if (bench_generate_cmd->parsed()) {
      finish_common(generate_common, generate_text);
      const auto count = static_cast<int>(parse_integer("--count", generate_count, 1, 100'000));
      const auto sequence =
          static_cast<int>(parse_integer("--sequence-count", generate_sequence, 1, 100'000));
      return bench_qp_generate(output_folder(generate_common, "out/qp"), count, sequence,
                               generate_common.seed.value_or(1));
    }
    if (bench_control_cmd->parsed()) {
      const auto cycles =
          static_cast<long>(parse_integer("--cycles", control_cycles, 1, 100'000'000));
      return bench_control(cycles, control_common.json);
    }
  } catch (const UsageError& e) {
    std::cerr << "baton: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const baton::Error& e) {
    std::cerr << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "baton: out of memory\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "baton: " << e.what() << '\n';
    return kExitBadInput;
  }
  return kExitOk;
}
