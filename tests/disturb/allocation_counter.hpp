#pragma once
/// @file
/// Test support: the number of global operator new calls so far in this executable, to show that a hot-loop
/// function never allocates. The replacement operators live in allocation_counter.cpp, a separate translation
/// unit, so that GCC does not inline free() into callers and flag new/free as mismatched.

#include <cstddef>

namespace pma::test {

[[nodiscard]] std::size_t allocation_count();

}  // namespace pma::test
