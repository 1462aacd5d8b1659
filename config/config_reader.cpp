#include "config/config_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

namespace pma {
namespace {

bool is_index(const std::string& segment) {
  return !segment.empty() && segment.find_first_not_of("0123456789") == std::string::npos;
}

std::vector<std::string> split_key(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream in(key);
  std::string part;
  while (std::getline(in, part, '.')) parts.push_back(part);
  return parts;
}

/// The 1-based line of the n-th (1-based) line that starts with the document marker "---", or 0. At column 0 the
/// marker always starts a document, even after a block scalar, so a plain scan finds every one.
int marker_line(const std::string& text, int n) {
  std::istringstream in(text);
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.rfind("---", 0) == 0 && (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r') &&
        --n == 0) {
      return line_no;
    }
  }
  return 0;
}

/// Where a YAML text came from, for messages: "file:line" for a file (or a labelled text), the bare label for a
/// --set value (whose lines mean nothing to the user); `path` is the dotted key the text sits at.
struct TextOrigin {
  std::string label;
  bool lines = true;
  std::string path;
  [[nodiscard]] std::string at(int line) const {
    return lines && line > 0 ? label + ":" + std::to_string(line) : label;
  }
};

/// Refuses a key given twice in one mapping, anywhere below `node` (yaml-cpp keeps both and finds the first).
void check_unique_keys(const YAML::Node& node, const std::string& path, const TextOrigin& origin) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      check_unique_keys(node[i], path.empty() ? std::to_string(i) : path + "." + std::to_string(i), origin);
    }
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> first_line;
  for (const auto& entry : node) {
    if (entry.first.IsMap() || entry.first.IsSequence()) {
      // A complex key ("? [a, b]: 1", or "{a: 1}: 2" in a flow mapping): no reader has a name for it.
      throw ConfigError(origin.at(entry.first.Mark().line + 1) + ": " + (path.empty() ? "(top level)" : path) +
                        ": expected a plain name as a key, got a " + (entry.first.IsMap() ? "mapping" : "list") +
                        " as a key");
    }
    if (!entry.first.IsScalar()) continue;
    const std::string key = entry.first.Scalar();
    const std::string full = path.empty() ? key : path + "." + key;
    const int line = entry.first.Mark().line + 1;
    if (const auto [it, fresh] = first_line.try_emplace(key, line); !fresh) {
      throw ConfigError(origin.at(line) + ": " + full + ": expected each key once in a mapping, got it again" +
                        (origin.lines ? " (first on line " + std::to_string(it->second) + ")" : std::string()));
    }
    check_unique_keys(entry.second, full, origin);
  }
}

/// The 1-based line of byte `at` of text.
int line_of(const std::string& text, std::size_t at) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

/// The offset of the first byte that does not belong to valid UTF-8 in `text`, if any.
std::optional<std::size_t> first_invalid_utf8(std::string_view text) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = b[i];
    std::size_t length = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // the range of the second byte (overlong forms and surrogates excluded)
    if (c < 0x80) {
      length = 1;
    } else if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    }
    bool ok = length != 0 && i + length <= n;
    for (std::size_t k = 1; ok && k < length; ++k) {
      const unsigned char next = b[i + k];
      ok = k == 1 ? next >= lo && next <= hi : next >= 0x80 && next <= 0xBF;
    }
    if (!ok) return i;
    i += length;
  }
  return std::nullopt;
}

std::string hex_byte(unsigned char c) {
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02X", c);
  return hex;
}

/// Refuses text that is not UTF-8 (YAML's encoding): the parser would take it apart in ways that cost unbounded
/// time, or pass it on into strings that JSON cannot write.
void check_utf8(const std::string& text, const TextOrigin& origin) {
  if (const auto i = first_invalid_utf8(text)) {
    throw ConfigError(origin.at(line_of(text, *i)) + ": " + (origin.path.empty() ? "" : origin.path + ": ") +
                      "expected UTF-8 text, got the byte " + hex_byte(static_cast<unsigned char>(text[*i])) +
                      " (byte " + std::to_string(*i) + ")");
  }
}

/// Counts the nodes of a YAML text as the parser reports them, before any is built, and refuses more than
/// kMaxYamlNodes (an alias counting as the nodes it names) or an alias inside the node it names (a cycle, which
/// every walk of the tree would follow forever), naming the key of the list or mapping being read.
class NodeCounter final : public YAML::EventHandler {
 public:
  explicit NodeCounter(const TextOrigin& origin) : origin_(origin) {}

