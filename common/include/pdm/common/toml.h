#pragma once
// TOML input files (scenarios, crossing scenarios), read with toml++: parse_toml refuses the
// inputs toml++ 3.3.0 cannot handle safely and reports syntax errors as one line, and TomlReader
// reads one table with typed getters whose errors name the file, line, column, key path and
// what was expected ("pt.toml:12:3: agents[3].radius_m: expected a number in (0, 10], got -1").
// Include it only from code that has toml++'s headers on its include path (header-only use).
#include <toml++/toml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pdm {

/// Throws pdm::InputError ("source:line:column: TOML syntax error: ...") on a non-ASCII
/// character where toml++ 3.3.0 would reach TOML_UNREACHABLE (undefined behaviour in a release
/// build) instead of reporting an error: outside strings and comments (which includes a quote in
/// the middle of a bare value, `x = -e"...`, which toml++ scans as part of the value), and right
/// after a backslash in a basic string. TOML allows non-ASCII only inside strings and comments.
void reject_unsafe_toml(std::string_view text, const std::string& source);

/// reject_unsafe_toml, then toml++'s parser; a syntax error becomes one InputError line.
toml::table parse_toml(std::string_view text, const std::string& source);

/// A closed or half-open interval of accepted numbers, for messages and checks.
struct NumberRange {
  double min;
  double max;
  bool min_open = false;  ///< excludes min
  std::string text() const;
  bool contains(double v) const { return (min_open ? v > min : v >= min) && v <= max; }
};

/// "a table", "an integer", ... for messages.
std::string toml_type_name(const toml::node& node);
/// The value as a reader would recognise it (numbers, short strings) or its type name.
std::string describe_toml(const toml::node& node);

/// One table of a TOML document, with its key path for messages ("groups[1].settings").
/// Every getter throws pdm::InputError naming where the value is and what was expected.
class TomlReader {
 public:
  TomlReader(const std::string& source, const toml::table& table, std::string path)
      : source_(source), table_(table), path_(std::move(path)) {}

  const toml::table& table() const { return table_; }
  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }
  long line() const { return static_cast<long>(table_.source().begin.line); }
  std::string key_path(std::string_view key) const;

  /// Throws "source:line:column: path.key: message" at `node` (the table itself when null).
  [[noreturn]] void fail(const toml::node* node, std::string_view key,
                         const std::string& message) const;

  const toml::node* find(std::string_view key) const { return table_.get(key); }
  bool has(std::string_view key) const { return find(key) != nullptr; }
  const toml::node& require(std::string_view key, std::string_view what) const;
  /// Rejects any key not in `allowed`, naming the allowed ones.
  void only_keys(std::initializer_list<std::string_view> allowed) const;

  double number(std::string_view key, NumberRange range) const;
  std::optional<double> optional_number(std::string_view key, NumberRange range) const;
  double number_of(const toml::node& node, std::string_view key, NumberRange range) const;

  long long integer(std::string_view key, long long min, long long max) const;
  std::optional<long long> optional_integer(std::string_view key, long long min,
                                            long long max) const;
  long long integer_of(const toml::node& node, std::string_view key, long long min,
                       long long max) const;

  std::string string(std::string_view key) const;
  std::optional<std::string> optional_string(std::string_view key) const;
  std::string string_of(const toml::node& node, std::string_view key) const;
  std::optional<bool> optional_boolean(std::string_view key) const;

  /// A string that must be one of `choices`; returns its index.
  std::size_t choice(std::string_view key, std::initializer_list<std::string_view> choices) const;
  std::size_t choice_of(const toml::node& node, std::string_view key,
                        std::initializer_list<std::string_view> choices) const;

  /// An array of exactly `n` numbers, each in `each`; `what` describes it ("[x, y]").
  std::vector<double> numbers_of(const toml::node& node, std::string_view key, std::size_t n,
                                 std::string_view what, NumberRange each) const;

  /// The table at `key` (required) or nullptr when absent (optional_subtable).
  const toml::table& subtable(std::string_view key) const;
  const toml::table* optional_subtable(std::string_view key) const;
  const toml::array* optional_array(std::string_view key) const;

  /// A reader of the table `node` (an error when it is not a table) with key path `path`.
  TomlReader child(const toml::node& node, std::string_view key, const std::string& path) const;

 private:
  const std::string& source_;
  const toml::table& table_;
  std::string path_;
};

}  // namespace pdm
