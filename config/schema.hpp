#pragma once
/// @file
/// One declarative table per component: every key with its type, default, range or choices, unit, description and
/// whether it is tunable. Reading (strict, through ConfigMap: file:line errors, unknown keys refused), validation,
/// the resolved JSON, the Markdown table of docs/parameters.md and the --help text all derive from it, as in
/// ros2_controllers' generate_parameter_library. A table binds the keys to a component's own plain Params struct,
/// so the cores keep their structs and know nothing of YAML; the tables live in the composition layer.
///
/// Defaults are the values the object holds when reading starts: the struct's own initialisers, or a prototype the
/// caller put in the Context (e.g. a minimum-jerk reference whose duration is t_final). A vector or matrix whose
/// held value does not have the required length falls back to its `fallback` (if any), else the key is required.

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <any>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "config/config_reader.hpp"

namespace pma::schema {

/// An interval of allowed numbers; unbounded when neither end is given.
struct Range {
  std::optional<double> min;
  std::optional<double> max;
  bool min_open = false;
  bool max_open = false;

  static Range at_least(double a) { return {a, std::nullopt, false, false}; }
  static Range above(double a) { return {a, std::nullopt, true, false}; }
  static Range closed(double a, double b) { return {a, b, false, false}; }
  static Range open(double a, double b) { return {a, b, true, true}; }
  static Range open_closed(double a, double b) { return {a, b, true, false}; }  ///< (a, b]
  static Range closed_open(double a, double b) { return {a, b, false, true}; }  ///< [a, b)

  [[nodiscard]] bool bounded() const { return min.has_value() || max.has_value(); }
  [[nodiscard]] bool contains(double x) const;
  /// "in [0, 1]", "in (0, 1]", "> 0", ">= 1", "<= 5"; "" when unbounded.
  [[nodiscard]] std::string text() const;
};

/// The context a table is read in: the scenario's dimension d (the length of `Length::dim` vectors and matrices,
/// and `{d}` in expectation texts) and the prototypes a variant's alternative starts from.
struct Context {
  std::size_t dim = 0;
  std::vector<std::any> prototypes;

  template <class A>
  [[nodiscard]] const A* prototype() const {
    for (const std::any& p : prototypes) {
      if (const A* a = std::any_cast<A>(&p)) return a;
    }
    return nullptr;
  }
};

/// The length of a vector, of each side of a square matrix, or of a list of mappings.
struct Length {
  enum class Kind { any, dim, fixed };
  Kind kind = Kind::any;
  std::size_t n = 0;

  static Length any() { return {}; }
  static Length dim() { return {Kind::dim, 0}; }
  static Length fixed(std::size_t n) { return {Kind::fixed, n}; }
  [[nodiscard]] std::optional<std::size_t> resolve(const Context& ctx) const;
  [[nodiscard]] bool fits(std::size_t size, const Context& ctx) const;
  /// "d", "2", or "" for any length.
  [[nodiscard]] std::string text() const;
};

/// One key, as the documentation shows it.
struct FieldDoc {
  std::string key;
  std::string type;               ///< "number", "integer", "list of d numbers", "d x d matrix", "choice", ...
  std::string default_text;       ///< "" for a required key (or one without a default to show)
  bool default_is_value = false;  ///< default_text is a value as a file writes it (else prose, e.g. "t_final")
  std::string allowed;            ///< "in [0, 1]", "> 0", "pma, clf, ipi", ...
  std::string unit;
  std::string description;
  bool tunable = false;
  bool required = false;
};

/// A table's documentation: its keys, then its nested tables (a variant's alternatives, a mapping, list entries).
struct TableDoc {
  std::string title;   ///< e.g. "controller (type: pma)"
  std::string prefix;  ///< the dotted path of its keys, e.g. "controller." (for --help)
  std::string description;
  std::vector<FieldDoc> fields;
  std::vector<TableDoc> sections;
};

/// The tables as Markdown: a heading per table (level `level`, nested tables one deeper), its description, and a
/// table of key | type | default | allowed | unit | tunable | description.
[[nodiscard]] std::string render_markdown(const std::vector<TableDoc>& tables, int level = 2);
/// The tables as plain text for --help: one line per key, with its full dotted path.
[[nodiscard]] std::string render_help(const std::vector<TableDoc>& tables);

/// The first value that breaks its table: the dotted key, what was expected and, for a number, the value found
/// (as number_text writes it; empty otherwise).
struct Violation {
  std::string key;
  std::string expected;
  std::string got;
  /// "<prefix><key>: expected <expected>[, got <got>]", the form of ConfigMap's messages without the file.
  [[nodiscard]] std::string message(const std::string& prefix = "") const {
    return prefix + key + ": expected " + expected + (got.empty() ? "" : ", got " + got);
  }
};

/// Where a value was read: its dotted key and "file:line" (or the "--set k=v" that gave it), for a check made once
/// reading is done (e.g. that the file a key names exists, or that the ids a list expands into are unique).
struct Origin {
  std::string key;
  std::string where;
  /// Throws ConfigError "<where>: <key>: expected <expected>", the form of ConfigMap's messages.
  [[noreturn]] void fail(const std::string& expected) const;
};

/// A key given as one value or as a list of values (e.g. a campaign's study keys, each value one study): the
/// values with where each was written, and whether a list was written. Absent: no values.
template <class V>
struct OneOrList {
  std::vector<V> values;
  std::vector<Origin> origins;  ///< one per value: "<key>" for a single value, "<key>.<i>" for a list's
  Origin origin;                ///< the key itself
  bool list = false;
  /// The key was given (an empty list, where one is allowed, is given).
  [[nodiscard]] bool given() const { return list || !values.empty(); }
};

/// "{d}" in `text` replaced by ctx.dim.
[[nodiscard]] std::string with_dim(const std::string& text, const Context& ctx);
/// Numbers as the documentation and the messages write them, shortest first: 0.01, 1e6, 1e-8, -inf.
[[nodiscard]] std::string number_text(double x);

/// How a field reaches its value inside an object: a member, or a getter and a setter (for a value that is not
/// one member, such as the window [t_alpha, t_beta] or the shared gains of every axis).
template <class T, class V>
struct Access {
  std::function<V(const T&)> get;
  std::function<void(T&, V)> set;

