// Cost of the joint-limit box for the 7 joints of a Panda at 1 kHz: one cycle = compute_box +
// commit (+ 7 additions integrating q). Scenarios: far from the limits (the usual case), all joints
// braking against or resting on their upper limits (root finding every cycle), and random commands
// over the whole range (the test suite's mix). Argument: JointLimitOptions::missed_cycles (0: no
// robustness to missed commands; 3: the default; 20: a Panda's own stop).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "baton/control/joint_limits.hpp"
#include "bench_stats.hpp"

namespace {

using baton::control::JointLimitSet;
using baton::control::JointLimitShaper;

JointLimitSet panda_limits() {
  JointLimitSet l;
  l.q_max.resize(7);
  l.q_min.resize(7);
  l.v_max.resize(7);
  l.a_max.resize(7);
  l.j_max.resize(7);
  l.q_max << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  l.q_min << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  l.v_max << 2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100;
  l.a_max << 15, 7.5, 10, 12.5, 15, 20, 20;
  l.j_max << 7500, 3750, 5000, 6250, 7500, 10000, 10000;
  return l;
}

// mode 0: slow sinusoids around the middle; 1: push every joint into q_max; 2: random commands.
// The desired velocities are precomputed, so that only the shaper (and 7 clamps) is timed.
void cycle_benchmark(benchmark::State& state, int mode) {
  const JointLimitSet limits = panda_limits();
  JointLimitShaper shaper(limits, 1e-3, {.missed_cycles = static_cast<int>(state.range(0))});
  Eigen::VectorXd q = 0.5 * (limits.q_min + limits.q_max), lo(7), hi(7), cmd(7);
  if (mode == 1) q = limits.q_max.array() - 0.3;
  constexpr int kTable = 1 << 14;
  Eigen::MatrixXd desired(7, kTable);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int k = 0; k < kTable; ++k) {
    for (int i = 0; i < 7; ++i) {
      if (mode == 0) desired(i, k) = 0.3 * std::sin(2.0 * std::numbers::pi * k / kTable + i);
      if (mode == 1) desired(i, k) = limits.v_max[i];
      if (mode == 2) desired(i, k) = uni(rng) * limits.v_max[i];
    }
  }
  int k = 0;
  baton::bench::time_each_call(state, [&] {
    shaper.compute_box(q, lo, hi);
    cmd = desired.col(k).cwiseMax(lo).cwiseMin(hi);
    shaper.commit(cmd);
    q += 1e-3 * cmd;
    k = (k + 1) & (kTable - 1);
    benchmark::DoNotOptimize(q.data());
  });
}

void BM_JointLimitBox_Free(benchmark::State& state) {
  cycle_benchmark(state, 0);
}
void BM_JointLimitBox_AgainstLimits(benchmark::State& state) {
  cycle_benchmark(state, 1);
}
void BM_JointLimitBox_RandomCommands(benchmark::State& state) {
  cycle_benchmark(state, 2);
}

BENCHMARK(BM_JointLimitBox_Free)->ArgName("missed")->Arg(0)->Arg(3)->Arg(20);
BENCHMARK(BM_JointLimitBox_AgainstLimits)->ArgName("missed")->Arg(0)->Arg(3)->Arg(20);
BENCHMARK(BM_JointLimitBox_RandomCommands)->ArgName("missed")->Arg(0)->Arg(3)->Arg(20);

}  // namespace

BENCHMARK_MAIN();
