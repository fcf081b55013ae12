// grasp_choice: one evaluation of the grasp choice (GraspChooser::evaluate, grasp_choice.hpp) with
// the default parameters — every member of the rod's family in both hand orientations, each with
// its damped IK iterations from the measured joints and its clearance terms — on the Panda at its
// ready pose, for the nominal offer (0.55, 0, 0.40) m and for workspace-0908's high offer close to
// the base (seed 1). The skill runs it at a reach's start and on a re-evaluation, within a 1 ms
// control cycle.
#include <filesystem>

#include "baton/handover/grasp_choice.hpp"
#include "baton/handover/parameters.hpp"
#include "bench_stats.hpp"
#include "handover/offer_scene.hpp"

namespace {

using baton::expr::Vector3;
using baton::handover::GraspChooser;
using baton::handover::GraspScene;
using baton::handover::Parameters;

void run(benchmark::State& state, const Vector3& p, const Vector3& axis) {
  const auto panda =
      baton::model::RobotModel::panda(std::filesystem::path(BATON_SOURCE_DIR) / "models");
  const Eigen::VectorXd q = panda.description().ready;
  const Parameters params;
  GraspChooser chooser(panda, panda.link_index("panda_grasp_centre"), params.grasp_choice);
  const GraspScene s = baton::handover::offer_scene(panda, q, p, axis);
  baton::bench::time_each_call(state, [&] { benchmark::DoNotOptimize(chooser.evaluate(s, q)); });
  state.counters["candidates"] = static_cast<double>(chooser.candidates().size());
}

void BM_GraspChoiceNominal(benchmark::State& state) {
  run(state, Vector3(0.55, 0.0, 0.40), Vector3::UnitZ());
}
void BM_GraspChoiceHighNearTheBase(benchmark::State& state) {
  run(state, Vector3(0.1911, 0.1059, 0.9026), Vector3(0.6881, 0.0526, 0.7237));
}

BENCHMARK(BM_GraspChoiceNominal)->Iterations(2000);
BENCHMARK(BM_GraspChoiceHighNearTheBase)->Iterations(2000);

}  // namespace

BENCHMARK_MAIN();
