#pragma once
/// @file
/// Checks of command-line values that word their refusal as the configuration errors do, the value as typed:
///     --time-scale: expected a number > 0, got '0'
/// (CLI11 puts the option's name first). A refusal ends the program with exit status 2 (app/main.cpp), as a
/// ConfigError does.

#include <CLI/CLI.hpp>

#include <string>

#include "config/schema.hpp"

namespace pma::cli {

/// A finite number within `range`.
[[nodiscard]] CLI::Validator number_in(const schema::Range& range);
/// An integer (decimal digits, an optional sign) within `range`.
[[nodiscard]] CLI::Validator integer_in(const schema::Range& range);
/// Throws ConfigError "<option>: expected a folder, got 'x', which is a file" unless `folder` is one to write
/// into: an existing folder this process can create files in, or a path whose nearest existing ancestor is such a
/// folder. Refuses a file, a path below a file, and a place where nothing can be created (tried by creating and
/// removing a probe folder, so that a read-only file system is refused even for root); leaves nothing behind.
/// Called by the commands that write an output folder, so that its default is checked as well as a given value.
void require_output_folder(const std::string& option, const std::string& folder);

}  // namespace pma::cli
