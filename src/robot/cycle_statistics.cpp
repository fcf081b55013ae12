#include "baton/robot/cycle_statistics.hpp"

#include <algorithm>
#include <cmath>

namespace baton::robot {

Histogram::Histogram(double resolution, double range)
    : resolution_(resolution),
      bins_(static_cast<std::size_t>(std::ceil(range / resolution)) + 1, 0) {}

void Histogram::add(double seconds) noexcept {
  if (!std::isfinite(seconds)) return;
  const double s = std::max(0.0, seconds);
  const double b = std::floor(s / resolution_);
  const std::size_t k =
      b >= static_cast<double>(bins_.size() - 1) ? bins_.size() - 1 : static_cast<std::size_t>(b);
  ++bins_[k];
  ++count_;
  max_ = std::max(max_, s);
}

double Histogram::quantile(double q) const noexcept {
  if (count_ == 0) return 0.0;
  const double target = std::clamp(q, 0.0, 1.0) * static_cast<double>(count_);
  std::uint64_t seen = 0;
  for (std::size_t k = 0; k < bins_.size(); ++k) {
    seen += bins_[k];
    if (static_cast<double>(seen) >= target && seen > 0) {
      return std::min(max_, static_cast<double>(k + 1) * resolution_);
    }
  }
  return max_;
}

}  // namespace baton::robot
