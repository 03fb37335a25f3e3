#include "pdm/common/toml.h"

#include <cmath>
#include <sstream>

#include "pdm/common/enum_names.h"
#include "pdm/common/error.h"
#include "pdm/common/text.h"

namespace pdm {
namespace {

/// Integers print without exponent or decimals ("1000000", not "1e+06").
std::string nice(double v) {
  if (std::abs(v) < 1e15 && v == std::floor(v)) return std::to_string(static_cast<long long>(v));
  return format_double(v);
}

/// Walks a TOML text the way a TOML lexer splits it (strings, comments, bare values, keys) and
/// throws at the first non-ASCII character toml++ 3.3.0 would test for whitespace without a
/// defined answer (upstream issues #190 and #295, found here by fuzzing). A quote opens a string
/// only where a token starts: inside a bare value (`x = -e"...`) toml++ scans the quote and what
/// follows as part of the value, so the text after it is not a string.
class UnsafeTomlScanner {
 public:
  UnsafeTomlScanner(std::string_view text, const std::string& source)
      : text_(text), source_(source) {}

  void run() {
    for (i_ = 0; i_ < text_.size(); ++i_) {
      const auto c = static_cast<unsigned char>(text_[i_]);
      if ((c & 0xC0) != 0x80) ++column_;  // count code points, not continuation bytes
      if (c == '\n') ++line_, column_ = 0;
      switch (state_) {
        case State::normal:
          normal(c);
          break;
        case State::comment:
          if (c == '\n') state_ = State::normal;
          break;
        case State::basic:
          basic(c);
          break;
        case State::literal:
          if (c == '\'' || c == '\n') state_ = State::normal;
          break;
        case State::ml_basic:
          multi_line_basic(c);
          break;
        case State::ml_literal:
          if (starts("'''")) close_multi_line('\'');
          break;
      }
    }
  }

 private:
  enum class State { normal, comment, basic, literal, ml_basic, ml_literal };

  [[noreturn]] void fail(const char* where) const {
    throw InputError(source_ + ":" + std::to_string(line_) + ":" + std::to_string(column_) +
                     ": TOML syntax error: non-ASCII character " + where);
  }
  bool starts(std::string_view token) const { return text_.substr(i_).starts_with(token); }
  void skip(std::size_t n) { i_ += n, column_ += static_cast<long>(n); }
  static bool ends_bare_value(unsigned char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',' || c == ']' || c == '}' ||
           c == '#';
  }
  // A backslash at i_ whose next character after spaces and tabs is non-ASCII.
  bool escapes_non_ascii() const {
    std::size_t j = i_ + 1;
    while (j < text_.size() && (text_[j] == ' ' || text_[j] == '\t' || text_[j] == '\r'))
      ++j;
    return j < text_.size() && static_cast<unsigned char>(text_[j]) >= 0x80;
  }

  void normal(unsigned char c) {
    if (c >= 0x80) fail("outside a string or comment");
    if (in_bare_value_) {
      if (!ends_bare_value(c)) return;
      in_bare_value_ = false;
    }
    if (c == '#')
      state_ = State::comment;
    else if (starts("\"\"\""))
      state_ = State::ml_basic, skip(2);
    else if (starts("'''"))
      state_ = State::ml_literal, skip(2);
    else if (c == '"')
      state_ = State::basic;
    else if (c == '\'')
      state_ = State::literal;
    else
      structure(c);
  }

  // Tracks whether the next token is a value (after `=`, inside arrays) or a key.
  void structure(unsigned char c) {
    const char open = nesting_.empty() ? '\0' : nesting_.back();
    if (c == '=') {
      value_side_ = true;
    } else if (c == '[' && value_side_) {
      nesting_.push_back('[');
    } else if (c == '{' && value_side_) {
      nesting_.push_back('{');
      value_side_ = false;
    } else if (c == ']' && open == '[') {
      nesting_.pop_back();
    } else if (c == '}' && open == '{') {
      nesting_.pop_back();
      value_side_ = true;
    } else if (c == ',') {
      value_side_ = open != '{';
    } else if (c == '\n') {
      if (nesting_.empty()) value_side_ = false;
    } else if (value_side_ && c != ' ' && c != '\t' && c != '\r' && c != ']' && c != '}') {
      in_bare_value_ = true;
    }
  }

  void basic(unsigned char c) {
    if (c == '\\') {
      if (escapes_non_ascii()) fail("after a backslash (not a TOML escape)");
      skip(1);
    } else if (c == '"' || c == '\n') {
      state_ = State::normal;
    }
  }