  // Implicit: a member pointer is how most keys are bound, t.number("mu", &PlantSpec::mu).
  Access(V T::*member)
      : get([member](const T& t) { return t.*member; }), set([member](T& t, V v) { t.*member = std::move(v); }) {}
  Access(std::function<V(const T&)> g, std::function<void(T&, V)> s) : get(std::move(g)), set(std::move(s)) {}
};

/// The object itself (a table over a std::variant whose only key is the variant's selector).
template <class T>
Access<T, T> itself() {
  return {[](const T& t) { return t; }, [](T& t, T v) { t = std::move(v); }};
}

/// A condition on a whole object, checked right after its key is read and by validate(): `violated` returns what
/// was expected when the object breaks it (e.g. "a number > min (100)"), nothing when it holds. Reported at `key`
/// (by default the key it is declared with), e.g. a log scale that needs min > 0 is reported at min.
template <class T>
struct Check {
  std::function<std::optional<std::string>(const T&)> violated;
  std::string key;
};

/// What a key declares besides its binding, set by chaining on the handle a builder returns:
///     t.number("mu", &PlantSpec::mu).describe("mu of the Euler step").range(Range::closed(0, 1));
/// Not every option applies to every kind of key.
template <class T>
struct Options {
  std::string description;
  std::string unit;
  bool tunable = false;
  Range range;                            ///< number, integer
  std::string expected;                   ///< replaces the expectation made from the range, the choices or the kind
  std::string default_text;               ///< documents a default the table's prototype does not show ("t_final")
  std::string type;                       ///< documents the type where the kind's own would mislead
  bool required = false;                  ///< no default
  Length length;                          ///< vector, matrix, list
  bool defines_dim = false;               ///< vector: its length becomes the context's d for the keys after it
  std::vector<Check<T>> checks;           ///< run right after the key is read, and by validate()
  std::function<bool(const T&)> written;  ///< the key is written to JSON only when this holds (default: always)
  std::function<bool(const T&)> applies;  ///< the key exists only when this holds (e.g. one profile's key)
  std::string applies_text;               ///< documents `applies`
  /// mapping: receives the keys the mapping gave (e.g. to tell a key given from one inherited)
  std::function<void(T&, std::vector<std::string>)> keys_given;

  /// The expectation of a failed check: o.expected, else `fallback`.
  [[nodiscard]] std::string expectation(const std::string& fallback) const {
    return expected.empty() ? fallback : expected;
  }
};

/// The handle a builder returns: sets the options of the key just declared.
template <class T>
class Declared {
 public:
  explicit Declared(std::shared_ptr<Options<T>> o) : o_(std::move(o)) {}

  Declared& describe(std::string text) {
    return set([&](Options<T>& o) { o.description = std::move(text); });
  }
  Declared& unit(std::string unit) {
    return set([&](Options<T>& o) { o.unit = std::move(unit); });
  }
  /// Changeable while running (e.g. the PMA gains, `pma gains`), and what the optimizer tunes.
  Declared& tunable() {
    return set([](Options<T>& o) { o.tunable = true; });
  }
  Declared& range(Range r) {
    return set([&](Options<T>& o) { o.range = r; });
  }
  Declared& expected(std::string text) {
    return set([&](Options<T>& o) { o.expected = std::move(text); });
  }
  Declared& default_text(std::string text) {
    return set([&](Options<T>& o) { o.default_text = std::move(text); });
  }
  Declared& type(std::string text) {
    return set([&](Options<T>& o) { o.type = std::move(text); });
  }
  Declared& required() {
    return set([](Options<T>& o) { o.required = true; });
  }
  Declared& length(Length n) {
    return set([&](Options<T>& o) { o.length = n; });
  }
  Declared& defines_dim() {
    return set([](Options<T>& o) { o.defines_dim = true; });
  }
  /// ok(object) must hold once the key is read; else "<key>: expected <expected>", reported at `at` if given.
  Declared& check(std::function<bool(const T&)> ok, std::string expected, std::string at = "") {
    return check(
        [ok = std::move(ok), expected = std::move(expected)](const T& t) -> std::optional<std::string> {
          if (ok(t)) return std::nullopt;
          return expected;
        },
        std::move(at));
  }
  /// The same with an expectation that depends on the object.
  Declared& check(std::function<std::optional<std::string>(const T&)> violated, std::string at = "") {
    return set([&](Options<T>& o) { o.checks.push_back(Check<T>{std::move(violated), std::move(at)}); });
  }
  Declared& written_when(std::function<bool(const T&)> when) {
    return set([&](Options<T>& o) { o.written = std::move(when); });
  }
  Declared& keys_given(std::function<void(T&, std::vector<std::string>)> receive) {
    return set([&](Options<T>& o) { o.keys_given = std::move(receive); });
  }
  Declared& only_when(std::function<bool(const T&)> when, std::string text) {
    return set([&](Options<T>& o) {
      o.applies = std::move(when);
      o.applies_text = std::move(text);
    });
  }

