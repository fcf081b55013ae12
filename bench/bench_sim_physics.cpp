// The physics world's speed (docs/physics.md): the demo trial (models/scenarios/demo_fig7.yaml,
// bidirectional, the skill at 1 kHz) in the MuJoCo world, recording and rendering off. Every
// 100 control steps (0.1 s simulated) are timed on their own; the counters are the real-time
// factor (simulated s per wall s) of the whole trial, the median of the 0.1 s chunks' factors, and
// `rtf_p99`, the factor that 99 % of the chunks reach or beat (the 99th percentile of the chunks'
// wall time). Target: ≥ 20 × real time. A second benchmark times the world alone (the
// command of a recorded trial replayed, no skill), which is what the physics costs.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <numbers>
#include <vector>

#include "baton/handover/parameters.hpp"
#include "baton/model/robot_model.hpp"
#include "baton/sim/mujoco_world.hpp"
#include "baton/sim/trial.hpp"
#include "bench_stats.hpp"

namespace {

using baton::bench::Clock;
using baton::bench::quantile;
namespace sim = baton::sim;

const std::filesystem::path kModels = std::filesystem::path(BATON_SOURCE_DIR) / "models";
constexpr int kChunk = 100;  // control steps per timed chunk

const baton::model::RobotModel& panda() {
  static const baton::model::RobotModel model = baton::model::RobotModel::panda(kModels);
  return model;
}

void report(benchmark::State& state, std::vector<double>& chunk_wall, double simulated, double wall,
            double chunk_simulated) {
  const double median = quantile(chunk_wall, 0.5), p99 = quantile(chunk_wall, 0.99);
  state.counters["rtf"] = simulated / wall;
  state.counters["rtf_median"] = chunk_simulated / median;
  state.counters["rtf_p99"] = chunk_simulated / p99;
  state.counters["simulated_s"] = simulated / static_cast<double>(state.iterations());
}

void BM_PhysicsTrial_Demo_RecordingOff(benchmark::State& state) {
  const sim::TrialSpec spec = sim::load_trial(kModels / "scenarios" / "demo_fig7.yaml");
  baton::handover::Parameters params;
  params.robot_to_human = true;  // as `baton demo`
  const sim::WorldFactory factory = sim::mujoco_world_factory(kModels / "panda" / "panda.urdf");
  std::vector<double> chunk_wall;
  double simulated = 0.0, wall = 0.0, dt = spec.stages.front().dt;
  for (auto _ : state) {
    state.PauseTiming();
    sim::Trial trial(panda(), spec, params, factory);  // setup (the skill, MuJoCo's model)
    state.ResumeTiming();
    bool running = true;
    while (running) {
      const auto t0 = Clock::now();
      for (int k = 0; k < kChunk && running; ++k)
        running = trial.step();
      const double w = std::chrono::duration<double>(Clock::now() - t0).count();
      if (running) chunk_wall.push_back(w);
      wall += w;
    }
    simulated += trial.time();
  }
  report(state, chunk_wall, simulated, wall, kChunk * dt);
}

// The world alone: a reach-like joint velocity profile and the hand closing and opening, the
// person offering the rod (as in the demo's scenario), no skill.
void BM_PhysicsWorld_Step(benchmark::State& state) {
  sim::Scenario s = sim::load_trial(kModels / "scenarios" / "demo_fig7.yaml").stages.front();
  s.duration = 3600.0;
  const auto model = std::make_shared<const baton::model::RobotModel>(panda());
  sim::MujocoWorld world(model, s, kModels / "panda" / "panda.urdf");
  Eigen::VectorXd qdot = Eigen::VectorXd::Zero(7);
  std::vector<double> chunk_wall;
  double wall = 0.0;
  long steps = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (int k = 0; k < kChunk; ++k, ++steps) {
      const double t = static_cast<double>(steps % 4000) * s.dt;
      qdot.setConstant(0.2 * std::sin(2.0 * std::numbers::pi * t / 4.0));
      world.step(qdot, steps % 4000 < 2000 ? sim::HandCommand::close : sim::HandCommand::open);
    }
    const double w = std::chrono::duration<double>(Clock::now() - t0).count();
    chunk_wall.push_back(w);
    wall += w;
  }
  report(state, chunk_wall, static_cast<double>(steps) * s.dt, wall, kChunk * s.dt);
}

BENCHMARK(BM_PhysicsTrial_Demo_RecordingOff)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_PhysicsWorld_Step)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
