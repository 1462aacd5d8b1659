#include "scenario/demonstration_io.hpp"

#include <matio.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

#include "config/csv_table.hpp"
#include "scenario/mat_bounds.hpp"

namespace pma {
namespace {

using Eigen::Index;

// ---------------------------------------------------------------------------------------------------------------
// CSV

std::string format_double(double v) {
  char buf[32];
  const int len = std::snprintf(buf, sizeof buf, "%.17g", v);
  return {buf, static_cast<std::size_t>(len)};
}

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    const std::size_t length = comma == std::string_view::npos ? std::string_view::npos : comma - start;
    fields.push_back(trim(line.substr(start, length)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

/// A header as a message shows it: quoted and cut at 80 characters when it is text, else only its length, so that
/// a binary file never reaches the terminal.
std::string printable(std::string_view line) {
  const bool text = std::all_of(line.begin(), line.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u == '\t' || (u >= 0x20 && u != 0x7f);  // UTF-8 bytes (>= 0x80) are text too
  });
  if (!text) return "(binary data, " + std::to_string(line.size()) + " bytes before the first newline)";
  if (line.size() > 80) return "'" + std::string(line.substr(0, 77)) + "...'";
  return "'" + std::string(line) + "'";
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i == 0 ? "" : ",") + names[i];
  return out;
}

class CsvError {
 public:
  explicit CsvError(const std::filesystem::path& path) : file_(path.string()) {}

