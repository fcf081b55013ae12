// One control cycle of the reaching spec plus N registered soft inequality rows of which A are
// switched on, a different window every cycle: the workload of `baton bench control`'s "scaling"
// entries (apps/baton/bench_control_command.cpp), as a Google Benchmark for profiling one entry.
// Arguments: N registered, A switched on. Target: median ≤ 1.5 µs + 0.1 µs × A.
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "handover/phase_benchmark.hpp"

namespace {

using baton::handover::PhaseBenchmark;

// PhaseBenchmark::clearance_rows (the same rows, seed and switching as `baton bench control`).
void BM_ControlCycleScaling(benchmark::State& state) {
  const int registered = static_cast<int>(state.range(0));
  const int active = static_cast<int>(state.range(1));
  PhaseBenchmark workload(std::filesystem::path(BATON_SOURCE_DIR) / "models",
                          PhaseBenchmark::Phase::reaching,
                          PhaseBenchmark::clearance_rows(registered));
  baton::control::Controller& controller = workload.controller();
  std::vector<int> rows;
  for (int k = 0; k < registered; ++k)
    rows.push_back(controller.row("clearance" + std::to_string(k)));
  for (int row : rows)
    controller.set_row_active(row, false);
  std::vector<int> on;
  long cycle = -5000;
  const auto between = [&] {
    for (int row : on)
      controller.set_row_active(row, false);
    on.clear();
    if (registered > 0) {
      const long shift = static_cast<long>(active / 2 + 1) * (cycle < 0 ? -cycle : cycle);
      for (int j = 0; j < active; ++j) {
        const int row = rows[static_cast<std::size_t>((shift + j) % registered)];
        controller.set_row_active(row, true);
        on.push_back(row);
      }
    }
    ++cycle;
  };
  while (cycle < 0) {
    between();
    workload.step();  // warm up
  }
  baton::bench::time_each_call(
      state,
      [&] {
        between();
        workload.prepare();
      },
      [&] { benchmark::DoNotOptimize(workload.update()); });
}

BENCHMARK(BM_ControlCycleScaling)
    ->Args({0, 0})
    ->Args({50, 5})
    ->Args({200, 10})
    ->Args({500, 20})
    ->Iterations(100000);

}  // namespace

BENCHMARK_MAIN();
