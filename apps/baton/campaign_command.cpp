// `baton campaign` and `baton campaign merge`: many simulated handovers (a protocol of offers),
// their table, trials.csv, summary.json and (gnuplot) the workspace figure — the paper's Fig. 6 —
// and the handover-time histogram (docs/campaign.md).

#include <fmt/format.h>

#include <unistd.h>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>

#include "baton/error.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/campaign.hpp"
#include "baton/sim/output_file.hpp"
#include "baton/sim/recorder.hpp"
#include "baton/sim/replay.hpp"
#include "commands.hpp"

namespace baton::app {
namespace {

constexpr double kRodPiece = 0.06;  // half length of a rod's line piece in the figure [m]

// Progress on stderr: a line rewritten in place on a terminal, else a line per 10 %.
class Progress {
 public:
  explicit Progress(std::size_t total)
      : total_(total), tty_(isatty(STDERR_FILENO) != 0), start_(Clock::now()) {}

  void operator()(std::size_t done, std::size_t total) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
    const double left = rate > 0.0 ? static_cast<double>(total - done) / rate : 0.0;
    const std::string line =
        fmt::format("  {}/{} trials, {:.1f} trials/s, {:.0f} s left", done, total, rate, left);
    if (tty_) {
      fmt::print(stderr, "\r{:<60}", line);
      if (done == total) fmt::print(stderr, "\n");
    } else if (done == total || done * 10 / std::max<std::size_t>(total, 1) > reported_) {
      reported_ = done * 10 / std::max<std::size_t>(total, 1);
      if (done != last_) fmt::print(stderr, "{}\n", line);
      last_ = done;
    }
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::size_t total_;
  bool tty_;
  Clock::time_point start_;
  std::size_t reported_ = 0;
  std::size_t last_ = static_cast<std::size_t>(-1);
};

std::string stats_line(const sim::Statistics& s, const char* unit, int digits) {
  if (s.count == 0) return "-";
  return fmt::format(
      "mean {:.{}f} {}, std {:.{}f}, median {:.{}f}, min {:.{}f}, max {:.{}f}  (n={})", s.mean,
      digits, unit, s.std, digits, s.median, digits, s.min, digits, s.max, digits, s.count);
}

void print_table(const sim::CampaignSummary& s, const sim::Shard& shard) {
  const sim::CampaignInfo& i = s.info;
  fmt::print(
      "\ncampaign: protocol {}, seed {}, {} offers{}, {} world, reaching {}, {}{}{}\n", i.protocol,
      i.seed, i.offers,
      shard.whole() ? std::string() : fmt::format(" (shard {}/{})", shard.index, shard.count),
      i.world, i.reaching, i.bidirectional ? "bidirectional" : "human-to-robot",
      i.params.empty() ? "" : ", parameters " + i.params,
      i.replay.empty() ? "" : ", replay " + i.replay);
  print_row("trials", fmt::format("{}", s.trials));
  print_row("successes",
            fmt::format("{} ({:.1f} % of {} the robot could win; {:.1f} % of all)", s.successes,
                        100.0 * s.success_rate, s.trials - s.excluded, 100.0 * s.success_rate_all));
  print_row("dropped by the person",
            fmt::format("{} (no robot could win them; not counted)", s.excluded));
  print_row("release asks a pull",
            fmt::format("{} (people whose release rule no robot meets without pulling; {} failed, "
                        "counted)",
                        s.release_needs_pull, s.release_needs_pull_failed));
  print_row("failures", fmt::format("{}", s.trials - s.successes));
  for (const auto& [reason, count] : s.failures_by_reason) {
    fmt::print("    {:>5}  {}\n", count, reason);
  }
  print_row("by region", "trials  successes  (rate)   failures");
  for (const char* name : {"near", "far", "low", "middle", "high", "right", "centre", "left"}) {
    const auto it = s.by_region.find(name);
    if (it == s.by_region.end()) continue;
    const sim::RegionSummary& r = it->second;
    std::string failures;
    for (const auto& [reason, count] : r.failures)
      failures += fmt::format("{}{} {}", failures.empty() ? "" : ", ", count, reason);
    const std::size_t counted = r.trials - r.excluded;
    fmt::print(
        "    {:<8} {:>14} {:>10}  ({:5.1f} %)  {}\n", name, r.trials, r.successes,
        counted ? 100.0 * static_cast<double>(r.successes) / static_cast<double>(counted) : 0.0,
        failures);
  }
  fmt::print("  successful trials only:\n");
  print_row("handover time [s]", stats_line(s.handover_time_s, "s", 3));
  print_row("  reach", stats_line(s.reach_time_s, "s", 3));
  print_row("  closing", stats_line(s.closing_time_s, "s", 3));
  print_row("  both holding", stats_line(s.holding_time_s, "s", 3));
  print_row("  release", stats_line(s.release_time_s, "s", 3));
  print_row("give time [s]", stats_line(s.give_time_s, "s", 3));
  print_row("max contact force [N]", stats_line(s.max_contact_force_n, "N", 2));
  print_row("mean contact force [N]", stats_line(s.mean_contact_force_n, "N", 2));
  print_row("peak approach speed", stats_line(s.peak_approach_speed_mps, "m/s", 3));
  print_row("... near hand (10 cm)", stats_line(s.peak_speed_near_hand_mps, "m/s", 3));
  print_row("... at contact", stats_line(s.speed_at_contact_mps, "m/s", 3));
  print_row("over the speed limits",
            fmt::format("{} above {} m/s near the hand, {} above {} m/s at contact",
                        s.over_speed_near_hand, sim::kSpeedNearHand, s.over_speed_at_contact,
                        sim::kSpeedAtContact));
  print_row("both hold the rod [s]", stats_line(s.both_hold_time_s, "s", 3));
  print_row("limit violations",
            fmt::format("position {}, velocity {}, acceleration {}, jerk {}, rejected {} (in {} "
                        "trials)",
                        s.violations.position, s.violations.velocity, s.violations.acceleration,
                        s.violations.jerk, s.violations.rejected, s.trials_with_violations));
  print_row("collisions", fmt::format("{}", s.collisions));
  if (!s.missing.empty() && shard.whole()) {
    print_row("missing trials", fmt::format("{} (of {})", s.missing.size(), i.offers));
  }
}

// The robot at its start configuration as link-origin polylines in {w}, for the figure.
std::string robot_polyline(const Eigen::VectorXd& q) {
  const model::RobotModel robot = model::RobotModel::panda(models_dir());
  const Eigen::VectorXd config = q.size() ? q : robot.description().ready;
  std::string out;
  std::vector<expr::Frame> poses(static_cast<std::size_t>(robot.num_links()));
  robot.forward_kinematics(config, poses);
  for (const int link : robot.chain_to(robot.description().tool)) {
    const expr::Vector3& p = poses[static_cast<std::size_t>(link)].p;
    out += fmt::format("{} {} {}\n", p.x(), p.y(), p.z());
  }
  return out;
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  sim::write_output_file(file, text);
}

// workspace.png (Fig. 6: offers over the quarter sphere, success blue / failure red, each with a
// line piece along the rod axis; top, side and front views with the robot at its start pose) and
// handover_times.png (the handover times by phase). Scripts and data files stay next to them.
void plot(const sim::CampaignSummary& s, const std::vector<sim::TrialRow>& rows,
          const Eigen::VectorXd& q0, const std::filesystem::path& dir) {
  std::string offers;
  for (const sim::TrialRow& r : rows) {
    const expr::Vector3 a = r.offer_axis.normalized() * kRodPiece;
    const expr::Vector3 p = r.offer_position;
    // Outcome: 0 success, 1 collision, 2 another failure, 3 dropped by the person (excluded).
    const int outcome = r.success                       ? 0
                        : sim::excluded(r.failure_kind) ? 3
                        : r.collisions > 0              ? 1
                                                        : 2;
    offers += fmt::format("{} {} {} {} {} {} {} {}\n", p.x(), p.y(), p.z(), a.x(), a.y(), a.z(),
                          outcome, r.index);
  }
  write_text(dir / "offers.dat", offers);
  write_text(dir / "robot.dat", robot_polyline(q0));
  const std::string title = fmt::format(
      "{}{}: {}/{} succeeded ({} reaching){}", s.info.protocol,
      s.info.world == "kinematic" ? "" : " (" + s.info.world + " world)", s.successes, s.trials,
      s.info.reaching,
      s.handover_time_s.count ? fmt::format(", handover time {:.2f} ± {:.2f} s",
                                            s.handover_time_s.mean, s.handover_time_s.std)
                              : std::string());
  // One view: columns (h, v) of offers.dat / robot.dat, the workspace boundary as a parametric
  // curve, and the rods as line pieces (blue success, red collision, orange another failure).
  auto view = [](const char* name, int h, int v, const char* hl, const char* vl,
                 const char* boundary) {
    std::string plot = fmt::format(
        "set title \"{}\"\nset xlabel \"{}\"\nset ylabel \"{}\"\n"
        "plot {} with lines lw 2 lc rgb '#2ca02c' title 'workspace r = 0.8 m', \\\n"
        "  'robot.dat' using {}:{} with linespoints lw 4 pt 7 ps 0.6 lc rgb '#555555' "
        "title 'robot (start)'",
        name, hl, vl, boundary, h, v);
    // Successes thin and light, failures drawn over them, large: the regions that fail stand out.
    const struct {
      int outcome;
      const char* colour;
      const char* title;
      double lw, ps;
      int pt;
    } kinds[] = {{0, "#9ecae1", "success", 1.5, 0.4, 7},
                 {3, "#888888", "dropped by the person (excluded)", 2.0, 1.0, 1},
                 {2, "#ff7f0e", "failure: other", 3.0, 1.2, 6},
                 {1, "#d62728", "failure: collision", 3.0, 1.4, 2}};
    for (const auto& k : kinds) {
      plot += fmt::format(
          ", \\\n  'offers.dat' using ($7=={0} ? ${1}-${3} : NaN):(${2}-${4}):(2*${3}):(2*${4}) "
          "with vectors nohead lw {7} lc rgb '{5}' title '{6}', \\\n"
          "  '' using ($7=={0} ? ${1} : NaN):{2} with points pt {9} ps {8} lw 2 lc rgb '{5}' "
          "notitle",
          k.outcome, h, v, h + 3, v + 3, k.colour, k.title, k.lw, k.ps, k.pt);
    }
    return plot + "\n";
  };
  std::string gp;
  gp += "# Generated by `baton campaign`: the offers over the workspace (the paper's Fig. 6).\n";
  gp += "set terminal pngcairo size 1800,640 enhanced font 'Sans,11'\n";
  gp +=
      "set output 'workspace.png'\nset size ratio -1\nset grid\nset key bottom left opaque font "
      "',9'\n";
  gp += "set parametric\nset trange [0:pi]\n";
  gp += fmt::format("set multiplot layout 1,3 title {} noenhanced\n", gnuplot_text(title));
  gp += "set xrange [-0.1:0.9]\nset yrange [-0.85:0.85]\n";
  gp += view("top view (from above)", 1, 2, "x_w [m] (forward)", "y_w [m] (+: robot's left)",
             "0.8*sin(t), 0.8*cos(t)");
  gp += "set xrange [-0.3:0.9]\nset yrange [-0.1:0.9]\n";
  gp += view("side view (from the robot's right)", 1, 3, "x_w [m] (forward)", "z_w [m] (up)",
             "0.8*sin(t/2), 0.8*cos(t/2)");
  gp += "set xrange [-0.85:0.85]\nset yrange [-0.1:0.9]\n";
  gp += view("front view (the person's, facing the robot)", 2, 3, "y_w [m] (+: robot's left)",
             "z_w [m] (up)", "0.8*cos(t), 0.8*sin(t)");
  gp += "unset multiplot\n";
  write_text(dir / "workspace.gp", gp);

  // The successful trials' handover times as bars sorted by length, each stacked by phase (reach,
  // closing, both holding, release detection): where the time goes.
  std::vector<const sim::TrialRow*> timed;
  for (const sim::TrialRow& r : rows) {
    if (r.success && r.handover_time_s && r.reach_time_s) timed.push_back(&r);
  }
  std::sort(timed.begin(), timed.end(), [](const sim::TrialRow* a, const sim::TrialRow* b) {
    return *a->handover_time_s < *b->handover_time_s;
  });
  std::string times;
  for (const sim::TrialRow* r : timed) {
    times += fmt::format("{} {} {} {} {}\n", r->index, r->reach_time_s.value_or(0.0),
                         r->closing_time_s.value_or(0.0), r->holding_time_s.value_or(0.0),
                         r->release_time_s.value_or(0.0));
  }
  write_text(dir / "handover_times.dat", times);
  double longest = 1.0;
  for (const sim::TrialRow* r : timed)
    longest = std::max(longest, *r->handover_time_s);
  std::string hist;
  hist +=
      "# Generated by `baton campaign`: the handover times of the successful trials by phase.\n";
  hist += "set terminal pngcairo size 1200,640 enhanced font 'Sans,11'\n";
  hist += "set output 'handover_times.png'\nset grid ytics\n";
  hist += "set style data histograms\nset style histogram rowstacked\n";
  hist += "set style fill solid 0.8 noborder\nset boxwidth 1.0 relative\n";
  hist += "set xlabel 'successful trials, sorted by handover time'\nset xtics format ''\n";
  hist += "set ylabel 'handover time [s] (last approach start -> retraction start)'\n";
  hist += fmt::format("set yrange [0:{}]\nset xrange [-0.5:{}]\nset key top left opaque\n",
                      1.3 * longest, static_cast<double>(timed.size()) - 0.5);
  // The paper's mean (§4.2: 2.87 s ± 0.98 s over 12 handovers) and this campaign's median.
  hist +=
      "set arrow 1 from graph 0, first 2.87 to graph 1, first 2.87 nohead front dt 2 lw 2 lc rgb "
      "'#d62728'\n"
      "set label 1 'paper: 2.87 ± 0.98 s (dashed)' at graph 0.2, graph 0.95 "
      "textcolor rgb '#d62728'\n";
  if (s.handover_time_s.count) {
    hist += fmt::format(
        "set arrow 2 from graph 0, first {0} to graph 1, first {0} nohead front lw 2 lc rgb "
        "'#2ca02c'\n"
        "set label 2 'median {0:.2f} s (line); medians of the phases: reach {1:.2f}, closing "
        "{2:.2f}, both holding {3:.2f}, release {4:.2f} s' at graph 0.2, graph 0.90 textcolor "
        "rgb '#2ca02c'\n",
        s.handover_time_s.median, s.reach_time_s.median, s.closing_time_s.median,
        s.holding_time_s.median, s.release_time_s.median);
  }
  hist += fmt::format("set title {} noenhanced\n", gnuplot_text(title));
  hist +=
      "plot 'handover_times.dat' using 2 lc rgb '#1f77b4' title 'reach', \\\n"
      "  '' using 3 lc rgb '#ff7f0e' title 'closing', \\\n"
      "  '' using 4 lc rgb '#2ca02c' title 'both holding', \\\n"
      "  '' using 5 lc rgb '#9467bd' title 'release'\n";
  write_text(dir / "handover_times.gp", hist);

  if (!run_gnuplot(dir, "workspace.gp", "workspace.png")) return;
  if (times.empty()) {
    fmt::print("no successful trial: no handover_times.png\n");
  } else {
    run_gnuplot(dir, "handover_times.gp", "handover_times.png");
  }
}

// Writes the outputs of a campaign (or a merge) and prints its table.
void report(const sim::CampaignInfo& info, const std::vector<sim::TrialRow>& rows,
            const sim::Shard& shard, const Eigen::VectorXd& q0, const std::filesystem::path& dir,
            bool figures) {
  const sim::CampaignSummary s = sim::write_campaign(dir, info, rows, shard);
  print_table(s, shard);
  fmt::print("\nwrote {}\nwrote {}\n", (dir / "trials.csv").string(),
             (dir / "summary.json").string());
  if (figures) plot(s, rows, q0, dir);
}

// --rerun LABEL: the trial of that label (or index) again, recording on, with the outputs of
// `baton simulate`.
int rerun(const model::RobotModel& robot, const sim::Protocol& protocol,
          const sim::CampaignOptions& run, const std::string& label,
          const std::filesystem::path& dir, bool figures) {
  std::size_t index = protocol.size();
  for (std::size_t i = 0; i < protocol.size() && index == protocol.size(); ++i) {
    if (protocol.offer(i).label == label) index = i;
  }
  if (index == protocol.size()) {
    throw Error("--rerun '" + label + "': no trial of that label in protocol " + protocol.name +
                " (" + std::to_string(protocol.size()) + " offers; labels as in trials.csv)");
  }
  fmt::print("baton campaign: re-running {} (trial {} of protocol {}, seed {})\n", label, index,
             protocol.name, run.seed);
  sim::Recorder recorder(dir / "trial.csv");
  const sim::TrialSummary s = sim::rerun_trial(robot, protocol, index, run, &recorder);
  recorder.close();
  return report_trial(s, recorder, dir, figures);
}

// --render-failures: every failed trial again, filmed: failures/<label>/film_strip.png.
void render_failures(const model::RobotModel& robot, const sim::Protocol& protocol,
                     const sim::CampaignOptions& run, const std::vector<sim::TrialRow>& rows,
                     const std::filesystem::path& dir) {
  std::size_t failed = 0;
  for (const sim::TrialRow& r : rows)
    failed += r.success ? 0 : 1;
  fmt::print("\nrendering the film strips of {} failed trial(s) into {}\n", failed,
             (dir / "failures").string());
  for (const sim::TrialRow& r : rows) {
    if (r.success) continue;
    std::string name = r.label;
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
    }
    fmt::print("{} ({}):\n", r.label, r.failure);
    sim::Trial trial(robot, sim::trial_spec(protocol.offer(r.index), run.seed, r.index),
                     run.parameters, run.world);
    run_filmed(trial, nullptr, dir / "failures" / name, true, false);
  }
}

}  // namespace

