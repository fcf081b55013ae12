// reach_avoid: one control cycle (Controller::update) of the reaching spec (eq. 5–8, the joint-
// limit box) with the skill's collision-avoidance rows (PhaseBenchmark::Phase::reaching_avoid:
// every robot capsule from link 3 on against the person's hand and forearm and the table, those
// but the hand's against the rod, and the self-collision pairs), on the Panda reaching along
// PhaseBenchmark's closed-loop motion for a rod held by a person whose hand and forearm are just
// below and beside it — near contact, so that the person rows come within their influence
// distance and take part. BM_Reach is the same reach without the rows, in the same run.
// `baton bench control` reports the same workload as its `reach_avoid` entry.
#include "bench_stats.hpp"
#include "handover/phase_benchmark.hpp"

namespace {

using baton::handover::PhaseBenchmark;

void run(benchmark::State& state, PhaseBenchmark::Phase phase) {
  PhaseBenchmark workload(std::filesystem::path(BATON_SOURCE_DIR) / "models", phase);
  const baton::control::Controller& c = workload.controller();
  const std::vector<int>& rows = workload.avoidance_rows();
  for (int i = 0; i < 2000; ++i)
    workload.step();  // warm up
  double active = 0.0;
  long cycles = 0;
  baton::bench::time_each_call(
      state,
      [&] {
        for (const int r : rows)
          active += c.diagnostics().row_active[static_cast<std::size_t>(r)];
        ++cycles;
        workload.prepare();
      },
      [&] { benchmark::DoNotOptimize(workload.update()); });
  state.counters["avoid_rows"] = static_cast<double>(rows.size());
  state.counters["avoid_rows_active"] = cycles > 0 ? active / static_cast<double>(cycles) : 0.0;
}

void BM_ReachAvoid(benchmark::State& state) {
  run(state, PhaseBenchmark::Phase::reaching_avoid);
}
void BM_Reach(benchmark::State& state) {
  run(state, PhaseBenchmark::Phase::reaching);
}

BENCHMARK(BM_ReachAvoid)->Iterations(200000);
BENCHMARK(BM_Reach)->Iterations(200000);

}  // namespace

BENCHMARK_MAIN();
