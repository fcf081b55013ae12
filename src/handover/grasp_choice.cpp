#include "baton/handover/grasp_choice.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "baton/error.hpp"
#include "baton/expr/geometry.hpp"

namespace baton::handover {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kResidualPosition = 0.02;  // [m] a solve's position error worth one unit
constexpr double kResidualRotation = 0.2;   // [rad] a solve's rotation error worth one unit
constexpr double kMaxStep = 0.4;            // [rad] largest joint step of one solve iteration

expr::Matrix3 rot_z(double theta) {
  return Eigen::AngleAxisd(theta, expr::Vector3::UnitZ()).toRotationMatrix();
}
// R turned by π about its own x axis (R · Rx(π)).
expr::Matrix3 flipped(const expr::Matrix3& R) {
  expr::Matrix3 F = R;
  F.col(1) = -R.col(1);
  F.col(2) = -R.col(2);
  return F;
}
// The rotation vector of R (axis · angle, angle in [0, π]).
expr::Vector3 rotation_vector(const expr::Matrix3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}
// How far a capsule (a–b, r) comes within `clearance` of another (c–d, s), as a share of it [0,
// ...).
double intrusion(const expr::Vector3& a, const expr::Vector3& b, double r, const expr::Vector3& c,
                 const expr::Vector3& d, double s, double clearance) {
  const double gap = expr::closest_segments(a, b, c, d).distance - r - s;
  return std::max(0.0, clearance - gap) / clearance;
}

void check(std::string_view source, const std::string& key, double v, double lo, bool closed,
           double hi) {
  if (std::isfinite(v) && (closed ? v >= lo : v > lo) && v <= hi) return;
  std::ostringstream out;
  out << source << ": key 'grasp_choice." << key << "' must be in " << (closed ? '[' : '(') << lo
      << ", " << hi << "] (got " << v << ")";
  throw Error(out.str());
}

}  // namespace

void GraspChoiceParameters::validate(std::string_view source) const {
  check(source, "members", members, 1, true, 15);
  check(source, "spread", spread, 0.0, true, kPi);
  check(source, "ik_iterations", ik_iterations, 1, true, 50);
  check(source, "ik_damping", ik_damping, 0.0, false, 1.0);
  check(source, "limit_margin", limit_margin, 0.0, false, 1.5);
  check(source, "clearance", clearance, 0.0, false, 0.5);
  check(source, "path_clearance", path_clearance, 0.0, false, 0.5);
  check(source, "weight_reach", weight_reach, 0.0, true, 1e3);
  check(source, "weight_limit", weight_limit, 0.0, true, 1e3);
  check(source, "weight_person", weight_person, 0.0, true, 1e3);
  check(source, "weight_rod", weight_rod, 0.0, true, 1e3);
  check(source, "weight_path", weight_path, 0.0, true, 1e3);
  check(source, "weight_side", weight_side, 0.0, true, 1e3);
  check(source, "weight_rotation", weight_rotation, 0.0, true, 1e3);
  check(source, "hysteresis", hysteresis, 0.0, true, 1e3);
  check(source, "replan_distance", replan_distance, 0.0, false, 1.0);
  check(source, "replan_angle", replan_angle, 0.0, false, kPi);
}

GraspChooser::GraspChooser(const model::RobotModel& robot, int tool_link,
                           const GraspChoiceParameters& p)
    : robot_(&robot), tool_link_(tool_link), p_(p), n_(robot.num_joints()) {
  p_.validate("grasp_choice");
  if (n_ < 1 || n_ > kMaxJoints) {
    throw Error("grasp_choice: the robot has " + std::to_string(n_) + " joints (at most " +
                std::to_string(kMaxJoints) + ")");
  }
  lower_ = robot.position_lower();
  upper_ = robot.position_upper();
  q_.resize(n_);
  dq_.resize(n_);
  J_.resize(6, n_);
  for (const model::Joint& j : robot.joints())
    joint_links_.push_back(robot.link_index(j.child_link));
  poses_.resize(static_cast<std::size_t>(robot.num_links()));
  std::string hand, fingers;
  if (robot.has_description()) {
    hand = robot.description().hand;
    fingers = robot.description().fingers;
  }
  for (const model::Capsule& c : robot.collision_capsules()) {
    if (!fingers.empty() && c.link == fingers) continue;  // they wrap the rod (no rows either)
    capsules_.push_back({robot.link_index(c.link), c.a, c.b, c.radius, c.link == hand});
  }
  candidates_.resize(static_cast<std::size_t>(2 * p_.members));
}

void GraspChooser::reset() noexcept {
  has_choice_ = false;
}

