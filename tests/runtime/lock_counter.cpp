#include "lock_counter.hpp"

#include <dlfcn.h>
#include <pthread.h>

#include <atomic>

namespace {

std::atomic<std::size_t> g_locks{0};

using LockCall = int (*)(pthread_mutex_t*);

// The C library's own functions, found at the first call (which may come before static initialisation; no
// function-local static: its guard could lock).
std::atomic<LockCall> g_lock{nullptr};
std::atomic<LockCall> g_trylock{nullptr};

LockCall next(std::atomic<LockCall>& slot, const char* name) {
  LockCall call = slot.load(std::memory_order_acquire);
  if (call == nullptr) {
    call = reinterpret_cast<LockCall>(::dlsym(RTLD_NEXT, name));
    slot.store(call, std::memory_order_release);
  }
  return call;
}

}  // namespace

namespace pma::test {
std::size_t lock_count() { return g_locks.load(); }
}  // namespace pma::test

extern "C" int pthread_mutex_lock(pthread_mutex_t* mutex) noexcept {
  g_locks.fetch_add(1, std::memory_order_relaxed);
  return next(g_lock, "pthread_mutex_lock")(mutex);
}

extern "C" int pthread_mutex_trylock(pthread_mutex_t* mutex) noexcept {
  g_locks.fetch_add(1, std::memory_order_relaxed);
  return next(g_trylock, "pthread_mutex_trylock")(mutex);
}
