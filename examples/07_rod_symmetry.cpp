// Tutorial step 7: feature variables and symmetry (the rod). A rod can be grasped anywhere around
// its axis: every R_obj · Rz(φ) is as good as R_obj. Declaring φ a feature variable lets the QP
// solve for it together with q̇ (paper §3.1), so the hand turns only as much as it must. Compared
// with the same reach at φ fixed to 0; prints how far the hand turned in each.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "baton/control/controller.hpp"

using namespace baton;

namespace {

struct Result {
  double turned = 0.0;    // rotation of the hand from start to end [rad]
  double misalign = 0.0;  // angle between the hand's z and the rod's axis at the end [rad]
  double distance = 0.0;  // [m]
  double phi = 0.0;       // the chosen grasp angle about the rod's axis [rad]
};

Result reach(bool free_phi) {
  const auto panda = model::RobotModel::panda(BATON_MODELS_DIR);
  const expr::FrameExpr tool = panda.pose(model::kPandaToolLink);
  expr::Frame rod;  // {obj}: a point on the rod's axis, z along the axis
  rod.p = {0.5, 0.15, 0.35};
  rod.R = Eigen::AngleAxisd(2.5, expr::Vector3::UnitZ()).toRotationMatrix() *
          Eigen::AngleAxisd(std::numbers::pi, expr::Vector3::UnitX()).toRotationMatrix();

  task::TaskSpec spec(panda);
  const expr::ScalarExpr phi = free_phi ? spec.add_feature("phi", 1e-3) : expr::constant(0.0);
  const expr::RotationExpr goal = expr::constant_rotation(rod.R) * expr::rot_z(phi);
  spec.add_target("position", expr::origin(tool) - expr::constant(rod.p), {.gain = 2.0});
  spec.add_target("orientation", expr::log(expr::inverse(goal) * expr::rotation(tool)),
                  {.gain = 2.0});
  control::Controller controller(spec);
  Eigen::VectorXd q = model::panda_ready_configuration();
  const expr::Matrix3 start = panda.link_pose(model::kPandaToolLink, q).R;
  controller.reset();
  for (int step = 0; step <= 5000; ++step) {
    controller.update(q, step * 1e-3);
    q += controller.command() * 1e-3;
  }
  const expr::Frame end = panda.link_pose(model::kPandaToolLink, q);
  Result r;
  r.turned = Eigen::AngleAxisd(start.transpose() * end.R).angle();
  r.misalign = std::acos(std::clamp(end.R.col(2).dot(rod.R.col(2)), -1.0, 1.0));
  r.distance = (end.p - rod.p).norm();
  if (free_phi) r.phi = controller.feature_values()[0];
  return r;
}

}  // namespace

int main() {
  const Result fixed = reach(false), free = reach(true);
  const double deg = 180 / std::numbers::pi;
  std::printf("phi fixed at 0: the hand turned %.1f deg (z misaligned %.2f deg, %.1f mm away)\n",
              fixed.turned * deg, fixed.misalign * deg, 1e3 * fixed.distance);
  std::printf(
      "phi a feature : the hand turned %.1f deg (z misaligned %.2f deg, %.1f mm away), "
      "chosen phi = %.1f deg\n",
      free.turned * deg, free.misalign * deg, 1e3 * free.distance, free.phi * deg);
  const bool ok = free.misalign < 1e-2 && free.distance < 2e-3 && free.turned < fixed.turned;
  return ok ? 0 : 1;
}
