#pragma once
/// @file
/// Reading and writing demonstrations (docs/math.md §1): CSV files, and the MATLAB files of the LASA Handwriting data
/// set. Part of pma::scenario: the plant core itself touches no files. The LASA data set may not be
/// redistributed: the project never ships or downloads it, the user passes its path.

#include <filesystem>
#include <vector>

#include "plant/core/demonstration.hpp"

namespace pma {

/// Reads demonstrations from a CSV file. The first line is a header naming the columns, exactly
///     demo,t,x0,...,x{d-1}            or      demo,t,x0,...,x{d-1},v0,...,v{d-1}
/// (spaces around fields are ignored, blank lines skipped). `demo` is a label; rows with the same label form one
/// demonstration, in file order, and the demonstrations come in the order their labels first appear. t must be
/// strictly increasing within a demonstration, which needs at least 2 rows. Without v columns the velocities are
/// finite differences: at inner samples the derivative of the parabola through the three neighbours,
///     v_j = (h1^2 (x_{j+1} - x_j) + h2^2 (x_j - x_{j-1})) / (h1 h2 (h1 + h2)),  h1 = t_j - t_{j-1}, h2 = t_{j+1} - t_j
/// (the central difference (x_{j+1} - x_{j-1}) / (2h) when h1 = h2 = h, exact for quadratic paths), and one-sided
/// differences at both ends.
/// Throws std::runtime_error, naming the file, the line number and what was expected, if the file does not exist
/// or is not a regular file (a device or a pipe, never read), is larger than kMaxDataFileBytes (refused before it
/// is read), cannot be read, the header is missing or malformed, a row has the wrong number of columns, a value is not
/// a number or not finite, t does not increase, or a demonstration has fewer than 2 rows.
[[nodiscard]] std::vector<Demonstration> load_demonstrations_csv(const std::filesystem::path& path);

/// Writes demos in the format of load_demonstrations_csv, with v columns, demo labels 0..N-1 and 17 significant
/// digits, so that loading the file gives back the same doubles. Throws std::invalid_argument if demos is empty, a
/// demonstration is invalid or their dimensions differ; std::runtime_error if the file cannot be written.
void save_demonstrations_csv(const std::filesystem::path& path, const std::vector<Demonstration>& demos);

/// Reads demonstrations from a LASA MAT file (load_lasa_mat) when the extension is .mat in any letter case or the
/// file starts with a MAT file's header, else from a CSV file (load_demonstrations_csv).
[[nodiscard]] std::vector<Demonstration> load_demonstrations(const std::filesystem::path& path);

/// Reads a LASA Handwriting data set file: a MATLAB variable `demos`, a 1 x N cell array of structs with fields
/// pos (d x n double, 2 x 1000 in the data set), vel (d x n), t (1 x n, strictly increasing) and dt (positive
/// scalar). dt is validated but not returned (t carries the timing). Throws std::runtime_error naming the file, the
/// demonstration (MATLAB's 1-based demos{i}) and the field when the file is missing or not a regular file, larger
/// than kMaxDataFileBytes (refused before it is read), empty, not a MAT file (no
/// MATLAB header) or truncated (a data element longer than the rest of the file), `demos` is missing (the message
/// lists the variables there are), or any shape, type or value differs from that layout.
[[nodiscard]] std::vector<Demonstration> load_lasa_mat(const std::filesystem::path& path);

}  // namespace pma