  void OnDocumentStart(const YAML::Mark&) override { sizes_.clear(); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor, {}); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string& value) override {
    leaf(mark, anchor, value);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    entry(mark, {});
    const auto it = sizes_.find(anchor);
    if (it == sizes_.end()) fail(mark, "an alias outside the node its anchor names, got one inside it (a cycle)");
    add(mark, it->second);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor, false);
  }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, anchor, true);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    bool map = false;
    bool at_key = true;     // a mapping: the next node is a key
    std::size_t index = 0;  // a list: the next entry's index
    std::string key;        // a mapping: the key whose value is read
    YAML::anchor_t anchor = 0;
    std::size_t first = 0;  // count_ when it opened
  };

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& expected) const {
    std::string path = origin_.path;
    for (const Frame& f : frames_) {
      const std::string part = f.map ? f.key : std::to_string(f.index == 0 ? 0 : f.index - 1);
      if (!part.empty()) path += (path.empty() ? "" : ".") + part;
    }
    throw ConfigError(origin_.at(mark.line + 1) + ": " + (path.empty() ? "(top level)" : path) + ": expected " +
                      expected);
  }
  void add(const YAML::Mark& mark, std::size_t nodes) {
    count_ += nodes;
    if (count_ > kMaxYamlNodes) {
      fail(mark,
           "at most " + std::to_string(kMaxYamlNodes) +
               " YAML nodes in the file (values, lists and mappings; an alias counts as what it names), got more");
    }
  }
  /// A node begins inside the innermost container: a key of a mapping names the path from then on.
  void entry(const YAML::Mark&, const std::string& scalar) {
    if (frames_.empty()) return;
    Frame& f = frames_.back();
    if (f.map) {
      if (f.at_key) f.key = scalar;
      f.at_key = !f.at_key;
    } else {
      ++f.index;
    }
  }
  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor, const std::string& value) {
    entry(mark, value);
    add(mark, 1);
    if (anchor != 0) sizes_[anchor] = 1;
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor, bool map) {
    entry(mark, {});
    add(mark, 1);
    frames_.push_back(Frame{map, true, 0, {}, anchor, count_ - 1});
  }
  void close() {
    const Frame f = frames_.back();
    frames_.pop_back();
    if (f.anchor != 0) sizes_[f.anchor] = count_ - f.first;
  }

  const TextOrigin& origin_;
  std::vector<Frame> frames_;
  std::map<YAML::anchor_t, std::size_t> sizes_;  // the nodes of each anchored node that has ended
  std::size_t count_ = 0;
};

/// The only document of `text` (a null node when there is none), with unique keys; ConfigError naming the origin
/// and the line otherwise. A second document would be ignored by every reader, so it is refused. The text is
/// bounded first (kMaxYamlBytes, UTF-8, kMaxYamlNodes), so that reading it takes bounded time and memory.
YAML::Node parse_one_document(const std::string& text, const TextOrigin& origin) {
  if (text.size() > kMaxYamlBytes) {
    throw ConfigError(origin.at(0) + ": " + (origin.path.empty() ? "" : origin.path + ": ") + "expected at most " +
                      std::to_string(kMaxYamlBytes) + " bytes of YAML, got " + std::to_string(text.size()));
  }
  check_utf8(text, origin);
  std::vector<YAML::Node> documents;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    NodeCounter counter(origin);
    while (parser.HandleNextDocument(counter)) {
    }
    documents = YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(origin.at(e.mark.line + 1) + ": " + (origin.path.empty() ? "" : origin.path + ": ") +
                      "expected valid YAML: " + e.msg);
  }
  if (documents.empty()) return YAML::Node(YAML::NodeType::Null);
  if (documents.size() > 1) {
    // The marker that starts the second document: the second "---" when the first document opens with one.
    const int first_marker = marker_line(text, 1);
    const int first_content = documents[0].Mark().line + 1;
    const bool opens_with_marker = first_marker > 0 && (first_content <= 0 || first_marker <= first_content);
    throw ConfigError(origin.at(marker_line(text, opens_with_marker ? 2 : 1)) + ": " +
                      (origin.path.empty() ? "" : origin.path + ": ") +
                      "expected one YAML document, got a second one (a line '---' starts another document)");
  }
  check_unique_keys(documents[0], origin.path, origin);
  return documents[0];
}

}  // namespace