// Damped least squares from q0 towards the tool at `goal`, the joints but the last kept within
// their limits (the last is left free: the flipped hand shifts it by π); the solution in q_, the
// residual (|e_p| / 2 cm + |e_R| / 0.2 rad) returned.
double GraspChooser::solve(const expr::Frame& goal,
                           const Eigen::Ref<const Eigen::VectorXd>& q0) noexcept {
  q_ = q0;
  auto& J = J_;
  Eigen::Matrix<double, 6, 1> e;
  const double lambda2 = p_.ik_damping * p_.ik_damping;
  const auto& joints = robot_->joints();
  for (int it = 0;; ++it) {
    robot_->forward_kinematics(q_, poses_);
    const expr::Frame& tool = poses_[static_cast<std::size_t>(tool_link_)];
    e.head<3>() = goal.p - tool.p;
    e.tail<3>() = rotation_vector(goal.R * tool.R.transpose());
    if (it == p_.ik_iterations) break;
    for (int i = 0; i < n_; ++i) {
      const expr::Frame& frame = poses_[static_cast<std::size_t>(joint_links_[i])];
      const expr::Vector3 axis = frame.R * joints[static_cast<std::size_t>(i)].axis;
      if (joints[static_cast<std::size_t>(i)].type == model::JointType::prismatic) {
        J.col(i) << axis, expr::Vector3::Zero();
      } else {
        J.col(i) << axis.cross(tool.p - frame.p), axis;
      }
    }
    Eigen::Matrix<double, 6, 6> A;
    A.noalias() = J * J.transpose();
    A.diagonal().array() += lambda2;
    const Eigen::Matrix<double, 6, 1> y = A.ldlt().solve(e);
    dq_.noalias() = J.transpose() * y;
    const double largest = dq_.cwiseAbs().maxCoeff();
    if (largest > kMaxStep) dq_ *= kMaxStep / largest;
    q_ += dq_;
    for (int i = 0; i + 1 < n_; ++i)
      q_[i] = std::clamp(q_[i], lower_[i], upper_[i]);
  }
  return e.head<3>().norm() / kResidualPosition + e.tail<3>().norm() / kResidualRotation;
}

double GraspChooser::limit_term(const Eigen::VectorXd& q) const noexcept {
  double sum = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double margin = std::min(q[i] - lower_[i], upper_[i] - q[i]);
    const double shortfall = std::max(0.0, p_.limit_margin - margin) / p_.limit_margin;
    sum += shortfall * shortfall;
  }
  return sum;
}

// The clearance, side and rotation terms of a candidate whose solution's links are in poses_.
void GraspChooser::score(GraspCandidate& c, const GraspScene& s, const expr::Matrix3& R,
                         const Eigen::Ref<const Eigen::VectorXd>& q0) noexcept {
  const expr::Vector3 a = R.col(0);  // the approach direction
  const expr::Vector3 back = -s.standoff * a;
  double person = 0.0, rod = 0.0;
  for (const LinkCapsule& k : capsules_) {
    const expr::Frame& f = poses_[static_cast<std::size_t>(k.link)];
    const expr::Vector3 ka = f.p + f.R * k.a, kb = f.p + f.R * k.b;
    double worst = intrusion(ka, kb, k.radius, s.hand_a, s.hand_b, s.hand_radius, p_.clearance);
    if (s.forearm) {
      worst = std::max(worst, intrusion(ka, kb, k.radius, s.forearm_a, s.forearm_b,
                                        s.forearm_radius, p_.clearance));
    }
    if (k.hand) {  // and at the pre-grasp point, before the final approach
      worst = std::max(worst, intrusion(ka + back, kb + back, k.radius, s.hand_a, s.hand_b,
                                        s.hand_radius, p_.clearance));
    } else {
      rod =
          std::max(rod, intrusion(ka, kb, k.radius, s.rod_a, s.rod_b, s.rod_radius, p_.clearance));
    }
    person = std::max(person, worst);
  }
  const expr::Vector3 pregrasp = s.object.p + s.depth * a + back;
  const double path =
      intrusion(s.tool.p, pregrasp, 0.0, s.rod_a, s.rod_b, s.rod_radius, p_.path_clearance);
  double side = 0.0;
  if (s.person_direction) {
    const expr::Vector3 axis = s.object.R.col(2);
    expr::Vector3 u = s.towards_person - s.object.p;
    u -= axis * axis.dot(u);
    if (u.norm() > 1e-6) side = 0.5 * (1.0 - a.dot(u.normalized()));
  }
  c.person = p_.weight_person * person * person;
  c.rod = p_.weight_rod * rod * rod;
  c.path = p_.weight_path * path * path;
  c.side = p_.weight_side * side;
  // The hand's turn as the joints make it: the largest joint travel from q0 to the solution (the
  // flipped hand's last joint turns by up to π more or less than the member's).
  c.rotation = p_.weight_rotation * (q_ - q0).cwiseAbs().maxCoeff() / kPi;
  c.cost = c.reach + c.limit + c.person + c.rod + c.path + c.side + c.rotation;
}

