// Cost of one World::step() (1 ms of simulated time) in the phases of a handover:
// a person reaching/holding while the robot moves (no contact), palm contact, both holding.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <vector>

#include "baton/model/robot_model.hpp"
#include "baton/sim/world.hpp"
#include "bench_stats.hpp"

namespace {

using baton::sim::HandCommand;

const baton::model::RobotModel& panda() {
  static const baton::model::RobotModel model =
      baton::model::RobotModel::panda(std::filesystem::path(BATON_SOURCE_DIR) / "models");
  return model;
}

// A small constant joint velocity keeps the robot moving (forward kinematics every step).
Eigen::VectorXd slow_motion(double sign) {
  Eigen::VectorXd qd = Eigen::VectorXd::Zero(7);
  qd << 0.01, 0.01, -0.01, 0.01, 0.01, -0.01, 0.01;
  return sign * qd;
}

// The Panda's forward kinematics (every link frame), as the world and the skill run it per cycle.
void BM_PandaForwardKinematics(benchmark::State& state) {
  const auto& robot = panda();
  std::vector<baton::expr::Frame> poses(static_cast<std::size_t>(robot.num_links()));
  Eigen::VectorXd q = baton::model::panda_ready_configuration();
  double k = 0.0;
  baton::bench::time_each_call(state, [&] {
    q[1] = -0.785 + 1e-3 * k;
    k = k > 1000.0 ? 0.0 : k + 1.0;
    robot.forward_kinematics(q, poses);
    benchmark::DoNotOptimize(poses.back().p.data());
  });
  state.counters["links"] = robot.num_links();
}
BENCHMARK(BM_PandaForwardKinematics);

void BM_WorldStep_Giver(benchmark::State& state) {
  baton::sim::Scenario s;
  s.duration = 3600.0;
  baton::sim::World world(panda(), s);
  const Eigen::VectorXd plus = slow_motion(1.0), minus = slow_motion(-1.0);
  std::uint64_t k = 0;
  baton::bench::time_each_call(state, [&] {
    // Back and forth every 2 s so the robot stays near its start.
    const bool forward = (k++ / 2000) % 2 == 0;
    benchmark::DoNotOptimize(world.step(forward ? plus : minus, HandCommand::open));
  });
}
BENCHMARK(BM_WorldStep_Giver);

void BM_WorldStep_ReceiverBothHolding(benchmark::State& state) {
  baton::sim::Scenario s;
  s.duration = 3600.0;
  s.human.role = baton::sim::HumanRole::receiver;
  s.human.pull_max = 0.0;  // grasps and keeps holding with the robot
  baton::sim::World world(panda(), s);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  for (int i = 0; i < 3000; ++i)
    world.step(zero, HandCommand::close);
  baton::bench::time_each_call(
      state, [&] { benchmark::DoNotOptimize(world.step(zero, HandCommand::close)); });
  state.counters["both_holding"] = world.truth().holder == baton::sim::RodHolder::both ? 1 : 0;
}
BENCHMARK(BM_WorldStep_ReceiverBothHolding);

void BM_WorldConstruct(benchmark::State& state) {
  baton::sim::Scenario s;
  for (auto _ : state) {
    baton::sim::World world(panda(), s);
    benchmark::DoNotOptimize(&world);
  }
}
BENCHMARK(BM_WorldConstruct);

}  // namespace

BENCHMARK_MAIN();
