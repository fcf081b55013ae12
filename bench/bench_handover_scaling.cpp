// One control cycle of the reaching spec plus N registered soft inequality rows of which A are
// switched on, a different window every cycle: the workload of `baton bench control`'s "scaling"
// entries (apps/baton/bench_control_command.cpp), as a Google Benchmark for profiling one entry.
// Arguments: N registered, A switched on. Issue 12's target: median ≤ 1.5 µs + 0.1 µs × A.
#include <random>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "handover/phase_benchmark.hpp"

namespace {

using baton::handover::PhaseBenchmark;
namespace expr = baton::expr;

// Clearance planes n·p ≥ level on the tool, wrist and elbow origins, 2–8 cm from the points at
// the ready pose (the same rows, seed and switching as `baton bench control`).
void BM_ControlCycleScaling(benchmark::State& state) {
  const int registered = static_cast<int>(state.range(0));
  const int active = static_cast<int>(state.range(1));
  const auto extend = [&](baton::task::TaskSpec& spec, const expr::FrameExpr& tool) {
    const baton::model::RobotModel& robot = spec.robot();
    const expr::VectorExpr points[3] = {expr::origin(tool), expr::origin(robot.pose("panda_link7")),
                                        expr::origin(robot.pose("panda_link4"))};
    const Eigen::VectorXd ready = baton::model::panda_ready_configuration();
    const expr::Vector3 at_ready[3] = {robot.link_pose("panda_grasp_centre", ready).p,
                                       robot.link_pose("panda_link7", ready).p,
                                       robot.link_pose("panda_link4", ready).p};
    std::mt19937 rng(7);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::uniform_real_distribution<double> unif(0.02, 0.08);
    for (int k = 0; k < registered; ++k) {
      const expr::Vector3 n = expr::Vector3(gauss(rng), gauss(rng), gauss(rng)).normalized();
      const int which = k % 3;
      const double level = n.dot(at_ready[which]) - unif(rng);
      spec.add_bounds("clearance" + std::to_string(k), expr::dot(expr::constant(n), points[which]),
                      level, baton::task::kUnbounded, {.gain = 10.0, .weight = 100.0});
    }
  };
  PhaseBenchmark workload(std::filesystem::path(BATON_SOURCE_DIR) / "models",
                          PhaseBenchmark::Phase::reaching, extend);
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
