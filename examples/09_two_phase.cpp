// Tutorial step 9: monitors and groups — a two-phase skill. Constraints and monitors belong to
// groups that are switched at run time. Phase "approach" brings the hand 10 cm above a point; its
// monitor raises an event when the hand is within 5 mm; the application then switches to phase
// "descend". This is how the handover skill's phases are built (docs/handover.md).
#include <cstdio>

#include "baton/control/controller.hpp"

using namespace baton;

int main() {
  const auto panda = model::RobotModel::panda(BATON_MODELS_DIR);
  const expr::VectorExpr p = expr::origin(panda.pose(model::kPandaToolLink));
  const expr::Vector3 point(0.5, 0.2, 0.2), above = point + expr::Vector3(0, 0, 0.1);

  task::TaskSpec spec(panda);
  spec.add_group("approach", true);
  spec.add_group("descend", false);
  spec.add_target("above", p - expr::constant(above), {.gain = 2.0, .group = "approach"});
  spec.add_monitor("arrived", expr::norm(p - expr::constant(above)), 0.005, task::Crossing::falling,
                   "approach");
  spec.add_target("down", p - expr::constant(point), {.gain = 2.0, .group = "descend"});
  control::Controller controller(spec);
  const int approach = controller.group("approach"), descend = controller.group("descend");
  const int arrived = controller.monitor("arrived");

  Eigen::VectorXd q = model::panda_ready_configuration();
  controller.reset();
  int events = 0;
  for (int step = 0; step <= 6000; ++step) {
    const double t = step * 1e-3;
    controller.update(q, t);
    q += controller.command() * 1e-3;
    for (const int e : controller.diagnostics().events) {
      if (e != arrived) continue;
      ++events;
      std::printf("t %.3f s: '%s' fired, switching approach -> descend\n", t,
                  spec.monitors()[static_cast<std::size_t>(e)].name.c_str());
      controller.set_group_active(approach, false);
      controller.set_group_active(descend, true);
    }
  }
  const double d = (panda.link_pose(model::kPandaToolLink, q).p - point).norm();
  std::printf("after 6 s: %.2e m from the point, %d event(s)\n", d, events);
  return events == 1 && d < 1e-3 ? 0 : 1;
}
