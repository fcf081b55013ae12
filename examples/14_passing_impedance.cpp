// The passing phase (paper eq. 9–12): pose constraints and force admittance in conflict make an
// impedance. A person pushes on the held rod with a constant force; the hand settles at the
// deflection that the equivalent stiffness of eq. 13–15 predicts. Prints predicted and measured.
#include <cstdio>

#include "baton/control/controller.hpp"
#include "baton/handover/phases.hpp"

using namespace baton;

int main() {
  const auto panda = model::RobotModel::panda(BATON_MODELS_DIR);
  const expr::FrameExpr tool = panda.pose(model::kPandaToolLink);
  const handover::PassingParameters parameters;  // Table 1, C_f⁻¹ = diag(200, 70, 170) N/m

  task::TaskSpec spec(panda);
  spec.add_group("pass");
  handover::add_passing(spec, tool, parameters, "pass");
  control::Controller controller(spec);

  Eigen::VectorXd q = model::panda_ready_configuration();
  const expr::Frame held = panda.link_pose(model::kPandaToolLink, q);
  // F_meas is the force the robot exerts on the person, in {w} (docs/conventions.md §3): the person
  // pushes the rod towards the robot (−x) and down, so the robot exerts +x and +z on them.
  const expr::Vector3 f_meas(4.0, 0.0, 13.0);
  using In = handover::PassingInputs;
  controller.set_input(controller.input_vector(In::target_position), held.p);
  controller.set_input(controller.input_rotation(In::target_rotation), held.R);
  controller.set_input(controller.input_vector(In::force), f_meas);
  controller.set_input(controller.input_vector(In::moment), expr::Vector3::Zero());
  controller.set_input(controller.input_scalar(In::desired_share), 1.0);
  controller.reset();
  for (int step = 0; step < 20000; ++step) {
    controller.update(q, step * 1e-3);
    q += controller.command() * 1e-3;
  }
  const expr::Vector3 k = parameters.equivalent_stiffness_force();
  const expr::Vector3 predicted = -(f_meas - parameters.desired_force).cwiseQuotient(k);
  const expr::Vector3 measured = panda.link_pose(model::kPandaToolLink, q).p - held.p;
  std::printf("equivalent stiffness K_eq,f (eq. 15): %.0f %.0f %.0f N/m\n", k.x(), k.y(), k.z());
  std::printf("deflection after 20 s   predicted [mm]  measured [mm]\n");
  const char* axis[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    std::printf("  %s                     %13.3f  %13.3f\n", axis[i], 1e3 * predicted[i],
                1e3 * measured[i]);
  }
  return (predicted - measured).norm() < 1e-4 ? 0 : 1;  // within 0.1 mm
}
