// Tutorial step 4: a hard bound. Soft constraints trade off through their slack weights (eq. 4a);
// a hard one has no slack. Here the goal lies below a 0.25 m plane (a table), and a hard bounds
// row z_tf ≥ 0.25 keeps the hand above it: the soft position target gets as close as the bound
// lets it. A bounds row acts only near its bound: −k (z − 0.25) ≤ ż.
#include <algorithm>
#include <cstdio>

#include "baton/control/controller.hpp"

using namespace baton;

int main() {
  const auto panda = model::RobotModel::panda(BATON_MODELS_DIR);
  const expr::FrameExpr tool = panda.pose(model::kPandaToolLink);
  const expr::Vector3 goal(0.45, 0.1, 0.10);  // below the plane [m]
  constexpr double kPlane = 0.25;             // [m]

  task::TaskSpec spec(panda);
  spec.add_target("position", expr::origin(tool) - expr::constant(goal), {.gain = 2.0});
  spec.add_bounds("above_table", expr::z(expr::origin(tool)), kPlane, task::kUnbounded,
                  {.gain = 5.0, .hard = true});
  control::Controller controller(spec);
  Eigen::VectorXd q = model::panda_ready_configuration();
  controller.reset();

  double lowest = 1e9;
  for (int step = 0; step <= 5000; ++step) {
    controller.update(q, step * 1e-3);
    q += controller.command() * 1e-3;
    lowest = std::min(lowest, panda.link_pose(model::kPandaToolLink, q).p.z());
  }
  const expr::Vector3 p = panda.link_pose(model::kPandaToolLink, q).p;
  std::printf("goal (%.2f, %.2f, %.2f) m, plane z = %.2f m\n", goal.x(), goal.y(), goal.z(),
              kPlane);
  std::printf("after 5 s the hand is at (%.4f, %.4f, %.4f) m; lowest z on the way %.4f m\n", p.x(),
              p.y(), p.z(), lowest);
  const bool reached_xy = (p.head<2>() - goal.head<2>()).norm() < 2e-3;
  return lowest >= kPlane - 1e-4 && reached_xy ? 0 : 1;
}