  void multi_line_basic(unsigned char c) {
    if (after_line_continuation_) {
      if (c >= 0x80) fail("right after a line-ending backslash in a multi-line string");
      if (c != ' ' && c != '\t' && c != '\n' && c != '\r') after_line_continuation_ = false;
    }
    if (c == '\\') {
      std::size_t j = i_ + 1;
      while (j < text_.size() && (text_[j] == ' ' || text_[j] == '\t' || text_[j] == '\r'))
        ++j;
      if (j < text_.size() && text_[j] == '\n')
        after_line_continuation_ = true;
      else if (escapes_non_ascii())
        fail("after a backslash (not a TOML escape)");
      else
        skip(1);  // an escape: skip the escaped character
    } else if (starts("\"\"\"")) {
      close_multi_line('"');
    }
  }

  // At three or more quotes ending a multi-line string: TOML lets one or two quotes stand just
  // inside the closing delimiter, so a run of up to five ends the string at its last quote.
  void close_multi_line(char quote) {
    std::size_t run = 0;
    while (i_ + run < text_.size() && text_[i_ + run] == quote && run < 5)
      ++run;
    state_ = State::normal;
    skip(run - 1);
  }

  std::string_view text_;
  const std::string& source_;
  std::size_t i_ = 0;
  long line_ = 1;
  long column_ = 0;
  State state_ = State::normal;
  bool after_line_continuation_ = false;
  bool value_side_ = false;     ///< the next token is a value, not a key
  bool in_bare_value_ = false;  ///< inside a number, boolean, date or other unquoted value
  std::string nesting_;         ///< open value arrays '[' and inline tables '{'
};

std::string location(const std::string& source, const toml::source_region& where) {
  return source + ":" + std::to_string(where.begin.line) + ":" + std::to_string(where.begin.column);
}

}  // namespace

void reject_unsafe_toml(std::string_view text, const std::string& source) {
  UnsafeTomlScanner(text, source).run();
}

toml::table parse_toml(std::string_view text, const std::string& source) {
  reject_unsafe_toml(text, source);
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::string line = location(source, e.source()) + ": TOML syntax error: ";
    line += e.description();
    for (char& c : line)
      if (c == '\n' || c == '\r') c = ' ';
    throw InputError(line);
  }
}

std::string NumberRange::text() const {
  return std::string(min_open ? "(" : "[") + nice(min) + ", " + nice(max) + "]";
}

std::string toml_type_name(const toml::node& node) {
  using enum toml::node_type;
  static constexpr EnumNames<toml::node_type, 10> kNames{{{{none, "nothing"},
                                                           {table, "a table"},
                                                           {array, "an array"},
                                                           {string, "a string"},
                                                           {integer, "an integer"},
                                                           {floating_point, "a float"},
                                                           {boolean, "a boolean"},
                                                           {date, "a date"},
                                                           {time, "a time"},
                                                           {date_time, "a date-time"}}}};
  return std::string(kNames.name(node.type()));
}

std::string describe_toml(const toml::node& node) {
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* f = node.as_floating_point()) return format_double(f->get());
  if (const auto* s = node.as_string()) {
    std::string v = s->get();
    if (v.size() > 40) v = v.substr(0, 40) + "...";
    return "\"" + v + "\"";
  }
  return toml_type_name(node);
}

std::string TomlReader::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void TomlReader::fail(const toml::node* node, std::string_view key,
                      const std::string& message) const {
  const toml::source_region& where = node != nullptr ? node->source() : table_.source();
  throw InputError(location(source_, where) + ": " + key_path(key) + ": " + message);
}

const toml::node& TomlReader::require(std::string_view key, std::string_view what) const {
  const toml::node* node = find(key);
  if (node == nullptr)
    fail(nullptr, key, "missing required key (expected " + std::string(what) + ")");
  return *node;
}

void TomlReader::only_keys(std::initializer_list<std::string_view> allowed) const {
  for (const auto& [key, node] : table_) {
    bool known = false;
    for (auto k : allowed)
      known = known || key.str() == k;
    if (known) continue;
    std::string list;
    for (auto k : allowed)
      list += (list.empty() ? "" : ", ") + std::string(k);
    throw InputError(location(source_, key.source()) + ": " + key_path(key.str()) +
                     ": unknown key (expected one of: " + list + ")");
  }
}

double TomlReader::number(std::string_view key, NumberRange range) const {
  return number_of(require(key, "a number in " + range.text()), key, range);
}

