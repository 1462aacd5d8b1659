#pragma once
/// @file
/// The message of the error a call throws, for tests that pin an error's wording.

#include <exception>
#include <functional>
#include <string>

namespace pma::testing_support {

/// What `f` threw as an `Error`, or "no error" when it returned.
template <class Error = std::exception>
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace pma::testing_support
