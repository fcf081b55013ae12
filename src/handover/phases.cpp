#include "baton/handover/phases.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "baton/error.hpp"

namespace baton::handover {
namespace {

expr::ScalarExpr profile(Profile p, const expr::ScalarExpr& t, const expr::ScalarExpr& t0,
                         const expr::ScalarExpr& duration) {
  if (p == Profile::minimum_jerk) return expr::min_jerk(t, t0, duration);
  return expr::clamp((t - t0) / duration, 0.0, 1.0);
}

expr::VectorExpr diagonal(const expr::Vector3& d, const expr::VectorExpr& v) {
  return expr::vector(d.x() * expr::x(v), d.y() * expr::y(v), d.z() * expr::z(v));
}

constexpr double kPi = std::numbers::pi;

expr::Matrix3 rot_z(double theta) {
  expr::Matrix3 Rz;
  Rz << std::cos(theta), -std::sin(theta), 0.0, std::sin(theta), std::cos(theta), 0.0, 0.0, 0.0,
      1.0;
  return Rz;
}

// θ maximising tr(R_tfᵀ R_obj Rz(θ)) = a cos θ + b sin θ + const with M = R_objᵀ R_tf,
// a = M00 + M11, b = M10 − M01: θ = atan2(b, a).
double closest_angle(const expr::Matrix3& R_obj, const expr::Matrix3& R_tf) {
  const expr::Matrix3 M = R_obj.transpose() * R_tf;
  return std::atan2(M(1, 0) - M(0, 1), M(0, 0) + M(1, 1));
}

void check_positive(const char* what, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw Error(std::string(what) + " must be finite and > 0 (got " + std::to_string(value) + ")");
  }
}

}  // namespace

void add_reaching(task::TaskSpec& spec, const expr::FrameExpr& tool,
                  const ReachingParameters& parameters, const std::string& group) {
  const expr::FrameExpr start = expr::input_frame(ReachingInputs::start);
  const expr::FrameExpr goal = expr::input_frame(ReachingInputs::goal);
  const expr::RotationExpr R_obj = expr::input_rotation(ReachingInputs::object);
  if (!std::isfinite(parameters.standoff) || parameters.standoff < 0.0) {
    throw Error("reaching: standoff must be finite and >= 0 (got " +
                std::to_string(parameters.standoff) + ")");
  }
  if (!(parameters.approach_share > 0.0 && parameters.approach_share < 1.0)) {
    throw Error("reaching: approach_share must be in (0, 1) (got " +
                std::to_string(parameters.approach_share) + ")");
  }
  const expr::ScalarExpr t0 = expr::input_scalar(ReachingInputs::t0);
  const expr::ScalarExpr duration = expr::input_scalar(ReachingInputs::duration);
  expr::VectorExpr p_traj;
  expr::RotationExpr R_traj;
  if (parameters.standoff > 0.0) {
    // Two segments: start → pre-grasp (turning), then pre-grasp → goal along x_goal.
    const double share = parameters.approach_share;
    const expr::ScalarExpr turn = (1.0 - share) * duration;
    const expr::ScalarExpr s1 = profile(parameters.profile, spec.time(), t0, turn);
    const expr::ScalarExpr s2 =
        profile(parameters.profile, spec.time(), t0 + turn, share * duration);
    const expr::VectorExpr approach = parameters.standoff * expr::x_axis(expr::rotation(goal));
    p_traj = expr::lerp(expr::origin(start), expr::origin(goal) - approach, s1) + s2 * approach;
    R_traj = expr::slerp(expr::rotation(start), expr::rotation(goal), s1);
  } else {
    const expr::ScalarExpr s = profile(parameters.profile, spec.time(), t0, duration);
    p_traj = expr::lerp(expr::origin(start), expr::origin(goal), s);
    R_traj = expr::slerp(expr::rotation(start), expr::rotation(goal), s);
  }

  // eq. 5
  spec.add_target("reach.position", expr::origin(tool) - p_traj,
                  {.gain = parameters.gain_translation,
                   .weight = parameters.weight_translation,
                   .group = group});
  // eq. 6–8: ω_error in {traj}, taken to {obj}; the z component (the rod's axis) is left free.
  const expr::VectorExpr omega_error = expr::log(expr::inverse(R_traj) * expr::rotation(tool));
  const expr::VectorExpr omega_error_obj = expr::inverse(R_obj) * (R_traj * omega_error);
  spec.add_target(
      "reach.rotation", omega_error_obj,
      {.gain = parameters.gain_rotation, .weight = parameters.weight_rotation, .group = group},
      {true, true, false});
  if (parameters.weight_axis_rotation > 0.0) {
    spec.add_group(group + ".axis", true);
    spec.add_target("reach.axis_rotation", omega_error_obj,
                    {.gain = parameters.gain_rotation,
                     .weight = parameters.weight_axis_rotation,
                     .group = group + ".axis"},
                    {false, false, true});
  }
}