std::string ConfigSource::locate(const std::string& key, const YAML::Node& node) const {
  for (const auto& [overridden, text] : overrides) {
    if (key == overridden || key.rfind(overridden + ".", 0) == 0) return text;
  }
  if (node.IsDefined() && node.Mark().line >= 0) return file + ":" + std::to_string(node.Mark().line + 1);
  return file;
}

YAML::Node load_yaml_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw ConfigError(file.string() + ": expected a readable YAML file, but it does not exist or is not a file");
  }
  if (const std::uintmax_t size = std::filesystem::file_size(file, ec); !ec && size > kMaxYamlBytes) {
    throw ConfigError(file.string() + ": expected at most " + std::to_string(kMaxYamlBytes) + " bytes of YAML, got " +
                      std::to_string(size));
  }
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw ConfigError(file.string() + ": cannot read the file");
  try {
    return parse_one_document(text.str(), TextOrigin{file.string(), true, ""});
  } catch (const YAML::Exception& e) {
    throw ConfigError(file.string() + ": cannot read: " + e.what());
  }
}

YAML::Node load_yaml_with_overrides(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                                    ConfigSource& source) {
  source.file = file.string();
  YAML::Node root = load_yaml_file(file);
  if (!root.IsMap()) throw ConfigError(file.string() + ": expected a YAML mapping at the top level");

  for (const std::string& text : overrides) {
    const std::string label = "--set " + text;
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError(label + ": expected key=value");
    const std::string key = text.substr(0, eq);
    const YAML::Node value = parse_one_document(text.substr(eq + 1), TextOrigin{label, false, key});
    const std::vector<std::string> parts = split_key(key);
    YAML::Node node = root;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const std::string& part = parts[i];
      if (part.empty()) throw ConfigError(label + ": expected a dotted key without empty parts");
      const bool last = i + 1 == parts.size();
      if (node.IsSequence()) {
        if (!is_index(part) || std::stoul(part) >= node.size()) {
          throw ConfigError(label + ": " + key + ": expected a list index below " + std::to_string(node.size()) +
                            " at '" + part + "'");
        }
        const auto index = std::stoul(part);
        if (last) {
          node[index] = value;
        } else {
          YAML::Node next = node[index];
          node.reset(next);  // yaml-cpp: plain assignment would overwrite the referenced node
        }
        continue;
      }
      if (!node.IsMap() && !node.IsNull()) {
        throw ConfigError(label + ": " + key + ": '" + part + "' is below a value that is not a mapping");
      }
      if (last) {
        node[part] = value;
      } else {
        if (!node[part].IsDefined() || node[part].IsNull()) node[part] = YAML::Node(YAML::NodeType::Map);
        YAML::Node next = node[part];
        node.reset(next);
      }
    }
    source.overrides[key] = label;
  }
  return root;
}

YAML::Node load_yaml_text(const std::string& text, const std::string& label, ConfigSource& source) {
  source.file = label;
  const YAML::Node root = parse_one_document(text, TextOrigin{label, true, ""});
  if (!root.IsMap()) throw ConfigError(label + ": expected a YAML mapping at the top level");
  return root;
}

ConfigMap::ConfigMap(YAML::Node node, std::string path, std::shared_ptr<const ConfigSource> source)
    : node_(std::move(node)), path_(std::move(path)), source_(std::move(source)) {
  if (!node_.IsMap()) {
    throw ConfigError(source_->locate(path_, node_) + ": " + (path_.empty() ? "(top level)" : path_) +
                      ": expected a mapping of keys to values, got " + describe(node_));
  }
}