const GraspCandidate& GraspChooser::evaluate(const GraspScene& s,
                                             const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  const expr::Matrix3& R_obj = s.object.R;
  // The members: the preferred one's angle and `members` − 1 more spread evenly over ±spread.
  const expr::Vector3 preferred = s.preferred.col(0);
  const double preferred_angle =
      std::atan2(preferred.dot(R_obj.col(1)), preferred.dot(R_obj.col(0)));
  const int half = (p_.members - 1) / 2;
  const int last = n_ - 1;
  std::size_t best = 0;
  for (int k = 0; k < p_.members; ++k) {
    // 0, +1, −1, +2, −2, ... steps of spread / half from the preferred angle.
    const int step = (k + 1) / 2 * (k % 2 == 1 ? 1 : -1);
    const double angle = preferred_angle + (half > 0 ? p_.spread * step / half : 0.0);
    const expr::Matrix3 R = R_obj * rot_z(angle);
    const expr::Frame goal{R, s.object.p + s.depth * R.col(0)};
    const double residual = solve(goal, q);
    // The hand turned by π about its approach axis: the last joint turned by π (the shift nearer
    // where it is now), the other joints as solved.
    const double q_last = q_[last];
    for (int f = 0; f < 2; ++f) {
      GraspCandidate& c = candidates_[static_cast<std::size_t>(2 * k + f)];
      c.angle = angle;
      c.flipped = f == 1;
      if (f == 1) {
        const double up = q_last + kPi, down = q_last - kPi;
        q_[last] = std::abs(up - q[last]) < std::abs(down - q[last]) ? up : down;
        robot_->forward_kinematics(q_, poses_);
      }
      c.last_joint = q_[last];
      c.reach = p_.weight_reach * residual;
      c.limit = p_.weight_limit * limit_term(q_);
      score(c, s, f == 1 ? flipped(R) : R, q);
      if (c.cost < candidates_[best].cost || (k == 0 && f == 0)) {
        best = static_cast<std::size_t>(2 * k + f);
      }
    }
  }
  return candidates_[best];
}

int GraspChooser::find(double angle, bool turned) const noexcept {
  // The evaluated candidate nearest the chosen approach: same hand orientation, nearest angle.
  int best = -1;
  double nearest = 0.0;
  for (std::size_t i = 0; i < candidates_.size(); ++i) {
    const GraspCandidate& c = candidates_[i];
    if (c.flipped != turned) continue;
    const double d = std::abs(std::remainder(c.angle - angle, 2.0 * kPi));
    if (best < 0 || d < nearest) {
      best = static_cast<int>(i);
      nearest = d;
    }
  }
  return best;
}

bool GraspChooser::choose(const GraspScene& scene,
                          const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  const GraspCandidate best = evaluate(scene, q);
  evaluated_at_ = scene.object;
  const expr::Matrix3& R_obj = scene.object.R;
  if (has_choice_) {
    // The held choice re-evaluated: the candidate of its hand orientation nearest its approach
    // direction (kept in {w}) for the rod as it is now.
    const double angle =
        std::atan2(chosen_approach_.dot(R_obj.col(1)), chosen_approach_.dot(R_obj.col(0)));
    const int held = find(angle, chosen_.flipped);
    if (held >= 0 &&
        candidates_[static_cast<std::size_t>(held)].cost <= best.cost + p_.hysteresis) {
      chosen_ = candidates_[static_cast<std::size_t>(held)];
      return false;
    }
  }
  chosen_ = best;
  chosen_approach_ = R_obj * rot_z(best.angle).col(0);
  has_choice_ = true;
  return true;
}

bool GraspChooser::due(const expr::Frame& object) const noexcept {
  if (!has_choice_) return true;
  return (object.p - evaluated_at_.p).norm() > p_.replan_distance ||
         std::acos(std::clamp(object.R.col(2).dot(evaluated_at_.R.col(2)), -1.0, 1.0)) >
             p_.replan_angle;
}

expr::Matrix3 GraspChooser::goal_rotation(const expr::Matrix3& R_obj) const noexcept {
  const double angle =
      std::atan2(chosen_approach_.dot(R_obj.col(1)), chosen_approach_.dot(R_obj.col(0)));
  const expr::Matrix3 R = R_obj * rot_z(angle);
  return chosen_.flipped ? flipped(R) : R;
}

}  // namespace baton::handover
