#pragma once
// Counts MuJoCo's own heap allocations on the calling thread. MuJoCo is C: it allocates with
// malloc (mju_malloc), which allocation_counter.hpp (global operator new) does not see; while a
// MujocoAllocationHook lives, mju_malloc goes through a counter (MuJoCo's mju_user_malloc hook).
// Include only where MuJoCo is built (BATON_HAVE_MUJOCO).

#include <mujoco/mujoco.h>

#include <cstdint>
#include <cstdlib>

namespace baton::testing {

namespace detail {
inline thread_local std::uint64_t mujoco_allocations = 0;
inline void* counted_mujoco_malloc(std::size_t size) {
  ++mujoco_allocations;
  // Aligned to 64 bytes as MuJoCo's own allocator (mjModel's buffer layout assumes it); freed by
  // MuJoCo's default free().
  constexpr std::size_t align = 64;
  return std::aligned_alloc(align, (size + align - 1) / align * align);
}
}  // namespace detail

/// MuJoCo allocations (mju_malloc) made by this thread while a MujocoAllocationHook was alive.
inline std::uint64_t mujoco_allocations_on_this_thread() noexcept {
  return detail::mujoco_allocations;
}

/// While alive, every mju_malloc is counted (on the thread that calls it). Install it before the
/// code under test starts its threads; one at a time.
class MujocoAllocationHook {
 public:
  MujocoAllocationHook() noexcept : previous_(mju_user_malloc) {
    mju_user_malloc = detail::counted_mujoco_malloc;
  }
  ~MujocoAllocationHook() { mju_user_malloc = previous_; }
  MujocoAllocationHook(const MujocoAllocationHook&) = delete;
  MujocoAllocationHook& operator=(const MujocoAllocationHook&) = delete;

 private:
  void* (*previous_)(std::size_t);
};

}  // namespace baton::testing
