// prediction: one cycle of the transfer point prediction (TransferPointPredictor::update,
// perception.hpp) with the default parameters, fed a person's reach as the skill sees it every
// 1 ms cycle — a 0.9 s minimum-jerk reach of the grip over 0.52 m, the rod turning by 0.6 rad,
// then 0.6 s at rest, repeated — so that the timed calls cover the motion's start, its peak,
// the prediction holding and its end. The skill runs it once per control cycle.
#include <Eigen/Geometry>
#include <algorithm>
#include <vector>

#include "baton/handover/perception.hpp"
#include "bench_stats.hpp"

namespace {

using baton::expr::Frame;
using baton::expr::Vector3;
using baton::handover::TransferPointPredictor;
using baton::handover::TransferPredictionParameters;

constexpr double kDt = 1e-3;

struct Sample {
  Frame object;
  Vector3 grip;
};

// One period of the workload: the reach and the rest after it, at 1 kHz.
std::vector<Sample> reach_and_rest() {
  const Vector3 from(1.0, 0.35, 0.15), to(0.55, 0.10, 0.40);
  std::vector<Sample> samples;
  for (double t = 0.0; t < 1.5; t += kDt) {
    const double x = std::min(t / 0.9, 1.0);
    const double s = x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
    const Vector3 grip = from + s * (to - from);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.6 * s, Vector3::UnitX()).toRotationMatrix();
    samples.push_back({Frame{R, grip + 0.14 * R.col(2)}, grip});
  }
  return samples;
}

void BM_TransferPointPrediction(benchmark::State& state) {
  const std::vector<Sample> samples = reach_and_rest();
  TransferPointPredictor predictor{TransferPredictionParameters{}};
  std::size_t k = samples.size() - 1;
  double t = 0.0;
  baton::bench::time_each_call(
      state,
      [&] {
        k = (k + 1) % samples.size();
        t += kDt;
      },
      [&] {
        const Sample& s = samples[k];
        benchmark::DoNotOptimize(predictor.update(t, s.object, s.grip, true));
      });
}

BENCHMARK(BM_TransferPointPrediction)->Iterations(150000);

}  // namespace

BENCHMARK_MAIN();
