#pragma once
// Per-call timing for Google Benchmark: every call inside the benchmark loop is timed on its own,
// and the median and 99th percentile of those times are reported as counters (in ns), next to
// Google Benchmark's mean. The clock's own cost, measured once, is subtracted.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <utility>
#include <cstddef>
#include <vector>

namespace baton::bench {

using Clock = std::chrono::steady_clock;

/// Median cost of one pair of clock reads [ns].
inline double clock_overhead_ns() {
  static const double overhead = [] {
    std::vector<double> samples(20001);
    for (double& s : samples) {
      const auto t0 = Clock::now();
      const auto t1 = Clock::now();
      s = std::chrono::duration<double, std::nano>(t1 - t0).count();
    }
    std::nth_element(samples.begin(), samples.begin() + samples.size() / 2, samples.end());
    return samples[samples.size() / 2];
  }();
  return overhead;
}

/// The q-quantile (0 ≤ q ≤ 1) of samples; reorders them.
inline double quantile(std::vector<double>& samples, double q) {
  if (samples.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(samples.size() - 1) + 0.5);
  std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(k),
                   samples.end());
  return samples[k];
}

/// Runs `prepare` (untimed) and then `call` once per benchmark iteration, timing each call, and
/// reports median_ns and p99_ns.
template <typename Prepare, typename Call>
void time_each_call(benchmark::State& state, Prepare&& prepare, Call&& call) {
  const double overhead = clock_overhead_ns();
  std::vector<double> samples;
  samples.reserve(1 << 20);
  for (auto _ : state) {
    prepare();
    const auto t0 = Clock::now();
    call();
    const auto t1 = Clock::now();
    if (samples.size() < samples.capacity()) {
      samples.push_back(
          std::max(0.0, std::chrono::duration<double, std::nano>(t1 - t0).count() - overhead));
    }
  }
  state.counters["median_ns"] = quantile(samples, 0.5);
  state.counters["p99_ns"] = quantile(samples, 0.99);
}

/// Runs `call` once per benchmark iteration, timing each call, and reports median_ns and p99_ns.
template <typename Call>
void time_each_call(benchmark::State& state, Call&& call) {
  time_each_call(state, [] {}, std::forward<Call>(call));
}

}  // namespace baton::bench
