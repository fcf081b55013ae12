#include "fingers.hpp"

#include <cmath>
#include <limits>

namespace baton::sim {

double palm_front(const model::RobotModel& model) {
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(model.num_joints());
  const model::RobotDescription& description = model.description();
  const Frame hand = model.link_pose(description.hand, q0);
  const Frame tf = model.link_pose(description.tool, q0);
  double front = -std::numeric_limits<double>::infinity();
  for (const auto& c : model.collision_capsules()) {
    if (c.link != description.hand) continue;
    for (const Vector3& e : {c.a, c.b}) {
      const Vector3 local = tf.R.transpose() * (hand.R * e + hand.p - tf.p);
      front = std::max(front, local.x() + c.radius);
    }
  }
  return std::isfinite(front) ? front : 0.0;
}

double finger_x(const model::RobotModel& model, double rod_radius) {
  return palm_front(model) + rod_radius + FingerGeometry::wrap;
}

std::array<WorldCapsule, 2> finger_capsules(const Frame& tool, double x, double y) noexcept {
  std::array<WorldCapsule, 2> fingers;
  for (int side = 0; side < 2; ++side) {
    const Vector3 centre = tool.p + tool.R * Vector3(x, side == 0 ? y : -y, 0.0);
    const Vector3 half = FingerGeometry::half_length * tool.R.col(2);
    fingers[static_cast<std::size_t>(side)] = {centre - half, centre + half,
                                               FingerGeometry::radius};
  }
  return fingers;
}

}  // namespace baton::sim
