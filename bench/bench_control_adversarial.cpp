// Worst-case Controller::update() over adversarial inputs (cases in
// control_adversarial.hpp: huge, tiny, NaN/Inf and absurd inputs, joint positions far out of range,
// a degenerate hard row at a near-singular configuration, every bound active, a sweep into QP
// overflow). Each benchmark runs one case's cycle sequence over and over (restarting it every
// Rig::kCycles cycles, untimed) and reports, per update() call: median_ns, p99_ns, max_ns (wall
// time, includes preemption by the OS) and max_cpu_ns (this thread's CPU time: the cost itself).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <vector>

#include "bench_stats.hpp"
#include "control_adversarial.hpp"

namespace {

using baton::control::adversarial::kCaseNames;
using baton::control::adversarial::kNumCases;
using baton::control::adversarial::Rig;

double thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e9 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec);
}

void BM_UpdateAdversarial(benchmark::State& state) {
  const int only = static_cast<int>(state.range(0));  // a case, or −1: all cases in turn
  Rig rig(std::filesystem::path(BATON_SOURCE_DIR) / "models");
  auto& controller = rig.controller();
  const double overhead = baton::bench::clock_overhead_ns();
  std::vector<double> wall;
  wall.reserve(1 << 20);
  double max_wall = 0.0, max_cpu = 0.0;
  int c = only >= 0 ? only : 0, cycle = 0;
  rig.start(c);
  for (auto _ : state) {
    if (cycle == Rig::kCycles) {
      cycle = 0;
      if (only < 0) c = (c + 1) % kNumCases;
      rig.start(c);
    }
    rig.prepare();
    const double cpu0 = thread_cpu_ns();
    const auto t0 = baton::bench::Clock::now();
    benchmark::DoNotOptimize(controller.update(rig.q(), rig.t()));
    const auto t1 = baton::bench::Clock::now();
    const double cpu = thread_cpu_ns() - cpu0;
    rig.advance();
    ++cycle;
    const double ns =
        std::max(0.0, std::chrono::duration<double, std::nano>(t1 - t0).count() - overhead);
    if (wall.size() < wall.capacity()) wall.push_back(ns);
    max_wall = std::max(max_wall, ns);
    max_cpu = std::max(max_cpu, cpu);
  }
  state.counters["median_ns"] = baton::bench::quantile(wall, 0.5);
  state.counters["p99_ns"] = baton::bench::quantile(wall, 0.99);
  state.counters["max_ns"] = max_wall;
  state.counters["max_cpu_ns"] = max_cpu;
  state.SetLabel(only >= 0 ? kCaseNames[only] : "all cases");
}

void cases(benchmark::internal::Benchmark* b) {
  for (int c = -1; c < kNumCases; ++c)
    b->Arg(c);
}

BENCHMARK(BM_UpdateAdversarial)->Apply(cases);

}  // namespace

BENCHMARK_MAIN();