  [[noreturn]] void at_line(std::size_t line, const std::string& what) const {
    throw std::runtime_error(file_ + ":" + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void in_file(const std::string& what) const { throw std::runtime_error(file_ + ": " + what); }

 private:
  std::string file_;
};

/// The column names of a valid header, or an empty vector. Sets d and has_vel.
std::vector<std::string> parse_header(std::string_view line, Index& d, bool& has_vel) {
  const std::vector<std::string_view> fields = split_fields(line);
  if (fields.size() < 3 || fields[0] != "demo" || fields[1] != "t") return {};
  std::size_t x_count = 0;
  while (2 + x_count < fields.size() && fields[2 + x_count] == "x" + std::to_string(x_count)) ++x_count;
  if (x_count == 0) return {};
  const std::size_t rest = fields.size() - 2 - x_count;
  if (rest != 0 && rest != x_count) return {};
  for (std::size_t j = 0; j < rest; ++j) {
    if (fields[2 + x_count + j] != "v" + std::to_string(j)) return {};
  }
  d = static_cast<Index>(x_count);
  has_vel = rest != 0;
  return {fields.begin(), fields.end()};
}

/// Rows of one demonstration while the file is read.
struct DemoRows {
  std::string label;
  std::vector<double> t;
  std::vector<double> pos;  // row after row, d values each
  std::vector<double> vel;
  std::size_t last_line = 0;
};

/// Velocities by finite differences (see load_demonstrations_csv): exact for quadratic paths inside.
Eigen::MatrixXd finite_difference_velocities(const Eigen::MatrixXd& pos, const Eigen::VectorXd& t) {
  const Index n = pos.cols();
  Eigen::MatrixXd vel(pos.rows(), n);
  vel.col(0) = (pos.col(1) - pos.col(0)) / (t[1] - t[0]);
  vel.col(n - 1) = (pos.col(n - 1) - pos.col(n - 2)) / (t[n - 1] - t[n - 2]);
  for (Index j = 1; j + 1 < n; ++j) {
    const double h1 = t[j] - t[j - 1];
    const double h2 = t[j + 1] - t[j];
    vel.col(j) =
        (h1 * h1 * (pos.col(j + 1) - pos.col(j)) + h2 * h2 * (pos.col(j) - pos.col(j - 1))) / (h1 * h2 * (h1 + h2));
  }
  return vel;
}

// ---------------------------------------------------------------------------------------------------------------
// MAT

struct MatCloser {
  void operator()(mat_t* mat) const { Mat_Close(mat); }
};
struct MatVarFreer {
  void operator()(matvar_t* var) const { Mat_VarFree(var); }
};

std::string class_name(matio_classes c) {
  switch (c) {
    case MAT_C_EMPTY: return "empty";
    case MAT_C_CELL: return "cell";
    case MAT_C_STRUCT: return "struct";
    case MAT_C_OBJECT: return "object";
    case MAT_C_CHAR: return "char";
    case MAT_C_SPARSE: return "sparse";
    case MAT_C_DOUBLE: return "double";
    case MAT_C_SINGLE: return "single";
    case MAT_C_INT8: return "int8";
    case MAT_C_UINT8: return "uint8";
    case MAT_C_INT16: return "int16";
    case MAT_C_UINT16: return "uint16";
    case MAT_C_INT32: return "int32";
    case MAT_C_UINT32: return "uint32";
    case MAT_C_INT64: return "int64";
    case MAT_C_UINT64: return "uint64";
    case MAT_C_FUNCTION: return "function";
    case MAT_C_OPAQUE: return "opaque";
  }
  return "unknown";
}

std::string dims_of(const matvar_t& var) {
  std::string out;
  for (int i = 0; i < var.rank; ++i) out += (i == 0 ? "" : "x") + std::to_string(var.dims[i]);
  return out.empty() ? "0-d" : out;
}

/// A MAT file's first 128 bytes: text starting "MATLAB" (level 5 and 7.3 files), then at 126..127 the endian
/// indicator, "IM" for a little-endian file.
constexpr std::size_t kMatHeaderBytes = 128;

bool has_mat_header(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[6] = {};
  return in.read(head, sizeof head) && std::string_view(head, sizeof head) == "MATLAB";
}

/// Checks what matio does not report itself, so that a damaged file is not taken for one without `demos`, and what
/// it would allocate from a damaged header: the file is not empty, has the header of a MAT file, and (level 5)
/// every data element fits and every array's size is backed by its data (scenario/mat_bounds.hpp). Throws
/// std::runtime_error naming the file.
void check_mat_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error(file + ": cannot open: no such file (expected a LASA MAT file)");
  }
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(file + ": cannot read the file size: " + ec.message());
  if (size == 0) throw std::runtime_error(file + ": not a MAT file: the file is empty");
  if (size > kMaxDataFileBytes) {
    throw std::runtime_error(file + ": expected a LASA MAT file of at most " + std::to_string(kMaxDataFileBytes) +
                             " bytes, got " + std::to_string(size));
  }
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes(static_cast<std::size_t>(size));
  if (!in.read(bytes.data(), static_cast<std::streamsize>(size))) {
    throw std::runtime_error(file + ": cannot read the file");
  }
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  if (size < kMatHeaderBytes || std::string_view(bytes.data(), 6) != "MATLAB") {
    throw std::runtime_error(file +
                             ": not a MAT file: expected the 128-byte header of a MATLAB MAT file (text "
                             "starting 'MATLAB 5.0 MAT-file'), got " +
                             (size < kMatHeaderBytes ? std::to_string(size) + " bytes" : std::string("other data")));
  }
  const bool little = b[126] == 'I' && b[127] == 'M';
  if (!little && !(b[126] == 'M' && b[127] == 'I')) {
    throw std::runtime_error(file + ": not a MAT file: its header has no endian indicator ('IM' or 'MI' at byte 126)");
  }
  // matio goes by the version field, not the header's text (which may say 7.3 over level-5 data).
  const unsigned version = little ? b[124] | b[125] << 8 : b[124] << 8 | b[125];
  if (version == 0x0200) return;  // 7.3: HDF5 inside, read by its own library
  check_mat5_bounds(std::string_view(bytes.data(), bytes.size()), little, file);
}

/// The names of the file's variables.
std::vector<std::string> variable_names(mat_t* mat) {
  Mat_Rewind(mat);
  std::vector<std::string> names;
  while (matvar_t* info = Mat_VarReadNextInfo(mat)) {
    names.emplace_back(info->name != nullptr ? info->name : "?");
    Mat_VarFree(info);
  }
  return names;
}

/// Reads the LASA fields of one demos{i} struct, every message prefixed with "<file>: demos{i}".
class LasaDemoReader {
 public:
  LasaDemoReader(std::string prefix, matvar_t* cell) : prefix_(std::move(prefix)), cell_(cell) {}

