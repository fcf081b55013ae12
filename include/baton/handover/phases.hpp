#pragma once
// The handover's phases as task specifications (paper §3.2–3.4): reaching (eq. 5–8), passing
// (eq. 9–12) and retracting (§3.4). Each function adds its constraints to a TaskSpec under one
// group, so that all phases live in one compiled controller and a phase switch is a group switch.
// The inputs they read are named by the *Inputs structs below; the application (the skill's state
// machine, or a benchmark) writes them every cycle.

#include <string>

#include "baton/expr/expression.hpp"
#include "baton/expr/types.hpp"
#include "baton/task/task_spec.hpp"

namespace baton::handover {

/// Time profile s(t) ∈ [0, 1] of a set-point trajectory.
enum class Profile {
  linear,        ///< s = clamp((t − t0)/T, 0, 1): the paper's linear trajectory
  minimum_jerk,  ///< s = 10τ³ − 15τ⁴ + 6τ⁵: zero velocity and acceleration at both ends
};

/// Input channels of the reaching phase.
struct ReachingInputs {
  static constexpr const char* start =
      "reach.start";  ///< frame: {tf} when the trajectory was (re)planned, in {w}
  static constexpr const char* goal =
      "reach.goal";  ///< frame: the trajectory's end, {obj} turned about its z to face {tf}
  static constexpr const char* object =
      "reach.object";  ///< rotation: R_obj, the measured object orientation in {w}
  static constexpr const char* t0 = "reach.t0";  ///< scalar: planning time [s]
  static constexpr const char* duration =
      "reach.duration";  ///< scalar: trajectory duration [s] (> 0)
};

/// The reaching phase's parameters (eq. 5–8; YAML section `reaching`).
struct ReachingParameters {
  double gain_translation = 2.0;    ///< k of eq. 5 [1/s] (Table 1)
  double gain_rotation = 2.0;       ///< k of eq. 7–8 [1/s] (Table 1)
  double weight_translation = 1.0;  ///< slack weight of the 3 translation rows (Table 1)
  double weight_rotation = 1.0;     ///< slack weight of the 2 rotation rows (Table 1)
  /// Weight of the rotation about the rod's axis (row "reach.axis_rotation.z"), which follows the
  /// trajectory to the goal chosen within `approach_cone`. 0 leaves it free, as in eq. 7–8 (the
  /// paper); a low weight lets it yield first when the rows conflict.
  double weight_axis_rotation = 0.05;
  /// The goal's approach direction (x of {tf}) stays within this angle of the direction of travel
  /// (from the tool to the object when the reach is planned), so the palm, not the back or the
  /// side of the hand, meets the rod [rad]. π: no preference (the paper).
  double approach_cone = 0.3490658503988659;  // 20°
  /// Pre-grasp standoff [m]: the set point first goes (turning to the goal orientation) to the
  /// point this far behind the goal along its approach direction, then straight along it to the
  /// goal, so the hand turns away from the rod and the palm leads. 0: one straight segment (the
  /// paper).
  double standoff = 0.10;
  /// Share of the trajectory's duration spent on the final straight approach (with a standoff).
  double approach_share = 0.35;
  Profile profile = Profile::minimum_jerk;  ///< the trajectory's time profile (the paper: linear)

  /// The paper's reaching (§3.2): a linear profile and the axis rotation left free.
  static ReachingParameters paper();
};

/// Reaching (eq. 5–8): the tool frame follows p_traj(t), R_traj(t) from `start` to `goal`
/// (with a standoff d: p_traj goes to p_goal − d x_goal while R_traj turns to R_goal, in the first
/// 1 − approach_share of the duration, then straight to p_goal);
/// e_transl = p_tf − p_traj (3 rows); ω_error = log(R_trajᵀ R_tf)^∨ and only its x and y
/// components in {obj} are constrained (rows "reach.rotation.x/.y"), so the rotation about the
/// rod's axis stays free. ω_error is taken to {obj} through {w} (R_objᵀ R_traj ω_error), the
/// frame-consistent reading of eq. 7–8 (identical to it when R_traj = R_obj). With
/// weight_axis_rotation > 0 the z component is a separate soft row of that weight
/// ("reach.axis_rotation.z") in its own group `<group>.axis` (added active), so that a reach that
/// does not care about the axis (presenting a held rod) can switch it off.
void add_reaching(task::TaskSpec& spec, const expr::FrameExpr& tool,
                  const ReachingParameters& parameters, const std::string& group);

/// Input channels of the passing phase.
struct PassingInputs {
  static constexpr const char* target_position = "pass.p_target";  ///< vector: p_target in {w} [m]
  static constexpr const char* target_rotation = "pass.R_target";  ///< rotation: R_target in {w}
  static constexpr const char* force =
      "pass.force";  ///< vector: F_meas in {w} [N], the force the robot exerts
  static constexpr const char* moment = "pass.moment";  ///< vector: M_meas in {w} [N·m]
  /// scalar: the share s ∈ [0, 1] of F_des and M_des applied (the skill ramps the lift in once the
  /// hand has closed on the object)
  static constexpr const char* desired_share = "pass.desired_share";
};

/// The passing phase's parameters (eq. 9–15; YAML section `passing`).
struct PassingParameters {
  double gain_translation = 1.5;    ///< k_t [1/s] (Table 1)
  double gain_rotation = 1.0;       ///< k_r [1/s]
  double gain_force = 1.5;          ///< k_f [1/s]
  double gain_moment = 1.0;         ///< k_m [1/s]
  double weight_translation = 1.0;  ///< w_t, slack weight of the position rows (Table 1)
  /// w_r, of the orientation rows, and w_m, of the moment rows: 0.05 (Table 1: 1). K_eq,m
  /// (eq. 15) depends only on their ratio, so the impedance is the paper's; but when the rows
  /// conflict (the wrist at a joint limit, the person turning the rod) the orientation gives way
  /// and the position — the person's hand — holds. With the paper's 1 the position drifted up to
  /// 8 cm in such trials, pulling the rod from the person (docs/handover.md).
  double weight_rotation = 0.05;
  double weight_force = 1.0;    ///< w_f, of the force rows
  double weight_moment = 0.05;  ///< w_m, of the moment rows: see weight_rotation
  expr::Vector3 stiffness_force = {200.0, 70.0, 170.0};  ///< C_f⁻¹ diagonal [N/m]
  expr::Vector3 stiffness_moment = {3.0, 3.0, 3.0};      ///< C_m⁻¹ diagonal [N·m/rad]
  /// F_des [N] in {w}. The paper's 10 N lifts a rod held by a person of 200–400 N/m by
  /// (F_des + m g)/(K_h + K_eq,z) = 2.1–3.2 cm before they let go; 4 N keeps it below 1.6 cm
  /// (docs/handover.md, "Lift and release").
  expr::Vector3 desired_force = {0.0, 0.0, 4.0};
  expr::Vector3 desired_moment = {0.0, 0.0, 0.0};  ///< M_des [N·m] in {w}