 private:
  template <class F>
  Declared& set(F f) {
    f(*o_);
    return *this;
  }
  std::shared_ptr<Options<T>> o_;
};

/// One key of a Table<T> (or the keys of an embedded table): its options and the functions made from its
/// declaration. The functions read the options when called, so options set after the builder returned count.
template <class T>
struct Field {
  std::string key;  ///< "" for the keys of an embedded table
  std::shared_ptr<Options<T>> options = std::make_shared<Options<T>>();
  std::function<std::vector<FieldDoc>(const Options<T>&)> docs;
  std::vector<TableDoc> sections;
  std::function<void(ConfigMap&, T&, Context&)> read;
  std::function<void(const T&, nlohmann::json&)> write;
  std::function<std::optional<Violation>(const T&, const Context&)> validate;
};

template <class T>
class Table;

/// One alternative of a variant key: its name in the file, and the table of its own keys.
template <class V>
struct Alternative {
  std::string name;
  std::function<bool(const V&)> holds;
  std::function<V(const V& held, const Context&)> start;
  std::function<void(ConfigMap&, V&, Context&)> read;
  std::function<void(const V&, nlohmann::json&)> write;
  std::function<std::optional<Violation>(const V&, const Context&)> validate;
  std::function<TableDoc(const std::string& prefix)> doc;
};

/// The alternative A of the variant V, named `name`, with its keys in `table`. Reading starts from the context's
/// prototype of A, else from the held value when it already is an A, else from A{}.
template <class V, class A>
Alternative<V> alternative(std::string name, Table<A> table);

/// How a list of mappings reads its entries.
template <class T, class E>
struct ListOptions {
  std::function<E(const T&)> prototype;  ///< each entry is read over this (default: E{})
  bool empty_keeps = false;              ///< an empty list keeps the held value (else it is refused)
  /// Entries must differ by this (when given); a repeat is reported at identity_key of the entry with
  /// identity_expected.
  std::function<std::string(const E&)> identity;
  std::string identity_key;
  std::string identity_expected;
};

template <class T>
class Table {
 public:
  /// `prototype` holds the defaults the documentation shows (and the caller may start reading from it).
  explicit Table(std::string title, std::string description = "", T prototype = T{})
      : title_(std::move(title)), description_(std::move(description)), prototype_(std::move(prototype)) {}

  Declared<T> number(std::string key, Access<T, double> access);
  template <std::integral I>
  Declared<T> integer(std::string key, Access<T, I> access);
  template <std::integral I>
  Declared<T> integer(std::string key, I T::*member) {
    return integer<I>(std::move(key), Access<T, I>(member));
  }
  Declared<T> boolean(std::string key, Access<T, bool> access);
  Declared<T> string(std::string key, Access<T, std::string> access);
  /// One of the named values; absent: the held value's name.
  template <class V>
  Declared<T> choice(std::string key, Access<T, V> access, std::vector<std::pair<std::string, V>> choices);
  template <class V>
  Declared<T> choice(std::string key, V T::*member, std::vector<std::pair<std::string, V>> choices) {
    return choice<V>(std::move(key), Access<T, V>(member), std::move(choices));
  }
  /// A string parsed by `parse` (nothing: refused, "one of <allowed>") and written by `print`; absent: the held
  /// value. For names with more spellings than one, e.g. algorithms in any letter case.
  template <class V>
  Declared<T> parsed(std::string key, Access<T, V> access, std::function<std::optional<V>(const std::string&)> parse,
                     std::function<std::string(const V&)> print, std::vector<std::string> allowed);
  /// One scalar or a non-empty list of scalars (an empty list too when `empty_ok`), each parsed by `parse`
  /// (nothing: refused, "<key>[.<i>]: expected <expected>") and written by `print`, a list as a list; absent: the
  /// held value. `type` names one value in the documentation ("integer" gives "integer or list"), `allowed` the
  /// values it takes ("inproc, dds", ">= 0").
  template <class V>
  Declared<T> one_or_list(std::string key, std::string type, std::string allowed, Access<T, OneOrList<V>> access,
                          std::function<std::optional<V>(const std::string&)> parse,
                          std::function<nlohmann::json(const V&)> print, bool empty_ok = false);
  /// Records where `key` was written, or where the mapping itself is when `key` is "" or absent; reads no key
  /// and is not documented.
  void origin(std::string key, Access<T, Origin> access);
  /// A list of finite numbers of the declared length; absent: the held value, else fallback(ctx), whichever has
  /// that length first; else the key is required.
  Declared<T> vector(std::string key, Access<T, Eigen::VectorXd> access,
                     std::function<Eigen::VectorXd(const Context&)> fallback = {});
  /// A square matrix (a list of rows) of the declared side; defaults as for vector().
  Declared<T> matrix(std::string key, Access<T, Eigen::MatrixXd> access,
                     std::function<Eigen::MatrixXd(const Context&)> fallback = {});
  /// A file path, relative to the configuration file's folder; required; written as an absolute path.
  Declared<T> path(std::string key, Access<T, std::filesystem::path> access);
  /// A list of axis indices in [0, d); absent: the held value (empty: every axis).
  Declared<T> axes(std::string key, Access<T, std::vector<std::size_t>> access);

  /// The keys of `table` at this level, read into and written from access(object).
  template <class S>
  void embed(Table<S> table, std::type_identity_t<Access<T, S>> access);
  /// A nested mapping with the keys of `table`; absent: the held value.
  template <class S>
  Declared<T> mapping(std::string key, Table<S> table, std::type_identity_t<Access<T, S>> access);
  /// A list of mappings, each with the keys of `table`, of the declared length (`expected` names it); absent: the
  /// held value (unless required()).
  template <class E>
  Declared<T> list(std::string key, Table<E> table, std::type_identity_t<Access<T, std::vector<E>>> access,
                   ListOptions<T, E> lo = {});
  /// A key that selects one alternative of the variant V; the alternative's keys follow in the same mapping.
  /// Absent: the held alternative (unless required()).
  template <class V>
  Declared<T> variant(std::string key, Access<T, V> access, std::vector<Alternative<V>> alternatives);
  template <class V>
  Declared<T> variant(std::string key, V T::*member, std::vector<Alternative<V>> alternatives) {
    return variant<V>(std::move(key), Access<T, V>(member), std::move(alternatives));
  }
  /// A key read by the caller (e.g. a section with a table of its own): documented, never read nor written here.
  void section(std::string key, std::string type, std::string description);
  /// The same for a key the caller reads in its own way; `doc` says what it is.
  void documented(FieldDoc doc);

  /// Reads every key that applies, in the table's order, into `object`; each value is checked as it is read, so
  /// the first problem is reported as ConfigMap does ("<file>:<line>: <key>: expected ..."). Does not call
  /// m.finish(): the caller may read more keys of the same mapping.
  void read(ConfigMap& m, T& object, Context& ctx) const {
    for (const Field<T>& f : fields_) {
      if (f.options->applies && !f.options->applies(object)) continue;
      f.read(m, object, ctx);
    }
  }
  /// read() then m.finish(): every key of the mapping belongs to the table.
  void read_all(ConfigMap& m, T& object, Context& ctx) const {
    read(m, object, ctx);
    m.finish();
  }

