// Benchmarks of the expr layer: one evaluate() (values + all partial derivatives) of
//  - the 7-joint Panda-like chain tool frame (pose + 6×7 geometric Jacobian),
//  - the reaching task functions of the paper, eq. 5–8, w.r.t. 7 joints and time,
//  - every link pose of the chain (7 outputs),
//  - 40 capsule distances: 8 robot capsules (7 links and the hand) × 5 capsules given as inputs
//    (the rod, the person's hand, forearm, upper arm and torso), each a segment_distance node,
//    all evaluated and, as a row pre-check would select them, 10 of them (evaluate(OutputSet)),
// plus the setup cost of compiling the reaching plan. median_ns / p99_ns are per call.

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "baton/expr/expr.hpp"
#include "bench_stats.hpp"

namespace {

using namespace baton::expr;

Frame urdf_origin(const Vector3& xyz, double roll) {
  Frame f;
  f.R = Eigen::AngleAxisd(roll, Vector3::UnitX()).toRotationMatrix();
  f.p = xyz;
  return f;
}

std::vector<Frame> panda_origins() {
  constexpr double h = std::numbers::pi / 2;
  return {urdf_origin({0, 0, 0.333}, 0),        urdf_origin({0, 0, 0}, -h),
          urdf_origin({0, -0.316, 0}, h),       urdf_origin({0.0825, 0, 0}, h),
          urdf_origin({-0.0825, 0.384, 0}, -h), urdf_origin({0, 0, 0}, h),
          urdf_origin({0.088, 0, 0}, h)};
}

std::vector<ScalarExpr> joints() {
  std::vector<ScalarExpr> q;
  for (int i = 0; i < 7; ++i) {
    std::string name = "q";  // (not "q" + to_string: GCC 12 -Wrestrict false positive)
    name += std::to_string(i + 1);
    q.push_back(variable(std::move(name), VariableKind::joint));
  }
  return q;
}

// T = T · Origin_i · Rot_z(q_i), as the model layer builds it; then the flange.
FrameExpr panda_tool(const std::vector<ScalarExpr>& q, std::vector<FrameExpr>* links = nullptr) {
  FrameExpr T = constant(Frame{});
  const auto origins = panda_origins();
  for (std::size_t i = 0; i < origins.size(); ++i) {
    T = T * constant(origins[i]) * frame(rot_axis(Vector3::UnitZ(), q[i]));
    if (links) links->push_back(T);
  }
  return T * constant(urdf_origin({0, 0, 0.107}, 0));
}

Eigen::VectorXd ready(int n) {
  Eigen::VectorXd q(n);
  q.setZero();
  q.head<7>() << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  return q;
}

void BM_PandaToolFrame(benchmark::State& state) {
  const auto q = joints();
  PlanBuilder pb(q);
  const auto tool = pb.add(panda_tool(q));
  Plan plan = pb.compile();
  Eigen::VectorXd x = ready(7);
  double k = 0.0;
  baton::bench::time_each_call(state, [&] {
    x[0] = 1e-3 * k;
    k = k > 1000.0 ? 0.0 : k + 1.0;
    plan.set_variables(x);
    plan.evaluate();
    benchmark::DoNotOptimize(plan.value(tool).p.data());
    benchmark::DoNotOptimize(plan.jacobian(tool).data());
  });
  state.counters["instructions"] = plan.num_instructions();
}
BENCHMARK(BM_PandaToolFrame);

void BM_PandaAllLinks(benchmark::State& state) {
  const auto q = joints();
  PlanBuilder pb(q);
  std::vector<FrameExpr> links;
  pb.add(panda_tool(q, &links));
  std::vector<Output<Frame>> outs;
  for (const auto& l : links)
    outs.push_back(pb.add(l));
  Plan plan = pb.compile();
  Eigen::VectorXd x = ready(7);
  double k = 0.0;
  baton::bench::time_each_call(state, [&] {
    x[1] = -0.785 + 1e-3 * k;
    k = k > 1000.0 ? 0.0 : k + 1.0;
    plan.set_variables(x);
    plan.evaluate();
    benchmark::DoNotOptimize(plan.jacobian(outs.back()).data());
  });
  state.counters["instructions"] = plan.num_instructions();
}
BENCHMARK(BM_PandaAllLinks);

struct ReachingPlan {
  Plan plan;
  Output<Vector3> e_transl;
  Output<double> e_rot_x, e_rot_y;
};

// e_transl = p_tf(q) − p_traj(t); e_rot = log(R_trajᵀ R_tf)^∨; e_rot,x/y = rows x, y of
// R_objᵀ e_rot; p_traj/R_traj: lerp/slerp with a minimum-jerk profile from the start pose (input)
// to the measured object pose (input).
ReachingPlan reaching_plan() {
  const auto q = joints();
  const ScalarExpr t = variable("time", VariableKind::time);
  std::vector<ScalarExpr> columns = q;
  columns.push_back(t);
  PlanBuilder pb(columns);
  const FrameExpr tf = panda_tool(q);
  const FrameExpr start = input_frame("start");
  const FrameExpr object = input_frame("object");
  const ScalarExpr s = min_jerk(t, input_scalar("t0"), input_scalar("duration"));
  const VectorExpr p_traj = lerp(origin(start), origin(object), s);
  const RotationExpr R_traj = slerp(rotation(start), rotation(object), s);
  const VectorExpr w_err = log(inverse(R_traj) * rotation(tf));
  const VectorExpr w_obj = inverse(rotation(object)) * w_err;
  ReachingPlan r;
  r.e_transl = pb.add(origin(tf) - p_traj);
  r.e_rot_x = pb.add(x(w_obj));
  r.e_rot_y = pb.add(y(w_obj));
  r.plan = pb.compile();
  return r;
}

void BM_ReachingEq5To8(benchmark::State& state) {
  ReachingPlan r = reaching_plan();
  Plan& plan = r.plan;
  const auto start = plan.input_frame("start");
  const auto object = plan.input_frame("object");
  const auto t0 = plan.input_scalar("t0");
  const auto duration = plan.input_scalar("duration");
  Frame s0;
  s0.p = Vector3(0.3, 0.0, 0.5);
  s0.R = Eigen::AngleAxisd(std::numbers::pi, Vector3::UnitX()).toRotationMatrix();
  Frame obj;
  obj.p = Vector3(0.55, 0.2, 0.35);
  obj.R = Eigen::AngleAxisd(0.8, Vector3(1, 2, 0.5).normalized()).toRotationMatrix();
  Eigen::VectorXd x = ready(8);
  double k = 0.0;
  baton::bench::time_each_call(state, [&] {
    x[7] = 0.001 * k;  // time walks through the trajectory
    k = k > 2000.0 ? 0.0 : k + 1.0;
    plan.set_variables(x);
    plan.set_input(start, s0);
    plan.set_input(object, obj);
    plan.set_input(t0, 0.0);
    plan.set_input(duration, 1.5);
    plan.evaluate();
    benchmark::DoNotOptimize(plan.jacobian(r.e_transl).data());
    benchmark::DoNotOptimize(plan.jacobian(r.e_rot_x).data());
    benchmark::DoNotOptimize(plan.jacobian(r.e_rot_y).data());
  });
  state.counters["instructions"] = plan.num_instructions();
}
BENCHMARK(BM_ReachingEq5To8);

struct DistancePlan {
  Plan plan;
  std::vector<Output<double>> distances;
};

DistancePlan distance_plan() {
  const auto q = joints();
  PlanBuilder pb(q);
  std::vector<FrameExpr> links;
  const FrameExpr tool = panda_tool(q, &links);
  // Robot capsules: a segment along each link's z [m] and radius [m]; the hand along the tool's y.
  std::vector<std::pair<VectorExpr, VectorExpr>> robot;
  for (const auto& l : links)
    robot.emplace_back(l * constant(Vector3(0, 0, -0.08)), l * constant(Vector3(0, 0, 0.08)));
  robot.emplace_back(tool * constant(Vector3(0, -0.1, 0)), tool * constant(Vector3(0, 0.1, 0)));
  DistancePlan r;
  for (int o = 0; o < 5; ++o) {
    const std::string name = "object" + std::to_string(o);
    const VectorExpr a = input_vector(name + ".a"), b = input_vector(name + ".b");
    for (const auto& [ra, rb] : robot)
      r.distances.push_back(pb.add(segment_distance(ra, rb, a, b) - 0.06 - 0.04));
  }
  r.plan = pb.compile();
  return r;
}

void set_objects(Plan& plan) {
  for (int o = 0; o < 5; ++o) {
    const std::string name = "object" + std::to_string(o);
    const Vector3 a(0.5 + 0.05 * o, -0.3 + 0.15 * o, 0.2 + 0.1 * o);
    plan.set_input(plan.input_vector(name + ".a"), a);
    plan.set_input(plan.input_vector(name + ".b"), Vector3(a + Vector3(0.0, 0.1, 0.25)));
  }
}

void BM_Distances40(benchmark::State& state) {
  DistancePlan r = distance_plan();
  Plan& plan = r.plan;
  set_objects(plan);
  Eigen::VectorXd x = ready(7);
  double k = 0.0;
  baton::bench::time_each_call(state, [&] {
    x[0] = 1e-3 * k;
    k = k > 1000.0 ? 0.0 : k + 1.0;
    plan.set_variables(x);
    plan.evaluate();
    benchmark::DoNotOptimize(plan.jacobian(r.distances.back()).data());
  });
  state.counters["instructions"] = plan.num_instructions();
  state.counters["distances"] = static_cast<double>(r.distances.size());
}
BENCHMARK(BM_Distances40);

void BM_Distances40Subset10(benchmark::State& state) {
  DistancePlan r = distance_plan();
  Plan& plan = r.plan;
  set_objects(plan);
  OutputSet active = plan.output_set();
  for (std::size_t i = 0; i < r.distances.size(); i += 4)
    active.insert(r.distances[i]);
  Eigen::VectorXd x = ready(7);
  double k = 0.0;
  baton::bench::time_each_call(state, [&] {
    x[0] = 1e-3 * k;
    k = k > 1000.0 ? 0.0 : k + 1.0;
    plan.set_variables(x);
    plan.evaluate(active);
    benchmark::DoNotOptimize(plan.jacobian(r.distances.front()).data());
  });
  state.counters["instructions"] = plan.num_instructions(active);
  state.counters["distances"] = active.count();
}
BENCHMARK(BM_Distances40Subset10);

void BM_CompileReaching(benchmark::State& state) {
  baton::bench::time_each_call(state, [&] {
    ReachingPlan r = reaching_plan();
    benchmark::DoNotOptimize(&r);
  });
}
BENCHMARK(BM_CompileReaching);

}  // namespace

BENCHMARK_MAIN();
