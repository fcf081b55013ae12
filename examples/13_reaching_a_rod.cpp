// Reaching for a rod (paper eq. 5–8), with the skill's own phase builder: the Panda's grasp centre
// follows the paper's straight-line set point to a tilted rod; only the rotation about x and y of
// the rod frame is constrained, so the hand may approach from any direction around the rod's axis.
// Prints the distance and the alignment.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "baton/control/controller.hpp"
#include "baton/handover/phases.hpp"

using namespace baton;

int main() {
  const auto panda = model::RobotModel::panda(BATON_MODELS_DIR);
  const expr::FrameExpr tool = panda.pose(model::kPandaToolLink);

  task::TaskSpec spec(panda);
  spec.add_group("reach");
  handover::add_reaching(spec, tool, handover::ReachingParameters::paper(), "reach");
  control::Controller controller(spec);  // compiles once; update() never allocates

  Eigen::VectorXd q = model::panda_ready_configuration();
  const expr::Frame start = panda.link_pose(model::kPandaToolLink, q);
  expr::Frame rod;  // {obj}: on the rod's axis, z along it
  rod.p = {0.55, 0.25, 0.35};
  rod.R = Eigen::AngleAxisd(0.6, expr::Vector3(1, 0.5, 0).normalized()).toRotationMatrix();

  using In = handover::ReachingInputs;
  controller.set_input(controller.input_frame(In::start), start);
  controller.set_input(controller.input_frame(In::goal),
                       {handover::closest_symmetric_rotation(rod.R, start.R), rod.p});
  controller.set_input(controller.input_rotation(In::object), rod.R);
  controller.set_input(controller.input_scalar(In::t0), 0.0);
  controller.set_input(controller.input_scalar(In::duration), 1.5);
  controller.reset();

  std::printf("  t [s]   distance to rod [m]   angle between z_tf and rod axis [deg]   status\n");
  double distance = 0.0, angle = 0.0;
  for (int step = 0; step <= 3000; ++step) {
    const double t = step * 1e-3;
    const control::Status status = controller.update(q, t);
    q += controller.command() * 1e-3;  // a kinematic robot: ideal velocity tracking
    const expr::Frame tf = panda.link_pose(model::kPandaToolLink, q);
    distance = (tf.p - rod.p).norm();
    angle = std::acos(std::clamp(tf.R.col(2).dot(rod.R.col(2)), -1.0, 1.0));
    if (step % 250 == 0) {
      std::printf("  %5.2f   %19.4f   %38.2f   %s\n", t, distance, angle * 180 / std::numbers::pi,
                  control::to_string(status).data());
    }
  }
  return distance < 2e-3 && angle < 0.01 ? 0 : 1;
}
