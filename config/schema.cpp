#include "config/schema.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

namespace pma::schema {

std::string number_text(double x) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, x);
  if (ec != std::errc()) return "?";
  std::string text(buffer, end);
  // 1e+06 -> 1e6, 1e-08 -> 1e-8: as one writes them in a file
  if (const auto e = text.find('e'); e != std::string::npos) {
    std::string mantissa = text.substr(0, e);
    std::string exponent = text.substr(e + 1);
    const bool negative = exponent[0] == '-';
    if (exponent[0] == '+' || exponent[0] == '-') exponent.erase(0, 1);
    exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
    text = mantissa + "e" + (negative ? "-" : "") + exponent;
  }
  return text;
}

void Origin::fail(const std::string& expected) const {
  throw ConfigError(where + ": " + key + ": expected " + expected);
}

bool Range::contains(double x) const {
  if (min && (min_open ? !(x > *min) : !(x >= *min))) return false;
  if (max && (max_open ? !(x < *max) : !(x <= *max))) return false;
  return true;
}

std::string Range::text() const {
  if (min && max) {
    return std::string("in ") + (min_open ? "(" : "[") + number_text(*min) + ", " + number_text(*max) +
           (max_open ? ")" : "]");
  }
  if (min) return (min_open ? "> " : ">= ") + number_text(*min);
  if (max) return (max_open ? "< " : "<= ") + number_text(*max);
  return "";
}

std::optional<std::size_t> Length::resolve(const Context& ctx) const {
  switch (kind) {
    case Kind::any: return std::nullopt;
    case Kind::dim: return ctx.dim;
    case Kind::fixed: return n;
  }
  return std::nullopt;
}

bool Length::fits(std::size_t size, const Context& ctx) const {
  const auto required = resolve(ctx);
  return !required || *required == size;
}

std::string Length::text() const {
  switch (kind) {
    case Kind::any: return "";
    case Kind::dim: return "d";
    case Kind::fixed: return std::to_string(n);
  }
  return "";
}

std::string with_dim(const std::string& text, const Context& ctx) {
  std::string out = text;
  const std::string d = std::to_string(ctx.dim);
  for (auto at = out.find("{d}"); at != std::string::npos; at = out.find("{d}", at + d.size())) {
    out.replace(at, 3, d);
  }
  return out;
}

namespace detail {

std::string number_expectation(const Range& range, bool integer) {
  const std::string what = integer ? "an integer" : "a number";
  return range.bounded() ? what + " " + range.text() : what;
}

std::string vector_expectation(std::optional<std::size_t> n) {
  return n ? "a list of " + std::to_string(*n) + " finite numbers" : std::string("a non-empty list of finite numbers");
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

std::string vector_text(const Eigen::VectorXd& v) {
  if (v.size() == 0) return "";
  std::vector<std::string> items;
  for (Eigen::Index i = 0; i < v.size(); ++i) items.push_back(number_text(v[i]));
  return "[" + join(items, ", ") + "]";
}

std::string matrix_text(const Eigen::MatrixXd& m) {
  if (m.size() == 0) return "";
  std::vector<std::string> rows;
  for (Eigen::Index r = 0; r < m.rows(); ++r) rows.push_back(vector_text(m.row(r).transpose()));
  return "[" + join(rows, ", ") + "]";
}

nlohmann::json json_of(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

nlohmann::json json_of(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) rows.push_back(json_of(Eigen::VectorXd(m.row(r).transpose())));
  return rows;
}

}  // namespace detail

namespace {

std::string cell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string code(const std::string& text) { return text.empty() ? "" : "`" + text + "`"; }

void markdown(std::ostringstream& out, const TableDoc& t, int level) {
  out << std::string(static_cast<std::size_t>(std::max(level, 1)), '#') << ' ' << t.title << "\n\n";
  if (!t.description.empty()) out << t.description << "\n\n";
  if (!t.fields.empty()) {
    out << "| key | type | default | allowed | unit | tunable | description |\n";
    out << "|---|---|---|---|---|---|---|\n";
    for (const FieldDoc& f : t.fields) {
      out << "| " << code(f.key) << " | " << cell(f.type) << " | "
          << (f.required ? std::string("required") : cell(f.default_is_value ? code(f.default_text) : f.default_text))
          << " | " << cell(f.allowed) << " | " << cell(f.unit) << " | " << (f.tunable ? "yes" : "") << " | "
          << cell(f.description) << " |\n";
    }
    out << '\n';
  }
  for (const TableDoc& s : t.sections) markdown(out, s, level + 1);
}

void help(std::ostringstream& out, const TableDoc& t) {
  out << t.title << (t.description.empty() ? "" : ": " + t.description) << '\n';
  std::size_t width = 0;
  for (const FieldDoc& f : t.fields) width = std::max(width, t.prefix.size() + f.key.size());
  for (const FieldDoc& f : t.fields) {
    std::string what = f.type;
    if (!f.allowed.empty()) what += (f.type == "choice" ? ": " : " ") + f.allowed;
    if (!f.unit.empty()) what += ", " + f.unit;
    what += f.required ? "; required" : (f.default_text.empty() ? "" : "; default " + f.default_text);
    if (f.tunable) what += "; tunable";
    const std::string key = t.prefix + f.key;
    out << "  " << key << std::string(width - key.size() + 2, ' ') << '(' << what << ')';
    if (!f.description.empty()) out << ' ' << f.description;
    out << '\n';
  }
  out << '\n';
  for (const TableDoc& s : t.sections) help(out, s);
}

}  // namespace

std::string render_markdown(const std::vector<TableDoc>& tables, int level) {
  std::ostringstream out;
  for (const TableDoc& t : tables) markdown(out, t, level);
  return out.str();
}

std::string render_help(const std::vector<TableDoc>& tables) {
  std::ostringstream out;
  for (const TableDoc& t : tables) help(out, t);
  return out.str();
}

}  // namespace pma::schema
