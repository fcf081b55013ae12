// `baton bench control`: the full Controller::update() for the paper's reaching and passing specs,
// the reaching spec with the skill's collision-avoidance rows near contact (reach_avoid), and its
// scaling with many registered soft inequality rows of which a few take part.

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "handover/phase_benchmark.hpp"
#include "support/allocation_counter.hpp"

namespace baton::app {
namespace {

struct CycleStats {
  double median_us = 0, p99_us = 0, max_us = 0, allocations_per_cycle = 0;
  long cycles = 0, failed = 0;
};

using Clock = std::chrono::steady_clock;

// Switches rows between cycles (untimed, like the application's input writes).
using Between = std::function<void(handover::PhaseBenchmark&, long cycle)>;

CycleStats measure(handover::PhaseBenchmark& workload, long cycles, double overhead_us,
                   const Between& between = {}) {
  for (long i = 0; i < 5000; ++i) {
    if (between) between(workload, -1 - i);
    workload.step();  // warm caches and the QP's working set
  }
  std::vector<double> times(static_cast<std::size_t>(cycles));
  CycleStats stats;
  std::uint64_t allocations = 0;
  for (long i = 0; i < cycles; ++i) {
    if (between) between(workload, i);
    workload.prepare();
    const testing::AllocationCounter counter;
    const auto t0 = Clock::now();
    const control::Status status = workload.update();
    const auto t1 = Clock::now();
    allocations += counter.count();
    if (status != control::Status::ok) ++stats.failed;
    times[static_cast<std::size_t>(i)] =
        std::max(0.0, std::chrono::duration<double, std::micro>(t1 - t0).count() - overhead_us);
  }
  stats.cycles = cycles;
  stats.median_us = quantile(times, 0.5);
  stats.p99_us = quantile(times, 0.99);
  stats.max_us = *std::max_element(times.begin(), times.end());
  stats.allocations_per_cycle = static_cast<double>(allocations) / static_cast<double>(cycles);
  return stats;
}

CycleStats measure(handover::PhaseBenchmark::Phase phase, long cycles, double overhead_us) {
  handover::PhaseBenchmark workload(models_dir(), phase);
  return measure(workload, cycles, overhead_us);
}

struct ScalingPoint {
  int registered = 0, active = 0;
  CycleStats stats;
};

// The reaching spec plus `registered` soft inequality rows (PhaseBenchmark::clearance_rows) of
// which `active` are switched on each cycle: a different set every cycle (a window moving by
// active/2 + 1 rows), the rest off, as a collision-avoidance layer would switch the pairs that
// are near. Only update() is timed.
ScalingPoint measure_scaling(int registered, int active, long cycles, double overhead_us) {
  handover::PhaseBenchmark workload(models_dir(), handover::PhaseBenchmark::Phase::reaching,
                                    handover::PhaseBenchmark::clearance_rows(registered));
  control::Controller& controller = workload.controller();
  std::vector<int> rows;
  for (int k = 0; k < registered; ++k)
    rows.push_back(controller.row("clearance" + std::to_string(k)));
  std::vector<int> on;
  const auto between = [&](handover::PhaseBenchmark& w, long cycle) {
    control::Controller& c = w.controller();
    for (int row : on)
      c.set_row_active(row, false);
    on.clear();
    if (registered == 0) return;
    const long shift = static_cast<long>(active / 2 + 1) * (cycle < 0 ? -cycle : cycle);
    for (int j = 0; j < active; ++j) {
      const int row = rows[static_cast<std::size_t>((shift + j) % registered)];
      c.set_row_active(row, true);
      on.push_back(row);
    }
  };
  for (int row : rows)
    controller.set_row_active(row, false);
  ScalingPoint point;
  point.registered = registered;
  point.active = active;
  point.stats = measure(workload, cycles, overhead_us, between);
  return point;
}

}  // namespace

int bench_control(long cycles, bool json) {
  // The clock reads' cost is subtracted from every sample (as `baton bench qp` and bench/ do),
  // so that the figures are the cost of update() alone.
  const double overhead_us = clock_read_overhead_ns() * 1e-3;
  const CycleStats reach = measure(handover::PhaseBenchmark::Phase::reaching, cycles, overhead_us);
  const CycleStats pass = measure(handover::PhaseBenchmark::Phase::passing, cycles, overhead_us);
  handover::PhaseBenchmark avoid_workload(models_dir(),
                                          handover::PhaseBenchmark::Phase::reaching_avoid);
  // The avoidance rows taking part, counted between the timed cycles.
  double avoid_active = 0.0;
  const auto count_active = [&avoid_active](handover::PhaseBenchmark& w, long cycle) {
    if (cycle < 0) return;
    for (const int r : w.avoidance_rows())
      avoid_active += w.controller().diagnostics().row_active[static_cast<std::size_t>(r)];
  };
  const CycleStats avoid = measure(avoid_workload, cycles, overhead_us, count_active);
  const double avoid_rows_active = avoid_active / static_cast<double>(std::max(1L, cycles));
  std::vector<ScalingPoint> scaling;
  for (const auto& [n, a] : {std::pair{0, 0}, {50, 5}, {200, 10}, {500, 20}})
    scaling.push_back(measure_scaling(n, a, cycles, overhead_us));
  bool scaling_ok = true;
  for (const ScalingPoint& s : scaling) {
    scaling_ok = scaling_ok && s.stats.allocations_per_cycle == 0.0;
  }
  if (json) {
    const auto object = [](const CycleStats& s) {
      return nlohmann::json{
          {"median_us", s.median_us}, {"p99_us", s.p99_us},
          {"max_us", s.max_us},       {"allocations_per_cycle", s.allocations_per_cycle},
          {"cycles", s.cycles},       {"non_ok_cycles", s.failed}};
    };
    nlohmann::json points = nlohmann::json::array();
    for (const ScalingPoint& s : scaling) {
      nlohmann::json o = object(s.stats);
      o["registered"] = s.registered;
      o["active"] = s.active;
      points.push_back(o);
    }
    nlohmann::json reach_avoid = object(avoid);
    reach_avoid["avoidance_rows"] = avoid_workload.avoidance_rows().size();
    reach_avoid["avoidance_rows_active"] = avoid_rows_active;
    std::cout << nlohmann::json{{"reach", object(reach)},
                                {"pass", object(pass)},
                                {"reach_avoid", reach_avoid},
                                {"scaling", points},
                                {"clock_overhead_us", overhead_us}}
                     .dump(2)
              << '\n';
  } else {
    fmt::print(
        "Controller::update() on the Panda at 1 kHz, {} cycles per spec (the two clock reads "
        "around each, {:.3f} µs, subtracted)\n",
        cycles, overhead_us);
    fmt::print("{:<28} {:>10} {:>10} {:>10} {:>14}\n", "spec", "median µs", "p99 µs", "max µs",
               "allocs/cycle");
    fmt::print("{:<28} {:>10.3f} {:>10.3f} {:>10.1f} {:>14.1f}\n", "reach (eq. 5-8 + limits)",
               reach.median_us, reach.p99_us, reach.max_us, reach.allocations_per_cycle);
    fmt::print("{:<28} {:>10.3f} {:>10.3f} {:>10.1f} {:>14.1f}\n", "pass (eq. 9-12 + limits)",
               pass.median_us, pass.p99_us, pass.max_us, pass.allocations_per_cycle);
    fmt::print("{:<28} {:>10.3f} {:>10.3f} {:>10.1f} {:>14.1f}\n", "reach_avoid (+ avoidance)",
               avoid.median_us, avoid.p99_us, avoid.max_us, avoid.allocations_per_cycle);
    for (const ScalingPoint& s : scaling) {
      fmt::print("{:<28} {:>10.3f} {:>10.3f} {:>10.1f} {:>14.1f}\n",
                 fmt::format("reach + {} rows, {} on", s.registered, s.active), s.stats.median_us,
                 s.stats.p99_us, s.stats.max_us, s.stats.allocations_per_cycle);
    }
    fmt::print(
        "max: the longest single cycle; on a shared, non-real-time machine it includes the times\n"
        "the thread was preempted, which is why it can be far above p99.\n");
  }
  return reach.failed + pass.failed + avoid.failed == 0 && reach.allocations_per_cycle == 0.0 &&
                 pass.allocations_per_cycle == 0.0 && avoid.allocations_per_cycle == 0.0 &&
                 scaling_ok
             ? kExitOk
             : kExitFailed;
}

}  // namespace baton::app
