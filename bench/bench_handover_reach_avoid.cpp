// reach_avoid: one control cycle (Controller::update) of the reaching spec (eq. 5–8, the joint-
// limit box) with the skill's collision-avoidance rows (avoidance.hpp: every robot capsule from
// link 3 on against the person's hand and forearm, those but the hand's against the rod, and the
// self-collision pairs), on the Panda
// reaching along PhaseBenchmark's closed-loop motion for a rod held by a person whose hand and
// forearm are just below and beside it — near contact, so that the person rows come within their
// influence distance and take part. BM_Reach is the same reach without the rows, in the same run.
#include "baton/handover/avoidance.hpp"
#include "bench_stats.hpp"
#include "handover/phase_benchmark.hpp"

namespace {

using baton::expr::Vector3;
using baton::handover::AvoidanceInputs;
using baton::handover::PhaseBenchmark;

void run(benchmark::State& state, bool avoid) {
  std::vector<std::string> rows;
  PhaseBenchmark workload(
      std::filesystem::path(BATON_SOURCE_DIR) / "models", PhaseBenchmark::Phase::reaching,
      [&](baton::task::TaskSpec& spec, const baton::expr::FrameExpr&) {
        if (!avoid) return;
        const auto added = baton::handover::add_avoidance(spec, {});
        for (const auto* names :
             {&added.person_hand, &added.person_forearm, &added.rod, &added.self})
          rows.insert(rows.end(), names->begin(), names->end());
      });
  baton::control::Controller& c = workload.controller();
  std::vector<int> indices;
  if (avoid) {
    // The person's hand 10–18 cm below the rod's centre of motion (0.55, 0.15, 0.45), the
    // forearm going down and out towards where they stand.
    c.set_input(c.input_vector(AvoidanceInputs::hand_a), Vector3(0.55, 0.15, 0.35));
    c.set_input(c.input_vector(AvoidanceInputs::hand_b), Vector3(0.60, 0.19, 0.29));
    c.set_input(c.input_vector(AvoidanceInputs::forearm_a), Vector3(0.60, 0.19, 0.29));
    c.set_input(c.input_vector(AvoidanceInputs::forearm_b), Vector3(0.78, 0.30, 0.16));
    // The rod's axis, grip_far below to rod_top above its centre of motion.
    c.set_input(c.input_vector(AvoidanceInputs::rod_a), Vector3(0.55, 0.15, 0.26));
    c.set_input(c.input_vector(AvoidanceInputs::rod_b), Vector3(0.55, 0.15, 0.65));
    for (const std::string& name : rows)
      indices.push_back(c.row(name));
  }
  for (int i = 0; i < 2000; ++i)
    workload.step();  // warm up
  double active = 0.0;
  long cycles = 0;
  baton::bench::time_each_call(
      state,
      [&] {
        for (const int r : indices)
          active += c.diagnostics().row_active[static_cast<std::size_t>(r)];
        ++cycles;
        workload.prepare();
      },
      [&] { benchmark::DoNotOptimize(workload.update()); });
  state.counters["avoid_rows"] = static_cast<double>(indices.size());
  state.counters["avoid_rows_active"] = cycles > 0 ? active / static_cast<double>(cycles) : 0.0;
}

void BM_ReachAvoid(benchmark::State& state) {
  run(state, true);
}
void BM_Reach(benchmark::State& state) {
  run(state, false);
}

BENCHMARK(BM_ReachAvoid)->Iterations(200000);
BENCHMARK(BM_Reach)->Iterations(200000);

}  // namespace

BENCHMARK_MAIN();
