#pragma once
// The subcommands of the `baton` program. Each returns the process exit status (docs: README):
// 0 success, 1 bad input (the option, file or key named), 2 a trial, campaign or benchmark that
// ran and failed.

#include <fmt/format.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "baton/handover/parameters.hpp"
#include "baton/sim/world_backend.hpp"

namespace baton::sim {
struct TrialSummary;
class Recorder;
class Trial;
}  // namespace baton::sim

namespace baton::app {

/// Exit statuses of every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;
inline constexpr int kExitFailed = 2;

/// The label column of the terminal tables (simulate, demo, campaign): two spaces of indent, then
/// the label padded to this width, then the value.
inline constexpr std::size_t kLabelWidth = 24;

/// Prints one table row, `label` padded to kLabelWidth. A label that would push the value column
/// out of line is a compile error.
template <std::size_t N>
void print_row(const char (&label)[N], std::string_view value) {
  static_assert(N <= kLabelWidth, "the label is longer than the tables' label column");
  fmt::print("  {:<{}}{}\n", label, kLabelWidth, value);
}

/// Where the shipped models are: $BATON_MODELS_DIR, else <prefix>/share/baton/models next to an
/// installed binary, else the source tree this binary was built from.
std::filesystem::path models_dir();

/// The options the subcommands share, each declared once (main.cpp) and meaning the same in every
/// subcommand that takes it.
struct CommonOptions {
  std::filesystem::path out;          ///< --out: output folder; empty: out/<command>
  std::filesystem::path params;       ///< --params: skill parameter file; empty: the defaults
  std::optional<std::uint64_t> seed;  ///< --seed: replaces the input's seed (scenario or campaign)
  bool json = false;                  ///< --json: print JSON instead of tables
  bool figures = true;                ///< false with --no-figures
  /// --world: kinematic or mujoco (docs/physics.md); empty: the input file's `world` key
  std::string world;
  /// --render: film the trial (film_strip.png, trial.mp4; the physics world only)
  bool render = false;
};

/// The world to run in: --world if given, else the input's (a scenario's `world.kind`, a
/// protocol's `world`; kinematic by default).
sim::WorldKind world_kind(const CommonOptions& common, sim::WorldKind input);
/// The kinematic world, or the MuJoCo world on the shipped Panda. Throws baton::Error if this
/// build has no MuJoCo.
sim::WorldFactory world_factory(sim::WorldKind kind);

/// Runs `trial` to its end (recording into `recorder` if set). With `render`, films it into `dir`
/// (film_strip.png, and trial.mp4 unless `video` is false; docs/physics.md) and prints what the
/// film cost. Throws baton::Error if rendering is impossible (not the physics world, no OSMesa, no
/// ffmpeg, an output that cannot be written).
const sim::TrialSummary& run_filmed(sim::Trial& trial, sim::Recorder* recorder,
                                    const std::filesystem::path& dir, bool render,
                                    bool video = true);

/// The parameter policy of every subcommand that runs the skill: the parameter file (--params) or
/// the paper's defaults; `robot_to_human` is the file's if the file sets it, else the command's
/// default `default_robot_to_human` (simulate and demo: true; campaign: false, human-to-robot as
/// the paper's offers). `campaign --bidirectional` then sets it on.
handover::Parameters skill_parameters(const CommonOptions& common, bool default_robot_to_human);

/// The output folder (--out, or `fallback`), created and checked writable before any work.
/// Throws baton::Error naming it.
std::filesystem::path output_folder(const CommonOptions& common, const char* fallback);

/// `text` as a gnuplot string literal: single-quoted (gnuplot runs `commands` in backquotes inside
/// double quotes), each ' doubled, line breaks as spaces. For every text of a figure that comes
/// from an input file (a scenario's or protocol's name, a failure reason).
std::string gnuplot_text(std::string_view text);

/// Runs `gnuplot SCRIPT` in `dir`; prints what it wrote, or why there is no PNG (gnuplot missing
/// or failed). False if no PNG was made.
bool run_gnuplot(const std::filesystem::path& dir, const char* script, const char* png);

/// Median cost of the pair of steady-clock reads around a timed call [ns]: what `baton bench`
/// subtracts from every sample.
double clock_read_overhead_ns();

/// The q-quantile of `v` (nearest rank; NaN for an empty `v`).
double quantile(std::vector<double> v, double q);

/// Options of `baton model`.
struct ModelOptions {
  std::filesystem::path urdf;    ///< empty: the shipped Panda
  std::filesystem::path limits;  ///< empty: the shipped Panda's, or <urdf stem>_limits.yaml
  /// Robot description; empty: the shipped Panda's, or <urdf stem>_description.yaml if present.
  std::filesystem::path description;
  std::string link;  ///< empty: the last link of the model
  /// Joint configuration [rad, m]; empty: the robot description's ready configuration, else
  /// zero moved inside each joint's limits.
  std::vector<double> q;
  bool json = false;
};

/// `baton model`: the model's joints and limits, a link's pose and geometric Jacobian at q.
int model(const ModelOptions& options);

/// `baton demo`: the paper's Fig. 7 sequence (models/scenarios/demo_fig7.yaml) in simulation:
/// phase timeline and summary on stdout; trial.csv, summary.json, fig8.gp and fig8.png (gnuplot)
/// in the output folder. Exit status 0 only if the handover succeeded, else 2.
int demo(const CommonOptions& common);

/// `baton simulate SCENARIO [--params FILE] [--seed N] [--out DIR]`: one trial of the handover
/// skill in the simulated world, with the demo's outputs. Exit status 0 if the trial succeeded,
/// 2 if it failed.
int simulate(const std::filesystem::path& scenario, const CommonOptions& common);

/// Prints a trial's timeline and summary and writes summary.json and (`figures`) fig8.png next to
/// the recorder's trial.csv in `out_dir`. Exit status 0 if the trial succeeded, 2 if it failed.
int report_trial(const sim::TrialSummary& summary, const sim::Recorder& recorder,
                 const std::filesystem::path& out_dir, bool figures);

/// Prints a trial's phase timeline and summary (simulate, demo, run).
void print_trial(const sim::TrialSummary& summary);

/// Options of `baton run` (docs/realtime.md).
struct RunCommandOptions {
  CommonOptions common;
  std::string driver = "sim";             ///< sim, udp or franka
  std::filesystem::path scenario;         ///< sim: the scenario or trial file
  double duration = 0.0;                  ///< run time limit [s]; 0: until the handover ends
  bool realtime = true;                   ///< ask for SCHED_FIFO and locked memory
  std::string robot = "127.0.0.1:30201";  ///< udp: where commands go
  std::string listen = "30200";           ///< udp: the state port
  std::string tracker = "30202";          ///< udp: the object-pose port
  double overrun_limit = 0.010;           ///< [s] the overrun watchdog (RunnerOptions)
  double stale_state_limit = 0.010;       ///< [s] the stale-state watchdog
  double tracker_silence_limit = 0.5;     ///< [s] the silent-tracker watchdog
  double command_gap_limit = 0.010;       ///< [s] the longest command gap ridden
};

/// `baton run`: the skill through the real-time runner and a driver; trial.csv and
/// summary.json in the output folder. Exit status 0 if the run ended without a fault (and, with
/// the sim driver, the trial succeeded), 2 otherwise, 1 for bad input.
int run_robot(const RunCommandOptions& options);

/// Options of `baton campaign` (docs/campaign.md).
struct CampaignCommandOptions {
  CommonOptions common;
  std::string protocol;  ///< paper28, random, workspace or a protocol file
  std::size_t n = 100;   ///< random: offers; others: the first n offers (if n_given)
  bool n_given = false;
  std::size_t jobs = 1;
  std::string shard;                     ///< "K/N" or empty (the whole campaign)
  std::filesystem::path replay;          ///< motion recording (CSV) or empty
  std::vector<double> replay_transform;  ///< X Y Z [ROLL PITCH YAW] placing it in {w}
  bool linear = false;                   ///< the paper's reaching (ReachingParameters::paper())
  bool bidirectional = false;            ///< also hand the rod back (robot_to_human)
  double duration = 0.0;                 ///< time limit per trial [s]; 0: the protocol's (15 s)
  std::string rerun;                     ///< a trial's label: re-run it alone with recording on
  bool render_failures = false;          ///< re-run every failed trial and write its film strip
};

/// `baton campaign`: runs the protocol's trials (or the shard's), prints the table and writes
/// trials.csv, summary.json and the figures into the output folder. Exit status 0 when it ran
/// (trials may fail; that is the result), 1 for bad input.
int campaign(const CampaignCommandOptions& options);

/// `baton campaign merge DIR... --out DIR`: combines shard outputs into the unsharded report.
int campaign_merge(const std::vector<std::filesystem::path>& dirs, const CommonOptions& common);

/// `baton bench qp FILE...`: solves every instance of each QP instance file and prints timings
/// and agreement with the reference solutions; exit status 2 if an instance is not solved.
int bench_qp(const std::vector<std::string>& files, int repeats, bool json);

/// `baton bench qp-generate --out DIR`: writes the instance files of `bench qp` — reach, pass,
/// limit, mixed (`count` each), their sequences (`sequence_count` cycles each) and two random dense
/// families — generated from the shipped Panda with references checked by two solver paths and
/// the KKT conditions (docs/qp.md, "Instance files").
int bench_qp_generate(const std::filesystem::path& out, int count, int sequence_count,
                      std::uint64_t seed);

/// `baton bench control`: times `cycles` calls of Controller::update() for the reaching and the
/// passing spec and counts their heap allocations. Exit status 2 if any allocated or failed.
int bench_control(long cycles, bool json);

}  // namespace baton::app
