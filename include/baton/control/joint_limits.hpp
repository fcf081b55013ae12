#pragma once
// The joint-limit box L ≤ q̇ ≤ U of the controller's QP (docs/joint_limits.md).
//
// A Panda differentiates the commanded joint velocities with backward Euler at dt and stops when
// |v_k| > v_max, |a_k| > a_max or |j_k| > j_max, with a_k = (v_k − v_{k−1})/dt and
// j_k = (a_k − a_{k−1})/dt; the positions q_{k+1} = q_k + v_k·dt must stay in [q_min, q_max].
// JointLimitShaper gives, per joint and per cycle, the interval of commands v_k that pass those
// checks now AND leave a viable state: one from which a jerk-, acceleration- and velocity-limited
// braking sequence stops inside the position limits — also after the robot has carried the motion
// on by itself, at constant acceleration, for up to `missed_cycles` missed commands (what a Panda
// does with a command that comes too late). Whatever the QP picks inside the box, the box
// of the next cycle is non-empty again (invariance), so a controller that always clamps into it
// never sends a command the robot rejects and never leaves the position limits (proof per side and
// tests for both sides together: docs/joint_limits.md §5).
//
//   JointLimitShaper shaper(limits, 1e-3);      // setup: validates, allocates
//   shaper.reset(v_prev, a_prev);               // the robot's current commanded state (or reset())
//   every cycle (noexcept, allocation-free):
//     shaper.compute_box(q, lower, upper);      // q: measured [rad], dim n; lower/upper: dim n
//     ... QP with lower ≤ q̇ ≤ upper ...
//     shaper.commit(qdot);                      // records v_k, a_k (clamped into the box)
//
// Units: [rad], [rad/s], [rad/s²], [rad/s³] (or [m], … for prismatic joints), dt in [s].

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace baton::control {

/// Limits of n joints, each vector of dim n. q_min/q_max may be −inf/+inf (continuous joints);
/// v_max, a_max, j_max must be finite and > 0.
struct JointLimitSet {
  Eigen::VectorXd q_min;  ///< lower position limit [rad]
  Eigen::VectorXd q_max;  ///< upper position limit [rad]
  Eigen::VectorXd v_max;  ///< |velocity| limit [rad/s]
  Eigen::VectorXd a_max;  ///< |acceleration| limit [rad/s²]
  Eigen::VectorXd j_max;  ///< |jerk| limit [rad/s³]

  /// The number of joints n.
  [[nodiscard]] Eigen::Index size() const noexcept { return q_min.size(); }
  /// Throws baton::Error naming the joint index and the field: sizes differ or are 0, NaN,
  /// v/a/j not finite or ≤ 0, q_min > q_max, q_min = +inf or q_max = −inf.
  void validate() const;
};

/// Options of the shaper.
struct JointLimitOptions {
  /// Distance kept from q_min and q_max [rad] (≥ 0; at most half of each joint's range). The box
  /// keeps the positions inside [q_min + margin, q_max − margin].
  double position_margin = 0.0;
  /// Missed commands the box is robust to, N ≥ 0 (at most 1000). A Panda that misses a command
  /// carries the motion on at constant acceleration (v_{k+n} = v_k + n·a_k·dt, a_k = (v_k −
  /// v_{k−1})/dt) and stops after 20 in a row. Every command in the box leaves, after any n ≤ N
  /// such cycles, the velocities within ±v_max, the positions within the limits and a state from
  /// which the joint can still brake inside them (docs/joint_limits.md §5a). With N > 0 the box
  /// cruises at 0.999·v_max with zero acceleration (robust there to any number of missed cycles).
  /// Default 3: what libfranka's own rate limiter allows for on a Panda (kTolNumberPacketsLost =
  /// 3). 0: the commands the robot receives only.
  int missed_cycles = 3;
};

/// Bits of JointBoxFlags::active and JointBoxFlags::relaxed.
namespace limit {
inline constexpr std::uint8_t position_lower = 1 << 0;  ///< braking before q_min
inline constexpr std::uint8_t position_upper = 1 << 1;  ///< braking before q_max
inline constexpr std::uint8_t velocity = 1 << 2;        ///< |v| ≤ v_max now or after braking a
inline constexpr std::uint8_t acceleration = 1 << 3;    ///< |a_k| ≤ a_max
inline constexpr std::uint8_t jerk = 1 << 4;            ///< |j_k| ≤ j_max
inline constexpr std::uint8_t measurement = 1 << 5;     ///< q_k was NaN/Inf (relaxed only)
inline constexpr std::uint8_t state = 1 << 6;  ///< v_{k−1}/a_{k−1} NaN/Inf, replaced by 0 (relaxed)
/// Robustness to JointLimitOptions::missed_cycles missed commands (relaxed only): the state is
/// viable, but not after the robot's extrapolation of N more missed cycles (e.g. right after a
/// gap).
inline constexpr std::uint8_t missed_cycles = 1 << 7;
}  // namespace limit

/// Per joint: which limits bound the box (active) and which had to be given up (relaxed).
struct JointBoxFlags {
  std::uint8_t active = 0;   ///< limits that set lower or upper this cycle
  std::uint8_t relaxed = 0;  ///< limits the box does not guarantee this cycle
};

/// Outcome of compute_box().
enum class BoxStatus : std::uint8_t {
  ok,                   ///< every joint viable: the box guarantees all limits now and next cycle
  relaxed,              ///< some joint was not viable: see flags(); the box is still non-empty
  invalid_measurement,  ///< NaN/Inf in q: those joints got a braking box (flag measurement)
  size_mismatch,        ///< q, lower or upper is not of dim n: nothing written
};
/// Outcome of commit().
enum class CommitStatus : std::uint8_t {
  ok,               ///< the command was inside the box
  clamped,          ///< some entry was outside the box (by more than round-off) and was clamped
  invalid_command,  ///< NaN/Inf entries were replaced by the box's braking point
  size_mismatch,    ///< v is not of dim n: nothing recorded
};
/// Snake-case name ("ok", "relaxed", ...).
std::string_view to_string(BoxStatus status) noexcept;
/// Snake-case name ("ok", "clamped", ...).
std::string_view to_string(CommitStatus status) noexcept;

/// Maximal displacement in the direction of +v (≥ 0) of the continuous braking profile used as the
/// certificate: from velocity v and acceleration a, jerk −j_max until the acceleration reaches the
/// switching value −a_p (a_p ≤ a_max), hold −a_max if needed, jerk +j_max to rest; or, when
/// releasing a at full jerk already stops the motion towards +, that release. Nondecreasing in v
/// and a. Needs |a| ≤ a_max, a_max > 0, j_max > 0.
[[nodiscard]] double braking_excursion(double v, double a, double a_max, double j_max) noexcept;

namespace detail {
/// Per-joint constants of JointLimitShaper (implementation detail; see docs/joint_limits.md),
/// precomputed so that a cycle divides (almost) nothing.
struct JointConstants {
  double q_lo, q_hi;    ///< position limits with the margin [rad]
  double v, a, j;       ///< v_max; a_max and j_max shrunk by 1e-9 (round-off of the robot's checks)
  double a_c, j_c;      ///< a_max and j_max of the braking certificate (shrunk by 1e-6)
  double v_c;           ///< v_max of the certificate (v_max less 8 ulp)
  double reach;         ///< bound on the excursion + round-off term over all admissible states
  int missed;           ///< N: missed commands the box is robust to
  double reach_missed;  ///< reach after N extrapolated cycles (reach when N = 0)
  double span;          ///< bound on |q_{k+n} − q_{k+1}| over n ≤ N extrapolated cycles [rad]
  double inv_c;         ///< 1/(j_c·dt²)
  double v_cn;          ///< v_c of the velocity test with N missed cycles (N more roundings)
  double cruise_gap;  ///< ε = 1e-3·v_max if N > 0, else 0: the cruise velocity is v_c − ε [rad/s]
  double h, inv_h, half_jh, inv_jc, inv_2jc, inv_ac;  ///< dt, 1/dt, j·dt/2, 1/j_c, 1/(2j_c), 1/a_c
};
}  // namespace detail

/// Computes the joint-limit box each cycle. All memory is allocated in the constructor.
class JointLimitShaper {
 public:
  /// Validates (baton::Error naming joint and field; dt must be finite and > 0; the margin finite,
  /// ≥ 0 and at most half of every range; missed_cycles in [0, 1000]) and sizes everything. Starts
  /// at rest (v = a = 0).
  JointLimitShaper(JointLimitSet limits, double dt, JointLimitOptions options = {});

  /// The number of joints n.
  [[nodiscard]] Eigen::Index size() const noexcept { return n_; }
  /// The control period [s].
  [[nodiscard]] double dt() const noexcept { return h_; }
  /// The limits it was constructed with.
  [[nodiscard]] const JointLimitSet& limits() const noexcept { return limits_; }
  /// The options it was constructed with.
  [[nodiscard]] const JointLimitOptions& options() const noexcept { return options_; }

  /// At rest: v_{k−1} = a_{k−1} = 0.
  void reset() noexcept;
  /// The robot's current commanded velocity and acceleration (dim n each; a wrong size resets to
  /// rest). NaN/Inf entries become 0 and are reported as relaxed `state` by the next compute_box.
  /// Inconsistent values (|v| > v_max, |a| > a_max, or a state that cannot stop in time) are kept:
  /// the next boxes relax what they must (see flags()) and bring the joint back to a viable state.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& v_prev,
             const Eigen::Ref<const Eigen::VectorXd>& a_prev) noexcept;

  /// The box for this cycle from the measured positions q (dim n) into lower/upper (dim n).
  /// Never throws, never allocates; lower ≤ upper, both finite, |·| ≤ v_max, whatever the input.
  BoxStatus compute_box(const Eigen::Ref<const Eigen::VectorXd>& q,
                        Eigen::Ref<Eigen::VectorXd> lower,
                        Eigen::Ref<Eigen::VectorXd> upper) noexcept;

  /// Records the command sent this cycle: v_k (clamped into the last box; NaN/Inf → the box's
  /// braking point) and a_k = (v_k − v_{k−1})/dt. Without a box computed since the last commit,
  /// clamps into the velocity/acceleration/jerk interval only.
  CommitStatus commit(const Eigen::Ref<const Eigen::VectorXd>& v_command) noexcept;

  /// The command recorded by the last commit (v_{k−1} of the next cycle) [rad/s], dim n.
  [[nodiscard]] const Eigen::VectorXd& previous_velocity() const noexcept { return v_prev_; }
  /// a_{k−1} of the next cycle [rad/s²], dim n.
  [[nodiscard]] const Eigen::VectorXd& previous_acceleration() const noexcept { return a_prev_; }
  /// The last box's lower side (dim n) [rad/s].
  [[nodiscard]] const Eigen::VectorXd& lower() const noexcept { return lower_; }
  /// The last box's upper side (dim n) [rad/s].
  [[nodiscard]] const Eigen::VectorXd& upper() const noexcept { return upper_; }
  /// Per-joint flags of the last compute_box().
  [[nodiscard]] std::span<const JointBoxFlags> flags() const noexcept { return flags_; }

  /// The viability test itself: would commanding v on joint i, at measured position q after the
  /// previous command v_prev, pass the robot's velocity check and leave a viable state (position,
  /// and velocity after braking the acceleration), also after the robot's extrapolation of up to
  /// missed_cycles missed commands? The acceleration and jerk checks of this step are not part of
  /// it (they are the box's kinematic interval). For tests and diagnostics.
  [[nodiscard]] bool is_viable(Eigen::Index i, double q, double v_prev, double v) const noexcept;

 private:
  void compute_joint(Eigen::Index i, double q, double& lo, double& hi,
                     JointBoxFlags& flags) const noexcept;

  JointLimitSet limits_;
  JointLimitOptions options_;
  double h_;
  Eigen::Index n_;
  std::vector<detail::JointConstants> joints_;
  Eigen::VectorXd v_prev_, a_prev_, j_prev_, lower_, upper_;
  std::vector<JointBoxFlags> flags_;
  std::vector<std::uint8_t> pending_state_flags_;
  bool box_pending_ = false;
};

}  // namespace baton::control
