#pragma once
/// @file
/// Test support: the number of pthread_mutex_lock and pthread_mutex_trylock calls so far in this executable, to show
/// that a loop's path takes no lock (std::mutex, std::lock_guard and spdlog's sinks all lock through them). The
/// replacements live in lock_counter.cpp and forward to the C library's.

#include <cstddef>

namespace pma::test {

[[nodiscard]] std::size_t lock_count();

}  // namespace pma::test
