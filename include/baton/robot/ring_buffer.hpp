#pragma once
// A lock-free single-producer single-consumer ring of trivially copyable records: the cycle
// thread pushes, the writer thread pops. Capacity fixed at construction (setup allocates); push
// and pop are noexcept, allocation-free and wait-free (push fails when full: the caller counts).

#include <atomic>
#include <cstddef>
#include <new>
#include <type_traits>
#include <vector>

namespace baton::robot {

/// One producer, one consumer, a fixed capacity, no lock.
template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  /// Holds up to `capacity` records (rounded up to a power of two, at least 2).
  explicit SpscRing(std::size_t capacity) {
    std::size_t n = 2;
    while (n < capacity)
      n *= 2;
    slots_.resize(n);
    mask_ = n - 1;
  }
  SpscRing(const SpscRing&) = delete;             ///< not copyable
  SpscRing& operator=(const SpscRing&) = delete;  ///< not copyable

  /// Producer only. False (nothing written) when full.
  bool push(const T& value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) > mask_) return false;
    slots_[head & mask_] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  /// Consumer only. False when empty.
  bool pop(T& value) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    value = slots_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  /// The number of records it holds.
  std::size_t capacity() const noexcept { return mask_ + 1; }

 private:
  std::vector<T> slots_;
  std::size_t mask_ = 0;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace baton::robot
