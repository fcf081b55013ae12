#pragma once
// The wrist wrench estimate: true wrench + a bias that drifts slowly (first-order Gauss–Markov
// around a random initial bias) + white noise. No filtering (the skill filters).

#include <cstdint>

#include "baton/sim/geometry.hpp"
#include "baton/sim/random.hpp"
#include "baton/sim/scenario.hpp"

namespace baton::sim {

/// A wrench: force [N] and moment [N·m], both in {w}.
struct Wrench {
  Vector3 force = Vector3::Zero();
  Vector3 moment = Vector3::Zero();
};

class WrenchSensor {
 public:
  WrenchSensor(const WrenchParams& params, double dt, std::uint64_t seed) noexcept;

  /// Measures `true_wrench` (what the robot exerts on its environment, {w}).
  void step(const Wrench& true_wrench) noexcept;

  const Wrench& output() const noexcept { return out_; }
  /// The current bias (ground truth).
  const Wrench& bias() const noexcept { return bias_; }

 private:
  static constexpr int kDriftSteps = 10;

  WrenchParams params_;
  double dt_;
  Random rng_;
  double a_, b_;  // drift update: b ← b0 + a (b − b0) + b σ n
  std::uint64_t steps_ = 0;
  Wrench bias0_, bias_, out_;
};

}  // namespace baton::sim
