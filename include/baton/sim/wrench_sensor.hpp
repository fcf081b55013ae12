#pragma once
// The wrist wrench estimate (a Panda's −O_F_ext_hat_K): the true wrench the robot exerts on
// everything beyond its wrist — the hand and a held object with their weight and inertia, and
// contact — plus a bias fixed in the sensor's frame (it turns with the flange) that drifts slowly
// (first-order Gauss–Markov around a random initial bias), a model error of the robot's dynamics
// when moving, and white noise. No filtering (the skill filters).
//
// Independent of the kinematic world: the inputs are the hand's motion (HandMotion) and the true
// wrench; a dynamic backend can feed the same model its own motion and contact wrench.

#include <cstdint>

#include "baton/sim/geometry.hpp"
#include "baton/sim/random.hpp"
#include "baton/sim/scenario.hpp"

namespace baton::sim {

/// A wrench: force [N] and moment [N·m], both in {w}.
struct Wrench {
  Vector3 force = Vector3::Zero();   ///< [N], {w}
  Vector3 moment = Vector3::Zero();  ///< [N·m], {w}
};

/// The motion of the rigid body the sensor carries (the hand and what it holds), in {w}.
struct HandMotion {
  Frame frame;                                     ///< the sensor frame {s} = {tf} in {w}
  Vector3 velocity = Vector3::Zero();              ///< of the {tf} origin [m/s]
  Vector3 acceleration = Vector3::Zero();          ///< of the {tf} origin [m/s²]
  Vector3 angular_velocity = Vector3::Zero();      ///< [rad/s]
  Vector3 angular_acceleration = Vector3::Zero();  ///< [rad/s²]
};

/// The hand's motion by backward differences of its pose at every step (velocity from the last
/// two poses, acceleration from the last two velocities). Starts at rest.
class HandMotionEstimator {
 public:
  /// At rest at `frame`.
  void reset(const Frame& frame) noexcept;
  /// The pose after a step of `dt` [s]. noexcept, allocation-free.
  const HandMotion& update(const Frame& frame, double dt) noexcept;
  /// The last update's motion.
  const HandMotion& motion() const noexcept { return m_; }

 private:
  HandMotion m_;
};

/// The wrench the hand exerts on a point mass `mass` [kg] at `com` ({w}) carried rigidly with
/// `motion`: F = m (a_c + g ẑ) with a_c = a + α × r + ω × (ω × r), r = com − p_tf; moment about
/// the {tf} origin r × F. The rotational inertia about the centre of mass is neglected (≈ 1e-3
/// kg·m² for the hand: 0.005 N·m at 5 rad/s², a tenth of the moment noise).
Wrench carried_load_wrench(double mass, const Vector3& com, const HandMotion& motion) noexcept;

/// The simulated wrist force/torque sensor: bias (drifting, fixed in its frame), model error and
/// noise on the true wrench (WrenchParams).
class WrenchSensor {
 public:
  /// `dt`: the world's step [s]; `seed`: the bias direction and the noise streams.
  WrenchSensor(const WrenchParams& params, double dt, std::uint64_t seed) noexcept;

  /// Measures `true_wrench` (what the robot exerts on its environment, {w}, about the {tf}
  /// origin) while the hand moves with `motion`: adds R_s·bias (bias fixed in {s}), the model
  /// error and noise. noexcept, allocation-free.
  void step(const Wrench& true_wrench, const HandMotion& motion) noexcept;

  /// The last measurement, {w}, moment about the {tf} origin.
  const Wrench& output() const noexcept { return out_; }
  /// The current bias in the sensor frame {s} (ground truth).
  const Wrench& bias() const noexcept { return bias_; }
  /// The current bias in {w} (as of the last step's sensor rotation).
  const Wrench& bias_in_world() const noexcept { return bias_w_; }
  /// The last step's model error in {w} (ground truth).
  const Wrench& model_error() const noexcept { return error_; }
  /// The bias and model error in {w} at `motion` with no noise (the measurement of `true_wrench`
  /// before the first step).
  Wrench noiseless(const Wrench& true_wrench, const HandMotion& motion) noexcept;

 private:
  static constexpr int kDriftSteps = 10;

  WrenchParams params_;
  Random rng_;
  double a_, b_;  // drift update: b ← b0 + a (b − b0) + b σ n
  std::uint64_t steps_ = 0;
  Wrench bias0_, bias_, bias_w_, error_, out_;
};

}  // namespace baton::sim
