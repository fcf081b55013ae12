// Tutorial step 12: your own robot. Nothing in baton's controller is specific to the Panda: any
// URDF with a limits file works. models/ur5e/ is a 6-DOF arm written from the UR5e's published DH
// parameters (docs/tutorial.md shows how the URDF follows from the DH table). Checks the forward
// kinematics at q = 0 against the DH product, then runs step 3's reach on it: the same spec code,
// another robot.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "baton/control/controller.hpp"

using namespace baton;

int main() {
  const std::filesystem::path dir = std::filesystem::path(BATON_MODELS_DIR) / "ur5e";
  const auto arm = model::RobotModel::load(dir / "ur5e.urdf", dir / "ur5e_limits.yaml");

  // At q = 0 the DH product puts tool0 at (a2 + a3, −(d4 + d6), d1 − d5).
  const expr::Vector3 zero = arm.link_pose("tool0", Eigen::VectorXd::Zero(6)).p;
  const expr::Vector3 dh(-0.425 - 0.3922, -(0.1333 + 0.0996), 0.1625 - 0.0997);
  std::printf("%s: %d joints; tool0 at q = 0: (%.4f, %.4f, %.4f) m, DH: (%.4f, %.4f, %.4f) m\n",
              arm.name().c_str(), arm.num_joints(), zero.x(), zero.y(), zero.z(), dh.x(), dh.y(),
              dh.z());

  task::TaskSpec spec(arm);
  const expr::VectorExpr goal = expr::input_vector("goal");
  spec.add_target("position", expr::origin(arm.pose("tool0")) - goal, {.gain = 2.0});
  control::Controller controller(spec);
  const expr::Vector3 target(0.35, 0.25, 0.45);
  controller.set_input(controller.input_vector("goal"), target);

  const double pi = std::numbers::pi;
  Eigen::VectorXd q(6);
  q << 0, -pi / 2, pi / 2, -pi / 2, -pi / 2, 0;  // elbow up, tool pointing down
  controller.reset();
  for (int step = 0; step <= 4000; ++step) {
    controller.update(q, step * 1e-3);
    q += controller.command() * 1e-3;
  }
  const double distance = (arm.link_pose("tool0", q).p - target).norm();
  std::printf("reach on the 6-DOF arm: %.2e m from the goal after 4 s (status %s)\n", distance,
              control::to_string(controller.diagnostics().status).data());
  return (zero - dh).norm() < 1e-9 && distance < 1e-3 ? 0 : 1;
}
