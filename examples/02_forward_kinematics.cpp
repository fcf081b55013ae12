// Tutorial step 2: forward kinematics, as numbers and as expressions. A link's pose is also an
// expression of the joint variables; compiled into a Plan it gives the pose AND its exact
// Jacobian (algorithmic differentiation, paper §3.1) in one allocation-free sweep. Prints the
// flange at the ready pose and checks the Jacobian against finite differences.
#include <cstdio>
#include <vector>

#include "baton/expr/plan.hpp"
#include "baton/model/robot_model.hpp"

using namespace baton;

int main() {
  const auto panda = model::RobotModel::panda(BATON_MODELS_DIR);
  const Eigen::VectorXd q = model::panda_ready_configuration();

  // Numbers: every link's pose in {w} (the base frame) at q.
  std::vector<expr::Frame> poses(static_cast<std::size_t>(panda.num_links()));
  panda.forward_kinematics(q, poses);
  const expr::Vector3 flange = poses[static_cast<std::size_t>(panda.link_index("panda_link8"))].p;
  std::printf("flange at the ready pose: (%.4f, %.4f, %.4f) m in {w}\n", flange.x(), flange.y(),
              flange.z());

  // Expressions: the tool frame {tf} as a function of q, compiled once.
  expr::PlanBuilder builder(panda.joint_variables());
  const expr::Output<expr::Frame> tool = builder.add(panda.pose(model::kPandaToolLink));
  expr::Plan plan = builder.compile();
  plan.set_variables(q);
  plan.evaluate();  // noexcept, no allocation: this is what runs at 1 kHz
  const Eigen::MatrixXd J = plan.jacobian(tool);  // 6 × 7: rows 0–2 ∂p/∂q, rows 3–5 ω

  // The position rows against central differences.
  double worst = 0.0;
  for (int j = 0; j < panda.num_joints(); ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp[j] += 1e-6;
    qm[j] -= 1e-6;
    const expr::Vector3 d = (panda.link_pose(model::kPandaToolLink, qp).p -
                             panda.link_pose(model::kPandaToolLink, qm).p) /
                            2e-6;
    worst = std::max(worst, (d - J.block<3, 1>(0, j)).cwiseAbs().maxCoeff());
  }
  const expr::Vector3 p = plan.value(tool).p;
  std::printf(
      "grasp centre {tf}: (%.4f, %.4f, %.4f) m; Jacobian 6x%d, position rows match "
      "finite differences to %.1e\n",
      p.x(), p.y(), p.z(), static_cast<int>(J.cols()), worst);
  return worst < 1e-6 ? 0 : 1;
}