std::string ConfigMap::full_key(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string ConfigMap::describe(const YAML::Node& node) const {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list of " + std::to_string(node.size());
  return "a mapping";
}

bool ConfigMap::has(std::string_view key) const {
  const YAML::Node n = node_[std::string(key)];
  return n.IsDefined() && !n.IsNull();
}

YAML::Node ConfigMap::node_at(std::string_view key) {
  read_.emplace(key);
  return node_[std::string(key)];
}

void ConfigMap::fail(std::string_view key, std::string_view expected) const {
  const YAML::Node n = node_[std::string(key)];
  const std::string k = full_key(key);
  std::string message =
      source_->locate(k, n.IsDefined() ? n : node_) + ": " + k + ": expected " + std::string(expected);
  if (n.IsDefined()) message += ", got " + describe(n);
  throw ConfigError(message);
}

void ConfigMap::fail_entry(std::string_view key, std::size_t index, std::string_view expected) const {
  const YAML::Node list = node_[std::string(key)];
  const YAML::Node n = list.IsSequence() && index < list.size() ? list[index] : YAML::Node();
  const std::string k = full_key(key) + "." + std::to_string(index);
  std::string message =
      source_->locate(k, n.IsDefined() ? n : node_) + ": " + k + ": expected " + std::string(expected);
  if (n.IsDefined()) message += ", got " + describe(n);
  throw ConfigError(message);
}

std::string ConfigMap::where(std::string_view key) const {
  if (key.empty()) return source_->locate(path_, node_);
  const YAML::Node n = node_[std::string(key)];
  return source_->locate(full_key(key), n.IsDefined() ? n : node_);
}

std::vector<std::string> ConfigMap::keys() const {
  std::vector<std::string> out;
  for (const auto& entry : node_) out.push_back(entry.first.as<std::string>());
  return out;
}

double ConfigMap::number(std::string_view key, std::optional<double> fallback) {
  const YAML::Node n = node_at(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (fallback) return *fallback;
    fail(key, "a number (required)");
  }
  double value = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, value)) fail(key, "a number");
  if (!std::isfinite(value)) fail(key, "a finite number");
  return value;
}

std::int64_t ConfigMap::integer(std::string_view key, std::optional<std::int64_t> fallback) {
  const YAML::Node n = node_at(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (fallback) return *fallback;
    fail(key, "an integer (required)");
  }
  long long value = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, value)) fail(key, "an integer");
  return value;
}

bool ConfigMap::boolean(std::string_view key, std::optional<bool> fallback) {
  const YAML::Node n = node_at(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (fallback) return *fallback;
    fail(key, "true or false (required)");
  }
  bool value = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, value)) fail(key, "true or false");
  return value;
}

std::string ConfigMap::string(std::string_view key, std::optional<std::string> fallback) {
  const YAML::Node n = node_at(key);
  if (!n.IsDefined() || n.IsNull()) {
    if (fallback) return *fallback;
    fail(key, "a string (required)");
  }
  if (!n.IsScalar()) fail(key, "a string");
  return n.Scalar();
}

std::string ConfigMap::choice(std::string_view key, const std::vector<std::string>& allowed,
                              std::optional<std::string> fallback) {
  std::string options;
  for (const auto& a : allowed) options += (options.empty() ? "" : " | ") + a;
  const YAML::Node n = node_[std::string(key)];
  if ((!n.IsDefined() || n.IsNull()) && !fallback) fail(key, "one of " + options + " (required)");
  const std::string value = string(key, fallback);
  for (const auto& a : allowed) {
    if (a == value) return value;
  }
  fail(key, "one of " + options);
}

std::optional<Eigen::VectorXd> ConfigMap::optional_vector(std::string_view key, std::optional<std::size_t> size) {
  if (!has(key)) {
    read_.emplace(key);
    return std::nullopt;
  }
  return vector(key, size);
}

Eigen::VectorXd ConfigMap::vector(std::string_view key, std::optional<std::size_t> size) {
  const YAML::Node n = node_at(key);
  const std::string expected = size ? "a list of " + std::to_string(*size) + " finite numbers"
                                    : std::string("a non-empty list of finite numbers");
  if (!n.IsDefined() || n.IsNull()) fail(key, expected + " (required)");
  if (!n.IsSequence() || n.size() == 0 || (size && n.size() != *size)) fail(key, expected);
  Eigen::VectorXd v(static_cast<Eigen::Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i) {
    double x = 0.0;
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], x) || !std::isfinite(x)) {
      fail(key, expected + " (entry " + std::to_string(i) + " is not)");
    }
    v[static_cast<Eigen::Index>(i)] = x;
  }
  return v;
}

