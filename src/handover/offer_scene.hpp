#pragma once
// Private to the library (src/, not installed). The grasp choice's scene of a reference offer, as
// the tests and bench/bench_handover_grasp_choice.cpp evaluate it.

#include <Eigen/Geometry>

#include "baton/handover/grasp_choice.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/handover/phases.hpp"
#include "baton/model/robot_model.hpp"

namespace baton::handover {

/// A rod offered with its grasp {obj} at `p` along `axis` in {w} [m] (x of {obj} away from the
/// base's axis), the person's hand at its held end (the default parameters' grip segment) and the
/// person beyond the offer from the base; the robot at q, its tool the Panda's grasp centre.
inline GraspScene offer_scene(const model::RobotModel& panda, const Eigen::VectorXd& q,
                              const expr::Vector3& p, expr::Vector3 axis) {
  using expr::Vector3;
  const Parameters params;
  const AvoidanceParameters& a = params.avoidance;
  axis.normalize();
  GraspScene s;
  const Vector3 radial = Vector3(p.x(), p.y(), 0.0).normalized();
  const Vector3 x = (radial - axis * axis.dot(radial)).normalized();
  s.object.R.col(0) = x;
  s.object.R.col(1) = axis.cross(x);
  s.object.R.col(2) = axis;
  s.object.p = p;
  s.tool = panda.link_pose("panda_grasp_centre", q);
  s.depth = params.reach_contact_depth;
  s.standoff = params.reaching.standoff;
  s.rod_a = p - a.grip_far * axis;
  s.rod_b = p + a.rod_top * axis;
  s.rod_radius = a.rod_radius;
  s.hand_a = p - a.grip_near * axis;
  s.hand_b = p - a.grip_far * axis;
  s.hand_radius = a.person_hand_radius;
  s.person_direction = true;
  s.towards_person = p + Vector3(p.x(), p.y(), 0.0);
  s.preferred = closest_symmetric_rotation(s.object.R, s.tool.R, Vector3(p - s.tool.p),
                                           params.reaching.approach_cone);
  return s;
}

}  // namespace baton::handover
