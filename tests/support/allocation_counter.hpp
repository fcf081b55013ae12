#pragma once
// Counts heap allocations made through the global operator new (and malloc-backed containers that
// use it) on the calling thread, so tests can prove that a hot call allocates nothing.

#include <cstdint>

namespace baton::testing {

/// Number of global operator new calls made by this thread since it started.
std::uint64_t allocations_on_this_thread() noexcept;

/// Counts the allocations made by this thread while it is alive.
class AllocationCounter {
 public:
  AllocationCounter() noexcept : start_(allocations_on_this_thread()) {}
  /// Allocations since construction.
  [[nodiscard]] std::uint64_t count() const noexcept {
    return allocations_on_this_thread() - start_;
  }

 private:
  std::uint64_t start_;
};

}  // namespace baton::testing