  /// Adds the keys of `object` to the JSON object `j`, in the file's schema (JSON is YAML: it reads back).
  void write(const T& object, nlohmann::json& j) const {
    for (const Field<T>& f : fields_) {
      const Options<T>& o = *f.options;
      if ((o.applies && !o.applies(object)) || (o.written && !o.written(object))) continue;
      f.write(object, j);
    }
  }
  [[nodiscard]] nlohmann::json to_json(const T& object) const {
    nlohmann::json j = nlohmann::json::object();
    write(object, j);
    return j;
  }

  /// The first value of `object` out of its range, choices, length or checks: the checks read() makes, for an
  /// object made in code (e.g. gains changed at run time).
  [[nodiscard]] std::optional<Violation> validate(const T& object, const Context& ctx) const {
    for (const Field<T>& f : fields_) {
      if (f.options->applies && !f.options->applies(object)) continue;
      if (auto v = f.validate(object, ctx)) return v;
      for (const Check<T>& c : f.options->checks) {
        if (auto expected = c.violated(object)) return Violation{c.key.empty() ? f.key : c.key, *expected, ""};
      }
    }
    return std::nullopt;
  }

  /// The documentation; `prefix` is the dotted path of the table's keys in the file ("controller.").
  [[nodiscard]] TableDoc doc(const std::string& prefix = "") const {
    TableDoc d{title_, prefix, description_, {}, {}};
    for (const Field<T>& f : fields_) {
      const std::vector<FieldDoc> docs = f.docs(*f.options);
      d.fields.insert(d.fields.end(), docs.begin(), docs.end());
      for (const TableDoc& s : f.sections) d.sections.push_back(with_prefix(s, prefix));
    }
    return d;
  }

  [[nodiscard]] const std::string& title() const { return title_; }
  [[nodiscard]] const std::string& description() const { return description_; }
  [[nodiscard]] const T& prototype() const { return prototype_; }

 private:
  /// A nested table's doc under the key that holds it; its own title goes to the description.
  static TableDoc titled(TableDoc d, std::string title) {
    d.description = d.title + (d.description.empty() ? "" : ": " + d.description);
    d.title = std::move(title);
    return d;
  }
  static TableDoc with_prefix(TableDoc d, const std::string& prefix) {
    d.prefix = prefix + d.prefix;
    for (TableDoc& s : d.sections) s = with_prefix(std::move(s), prefix);
    return d;
  }

  /// A new field for `key`, documented by `document` (which fills the kind's type, default and allowed values).
  Field<T>& add(std::string key, std::function<void(FieldDoc&, const Options<T>&)> document);
  static void run_checks(const Options<T>& o, const ConfigMap& m, const std::string& key, const T& object) {
    for (const Check<T>& c : o.checks) {
      if (auto expected = c.violated(object)) m.fail(c.key.empty() ? key : c.key, *expected);
    }
  }

