// Tutorial step 1 (docs/tutorial.md): load a robot. A model is a URDF (kinematic tree, position
// and velocity limits, collision cylinders read as capsules) plus a small YAML file with what URDF
// cannot say: the acceleration and jerk limits of every actuated joint. Prints the joint table.
#include <cstdio>
#include <filesystem>

#include "baton/model/robot_model.hpp"

using namespace baton;

int main() {
  const std::filesystem::path dir = std::filesystem::path(BATON_MODELS_DIR) / "panda";
  const model::RobotModel panda =
      model::RobotModel::load(dir / "panda.urdf", dir / "panda_limits.yaml");

  std::printf("robot '%s': %d actuated joints, %d links below base '%s', %zu collision capsules\n",
              panda.name().c_str(), panda.num_joints(), panda.num_links(),
              panda.base_link().c_str(), panda.collision_capsules().size());
  std::printf("  %-13s %9s %9s %12s %14s %14s\n", "joint", "min [rad]", "max [rad]", "vel [rad/s]",
              "acc [rad/s^2]", "jerk [rad/s^3]");
  for (const model::Joint& j : panda.joints()) {
    std::printf("  %-13s %9.4f %9.4f %12.4f %14.1f %14.0f\n", j.name.c_str(), j.limits.lower,
                j.limits.upper, j.limits.velocity, j.limits.acceleration, j.limits.jerk);
  }
  // Every field is checked at load: a missing jerk limit, a NaN or a malformed URDF is a
  // baton::Error naming the file and the joint.
  return panda.num_joints() == 7 ? 0 : 1;
}