  Demonstration read() const {
    if (cell_ == nullptr || cell_->class_type != MAT_C_STRUCT) {
      fail(": expected a struct with fields pos, vel, t, dt, got " +
           (cell_ == nullptr ? std::string("nothing") : class_name(cell_->class_type)));
    }
    if (cell_->rank != 2 || cell_->dims[0] != 1 || cell_->dims[1] != 1) {
      fail(": expected a 1x1 struct, got a " + dims_of(*cell_) + " struct array");
    }
    const matvar_t& pos = real_matrix("pos");
    const matvar_t& vel = real_matrix("vel");
    const matvar_t& t = real_matrix("t");
    const matvar_t& dt = real_matrix("dt");
    const std::size_t d = pos.dims[0];
    const std::size_t n = pos.dims[1];
    if (d < 1 || n < 2) fail(".pos: expected d x n with d >= 1 and n >= 2 (2x1000 in LASA), got " + dims_of(pos));
    if (vel.dims[0] != d || vel.dims[1] != n) {
      fail(".vel: expected " + dims_of(pos) + " like pos, got " + dims_of(vel));
    }
    if (!((t.dims[0] == 1 && t.dims[1] == n) || (t.dims[0] == n && t.dims[1] == 1))) {
      fail(".t: expected 1x" + std::to_string(n) + " (one time per sample of pos), got " + dims_of(t));
    }
    if (dt.dims[0] != 1 || dt.dims[1] != 1) fail(".dt: expected a 1x1 scalar, got " + dims_of(dt));
    const double dt_value = *static_cast<const double*>(dt.data);
    if (!(std::isfinite(dt_value) && dt_value > 0.0)) {
      fail(".dt: expected a finite value > 0, got " + format_double(dt_value));
    }
    const auto rows = static_cast<Index>(d);
    const auto cols = static_cast<Index>(n);
    // MATLAB stores column-major, as Eigen does by default.
    Demonstration demo{Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(pos.data), rows, cols),
                       Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(vel.data), rows, cols),
                       Eigen::Map<const Eigen::VectorXd>(static_cast<const double*>(t.data), cols)};
    if (!demo.pos.allFinite()) fail(".pos: expected finite values, found NaN or infinity");
    if (!demo.vel.allFinite()) fail(".vel: expected finite values, found NaN or infinity");
    if (!demo.t.allFinite()) fail(".t: expected finite values, found NaN or infinity");
    for (Index j = 1; j < cols; ++j) {
      if (!(demo.t[j] > demo.t[j - 1])) {
        fail(".t: expected strictly increasing times, but t(" + std::to_string(j + 1) +
             ") = " + format_double(demo.t[j]) + " <= t(" + std::to_string(j) + ") = " + format_double(demo.t[j - 1]));
      }
    }
    return demo;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error(prefix_ + what); }

  const matvar_t& real_matrix(const char* name) const {
    const matvar_t* field = Mat_VarGetStructFieldByName(cell_, name, 0);
    const std::string where = std::string(".") + name;
    if (field == nullptr) fail(": missing field '" + std::string(name) + "' (expected fields pos, vel, t, dt)");
    if (field->class_type != MAT_C_DOUBLE || field->isComplex != 0 || field->data_type != MAT_T_DOUBLE ||
        field->data == nullptr) {
      fail(where + ": expected a real double matrix, got " + std::string(field->isComplex != 0 ? "complex " : "") +
           class_name(field->class_type) + (field->data == nullptr ? " without data" : ""));
    }
    if (field->rank != 2) fail(where + ": expected a 2-D matrix, got " + dims_of(*field));
    return *field;
  }

  std::string prefix_;
  matvar_t* cell_;
};

}  // namespace