ReachingParameters ReachingParameters::paper() {
  ReachingParameters p;
  p.weight_axis_rotation = 0.0;
  p.approach_cone = kPi;
  p.standoff = 0.0;
  p.profile = Profile::linear;
  return p;
}

expr::Vector3 PassingParameters::equivalent_stiffness_force() const {
  return stiffness_force * (weight_translation * gain_translation) / (weight_force * gain_force);
}

expr::Vector3 PassingParameters::equivalent_stiffness_moment() const {
  return stiffness_moment * (weight_rotation * gain_rotation) / (weight_moment * gain_moment);
}

expr::Vector3 PassingParameters::equivalent_damping_force() const {
  return stiffness_force * (weight_translation + weight_force) / (weight_force * gain_force);
}

void add_passing(task::TaskSpec& spec, const expr::FrameExpr& tool,
                 const PassingParameters& parameters, const std::string& group) {
  for (int i = 0; i < 3; ++i) {
    check_positive("passing: stiffness_force", parameters.stiffness_force[i]);
    check_positive("passing: stiffness_moment", parameters.stiffness_moment[i]);
  }
  const expr::VectorExpr p = expr::origin(tool);
  const expr::RotationExpr R = expr::rotation(tool);
  const expr::VectorExpr p_target = expr::input_vector(PassingInputs::target_position);
  const expr::RotationExpr R_target = expr::input_rotation(PassingInputs::target_rotation);
  const expr::ScalarExpr share = expr::input_scalar(PassingInputs::desired_share);
  const expr::VectorExpr force_error =
      expr::input_vector(PassingInputs::force) - share * expr::constant(parameters.desired_force);
  const expr::VectorExpr moment_error =
      expr::input_vector(PassingInputs::moment) - share * expr::constant(parameters.desired_moment);

  // eq. 9–10: the pose captured at contact; the rotation error in {w}.
  spec.add_target("pass.position", p - p_target,
                  {.gain = parameters.gain_translation,
                   .weight = parameters.weight_translation,
                   .group = group});
  spec.add_target(
      "pass.rotation", R * expr::log(expr::inverse(R) * R_target),
      {.gain = parameters.gain_rotation, .weight = parameters.weight_rotation, .group = group});
  // eq. 11–12: dp_tf/dt = −k_f C_f (F_meas − F_des), ω_tf = −k_m C_m (M_meas − M_des).
  spec.add_measurement(
      "pass.force", p, diagonal(parameters.stiffness_force.cwiseInverse(), force_error),
      {.gain = parameters.gain_force, .weight = parameters.weight_force, .group = group});
  spec.add_measurement(
      "pass.moment", R, diagonal(parameters.stiffness_moment.cwiseInverse(), moment_error),
      {.gain = parameters.gain_moment, .weight = parameters.weight_moment, .group = group});
}

std::string RetractingInputs::q_start(int joint) {
  return "retract.q_start." + std::to_string(joint);
}
std::string RetractingInputs::q_goal(int joint) {
  return "retract.q_goal." + std::to_string(joint);
}

void add_retracting(task::TaskSpec& spec, const RetractingParameters& parameters,
                    const std::string& group) {
  const expr::ScalarExpr s =
      profile(parameters.profile, spec.time(), expr::input_scalar(RetractingInputs::t0),
              expr::input_scalar(RetractingInputs::duration));
  const auto& joints = spec.joints();
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const int j = static_cast<int>(i);
    const expr::ScalarExpr q0 = expr::input_scalar(RetractingInputs::q_start(j));
    const expr::ScalarExpr q1 = expr::input_scalar(RetractingInputs::q_goal(j));
    spec.add_target("retract.joint" + std::to_string(j), joints[i] - (q0 + s * (q1 - q0)),
                    {.gain = parameters.gain, .weight = parameters.weight, .group = group});
  }
}

expr::Matrix3 closest_symmetric_rotation(const expr::Matrix3& R_obj, const expr::Matrix3& R_tf) {
  return R_obj * rot_z(closest_angle(R_obj, R_tf));
}

expr::Matrix3 closest_symmetric_rotation(const expr::Matrix3& R_obj, const expr::Matrix3& R_tf,
                                         const expr::Vector3& approach, double cone) {
  const double theta = closest_angle(R_obj, R_tf);
  // x of R_obj Rz(θ) is R_obj (cos θ, sin θ, 0): nearest to `approach` at θ = atan2(a·y, a·x).
  const double ax = approach.dot(R_obj.col(0)), ay = approach.dot(R_obj.col(1));
  if (!(cone < kPi) || std::hypot(ax, ay) < 1e-9 * std::max(1.0, approach.norm())) {
    return R_obj * rot_z(theta);
  }
  const double preferred = std::atan2(ay, ax);
  const double offset = std::remainder(theta - preferred, 2.0 * kPi);  // in [−π, π]
  return R_obj * rot_z(preferred + std::clamp(offset, -cone, cone));
}

}  // namespace baton::handover