  std::string title_;
  std::string description_;
  T prototype_;
  std::vector<Field<T>> fields_;
};

// ---------------------------------------------------------------------------------------------------------------
// Implementation: each builder turns one declaration into the read, write, validate and doc of one Field.

namespace detail {

/// The default a table's prototype holds, unless the declaration documents its own.
inline void show_default(FieldDoc& d, const std::string& value) {
  if (!d.default_text.empty() || value.empty()) return;
  d.default_text = value;
  d.default_is_value = true;
}

std::string number_expectation(const Range& range, bool integer);

/// The range an integer key of type I accepts: the declared one, bounded below by 0 for an unsigned type.
template <std::integral I>
Range integer_range(Range r) {
  if constexpr (std::is_unsigned_v<I>) {
    if (!r.min || *r.min < 0.0) {
      r.min = 0.0;
      r.min_open = false;
    }
  }
  return r;
}
std::string vector_expectation(std::optional<std::size_t> n);
std::string vector_text(const Eigen::VectorXd& v);
std::string matrix_text(const Eigen::MatrixXd& m);
nlohmann::json json_of(const Eigen::VectorXd& v);
nlohmann::json json_of(const Eigen::MatrixXd& m);
std::string join(const std::vector<std::string>& items, const std::string& separator);

template <class V>
std::vector<std::string> names_of(const std::vector<std::pair<std::string, V>>& choices) {
  std::vector<std::string> names;
  for (const auto& choice : choices) names.push_back(choice.first);
  return names;
}

template <class V>
const std::string* name_of(const std::vector<std::pair<std::string, V>>& choices, const V& value) {
  for (const auto& choice : choices) {
    if (choice.second == value) return &choice.first;
  }
  return nullptr;
}

}  // namespace detail

template <class T>
Field<T>& Table<T>::add(std::string key, std::function<void(FieldDoc&, const Options<T>&)> document) {
  Field<T> f;
  f.key = key;
  f.docs = [key, document = std::move(document)](const Options<T>& o) {
    FieldDoc d;
    d.key = key;
    d.unit = o.unit;
    d.description = o.description;
    if (!o.applies_text.empty()) d.description += (d.description.empty() ? "(" : " (") + o.applies_text + ")";
    d.tunable = o.tunable;
    d.required = o.required;
    d.default_text = o.default_text;
    document(d, o);
    if (!o.type.empty()) d.type = o.type;
    return std::vector<FieldDoc>{d};
  };
  fields_.push_back(std::move(f));
  return fields_.back();
}

template <class T>
Declared<T> Table<T>::number(std::string key, Access<T, double> access) {
  const double held = access.get(prototype_);
  Field<T>& f = add(key, [held](FieldDoc& d, const Options<T>& o) {
    d.type = "number";
    d.allowed = o.range.text();
    detail::show_default(d, number_text(held));
  });
  auto o = f.options;
  f.read = [key, access, o](ConfigMap& m, T& t, Context&) {
    const double v = o->required ? m.number(key) : m.number(key, access.get(t));
    if (!o->range.contains(v)) m.fail(key, o->expectation(detail::number_expectation(o->range, false)));
    access.set(t, v);
    run_checks(*o, m, key, t);
  };
  f.write = [key, access](const T& t, nlohmann::json& j) { j[key] = access.get(t); };
  f.validate = [key, access, o](const T& t, const Context&) -> std::optional<Violation> {
    const double v = access.get(t);
    if (o->range.contains(v)) return std::nullopt;
    return Violation{key, o->expectation(detail::number_expectation(o->range, false)), number_text(v)};
  };
  return Declared<T>(o);
}

template <class T>
template <std::integral I>
Declared<T> Table<T>::integer(std::string key, Access<T, I> access) {
  const I held = access.get(prototype_);
  Field<T>& f = add(key, [held](FieldDoc& d, const Options<T>& o) {
    d.type = "integer";
    d.allowed = detail::integer_range<I>(o.range).text();
    detail::show_default(d, std::to_string(held));
  });
  auto o = f.options;
  f.read = [key, access, o](ConfigMap& m, T& t, Context&) {
    const std::int64_t v = o->required ? m.integer(key) : m.integer(key, static_cast<std::int64_t>(access.get(t)));
    Range range = detail::integer_range<I>(o->range);
    if (!range.contains(static_cast<double>(v)) || !std::in_range<I>(v)) {
      // A value the type cannot hold would wrap around (-1 as 2^64 - 1): the message names the type's limit too.
      if (std::cmp_greater(v, std::numeric_limits<I>::max()) && !range.max) {
        range.max = static_cast<double>(std::numeric_limits<I>::max());
      }
      if (std::cmp_less(v, std::numeric_limits<I>::min()) && !range.min) {
        range.min = static_cast<double>(std::numeric_limits<I>::min());
      }
      m.fail(key, o->expectation(detail::number_expectation(range, true)));
    }
    access.set(t, static_cast<I>(v));
    run_checks(*o, m, key, t);
  };
  f.write = [key, access](const T& t, nlohmann::json& j) { j[key] = access.get(t); };
  f.validate = [key, access, o](const T& t, const Context&) -> std::optional<Violation> {
    const Range range = detail::integer_range<I>(o->range);
    const I v = access.get(t);
    if (range.contains(static_cast<double>(v))) return std::nullopt;
    return Violation{key, o->expectation(detail::number_expectation(range, true)), std::to_string(v)};
  };
  return Declared<T>(o);
}

template <class T>
Declared<T> Table<T>::boolean(std::string key, Access<T, bool> access) {
  const bool held = access.get(prototype_);
  Field<T>& f = add(key, [held](FieldDoc& d, const Options<T>&) {
    d.type = "boolean";
    detail::show_default(d, held ? "true" : "false");
  });
  auto o = f.options;
  f.read = [key, access, o](ConfigMap& m, T& t, Context&) {
    access.set(t, o->required ? m.boolean(key) : m.boolean(key, access.get(t)));
    run_checks(*o, m, key, t);
  };
  f.write = [key, access](const T& t, nlohmann::json& j) { j[key] = access.get(t); };
  f.validate = [](const T&, const Context&) -> std::optional<Violation> { return std::nullopt; };
  return Declared<T>(o);
}

template <class T>
Declared<T> Table<T>::string(std::string key, Access<T, std::string> access) {
  const std::string held = access.get(prototype_);
  Field<T>& f = add(key, [held](FieldDoc& d, const Options<T>&) {
    d.type = "string";
    detail::show_default(d, held.empty() ? "\"\"" : held);
  });
  auto o = f.options;
  f.read = [key, access, o](ConfigMap& m, T& t, Context&) {
    access.set(t, o->required ? m.string(key) : m.string(key, access.get(t)));
    run_checks(*o, m, key, t);
  };
  f.write = [key, access](const T& t, nlohmann::json& j) { j[key] = access.get(t); };
  f.validate = [](const T&, const Context&) -> std::optional<Violation> { return std::nullopt; };
  return Declared<T>(o);
}

template <class T>
template <class V>
Declared<T> Table<T>::choice(std::string key, Access<T, V> access, std::vector<std::pair<std::string, V>> choices) {
  const std::string* held_name = detail::name_of(choices, access.get(prototype_));
  const std::string held = held_name != nullptr ? *held_name : std::string();
  Field<T>& f = add(key, [held, names = detail::names_of(choices)](FieldDoc& d, const Options<T>&) {
    d.type = "choice";
    d.allowed = detail::join(names, ", ");
    detail::show_default(d, held);
  });
  auto o = f.options;
  const std::string one_of = "one of " + detail::join(detail::names_of(choices), " | ");
  f.read = [key, access, choices, o, one_of](ConfigMap& m, T& t, Context&) {
    const std::string* held_here = o->required ? nullptr : detail::name_of(choices, access.get(t));
    if (held_here == nullptr && !m.has(key)) m.fail(key, o->expectation(one_of) + " (required)");
    const std::string text = held_here != nullptr ? m.string(key, *held_here) : m.string(key);
    for (const auto& choice : choices) {
      if (choice.first != text) continue;
      access.set(t, choice.second);
      run_checks(*o, m, key, t);
      return;
    }
    m.fail(key, o->expectation(one_of));
  };
  f.write = [key, access, choices](const T& t, nlohmann::json& j) {
    if (const std::string* name = detail::name_of(choices, access.get(t))) j[key] = *name;
  };
  f.validate = [key, access, choices, o, one_of](const T& t, const Context&) -> std::optional<Violation> {
    if (detail::name_of(choices, access.get(t)) != nullptr) return std::nullopt;
    return Violation{key, o->expectation(one_of), ""};
  };
  return Declared<T>(o);
}

template <class T>
template <class V>
Declared<T> Table<T>::parsed(std::string key, Access<T, V> access,
                             std::function<std::optional<V>(const std::string&)> parse,
                             std::function<std::string(const V&)> print, std::vector<std::string> allowed) {
  const std::string held = print(access.get(prototype_));
  Field<T>& f = add(key, [held, allowed](FieldDoc& d, const Options<T>&) {
    d.type = "choice";
    d.allowed = detail::join(allowed, ", ");
    detail::show_default(d, held);
  });
  auto o = f.options;
  const std::string one_of = "one of " + detail::join(allowed, ", ");
  f.read = [key, access, parse, o, one_of](ConfigMap& m, T& t, Context&) {
    if (!m.has(key)) {
      if (o->required) m.fail(key, o->expectation(one_of) + " (required)");
      m.allow(key);
      return;
    }
    const std::optional<V> v = parse(m.string(key));
    if (!v) m.fail(key, o->expectation(one_of));
    access.set(t, *v);
    run_checks(*o, m, key, t);
  };
  f.write = [key, access, print](const T& t, nlohmann::json& j) { j[key] = print(access.get(t)); };
  f.validate = [](const T&, const Context&) -> std::optional<Violation> { return std::nullopt; };
  return Declared<T>(o);
}

template <class T>
template <class V>
Declared<T> Table<T>::one_or_list(std::string key, std::string type, std::string allowed,
                                  Access<T, OneOrList<V>> access,
                                  std::function<std::optional<V>(const std::string&)> parse,
                                  std::function<nlohmann::json(const V&)> print, bool empty_ok) {
  Field<T>& f = add(key, [type, allowed](FieldDoc& d, const Options<T>&) {
    d.type = type + " or list";
    d.allowed = allowed;
  });
  auto o = f.options;
  f.read = [key, access, parse, o, empty_ok](ConfigMap& m, T& t, Context&) {
    const std::string expected = o->expectation("a value of " + key);
    const std::optional<ConfigMap::Scalars> given = m.scalars(key, expected, !empty_ok);
    if (!given) {
      if (o->required) m.fail(key, expected + " or a list of them (required)");
      m.allow(key);
      return;
    }
    OneOrList<V> v;
    v.list = given->list;
    v.origin = Origin{m.path().empty() ? key : m.path() + "." + key, m.where(key)};
    for (std::size_t i = 0; i < given->texts.size(); ++i) {
      std::optional<V> value = parse(given->texts[i]);
      if (!value) {
        if (v.list) m.fail_entry(key, i, expected);
        m.fail(key, expected);
      }
      v.values.push_back(std::move(*value));
      v.origins.push_back(Origin{v.list ? v.origin.key + "." + std::to_string(i) : v.origin.key, given->wheres[i]});
    }
    access.set(t, std::move(v));
    run_checks(*o, m, key, t);
  };
  f.write = [key, access, print](const T& t, nlohmann::json& j) {
    const OneOrList<V> v = access.get(t);
    if (!v.given()) return;
    if (!v.list) {
      j[key] = print(v.values.front());
      return;
    }
    nlohmann::json values = nlohmann::json::array();
    for (const V& value : v.values) values.push_back(print(value));
    j[key] = std::move(values);
  };
  f.validate = [](const T&, const Context&) -> std::optional<Violation> { return std::nullopt; };
  return Declared<T>(o);
}

template <class T>
void Table<T>::origin(std::string key, Access<T, Origin> access) {
  Field<T> f;
  f.key = key;
  f.docs = [](const Options<T>&) { return std::vector<FieldDoc>{}; };
  f.read = [key, access](ConfigMap& m, T& t, Context&) {
    const bool here = !key.empty() && m.has(key);
    const std::string path = here ? (m.path().empty() ? key : m.path() + "." + key) : m.path();
    access.set(t, Origin{path, m.where(here ? key : std::string_view())});
  };
  f.write = [](const T&, nlohmann::json&) {};
  f.validate = [](const T&, const Context&) -> std::optional<Violation> { return std::nullopt; };
  fields_.push_back(std::move(f));
}

template <class T>
Declared<T> Table<T>::vector(std::string key, Access<T, Eigen::VectorXd> access,
                             std::function<Eigen::VectorXd(const Context&)> fallback) {
  const Eigen::VectorXd held = access.get(prototype_);
  Field<T>& f = add(key, [held](FieldDoc& d, const Options<T>& o) {
    const std::string n = o.length.text();
    d.type = n.empty() ? "list of numbers" : "list of " + n + " numbers";
    detail::show_default(d, detail::vector_text(held));
  });
  auto o = f.options;
  f.read = [key, access, o, fallback](ConfigMap& m, T& t, Context& ctx) {
    const auto n = o->length.resolve(ctx);
    const auto fits = [&](const Eigen::VectorXd& v) {
      return v.size() > 0 && o->length.fits(static_cast<std::size_t>(v.size()), ctx);
    };
    Eigen::VectorXd v;
    Eigen::VectorXd here = access.get(t);
    if (m.has(key) || o->required) {
      v = m.vector(key, n);
    } else if (fits(here)) {
      m.allow(key);
      v = std::move(here);
    } else if (Eigen::VectorXd fb = fallback ? fallback(ctx) : Eigen::VectorXd(); fits(fb)) {
      m.allow(key);
      v = std::move(fb);
    } else {
      v = m.vector(key, n);  // absent, and no default of the required length: "... (required)"
    }
    if (o->defines_dim) ctx.dim = static_cast<std::size_t>(v.size());
    access.set(t, std::move(v));
    run_checks(*o, m, key, t);
  };
  f.write = [key, access](const T& t, nlohmann::json& j) { j[key] = detail::json_of(access.get(t)); };
  f.validate = [key, access, o](const T& t, const Context& ctx) -> std::optional<Violation> {
    const Eigen::VectorXd v = access.get(t);
    if (v.size() > 0 && o->length.fits(static_cast<std::size_t>(v.size()), ctx) && v.allFinite()) {
      return std::nullopt;
    }
    return Violation{key, detail::vector_expectation(o->length.resolve(ctx)), ""};
  };
  return Declared<T>(o);
}

template <class T>
Declared<T> Table<T>::matrix(std::string key, Access<T, Eigen::MatrixXd> access,
                             std::function<Eigen::MatrixXd(const Context&)> fallback) {
  const Eigen::MatrixXd held = access.get(prototype_);
  Field<T>& f = add(key, [held](FieldDoc& d, const Options<T>& o) {
    const std::string n = o.length.text().empty() ? "n" : o.length.text();
    d.type = n + " x " + n + " matrix";
    detail::show_default(d, detail::matrix_text(held));
  });
  auto o = f.options;
  f.read = [key, access, o, fallback](ConfigMap& m, T& t, Context& ctx) {
    const auto n = o->length.resolve(ctx);
    const auto fits = [&](const Eigen::MatrixXd& v) {
      return v.size() > 0 && v.rows() == v.cols() && o->length.fits(static_cast<std::size_t>(v.rows()), ctx);
    };
    Eigen::MatrixXd v;
    Eigen::MatrixXd here = access.get(t);
    if (m.has(key) || o->required) {
      v = m.matrix(key, n, n);
    } else if (fits(here)) {
      m.allow(key);
      v = std::move(here);
    } else if (Eigen::MatrixXd fb = fallback ? fallback(ctx) : Eigen::MatrixXd(); fits(fb)) {
      m.allow(key);
      v = std::move(fb);
    } else {
      v = m.matrix(key, n, n);
    }
    access.set(t, std::move(v));
    run_checks(*o, m, key, t);
  };
  f.write = [key, access](const T& t, nlohmann::json& j) { j[key] = detail::json_of(access.get(t)); };
  f.validate = [key, access, o](const T& t, const Context& ctx) -> std::optional<Violation> {
    const Eigen::MatrixXd v = access.get(t);
    if (v.size() > 0 && v.rows() == v.cols() && o->length.fits(static_cast<std::size_t>(v.rows()), ctx) &&
        v.allFinite()) {
      return std::nullopt;
    }
    const auto n = o->length.resolve(ctx);
    const std::string side = n ? std::to_string(*n) : std::string("n");
    return Violation{key, "a " + side + " x " + side + " matrix of finite numbers", ""};
  };
  return Declared<T>(o);
}

template <class T>
Declared<T> Table<T>::path(std::string key, Access<T, std::filesystem::path> access) {
  Field<T>& f = add(key, [](FieldDoc& d, const Options<T>&) {
    d.type = "path";
    d.required = true;
  });
  auto o = f.options;
  f.read = [key, access, o](ConfigMap& m, T& t, Context&) {
    access.set(t, m.file_path(key));
    run_checks(*o, m, key, t);
  };
  f.write = [key, access](const T& t, nlohmann::json& j) {
    j[key] = std::filesystem::absolute(access.get(t)).string();
  };
  f.validate = [key, access](const T& t, const Context&) -> std::optional<Violation> {
    if (!access.get(t).empty()) return std::nullopt;
    return Violation{key, "a file path", ""};
  };
  return Declared<T>(o);
}

template <class T>
Declared<T> Table<T>::axes(std::string key, Access<T, std::vector<std::size_t>> access) {
  Field<T>& f = add(key, [](FieldDoc& d, const Options<T>&) {
    d.type = "list of axis indices";
    d.allowed = "in [0, d)";
    if (d.default_text.empty()) d.default_text = "every axis";
  });
  auto o = f.options;
  f.read = [key, access, o](ConfigMap& m, T& t, Context& ctx) {
    m.allow(key);
    if (!m.has(key)) return;
    std::vector<std::size_t> axes;
    for (const std::int64_t axis : m.integer_list(key)) {
      if (axis < 0 || axis >= static_cast<std::int64_t>(ctx.dim)) {
        m.fail(key, with_dim(o->expectation("axis indices in [0, {d})"), ctx));
      }
      axes.push_back(static_cast<std::size_t>(axis));
    }
    access.set(t, std::move(axes));
    run_checks(*o, m, key, t);
  };
  f.write = [key, access](const T& t, nlohmann::json& j) { j[key] = access.get(t); };
  f.validate = [key, access, o](const T& t, const Context& ctx) -> std::optional<Violation> {
    for (const std::size_t axis : access.get(t)) {
      if (axis >= ctx.dim) return Violation{key, with_dim(o->expectation("axis indices in [0, {d})"), ctx), ""};
    }
    return std::nullopt;
  };
  return Declared<T>(o);
}

template <class T>
template <class S>
void Table<T>::embed(Table<S> table, std::type_identity_t<Access<T, S>> access) {
  const TableDoc sub = table.doc();
  auto shared = std::make_shared<const Table<S>>(std::move(table));
  Field<T> f;
  f.docs = [fields = sub.fields](const Options<T>&) { return fields; };
  f.sections = sub.sections;
  f.read = [shared, access](ConfigMap& m, T& t, Context& ctx) {
    S s = access.get(t);
    shared->read(m, s, ctx);
    access.set(t, std::move(s));
  };
  f.write = [shared, access](const T& t, nlohmann::json& j) { shared->write(access.get(t), j); };
  f.validate = [shared, access](const T& t, const Context& ctx) { return shared->validate(access.get(t), ctx); };
  fields_.push_back(std::move(f));
}

template <class T>
template <class S>
Declared<T> Table<T>::mapping(std::string key, Table<S> table, std::type_identity_t<Access<T, S>> access) {
  Field<T>& f = add(key, [title = table.title()](FieldDoc& d, const Options<T>&) {
    d.type = "mapping";
    if (d.description.empty()) d.description = title;
  });
  f.sections.push_back(titled(table.doc(key + "."), key));
  auto shared = std::make_shared<const Table<S>>(std::move(table));
  auto o = f.options;
  f.read = [key, shared, access, o](ConfigMap& m, T& t, Context& ctx) {
    if (auto sub = m.optional_map(key)) {
      S s = access.get(t);
      shared->read_all(*sub, s, ctx);
      access.set(t, std::move(s));
      if (o->keys_given) o->keys_given(t, sub->keys());
    }
    run_checks(*o, m, key, t);
  };
  f.write = [key, shared, access](const T& t, nlohmann::json& j) { j[key] = shared->to_json(access.get(t)); };
  f.validate = [key, shared, access](const T& t, const Context& ctx) -> std::optional<Violation> {
    if (auto v = shared->validate(access.get(t), ctx)) return Violation{key + "." + v->key, v->expected, v->got};
    return std::nullopt;
  };
  return Declared<T>(o);
}

template <class T>
template <class E>
Declared<T> Table<T>::list(std::string key, Table<E> table, std::type_identity_t<Access<T, std::vector<E>>> access,
                           ListOptions<T, E> lo) {
  Field<T>& f = add(key, [title = table.title()](FieldDoc& d, const Options<T>& o) {
    const std::string n = o.length.text();
    d.type = n.empty() ? "list of mappings" : "list of " + n + " mappings";
    if (d.description.empty()) d.description = title;
  });
  f.sections.push_back(titled(table.doc(key + "[i]."), key + "[i]"));
  auto shared = std::make_shared<const Table<E>>(std::move(table));
  auto o = f.options;
  f.read = [key, shared, access, o, lo](ConfigMap& m, T& t, Context& ctx) {
    if (!m.has(key)) {
      if (o->required) m.fail(key, with_dim(o->expectation("a list of mappings"), ctx) + " (required)");
      m.allow(key);
      return;
    }
    std::vector<ConfigMap> entries = m.map_list(key);
    if (entries.empty() && lo.empty_keeps) return;
    if (entries.empty() || !o->length.fits(entries.size(), ctx)) {
      m.fail(key, with_dim(o->expectation("a list of mappings"), ctx));
    }
    std::vector<E> values;
    std::vector<std::string> identities;
    for (ConfigMap& entry : entries) {
      E e = lo.prototype ? lo.prototype(t) : E{};
      shared->read(entry, e, ctx);
      if (lo.identity) {
        std::string id = lo.identity(e);
        if (std::find(identities.begin(), identities.end(), id) != identities.end()) {
          entry.fail(lo.identity_key, lo.identity_expected);
        }
        identities.push_back(std::move(id));
      }
      entry.finish();
      values.push_back(std::move(e));
    }
    access.set(t, std::move(values));
    run_checks(*o, m, key, t);
  };
  f.write = [key, shared, access](const T& t, nlohmann::json& j) {
    nlohmann::json entries = nlohmann::json::array();
    for (const E& e : access.get(t)) entries.push_back(shared->to_json(e));
    j[key] = std::move(entries);
  };
  f.validate = [key, shared, access](const T& t, const Context& ctx) -> std::optional<Violation> {
    const std::vector<E> values = access.get(t);
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (auto v = shared->validate(values[i], ctx)) {
        return Violation{key + "." + std::to_string(i) + "." + v->key, v->expected, v->got};
      }
    }
    return std::nullopt;
  };
  return Declared<T>(o);
}

