// Tutorial step 6: a moving target and feed-forward. When the target is an expression of the time
// variable t, the controller differentiates it too and adds −∂e/∂t to the row (eq. 3): the hand
// tracks a circle with a tiny lag. The same circle fed as an input channel each cycle has no
// known time derivative, so the first-order dynamics lag behind by about v/k.
#include <cmath>
#include <cstdio>
#include <numbers>

#include "baton/control/controller.hpp"

using namespace baton;

namespace {

constexpr double kRadius = 0.08, kOmega = 2.0;  // [m], [rad/s]: 0.16 m/s around the circle
const expr::Vector3 kCentre(0.45, 0.0, 0.40);

expr::Vector3 circle(double t) {
  return kCentre + kRadius * expr::Vector3(std::cos(kOmega * t), std::sin(kOmega * t), 0.0);
}

// Mean tracking error over the second lap [m].
double track(bool feed_forward) {
  const auto panda = model::RobotModel::panda(BATON_MODELS_DIR);
  const expr::FrameExpr tool = panda.pose(model::kPandaToolLink);
  task::TaskSpec spec(panda);
  expr::VectorExpr target;
  if (feed_forward) {
    const expr::ScalarExpr angle = kOmega * spec.time();
    target =
        expr::constant(kCentre) + kRadius * expr::vector(expr::cos(angle), expr::sin(angle), 0.0);
  } else {
    target = expr::input_vector("target");
  }
  spec.add_target("follow", expr::origin(tool) - target, {.gain = 5.0});
  control::Controller controller(spec);
  Eigen::VectorXd q = model::panda_ready_configuration();
  controller.reset();
  const double lap = 2 * std::numbers::pi / kOmega;
  double sum = 0.0;
  int n = 0;
  for (int step = 0; step * 1e-3 < 2 * lap; ++step) {
    const double t = step * 1e-3;
    if (!feed_forward) controller.set_input(controller.input_vector("target"), circle(t));
    controller.update(q, t);
    q += controller.command() * 1e-3;
    if (t > lap) {
      sum += (panda.link_pose(model::kPandaToolLink, q).p - circle(t + 1e-3)).norm();
      ++n;
    }
  }
  return sum / n;
}

}  // namespace

int main() {
  const double with = track(true), without = track(false);
  std::printf(
      "mean tracking error on the second lap: %.2f mm with feed-forward (t in the "
      "expression), %.2f mm without (an input channel)\n",
      1e3 * with, 1e3 * without);
  std::printf("first-order lag predicted without feed-forward: v/k = %.1f mm\n",
              1e3 * kRadius * kOmega / 5.0);
  return with < 0.1 * without ? 0 : 1;
}
