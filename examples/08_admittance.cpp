// Tutorial step 8: model/measurement — a force admittance (paper eq. 11). A measurement row says
// how a measured error should change: J_model q̇ = −k · measured. With model = x_tf(q) and
// measured = C (F − F_des) the hand moves along x until the measured force equals F_des: pushing
// on a stiff wall (a spring of 2000 N/m at x = 0.55 m) with 5 N, it settles 2.5 mm into it.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "baton/control/controller.hpp"

using namespace baton;

int main() {
  const auto panda = model::RobotModel::panda(BATON_MODELS_DIR);
  const expr::FrameExpr tool = panda.pose(model::kPandaToolLink);
  constexpr double kWall = 0.55, kStiffness = 2000.0;          // [m], [N/m]
  constexpr double kDesired = 5.0, kCompliance = 1.0 / 400.0;  // [N], C [m/N]

  Eigen::VectorXd q = model::panda_ready_configuration();
  const expr::Vector3 start = panda.link_pose(model::kPandaToolLink, q).p;

  task::TaskSpec spec(panda);
  const expr::ScalarExpr force = expr::input_scalar("force");  // the robot's force on the wall [N]
  spec.add_measurement("push", expr::x(expr::origin(tool)), kCompliance * (force - kDesired),
                       {.gain = 10.0});
  // y and z held where they are; the orientation is left free (regularised).
  const expr::VectorExpr p = expr::origin(tool);
  spec.add_target("hold_y", expr::y(p), {.gain = 2.0}, start.y());
  spec.add_target("hold_z", expr::z(p), {.gain = 2.0}, start.z());
  control::Controller controller(spec);
  const expr::Input<double> force_in = controller.input_scalar("force");
  controller.reset();

  double f = 0.0;
  for (int step = 0; step <= 6000; ++step) {
    const double x = panda.link_pose(model::kPandaToolLink, q).p.x();
    f = kStiffness * std::max(0.0, x - kWall);  // the wrist sensor's reading
    controller.set_input(force_in, f);
    controller.update(q, step * 1e-3);
    q += controller.command() * 1e-3;
    if (step % 1000 == 0) std::printf("  t %.1f s: x = %.4f m, force %.2f N\n", step * 1e-3, x, f);
  }
  std::printf("settled at %.2f N (asked for %.2f N), %.2f mm into the wall (F_des/k_wall = %.2f)\n",
              f, kDesired, 1e3 * (panda.link_pose(model::kPandaToolLink, q).p.x() - kWall),
              1e3 * kDesired / kStiffness);
  return std::abs(f - kDesired) < 0.05 ? 0 : 1;
}
