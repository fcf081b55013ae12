// Tutorial step 3: reach a point. A behaviour is a task function e(q, t) → 0 with first-order
// dynamics de/dt = −k e (paper eq. 1–3): here e = p_tf(q) − goal, three rows, k = 2 1/s. The
// controller solves one QP per cycle (eq. 4) for the joint velocities within the joint limits.
#include <cstdio>

#include "baton/control/controller.hpp"

using namespace baton;

int main() {
  const auto panda = model::RobotModel::panda(BATON_MODELS_DIR);
  const expr::FrameExpr tool = panda.pose(model::kPandaToolLink);

  task::TaskSpec spec(panda);
  const expr::VectorExpr goal = expr::input_vector("goal");  // an input channel, set per cycle
  spec.add_target("position", expr::origin(tool) - goal, {.gain = 2.0});
  control::Controller controller(spec);  // compiles once (allocates); update() never does

  const expr::Vector3 target(0.5, -0.2, 0.3);  // [m] in {w}
  controller.set_input(controller.input_vector("goal"), target);
  Eigen::VectorXd q = model::panda_ready_configuration();
  controller.reset();  // the robot is at rest

  std::printf("  t [s]   distance [m]   status\n");
  double distance = 0.0;
  for (int step = 0; step <= 4000; ++step) {
    const control::Status status = controller.update(q, step * 1e-3);
    q += controller.command() * 1e-3;  // a kinematic robot: ideal velocity tracking
    distance = (panda.link_pose(model::kPandaToolLink, q).p - target).norm();
    if (step % 500 == 0) {
      std::printf("  %5.2f   %12.5f   %s\n", step * 1e-3, distance,
                  control::to_string(status).data());
    }
  }
  // First-order dynamics: the distance shrinks like exp(−k t) until the joint limits' velocity,
  // acceleration and jerk bounds (always in the QP) shape the start.
  std::printf("after 4 s: %.2e m from the goal\n", distance);
  return distance < 1e-3 ? 0 : 1;
}
