#include "support/lock_counter.hpp"

#include <dlfcn.h>
#include <pthread.h>

namespace {
thread_local std::uint64_t g_locks = 0;

// The C library's own function behind an interposed name, looked up once (the dynamic linker's
// lookup locks through its own internal calls, not through these names).
template <typename F>
F next(F& cached, const char* name) noexcept {
  if (cached == nullptr) cached = reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
  return cached;
}

int (*g_mutex_lock)(pthread_mutex_t*) = nullptr;
int (*g_mutex_trylock)(pthread_mutex_t*) = nullptr;
int (*g_rwlock_rdlock)(pthread_rwlock_t*) = nullptr;
int (*g_rwlock_wrlock)(pthread_rwlock_t*) = nullptr;
}  // namespace

extern "C" {
int pthread_mutex_lock(pthread_mutex_t* mutex) {
  ++g_locks;
  return next(g_mutex_lock, "pthread_mutex_lock")(mutex);
}
int pthread_mutex_trylock(pthread_mutex_t* mutex) {
  ++g_locks;
  return next(g_mutex_trylock, "pthread_mutex_trylock")(mutex);
}
int pthread_rwlock_rdlock(pthread_rwlock_t* lock) {
  ++g_locks;
  return next(g_rwlock_rdlock, "pthread_rwlock_rdlock")(lock);
}
int pthread_rwlock_wrlock(pthread_rwlock_t* lock) {
  ++g_locks;
  return next(g_rwlock_wrlock, "pthread_rwlock_wrlock")(lock);
}
}

namespace baton::testing {
std::uint64_t locks_on_this_thread() noexcept {
  return g_locks;
}
}  // namespace baton::testing