  /// K_eq,f = C_f⁻¹ (w_t k_t)/(w_f k_f) (eq. 15) [N/m].
  expr::Vector3 equivalent_stiffness_force() const;
  /// K_eq,m = C_m⁻¹ (w_r k_r)/(w_m k_m) (eq. 15) [N·m/rad].
  expr::Vector3 equivalent_stiffness_moment() const;
  /// D_eq,f = C_f⁻¹ (w_t + w_f)/(w_f k_f) [N·s/m]: the damping of the same impedance, which eq.
  /// 13–15 leave out because they hold the hand still. While it moves at v, the QP's weighted
  /// least-squares velocity v = −(w_t k_t e_p + w_f k_f C_f (F − F_des))/(w_t + w_f) gives
  /// F − F_des = K_eq,f (p_target − p_tf) − D_eq,f v (docs/conventions.md §3).
  expr::Vector3 equivalent_damping_force() const;
};

/// Passing (eq. 9–12): the pose held at the captured target plus force and moment admittance,
/// F_meas − s F_des and M_meas − s M_des with s the input PassingInputs::desired_share.
/// The combination is an impedance with the stiffness of eq. 13–15.
void add_passing(task::TaskSpec& spec, const expr::FrameExpr& tool,
                 const PassingParameters& parameters, const std::string& group);

/// Input channels of the retracting phase: "retract.q_start.<i>", "retract.q_goal.<i>" (scalars,
/// one per joint [rad]), "retract.t0" and "retract.duration" [s].
struct RetractingInputs {
  static std::string q_start(int joint);           ///< "retract.q_start.<joint>": its start [rad]
  static std::string q_goal(int joint);            ///< "retract.q_goal.<joint>": its goal [rad]
  static constexpr const char* t0 = "retract.t0";  ///< scalar: start time [s]
  static constexpr const char* duration = "retract.duration";  ///< scalar: duration [s] (> 0)
};

/// The retracting phase's parameters (§3.4; YAML section `retracting`).
struct RetractingParameters {
  double gain = 3.0;                        ///< k of e_joint [1/s] (Table 1)
  double weight = 1.0;                      ///< slack weight of the joint rows
  Profile profile = Profile::minimum_jerk;  ///< the trajectory's time profile
};

/// Retracting (§3.4): e_joint = q − q_traj(t), a joint-space trajectory from q_start to q_goal.
void add_retracting(task::TaskSpec& spec, const RetractingParameters& parameters,
                    const std::string& group);

/// The member of the symmetric family {R_obj · Rz(θ)} closest to R_tf (the goal orientation of a
/// reach, docs/conventions.md §3): θ maximises tr(R_tfᵀ R_obj Rz(θ)).
expr::Matrix3 closest_symmetric_rotation(const expr::Matrix3& R_obj, const expr::Matrix3& R_tf);

/// The member of {R_obj · Rz(θ)} closest to R_tf among those whose x axis (the approach direction)
/// is within `cone` [rad] of `approach` (in {w}) projected onto the plane normal to the rod's axis.
/// Without a preference (`approach` along the axis or zero, or cone ≥ π) the closest member.
expr::Matrix3 closest_symmetric_rotation(const expr::Matrix3& R_obj, const expr::Matrix3& R_tf,
                                         const expr::Vector3& approach, double cone);

}  // namespace baton::handover
