#pragma once
/// @file
/// A mutex with priority inheritance (PTHREAD_PRIO_INHERIT): a thread of normal priority that holds it while a
/// SCHED_FIFO loop thread waits for it runs at the loop's priority until it lets go, so the loop waits for the
/// holder's short critical section only, never for whatever else the scheduler would run first. Meets the standard
/// Lockable requirements (std::unique_lock, std::condition_variable_any).

#include <pthread.h>

#include <cerrno>
#include <system_error>

namespace pma {

class PiMutex {
 public:
  PiMutex() {
    pthread_mutexattr_t attr;
    ::pthread_mutexattr_init(&attr);
    ::pthread_mutexattr_setprotocol(&attr, PTHREAD_PRIO_INHERIT);
    const int error = ::pthread_mutex_init(&mutex_, &attr);
    ::pthread_mutexattr_destroy(&attr);
    if (error != 0) throw std::system_error(error, std::generic_category(), "pthread_mutex_init");
  }
  ~PiMutex() { ::pthread_mutex_destroy(&mutex_); }
  PiMutex(const PiMutex&) = delete;
  PiMutex& operator=(const PiMutex&) = delete;

  void lock() {
    if (const int error = ::pthread_mutex_lock(&mutex_); error != 0) {
      throw std::system_error(error, std::generic_category(), "pthread_mutex_lock");
    }
  }
  bool try_lock() { return ::pthread_mutex_trylock(&mutex_) == 0; }
  void unlock() { ::pthread_mutex_unlock(&mutex_); }

 private:
  pthread_mutex_t mutex_;
};

}  // namespace pma