Eigen::MatrixXd ConfigMap::matrix(std::string_view key, std::optional<std::size_t> rows,
                                  std::optional<std::size_t> cols) {
  const YAML::Node n = node_at(key);
  std::string expected = "a list of ";
  expected += rows ? std::to_string(*rows) : std::string("one or more");
  expected += " rows of ";
  expected += cols ? std::to_string(*cols) : std::string("equally many");
  expected += " finite numbers";
  if (!n.IsDefined() || n.IsNull()) fail(key, expected + " (required)");
  if (!n.IsSequence() || n.size() == 0 || (rows && n.size() != *rows)) fail(key, expected);
  const std::size_t width = cols ? *cols : (n[0].IsSequence() ? n[0].size() : 0);
  if (width == 0) fail(key, expected);
  Eigen::MatrixXd m(static_cast<Eigen::Index>(n.size()), static_cast<Eigen::Index>(width));
  for (std::size_t r = 0; r < n.size(); ++r) {
    if (!n[r].IsSequence() || n[r].size() != width) fail(key, expected + " (row " + std::to_string(r) + " is not)");
    for (std::size_t c = 0; c < width; ++c) {
      double x = 0.0;
      if (!n[r][c].IsScalar() || !YAML::convert<double>::decode(n[r][c], x) || !std::isfinite(x)) {
        fail(key, expected + " (row " + std::to_string(r) + " is not)");
      }
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = x;
    }
  }
  return m;
}

std::vector<std::int64_t> ConfigMap::integer_list(std::string_view key) {
  const YAML::Node n = node_at(key);
  if (!n.IsSequence()) fail(key, "a list of integers");
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    long long x = 0;
    if (!n[i].IsScalar() || !YAML::convert<long long>::decode(n[i], x)) fail(key, "a list of integers");
    out.push_back(x);
  }
  return out;
}

std::optional<ConfigMap::Scalars> ConfigMap::scalars(std::string_view key, std::string_view expected, bool non_empty) {
  const YAML::Node n = node_at(key);
  if (!n.IsDefined() || n.IsNull()) return std::nullopt;
  const std::string k = full_key(key);
  Scalars s;
  if (n.IsScalar()) {
    s.texts.push_back(n.Scalar());
    s.wheres.push_back(source_->locate(k, n));
    return s;
  }
  if (!n.IsSequence() || (non_empty && n.size() == 0)) {
    fail(key, std::string(expected) + (non_empty ? " or a non-empty list of them" : " or a list of them"));
  }
  s.list = true;
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) fail_entry(key, i, expected);
    s.texts.push_back(n[i].Scalar());
    s.wheres.push_back(source_->locate(k + "." + std::to_string(i), n[i]));
  }
  return s;
}

std::filesystem::path ConfigMap::file_path(std::string_view key) {
  const std::string text = string(key);
  if (text.empty()) fail(key, "a file path");
  std::filesystem::path p(text);
  const std::string k = full_key(key);
  const bool overridden = source_->locate(k, YAML::Node()) != source_->file;
  if (p.is_relative() && !overridden) p = std::filesystem::path(source_->file).parent_path() / p;
  p = p.lexically_normal();
  // A resolved scenario travels as JSON (START, summary.json), which holds UTF-8 only: the folder a relative path
  // is taken from may not be.
  if (const std::string resolved = p.string(); const auto i = first_invalid_utf8(resolved)) {
    fail(key, "a file path in UTF-8 (" + resolved.substr(0, *i) + " is followed by the byte " +
                  hex_byte(static_cast<unsigned char>(resolved[*i])) + ": rename the file or its folder)");
  }
  return p;
}

ConfigMap ConfigMap::map(std::string_view key) {
  const YAML::Node n = node_at(key);
  if (!n.IsDefined() || n.IsNull()) fail(key, "a mapping (required)");
  if (!n.IsMap()) fail(key, "a mapping of keys to values");
  return ConfigMap(n, full_key(key), source_);
}

std::optional<ConfigMap> ConfigMap::optional_map(std::string_view key) {
  if (!has(key)) {
    read_.emplace(key);
    return std::nullopt;
  }
  return map(key);
}

std::vector<ConfigMap> ConfigMap::map_list(std::string_view key) {
  const YAML::Node n = node_at(key);
  std::vector<ConfigMap> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsSequence()) fail(key, "a list of mappings");
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsMap()) fail(key, "a list of mappings (entry " + std::to_string(i) + " is not)");
    out.emplace_back(n[i], full_key(key) + "." + std::to_string(i), source_);
  }
  return out;
}

void ConfigMap::finish() const {
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    if (read_.count(key) != 0) continue;
    std::string allowed;
    for (const auto& r : read_) allowed += (allowed.empty() ? "" : ", ") + r;
    const std::string k = full_key(key);
    throw ConfigError(source_->locate(k, entry.first) + ": " + k + ": unknown key; expected one of: " + allowed);
  }
}

}  // namespace pma
