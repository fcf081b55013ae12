// A full bidirectional handover (the demo, models/scenarios/demo_fig7.yaml) with the skill at
// 1 kHz: simulated time per wall time, recording off and on. Counter `rtf` = the real-time factor
// (simulated seconds per wall second; target ≥ 200 with recording off).
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/recorder.hpp"
#include "baton/sim/trial.hpp"

namespace {

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";

const baton::model::RobotModel& panda() {
  static const baton::model::RobotModel model = baton::model::RobotModel::panda(kModels);
  return model;
}

void run(benchmark::State& state, bool record) {
  const baton::sim::TrialSpec spec =
      baton::sim::load_trial(kModels / "scenarios" / "demo_fig7.yaml");
  const baton::handover::Parameters params;  // as `baton demo`
  const auto csv = std::filesystem::temp_directory_path() / "baton_bench_trial.csv";
  double simulated = 0.0, wall = 0.0;
  bool success = true;
  for (auto _ : state) {
    state.PauseTiming();
    baton::sim::Trial trial(panda(), spec, params);  // setup (compiles the skill): not timed
    std::unique_ptr<baton::sim::Recorder> recorder;
    if (record) recorder = std::make_unique<baton::sim::Recorder>(csv);
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    while (trial.step(recorder.get())) {
    }
    if (recorder) recorder->close();
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += trial.time();
    state.PauseTiming();
    success = success && trial.finish().success;
    state.ResumeTiming();
  }
  state.counters["rtf"] = simulated / wall;
  state.counters["simulated_s"] = simulated / static_cast<double>(state.iterations());
  state.counters["success"] = success ? 1.0 : 0.0;
  std::filesystem::remove(csv);
}

void BM_SimTrial_Bidirectional_RecordingOff(benchmark::State& state) {
  run(state, false);
}
void BM_SimTrial_Bidirectional_RecordingOn(benchmark::State& state) {
  run(state, true);
}

BENCHMARK(BM_SimTrial_Bidirectional_RecordingOff)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_SimTrial_Bidirectional_RecordingOn)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