std::vector<Demonstration> load_demonstrations_csv(const std::filesystem::path& path) {
  const CsvError error(path);
  check_data_file(path, "a demonstrations CSV file");
  std::ifstream in(path);
  if (!in) error.in_file("cannot open the file for reading");

  std::string line;
  std::size_t line_no = 1;
  if (!std::getline(in, line)) error.at_line(1, "empty file; expected the header 'demo,t,x0,...,x{d-1}'");
  if (line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3);  // UTF-8 byte order mark of spreadsheet exports
  if (!line.empty() && line.back() == '\r') line.pop_back();
  Index d = 0;
  bool has_vel = false;
  const std::vector<std::string> columns = parse_header(line, d, has_vel);
  if (columns.empty()) {
    if (line.starts_with("MATLAB")) {
      error.at_line(1,
                    "this is a MATLAB MAT file, not CSV; expected the header 'demo,t,x0,...,x{d-1}' (name the file "
                    "*.mat to read it as a LASA MAT file)");
    }
    error.at_line(1, "bad header " + printable(line) +
                         "; expected 'demo,t,x0,...,x{d-1}' optionally followed by ',v0,...,v{d-1}'");
  }

  std::vector<DemoRows> demos;
  std::map<std::string, std::size_t, std::less<>> index_of;
  std::vector<double> values(columns.size());
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    const std::vector<std::string_view> fields = split_fields(line);
    if (fields.size() != columns.size()) {
      error.at_line(line_no, "expected " + std::to_string(columns.size()) + " comma-separated values (" +
                                 join(columns) + "), got " + std::to_string(fields.size()));
    }
    if (fields[0].empty()) error.at_line(line_no, "empty demo label; expected a label in column 'demo'");
    for (std::size_t c = 1; c < fields.size(); ++c) {
      std::string_view token = fields[c];
      if (token.size() > 1 && token[0] == '+') token.remove_prefix(1);  // from_chars rejects an explicit '+'
      double v = 0.0;
      const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
      if (token.empty() || end != token.data() + token.size() ||
          (ec != std::errc() && ec != std::errc::result_out_of_range)) {
        error.at_line(line_no, "column '" + columns[c] + "': expected a number, got '" + std::string(fields[c]) + "'");
      }
      if (ec == std::errc::result_out_of_range || !std::isfinite(v)) {
        error.at_line(line_no,
                      "column '" + columns[c] + "': expected a finite number, got '" + std::string(fields[c]) + "'");
      }
      values[c] = v;
    }
    auto [it, inserted] = index_of.try_emplace(std::string(fields[0]), demos.size());
    if (inserted) demos.push_back(DemoRows{std::string(fields[0]), {}, {}, {}, 0});
    DemoRows& demo = demos[it->second];
    if (!demo.t.empty() && !(values[1] > demo.t.back())) {
      error.at_line(line_no, "t = " + std::string(fields[1]) + " of demo '" + demo.label +
                                 "' is not greater than t = " + format_double(demo.t.back()) + " on line " +
                                 std::to_string(demo.last_line) + "; expected strictly increasing t within a demo");
    }
    demo.t.push_back(values[1]);
    for (Index j = 0; j < d; ++j) demo.pos.push_back(values[2 + static_cast<std::size_t>(j)]);
    if (has_vel) {
      for (Index j = 0; j < d; ++j) demo.vel.push_back(values[2 + static_cast<std::size_t>(d + j)]);
    }
    demo.last_line = line_no;
  }
  if (in.bad()) error.in_file("read error after line " + std::to_string(line_no));
  if (demos.empty()) error.in_file("no data rows after the header; expected at least one demonstration");

  std::vector<Demonstration> out;
  out.reserve(demos.size());
  for (const DemoRows& rows : demos) {
    const auto n = static_cast<Index>(rows.t.size());
    if (n < 2) {
      error.at_line(rows.last_line, "demo '" + rows.label + "' has only this row; expected at least 2 rows per demo");
    }
    Demonstration demo;
    demo.t = Eigen::Map<const Eigen::VectorXd>(rows.t.data(), n);
    demo.pos = Eigen::Map<const Eigen::MatrixXd>(rows.pos.data(), d, n);
    demo.vel = has_vel ? Eigen::MatrixXd(Eigen::Map<const Eigen::MatrixXd>(rows.vel.data(), d, n))
                       : finite_difference_velocities(demo.pos, demo.t);
    out.push_back(std::move(demo));
  }
  return out;
}

