// What the subcommands share: the parameter policy, the output folder, running gnuplot.

#include <fmt/format.h>

#include <yaml-cpp/yaml.h>

#include <cstdlib>

#include "baton/error.hpp"
#include "baton/sim/output_file.hpp"
#include "commands.hpp"
#ifdef BATON_HAVE_MUJOCO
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

sim::WorldFactory world_factory(const CommonOptions& common) {
  if (common.world == "kinematic") return sim::kinematic_world_factory();
  if (common.world == "mujoco") {
#ifdef BATON_HAVE_MUJOCO
    return sim::mujoco_world_factory(models_dir() / "panda" / "panda.urdf");
#else
    throw Error(
        "--world mujoco: this baton was built without MuJoCo (install libmujoco-dev with "
        "scripts/install-deps, then rebuild)");
#endif
  }
  throw Error("--world: '" + common.world + "' is not a world (kinematic or mujoco)");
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

bool run_gnuplot(const std::filesystem::path& dir, const char* script, const char* png) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    fmt::print("gnuplot not found: no {} (install gnuplot-nox; the script is {})\n", png,
               (dir / script).string());
    return false;
  }
  const std::string command = fmt::format("cd '{}' && gnuplot {}", dir.string(), script);
  if (std::system(command.c_str()) != 0) {
    fmt::print("gnuplot failed on {}\n", (dir / script).string());
    return false;
  }
  fmt::print("wrote {}\n", (dir / png).string());
  return true;
}

}  // namespace baton::app