std::optional<double> TomlReader::optional_number(std::string_view key, NumberRange range) const {
  const toml::node* node = find(key);
  if (node == nullptr) return std::nullopt;
  return number_of(*node, key, range);
}

double TomlReader::number_of(const toml::node& node, std::string_view key,
                             NumberRange range) const {
  double v = 0.0;
  if (const auto* i = node.as_integer())
    v = static_cast<double>(i->get());
  else if (const auto* f = node.as_floating_point())
    v = f->get();
  else
    fail(&node, key, "expected a number in " + range.text() + ", got " + describe_toml(node));
  if (!std::isfinite(v) || !range.contains(v))
    fail(&node, key, "expected a number in " + range.text() + ", got " + describe_toml(node));
  return v;
}

long long TomlReader::integer(std::string_view key, long long min, long long max) const {
  return integer_of(require(key, "an integer"), key, min, max);
}

std::optional<long long> TomlReader::optional_integer(std::string_view key, long long min,
                                                      long long max) const {
  const toml::node* node = find(key);
  if (node == nullptr) return std::nullopt;
  return integer_of(*node, key, min, max);
}

long long TomlReader::integer_of(const toml::node& node, std::string_view key, long long min,
                                 long long max) const {
  const std::string expected =
      "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  const auto* i = node.as_integer();
  if (i == nullptr || i->get() < min || i->get() > max)
    fail(&node, key, expected + ", got " + describe_toml(node));
  return i->get();
}

std::string TomlReader::string(std::string_view key) const {
  return string_of(require(key, "a string"), key);
}

std::optional<std::string> TomlReader::optional_string(std::string_view key) const {
  const toml::node* node = find(key);
  if (node == nullptr) return std::nullopt;
  return string_of(*node, key);
}

std::string TomlReader::string_of(const toml::node& node, std::string_view key) const {
  const auto* s = node.as_string();
  if (s == nullptr) fail(&node, key, "expected a string, got " + describe_toml(node));
  return s->get();
}

std::optional<bool> TomlReader::optional_boolean(std::string_view key) const {
  const toml::node* node = find(key);
  if (node == nullptr) return std::nullopt;
  const auto* b = node->as_boolean();
  if (b == nullptr) fail(node, key, "expected true or false, got " + describe_toml(*node));
  return b->get();
}

std::size_t TomlReader::choice(std::string_view key,
                               std::initializer_list<std::string_view> choices) const {
  return choice_of(require(key, "a string"), key, choices);
}

std::size_t TomlReader::choice_of(const toml::node& node, std::string_view key,
                                  std::initializer_list<std::string_view> choices) const {
  const std::string value = string_of(node, key);
  std::size_t index = 0;
  std::string list;
  for (auto c : choices) {
    if (value == c) return index;
    list += (list.empty() ? "\"" : ", \"") + std::string(c) + "\"";
    ++index;
  }
  fail(&node, key, "expected one of " + list + ", got " + describe_toml(node));
}

std::vector<double> TomlReader::numbers_of(const toml::node& node, std::string_view key,
                                           std::size_t n, std::string_view what,
                                           NumberRange each) const {
  const auto* array = node.as_array();
  if (array == nullptr || array->size() != n)
    fail(&node, key,
         "expected " + std::string(what) + ", got " + describe_toml(node) +
             (array != nullptr ? " of " + std::to_string(array->size()) : ""));
  std::vector<double> out;
  for (const auto& element : *array)
    out.push_back(number_of(element, key, each));
  return out;
}

const toml::table& TomlReader::subtable(std::string_view key) const {
  const toml::node& node = require(key, "a table");
  if (!node.is_table()) fail(&node, key, "expected a table, got " + describe_toml(node));
  return *node.as_table();
}

const toml::table* TomlReader::optional_subtable(std::string_view key) const {
  return has(key) ? &subtable(key) : nullptr;
}

const toml::array* TomlReader::optional_array(std::string_view key) const {
  const toml::node* node = find(key);
  if (node == nullptr) return nullptr;
  if (!node->is_array()) fail(node, key, "expected an array, got " + describe_toml(*node));
  return node->as_array();
}

TomlReader TomlReader::child(const toml::node& node, std::string_view key,
                             const std::string& path) const {
  if (!node.is_table()) fail(&node, key, "expected a table, got " + describe_toml(node));
  return TomlReader(source_, *node.as_table(), path);
}

}  // namespace pdm