template <class T>
template <class V>
Declared<T> Table<T>::variant(std::string key, Access<T, V> access, std::vector<Alternative<V>> alternatives) {
  std::vector<std::string> names;
  std::string held;
  const V prototype = access.get(prototype_);
  for (const Alternative<V>& a : alternatives) {
    names.push_back(a.name);
    if (a.holds(prototype)) held = a.name;
  }
  Field<T>& f = add(key, [held, names](FieldDoc& d, const Options<T>& o) {
    d.type = "choice";
    d.allowed = detail::join(names, ", ");
    if (!o.required) detail::show_default(d, held);
  });
  for (const Alternative<V>& a : alternatives) {
    f.sections.push_back(titled(a.doc(""), title_ + " (" + key + ": " + a.name + ")"));
  }
  auto alts = std::make_shared<const std::vector<Alternative<V>>>(std::move(alternatives));
  auto o = f.options;
  const std::string one_of = "one of " + detail::join(names, " | ");
  f.read = [key, access, alts, o, one_of](ConfigMap& m, T& t, Context& ctx) {
    const V here = access.get(t);
    const Alternative<V>* held_alt = nullptr;
    for (const Alternative<V>& a : *alts) {
      if (!o->required && a.holds(here)) held_alt = &a;
    }
    if (held_alt == nullptr && !m.has(key)) m.fail(key, o->expectation(one_of) + " (required)");
    const std::string name = held_alt != nullptr ? m.string(key, held_alt->name) : m.string(key);
    for (const Alternative<V>& a : *alts) {
      if (a.name != name) continue;
      V v = a.start(here, ctx);
      a.read(m, v, ctx);
      access.set(t, std::move(v));
      run_checks(*o, m, key, t);
      return;
    }
    m.fail(key, o->expectation(one_of));
  };
  f.write = [key, access, alts](const T& t, nlohmann::json& j) {
    const V v = access.get(t);
    for (const Alternative<V>& a : *alts) {
      if (!a.holds(v)) continue;
      j[key] = a.name;
      a.write(v, j);
    }
  };
  f.validate = [access, alts](const T& t, const Context& ctx) -> std::optional<Violation> {
    const V v = access.get(t);
    for (const Alternative<V>& a : *alts) {
      if (a.holds(v)) return a.validate(v, ctx);
    }
    return std::nullopt;
  };
  return Declared<T>(o);
}

