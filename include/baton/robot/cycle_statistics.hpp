#pragma once
// Cycle-time statistics of a run (docs/realtime.md): a 1 µs histogram up to 20 ms (beyond: the
// last bin) and the exact maximum. Setup allocates; add() is noexcept and allocation-free.

#include <cstdint>
#include <vector>

namespace baton::robot {

/// A histogram of durations [s].
class Histogram {
 public:
  /// Bins of `resolution` [s] up to `range` [s].
  explicit Histogram(double resolution = 1e-6, double range = 20e-3);
  /// One sample [s] (a non-finite one is ignored).
  void add(double seconds) noexcept;
  /// The number of samples.
  std::uint64_t count() const noexcept { return count_; }
  /// The q-quantile (0…1) [s], to the bin's upper edge; 0 without samples.
  double quantile(double q) const noexcept;
  /// The largest sample [s].
  double max() const noexcept { return max_; }

 private:
  double resolution_;
  std::vector<std::uint32_t> bins_;
  std::uint64_t count_ = 0;
  double max_ = 0.0;
};

/// What a run's summary reports of its cycles [s].
struct CycleStatistics {
  std::uint64_t cycles = 0;  ///< cycles run
  /// Cycles whose computation (read → step → write) ended after the next cycle's deadline.
  std::uint64_t overruns = 0;
  /// Cycle start minus its deadline (t₀ + k·dt).
  double period_error_median = 0.0;  ///< [s]
  double period_error_p99 = 0.0;     ///< [s]
  double period_error_max = 0.0;     ///< [s]
  /// Cycle start to the end of write().
  double compute_median = 0.0;  ///< [s]
  double compute_p99 = 0.0;     ///< [s]
  double compute_max = 0.0;     ///< [s]
};

}  // namespace baton::robot
