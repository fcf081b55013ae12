// grasp_choice: one evaluation of the grasp choice (GraspChooser::evaluate, grasp_choice.hpp) with
// the default parameters — every member of the rod's family in both hand orientations, each with
// its damped IK iterations from the measured joints and its clearance terms — on the Panda at its
// ready pose, for the nominal offer (0.55, 0, 0.40) m and for workspace-0908's high offer close to
// the base (seed 1). The skill runs it at a reach's start and on a re-evaluation, within a 1 ms
// control cycle.
#include <Eigen/Geometry>
#include <filesystem>

#include "baton/handover/grasp_choice.hpp"
#include "baton/handover/parameters.hpp"
#include "baton/handover/phases.hpp"
#include "bench_stats.hpp"

namespace {

using baton::expr::Vector3;
using baton::handover::GraspChooser;
using baton::handover::GraspScene;
using baton::handover::Parameters;

void run(benchmark::State& state, const Vector3& p, Vector3 axis) {
  const auto panda =
      baton::model::RobotModel::panda(std::filesystem::path(BATON_SOURCE_DIR) / "models");
  const Eigen::VectorXd q = panda.description().ready;
  const Parameters params;
  const baton::handover::AvoidanceParameters& a = params.avoidance;
  GraspChooser chooser(panda, panda.link_index("panda_grasp_centre"), params.grasp_choice);
  // The rod at p along axis, x of {obj} away from the base's axis; the person's hand at its held
  // end, the person beyond the offer.
  axis.normalize();
  GraspScene s;
  const Vector3 radial = Vector3(p.x(), p.y(), 0.0).normalized();
  const Vector3 x = (radial - axis * axis.dot(radial)).normalized();
  s.object.R.col(0) = x;
  s.object.R.col(1) = axis.cross(x);
  s.object.R.col(2) = axis;
  s.object.p = p;
  s.tool = panda.link_pose("panda_grasp_centre", q);
  s.depth = params.reach_contact_depth;
  s.standoff = params.reaching.standoff;
  s.rod_a = p - a.grip_far * axis;
  s.rod_b = p + a.rod_top * axis;
  s.rod_radius = a.rod_radius;
  s.hand_a = p - a.grip_near * axis;
  s.hand_b = p - a.grip_far * axis;
  s.hand_radius = a.person_hand_radius;
  s.person_direction = true;
  s.towards_person = p + Vector3(p.x(), p.y(), 0.0);
  s.preferred = baton::handover::closest_symmetric_rotation(
      s.object.R, s.tool.R, Vector3(p - s.tool.p), params.reaching.approach_cone);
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
