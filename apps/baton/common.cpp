// What the subcommands share: the parameter policy, the output folder, running gnuplot.

#include <fmt/format.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <string>
#include <string_view>

#include "baton/error.hpp"
#include "baton/sim/output_file.hpp"
#include "baton/sim/trial.hpp"
#include "baton/sim/world_factory.hpp"
#include "commands.hpp"
#include "common/shell_quote.hpp"
#ifdef BATON_HAVE_MUJOCO
#include "baton/sim/mujoco_render.hpp"
#include "baton/sim/mujoco_world.hpp"
#endif

namespace baton::app {

namespace {

// Whether the parameter file sets `robot_to_human` itself (it was read and checked already).
bool sets_robot_to_human(const std::filesystem::path& file) {
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    return root.IsMap() && root["robot_to_human"];
  } catch (const YAML::Exception&) {
    return false;
  }
}

}  // namespace

sim::WorldKind world_kind(const CommonOptions& common, sim::WorldKind input) {
  if (common.world.empty()) return input;
  const auto kind = sim::world_kind_from_string(common.world);
  if (!kind) throw Error("--world: '" + common.world + "' is not a world (kinematic or mujoco)");
  return *kind;
}

sim::WorldFactory world_factory(sim::WorldKind kind) {
  return sim::world_factory(kind, models_dir());
}

const sim::TrialSummary& run_filmed(sim::Trial& trial, sim::Recorder* recorder,
                                    const std::filesystem::path& dir, bool render, bool video) {
  if (!render) return trial.run(recorder);
  if (trial.world().name() != "mujoco") {
    throw Error(
        "--render: rendering needs the physics world (--world mujoco, or `world: mujoco` "
        "in the scenario); this trial runs in the " +
        std::string(trial.world().name()) + " world");
  }
#ifdef BATON_HAVE_MUJOCO
  sim::FilmOptions options;
  options.video = video;
  sim::TrialFilm film(dir, options);
  const auto t0 = std::chrono::steady_clock::now();
  film.capture(trial);
  while (trial.step(recorder))
    film.capture(trial);
  const sim::TrialSummary& s = trial.finish();
  const sim::FilmReport r = film.finish(trial);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print(
      "film: {} video frames and {} film strip frames: rendering {:.2f} s, encoding {:.2f} s, "
      "the trial itself {:.2f} s (wall)\n",
      r.frames, r.strip_frames, r.render_s, r.encode_s, wall - r.render_s - r.encode_s);
  if (!r.film_strip.empty()) fmt::print("wrote {}\n", r.film_strip.string());
  if (!r.video.empty()) fmt::print("wrote {}\n", r.video.string());
  fmt::print("\n");
  return s;
#else
  (void)dir;
  (void)video;
  throw Error("--render: this baton was built without MuJoCo");
#endif
}

handover::Parameters skill_parameters(const CommonOptions& common, bool default_robot_to_human) {
  handover::Parameters p;
  if (!common.params.empty()) {
    p = handover::load_parameters(common.params);
    if (sets_robot_to_human(common.params)) return p;
  }
  p.robot_to_human = default_robot_to_human;
  return p;
}

std::filesystem::path output_folder(const CommonOptions& common, const char* fallback) {
  std::filesystem::path dir = common.out.empty() ? std::filesystem::path(fallback) : common.out;
  sim::check_output_folder(dir);
  return dir;
}

std::string gnuplot_text(std::string_view text) {
  std::string quoted = "'";
  for (const char c : text) {
    if (c == '\'') {
      quoted += "''";
    } else if (c == '\n' || c == '\r') {
      quoted += ' ';
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

bool run_gnuplot(const std::filesystem::path& dir, const char* script, const char* png) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    fmt::print("gnuplot not found: no {} (install gnuplot-nox; the script is {})\n", png,
               (dir / script).string());
    return false;
  }
  const std::string command =
      fmt::format("cd {} && gnuplot {}", common::shell_quote(dir.string()), script);
  if (std::system(command.c_str()) != 0) {
    // Whole or absent: what a failed gnuplot may have left of the figure goes.
    std::error_code ec;
    std::filesystem::remove(dir / png, ec);
    fmt::print("gnuplot failed on {}: no {}\n", (dir / script).string(), png);
    return false;
  }
  fmt::print("wrote {}\n", (dir / png).string());
  return true;
}

double clock_read_overhead_ns() {
  using Clock = std::chrono::steady_clock;
  std::vector<double> samples(20001);
  for (double& s : samples) {
    const auto t0 = Clock::now();
    const auto t1 = Clock::now();
    s = std::chrono::duration<double, std::nano>(t1 - t0).count();
  }
  std::nth_element(samples.begin(),
                   samples.begin() + static_cast<std::ptrdiff_t>(samples.size() / 2),
                   samples.end());
  return samples[samples.size() / 2];
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace baton::app