int campaign(const CampaignCommandOptions& o) {
  const std::uint64_t seed = o.common.seed.value_or(1);
  sim::Protocol protocol = sim::make_protocol(o.protocol, o.n, seed);
  if (o.n_given && !protocol.generate) protocol.truncate(o.n);  // the first N offers
  if (o.duration > 0.0) {
    protocol.modifiers.push_back(
        [duration = o.duration](sim::Offer& offer) { offer.scenario.duration = duration; });
  }
  sim::CampaignInfo info;
  info.protocol = protocol.name;
  info.seed = seed;
  info.offers = protocol.size();
  info.params = o.common.params.string();
  info.replay = o.replay.string();
  if (!o.replay.empty()) {
    expr::Frame transform;
    if (!o.replay_transform.empty()) {
      const std::vector<double>& v = o.replay_transform;
      if (v.size() != 3 && v.size() != 6) {
        throw Error("--replay-transform: expected X Y Z [ROLL PITCH YAW] ([m], [rad])");
      }
      transform.p = expr::Vector3(v[0], v[1], v[2]);
      if (v.size() == 6) transform.R = sim::rotation_from_rpy(v[3], v[4], v[5]);
    }
    sim::apply_replay(protocol, std::make_shared<const sim::MotionRecording>(
                                    sim::load_recording(o.replay, transform)));
  }
  sim::CampaignOptions run;
  run.seed = seed;
  run.jobs = o.jobs;
  run.shard = o.shard.empty() ? sim::Shard{} : sim::parse_shard(o.shard);
  run.parameters = skill_parameters(o.common, false);
  if (o.linear) {
    // The paper's reaching (§3.2): linear profile, the rotation about the rod's axis free, the
    // closest member of the symmetric family, no pre-grasp standoff; the gains stay.
    const handover::ReachingParameters paper = handover::ReachingParameters::paper();
    run.parameters.reaching.profile = paper.profile;
    run.parameters.reaching.weight_axis_rotation = paper.weight_axis_rotation;
    run.parameters.reaching.approach_cone = paper.approach_cone;
    run.parameters.reaching.standoff = paper.standoff;
  }
  if (o.bidirectional) run.parameters.robot_to_human = true;
  if (run.parameters.robot_to_human && !(o.duration > 0.0)) {
    // A bidirectional trial is two handovers (the robot gives the rod back): the protocol's
    // time limit is for one (docs/campaign.md, "Bidirectional").
    protocol.scale_duration(2.0);
  }
  const sim::WorldKind world = world_kind(o.common, protocol.world);
  if (o.render_failures && world != sim::WorldKind::mujoco) {
    throw Error(
        "--render-failures: rendering needs the physics world (--world mujoco, or "
        "`world: mujoco` in the protocol file)");
  }
  run.world = world_factory(world);
  info.world = std::string(sim::to_string(world));
  protocol.set_world(world);
  info.reaching = o.linear                                                       ? "paper (linear)"
                  : run.parameters.reaching.profile == handover::Profile::linear ? "linear"
                                                                                 : "minimum_jerk";
  info.bidirectional = run.parameters.robot_to_human;
  const std::filesystem::path out = output_folder(o.common, "out/campaign");
  const model::RobotModel robot = model::RobotModel::panda(models_dir());
  if (!o.rerun.empty()) return rerun(robot, protocol, run, o.rerun, out, o.common.figures);

  std::size_t in_shard = 0;
  for (std::size_t i = 0; i < protocol.size(); ++i)
    in_shard += run.shard.contains(i) ? 1 : 0;
  fmt::print("baton campaign: {} offers of protocol {}{}, {} worker(s), {} world\n", in_shard,
             info.protocol,
             run.shard.whole() ? std::string()
                               : fmt::format(" (shard {}/{} of {})", run.shard.index,
                                             run.shard.count, info.offers),
             o.jobs, info.world);
  std::fflush(stdout);
  Progress progress(in_shard);
  run.progress = [&progress](std::size_t done, std::size_t total) { progress(done, total); };
  const auto start = std::chrono::steady_clock::now();
  const std::vector<sim::TrialRow> rows = sim::run_campaign(robot, protocol, run);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fmt::print(
      "ran {} trials in {:.1f} s wall time ({:.1f} ms per trial per worker)\n", rows.size(), wall,
      rows.empty() ? 0.0
                   : 1e3 * wall * static_cast<double>(o.jobs) / static_cast<double>(rows.size()));
  const Eigen::VectorXd first_q0 =
      protocol.size() == 0 ? Eigen::VectorXd() : protocol.offer(0).scenario.q0;
  const Eigen::VectorXd q0 = first_q0.size() == 0 ? run.parameters.rest_configuration : first_q0;
  report(info, rows, run.shard, q0, out, o.common.figures);
  if (o.render_failures) render_failures(robot, protocol, run, rows, out);
  return kExitOk;
}

int campaign_merge(const std::vector<std::filesystem::path>& dirs, const CommonOptions& common) {
  const auto [info, rows] = sim::read_campaigns(dirs);
  const std::filesystem::path out = output_folder(common, "out/campaign");
  fmt::print("baton campaign merge: {} trials from {} folder(s)\n", rows.size(), dirs.size());
  report(info, rows, sim::Shard{}, handover::Parameters{}.rest_configuration, out, common.figures);
  return kExitOk;
}

}  // namespace baton::app
