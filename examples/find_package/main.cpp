// Loads the Panda shipped with an installed baton and prints its flange position at the ready pose.
#include <cstdio>

#include "baton/model/robot_model.hpp"

int main() {
  const auto panda = baton::model::RobotModel::panda(BATON_MODELS_DIR);
  Eigen::VectorXd q = baton::model::panda_ready_configuration();
  const auto flange = panda.link_pose("panda_link8", q);
  std::printf("flange at %.4f %.4f %.4f\n", flange.p.x(), flange.p.y(), flange.p.z());
  return 0;
}
