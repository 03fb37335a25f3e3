#include "pdm/common/csv.h"

#include <cctype>

#include "pdm/common/error.h"

namespace pdm {

std::optional<size_t> CsvTable::column(std::string_view name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  return std::nullopt;
}

namespace {

/// Splits a CSV text into records: RFC 4180 quoting, optional comment and blank-line skipping,
/// line numbers for messages.
class CsvScanner {
 public:
  CsvScanner(std::string_view text, std::string_view source, const CsvOptions& options)
      : text_(text), source_(source), options_(options) {}

  std::vector<CsvRecord> records() {
    std::vector<CsvRecord> out;
    while (i_ < text_.size())
      if (!skip_comment_or_blank_line()) out.push_back(record());
    return out;
  }

 private:
  bool at_field_end() const {
    return i_ >= text_.size() || text_[i_] == options_.delimiter || text_[i_] == '\n' ||
           text_[i_] == '\r';
  }

  // At a record start: skips one comment or blank line when the options ask for it.
  bool skip_comment_or_blank_line() {
    const std::size_t n = text_.size();
    if (options_.comment && text_[i_] == *options_.comment) {
      while (i_ < n && text_[i_] != '\n')
        ++i_;
      if (i_ < n) ++i_;
      ++line_;
      return true;
    }
    if (options_.skip_blank_lines && (text_[i_] == '\n' || text_[i_] == '\r')) {
      if (text_[i_] == '\r' && i_ + 1 < n && text_[i_ + 1] == '\n') ++i_;
      ++i_;
      ++line_;
      return true;
    }
    return false;
  }

  CsvRecord record() {
    CsvRecord record;
    record.line = line_;
    for (;;) {
      record.fields.push_back(i_ < text_.size() && text_[i_] == '"' ? quoted_field()
                                                                    : plain_field());
      if (i_ >= text_.size()) return record;
      if (text_[i_] == options_.delimiter) {
        ++i_;
        continue;
      }
      // A line end.
      if (text_[i_] == '\r' && i_ + 1 < text_.size() && text_[i_ + 1] == '\n') ++i_;
      ++i_;
      ++line_;
      return record;
    }
  }

  std::string quoted_field() {
    std::string field;
    const long quote_line = line_;
    ++i_;
    for (;;) {
      if (i_ >= text_.size())
        throw InputError(std::string(source_), quote_line, "",
                         "unterminated quoted field (file ends inside quotes)");
      const char c = text_[i_];
      if (c == '"') {
        if (i_ + 1 < text_.size() && text_[i_ + 1] == '"') {
          field.push_back('"');
          i_ += 2;
          continue;
        }
        ++i_;
        break;
      }
      if (c == '\n') ++line_;
      field.push_back(c);
      ++i_;
    }
    // After a closing quote only a delimiter or a line end may follow.
    if (!at_field_end())
      throw InputError(std::string(source_), line_, "", "unexpected character after closing quote");
    return field;
  }

  // A stray quote inside an unquoted field is kept as it is.
  std::string plain_field() {
    std::string field;
    while (!at_field_end())
      field.push_back(text_[i_++]);
    return field;
  }

  std::string_view text_;
  std::string_view source_;
  const CsvOptions& options_;
  std::size_t i_ = 0;
  long line_ = 1;
};

}  // namespace

std::vector<CsvRecord> parse_csv_records(std::string_view text, std::string_view source,
                                         const CsvOptions& options) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return CsvScanner(text, source, options).records();
}

CsvTable parse_csv_table(std::string_view text, std::string_view source,
                         const CsvOptions& options) {
  auto records = parse_csv_records(text, source, options);
  if (records.empty()) throw InputError(std::string(source), 0, "", "empty CSV: no header row");
  CsvTable table;
  table.header = std::move(records.front().fields);
  records.erase(records.begin());
  table.rows = std::move(records);
  return table;
}

namespace {

// A plain decimal number ("-1", "+2.5", "-3e-2") is read as a number by spreadsheets, not as a
// formula, so it keeps its sign.
bool is_plain_number(std::string_view s) {
  size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  size_t digits = 0;
  while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])))
    ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])))
      ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    size_t exponent = 0;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])))
      ++i, ++exponent;
    if (exponent == 0) return false;
  }
  return i == s.size();
}

}  // namespace

bool csv_formula_like(std::string_view field) {
  if (field.empty()) return false;
  const char c = field.front();
  if (c == '=' || c == '@' || c == '\t' || c == '\r') return true;
  return (c == '+' || c == '-') && !is_plain_number(field);
}

std::string csv_escape(std::string_view field, char delimiter) {
  std::string text;
  if (csv_formula_like(field)) {
    text.reserve(field.size() + 1);
    text += '\'';
    text += field;
    field = text;
  }
  if (field.find_first_of(std::string{delimiter, '"', '\n', '\r'}) == std::string_view::npos)
    return std::string(field);
  std::string out = "\"";
  for (char c : field) {
    if (c == '"')
      out += "\"\"";
    else
      out.push_back(c);
  }
  out += '"';
  return out;
}

}  // namespace pdm