template <class T>
void Table<T>::section(std::string key, std::string type, std::string description) {
  Field<T>& f = add(key, [type = std::move(type)](FieldDoc& d, const Options<T>&) { d.type = type; });
  f.options->description = std::move(description);
  f.read = [](ConfigMap&, T&, Context&) {};
  f.write = [](const T&, nlohmann::json&) {};
  f.validate = [](const T&, const Context&) -> std::optional<Violation> { return std::nullopt; };
}

template <class T>
void Table<T>::documented(FieldDoc doc) {
  Field<T>& f = add(doc.key, [doc](FieldDoc& d, const Options<T>&) { d = doc; });
  f.read = [](ConfigMap&, T&, Context&) {};
  f.write = [](const T&, nlohmann::json&) {};
  f.validate = [](const T&, const Context&) -> std::optional<Violation> { return std::nullopt; };
}

template <class V, class A>
Alternative<V> alternative(std::string name, Table<A> table) {
  auto shared = std::make_shared<const Table<A>>(std::move(table));
  Alternative<V> a;
  a.name = std::move(name);
  a.holds = [](const V& v) { return std::holds_alternative<A>(v); };
  a.start = [](const V& held, const Context& ctx) -> V {
    if (const A* p = ctx.prototype<A>()) return *p;
    if (const A* h = std::get_if<A>(&held)) return *h;
    return A{};
  };
  a.read = [shared](ConfigMap& m, V& v, Context& ctx) { shared->read(m, std::get<A>(v), ctx); };
  a.write = [shared](const V& v, nlohmann::json& j) { shared->write(std::get<A>(v), j); };
  a.validate = [shared](const V& v, const Context& ctx) { return shared->validate(std::get<A>(v), ctx); };
  a.doc = [shared](const std::string& prefix) { return shared->doc(prefix); };
  return a;
}

}  // namespace pma::schema
