// The passing phase's impedance measured in a world (test_trial.cpp, test_physics.cpp).
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/trial.hpp"

namespace baton::sim {

/// The impedance fitted per axis in {w}: F − F_des = c − K p_tf − D ṗ_tf.
struct PassingImpedance {
  Vector3 stiffness = Vector3::Zero();  ///< K [N/m]
  Vector3 damping = Vector3::Zero();    ///< D [N·s/m]
  Vector3 spread = Vector3::Zero();     ///< standard deviation of p_tf over the window [m]
  Vector3 residual = Vector3::Zero();   ///< RMS of the fit's residual [N]
  std::size_t samples = 0;
  std::string outcome;    ///< how the trial ended (a person who holds on: never a success)
  double contact = -1.0;  ///< when the first passing phase started [s], −1 if never
};

/// A person who holds on (models/scenarios/giver_hold_forever.yaml, for 50 s) and whose hand
/// drifts 4 cm with periods of about 12 s, without tremor: the admittance of eq. 11 yields to the
/// pull while the pose rows of eq. 9 hold the hand back, an impedance
/// F − F_des = K_eq,f (p_target − p_tf) − D_eq,f ṗ_tf (eq. 13–15, PassingParameters). Fitted per
/// axis by least squares over the first passing phase (one target), from `settle` after its start
/// to its end (at the latest the passing timeout, 40 s here): the skill's contact force estimate
/// less s·F_des (the QP's own inputs, SkillOutput) against the true tool position and its velocity
/// (central differences over ±5 ms). A constant term absorbs the captured target and any bias. The
/// lift and its probes are off (they change F_des while the person holds on), and so is the
/// release test (a tool that never rises min_motion = 5 cm in a window): the drifting person's
/// load once looked transferred, and the retraction the person resisted ended the phase early;
/// so is the let-go (release.let_go_load 0): this drift, 4 cm, is eight times the `workspace`
/// protocol's largest, and its load's change against the hand's motion, 2 N/s at its fastest,
/// once settled within 0.4 N for 0.4 s near a turn of the drift and ended the phase at 12.9 s.
/// The drift is slow
/// because eq. 13–15 describe the controller's law, J q̇ being the velocity it commands: a robot
/// that lags its command (physics) moves at another velocity, and at 3 s periods that shows as
/// extra stiffness (docs/physics.md, "The passing impedance").
inline PassingImpedance passing_impedance(const model::RobotModel& model,
                                          const std::filesystem::path& models,
                                          handover::Parameters params, const WorldFactory& factory,
                                          double settle = 2.0) {
  params.robot_to_human = false;
  params.passing_timeout = 40.0;
  params.release.lift_rate = 0.0;
  params.release.probe_lift = 0.0;
  params.release.min_motion = 0.05;
  params.release.let_go_load = 0.0;
  TrialSpec spec = load_trial(models / "scenarios" / "giver_hold_forever.yaml");
  Scenario& s = spec.stages.front();
  spec.duration = 50.0;
  s.human.drift_amplitude = 0.04;
  s.human.drift_period = 12.0;
  s.human.tremor_amplitude = 0.0;
  Trial trial(model, spec, params, factory);
  double contact = -1.0;
  std::vector<Vector3> force, position;
  while (trial.step()) {
    const bool passing = trial.skill().state() == handover::State::passing_receive;
    const double t = trial.time();
    if (passing && contact < 0.0) contact = t;
    if (!passing || t < contact + settle) {
      if (contact >= 0.0 && !passing) break;  // the first passing phase (one target) is over
      continue;
    }
    force.push_back(trial.output().contact_force - trial.output().desired_force);
    position.push_back(trial.world().truth().tool.p);
  }
  PassingImpedance fit;
  const TrialSummary& summary = trial.finish();
  fit.outcome = summary.success ? "success" : summary.failure.value_or("failure");
  fit.contact = contact;
  constexpr std::size_t h = 5;  // ±5 steps of the 1 ms trial step
  const double dt = spec.stages.front().dt;
  if (position.size() < 4 * h) return fit;
  fit.samples = position.size() - 2 * h;
  for (int i = 0; i < 3; ++i) {
    // Normal equations of f = c + a p + b v, centred (c drops out).
    const auto n = static_cast<double>(fit.samples);
    double mf = 0, mp = 0, mv = 0;
    std::vector<double> f(fit.samples), p(fit.samples), v(fit.samples);
    for (std::size_t j = 0; j < fit.samples; ++j) {
      f[j] = force[j + h][i];
      p[j] = position[j + h][i];
      v[j] = (position[j + 2 * h][i] - position[j][i]) / (2.0 * static_cast<double>(h) * dt);
      mf += f[j] / n;
      mp += p[j] / n;
      mv += v[j] / n;
    }
    double spp = 0, spv = 0, svv = 0, spf = 0, svf = 0;
    for (std::size_t j = 0; j < fit.samples; ++j) {
      const double dp = p[j] - mp, dv = v[j] - mv, df = f[j] - mf;
      spp += dp * dp;
      spv += dp * dv;
      svv += dv * dv;
      spf += dp * df;
      svf += dv * df;
    }
    const double det = spp * svv - spv * spv;
    const double a = (spf * svv - svf * spv) / det;
    const double b = (svf * spp - spf * spv) / det;
    fit.stiffness[i] = -a;
    fit.damping[i] = -b;
    fit.spread[i] = std::sqrt(spp / n);
    double rss = 0;
    for (std::size_t j = 0; j < fit.samples; ++j) {
      const double r = (f[j] - mf) - a * (p[j] - mp) - b * (v[j] - mv);
      rss += r * r;
    }
    fit.residual[i] = std::sqrt(rss / n);
  }
  return fit;
}

/// Prints the fit beside the prediction of eq. 15 (for the test log), then checks it: enough
/// samples, the drift moved the hand on every axis, and K and D within 10 % of
/// PassingParameters::equivalent_stiffness_force / equivalent_damping_force.
inline void expect_equation15(const char* world, const PassingImpedance& fit,
                              const handover::PassingParameters& passing) {
  const Vector3 k = passing.equivalent_stiffness_force();
  const Vector3 d = passing.equivalent_damping_force();
  std::printf("[ %s ] passing from %.3f s; the trial: %s\n", world, fit.contact,
              fit.outcome.c_str());
  for (int i = 0; i < 3; ++i) {
    std::printf(
        "[ %s ] passing axis %d: K %.1f N/m (eq. 15: %.1f), D %.1f N·s/m (predicted %.1f), "
        "p spread %.4f m, residual %.3f N, %zu samples\n",
        world, i, fit.stiffness[i], k[i], fit.damping[i], d[i], fit.spread[i], fit.residual[i],
        fit.samples);
  }
  ASSERT_GT(fit.samples, 30000u) << fit.outcome;
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(fit.spread[i], 0.002) << "axis " << i << ": the drift did not move the hand";
    EXPECT_NEAR(fit.stiffness[i], k[i], 0.1 * k[i]) << "axis " << i;
    EXPECT_NEAR(fit.damping[i], d[i], 0.1 * d[i]) << "axis " << i;
  }
}

}  // namespace baton::sim
