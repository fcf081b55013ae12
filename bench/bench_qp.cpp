// Micro-benchmarks of baton::qp::Solver on generated eTaSL-like problems: one solve call per
// timed call (forming H from J, b, w included), cold and warm-started, for the Panda size (n = 7)
// and the scaling sizes (n = 25 / m = 20, n = 50 / m = 40). Median and p99 per call are reported
// as counters (bench_stats.hpp). The instance-file numbers of docs/qp.md come from `baton bench
// qp`.

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "baton/qp/solver.hpp"
#include "bench_stats.hpp"

namespace {

using baton::qp::Dimensions;
using baton::qp::Problem;
using baton::qp::Solver;

/// A random problem: Gaussian J, targets of scale `reach` (large: many active bounds), a box of
/// half-width 0.2–1.2, `ne` equality and `ni` inequality rows consistent with a point in the box.
Problem make_problem(std::mt19937& rng, int n, int m, int ne, int ni, double reach) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  Problem p;
  p.n = n;
  p.m = m;
  p.ne = ne;
  p.ni = ni;
  const auto un = static_cast<std::size_t>(n);
  for (int k = 0; k < m * n; ++k)
    p.J.push_back(gauss(rng));
  for (int k = 0; k < m; ++k) {
    p.b.push_back(reach * gauss(rng));
    p.w.push_back(0.5 + unif(rng));
  }
  p.wq.assign(un, 1.0);
  p.mu = 1e-3;
  std::vector<double> x0(un);
  for (std::size_t i = 0; i < un; ++i) {
    const double h = 0.2 + unif(rng);
    p.lb.push_back(-h);
    p.ub.push_back(h);
    x0[i] = (unif(rng) - 0.5) * h;
  }
  for (int r = 0; r < ne + ni; ++r) {
    double ax = 0.0;
    for (std::size_t i = 0; i < un; ++i) {
      const double a = gauss(rng);
      p.A.push_back(a);
      ax += a * x0[i];
    }
    p.lA.push_back(r < ne ? ax : ax - 0.2);
    p.uA.push_back(r < ne ? ax : ax + 0.2);
  }
  return p;
}

std::vector<Problem> pool(int n, int m, int ne, int ni, double reach) {
  std::mt19937 rng(12345);
  std::vector<Problem> problems;
  for (int k = 0; k < 64; ++k)
    problems.push_back(make_problem(rng, n, m, ne, ni, reach));
  return problems;
}

void cold(benchmark::State& state, int n, int m, int ne, int ni, double reach) {
  const std::vector<Problem> problems = pool(n, m, ne, ni, reach);
  Solver solver(Dimensions{n, m, ne + ni});
  std::size_t k = 0;
  baton::bench::time_each_call(state, [&] {
    benchmark::DoNotOptimize(solver.solve(problems[k].view()).objective);
    k = (k + 1) % problems.size();
  });
}

/// Warm: a smooth sequence (targets drift by 1 % per step), each solve warm-started from the last.
void warm(benchmark::State& state, int n, int m, int ne, int ni, double reach) {
  std::mt19937 rng(777);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Problem base = make_problem(rng, n, m, ne, ni, reach);
  std::vector<Problem> seq;
  for (int k = 0; k < 256; ++k) {
    for (double& v : base.b)
      v += 0.01 * reach * gauss(rng);
    seq.push_back(base);
  }
  Solver solver(Dimensions{n, m, ne + ni});
  std::size_t k = 0;
  baton::bench::time_each_call(state, [&] {
    benchmark::DoNotOptimize(solver.solve_warm(seq[k].view()).objective);
    k = (k + 1) % seq.size();
  });
}

void BM_Panda7_Box_Cold(benchmark::State& s) {
  cold(s, 7, 6, 0, 0, 1.0);
}
void BM_Panda7_Box_ManyActive_Cold(benchmark::State& s) {
  cold(s, 7, 6, 0, 0, 10.0);
}
void BM_Panda7_Rows_Cold(benchmark::State& s) {
  cold(s, 7, 6, 1, 2, 1.0);
}
void BM_Panda7_Box_Warm(benchmark::State& s) {
  warm(s, 7, 6, 0, 0, 1.0);
}
void BM_Panda7_Rows_Warm(benchmark::State& s) {
  warm(s, 7, 6, 1, 2, 1.0);
}
void BM_N25_M20_Cold(benchmark::State& s) {
  cold(s, 25, 20, 0, 0, 1.0);
}
void BM_N50_M40_Cold(benchmark::State& s) {
  cold(s, 50, 40, 0, 0, 1.0);
}
void BM_N25_M20_Rows_Cold(benchmark::State& s) {
  cold(s, 25, 20, 2, 8, 1.0);
}

BENCHMARK(BM_Panda7_Box_Cold);
BENCHMARK(BM_Panda7_Box_ManyActive_Cold);
BENCHMARK(BM_Panda7_Rows_Cold);
BENCHMARK(BM_Panda7_Box_Warm);
BENCHMARK(BM_Panda7_Rows_Warm);
BENCHMARK(BM_N25_M20_Cold);
BENCHMARK(BM_N50_M40_Cold);
BENCHMARK(BM_N25_M20_Rows_Cold);

}  // namespace

BENCHMARK_MAIN();
