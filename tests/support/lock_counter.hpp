#pragma once
// Counts the locks taken on the calling thread: the test binary that uses it interposes the
// POSIX lock calls (pthread_mutex_lock and _trylock, pthread_rwlock_rdlock and _wrlock: what
// std::mutex, std::shared_mutex, std::condition_variable's waits and stdio's locks go through),
// counts each on the thread that takes it, and forwards to the C library's own. A lock taken
// without these calls (a raw futex, a spin on an atomic) is not seen.

#include <cstdint>

namespace baton::testing {

/// Number of POSIX lock calls made by this thread since it started.
std::uint64_t locks_on_this_thread() noexcept;

}  // namespace baton::testing