void save_demonstrations_csv(const std::filesystem::path& path, const std::vector<Demonstration>& demos) {
  if (demos.empty()) throw std::invalid_argument("save_demonstrations_csv: expected at least one demonstration");
  const Index d = demos.front().pos.rows();
  for (std::size_t i = 0; i < demos.size(); ++i) {
    try {
      validate_demonstration(demos[i]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("save_demonstrations_csv: demonstration " + std::to_string(i) + ": " + e.what());
    }
    if (demos[i].pos.rows() != d) {
      throw std::invalid_argument("save_demonstrations_csv: demonstration " + std::to_string(i) + " has dimension " +
                                  std::to_string(demos[i].pos.rows()) + ", expected " + std::to_string(d));
    }
  }
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot open the file for writing");
  out << "demo,t";
  for (Index j = 0; j < d; ++j) out << ",x" << j;
  for (Index j = 0; j < d; ++j) out << ",v" << j;
  out << '\n';
  for (std::size_t i = 0; i < demos.size(); ++i) {
    const Demonstration& demo = demos[i];
    for (Index s = 0; s < demo.t.size(); ++s) {
      out << i << ',' << format_double(demo.t[s]);
      for (Index j = 0; j < d; ++j) out << ',' << format_double(demo.pos(j, s));
      for (Index j = 0; j < d; ++j) out << ',' << format_double(demo.vel(j, s));
      out << '\n';
    }
  }
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": writing the file failed");
}

std::vector<Demonstration> load_demonstrations(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension == ".mat" || has_mat_header(path) ? load_lasa_mat(path) : load_demonstrations_csv(path);
}

std::vector<Demonstration> load_lasa_mat(const std::filesystem::path& path) {
  const std::string file = path.string();
  check_mat_file(path);
  const std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(file.c_str(), MAT_ACC_RDONLY));
  if (!mat) throw std::runtime_error(file + ": cannot open as a MATLAB MAT file (unreadable or not MAT)");
  const std::unique_ptr<matvar_t, MatVarFreer> demos(Mat_VarRead(mat.get(), "demos"));
  if (!demos) {
    const std::vector<std::string> names = variable_names(mat.get());
    if (std::find(names.begin(), names.end(), "demos") != names.end()) {
      throw std::runtime_error(file + ": variable 'demos' cannot be read: its data is damaged");
    }
    std::string held;
    for (const std::string& name : names) held += (held.empty() ? "" : ", ") + name;
    throw std::runtime_error(file + ": no variable 'demos' (the file holds " + (held.empty() ? "none" : held) +
                             "); expected the LASA layout, a 1xN cell array of structs with fields pos, vel, t, dt");
  }
  if (demos->class_type != MAT_C_CELL) {
    throw std::runtime_error(file + ": variable 'demos' is " + class_name(demos->class_type) +
                             ", expected a 1xN cell array of structs");
  }
  if (demos->rank != 2 || (demos->dims[0] != 1 && demos->dims[1] != 1) || demos->dims[0] * demos->dims[1] == 0) {
    throw std::runtime_error(file + ": variable 'demos' is a " + dims_of(*demos) +
                             " cell array, expected 1xN with N >= 1");
  }
  const std::size_t count = demos->dims[0] * demos->dims[1];
  std::vector<Demonstration> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const LasaDemoReader reader(file + ": demos{" + std::to_string(i + 1) + "}",
                                Mat_VarGetCell(demos.get(), static_cast<int>(i)));
    out.push_back(reader.read());
  }
  return out;
}

}  // namespace pma
