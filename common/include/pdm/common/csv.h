#pragma once
// A small RFC 4180 CSV reader: quoted fields with doubled quotes and embedded newlines, CRLF or
// LF line ends, an optional UTF-8 byte-order mark, and the line number where each record starts
// (for error messages). Malformed quoting is reported with file and line.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pdm {

struct CsvRecord {
  std::vector<std::string> fields;
  long line = 0;  ///< 1-based line where the record starts in the source text
};

struct CsvTable {
  std::vector<std::string> header;
  std::vector<CsvRecord> rows;
  /// Index of a header column, or nullopt.
  std::optional<size_t> column(std::string_view name) const;
};

struct CsvOptions {
  char delimiter = ',';
  /// Lines starting with this character (outside quotes, at record start) are skipped.
  std::optional<char> comment = '#';
  bool skip_blank_lines = true;
};

/// Parses every record of `text`. `source` names the file in error messages.
std::vector<CsvRecord> parse_csv_records(std::string_view text, std::string_view source,
                                         const CsvOptions& options = {});

/// Parses `text` whose first record is the header.
CsvTable parse_csv_table(std::string_view text, std::string_view source,
                         const CsvOptions& options = {});

/// True for a cell a spreadsheet would run as a formula: one starting with `=`, `+`, `-`, `@`,
/// tab or carriage return, except a plain decimal number such as `-1.5`.
bool csv_formula_like(std::string_view field);

/// The field as one CSV cell: a formula-like field (csv_formula_like) gets a leading `'` so
/// spreadsheets show it as text (formula injection, OWASP "CSV Injection"); the cell is quoted
/// when it holds the delimiter, a quote or a line break. Every CSV pdmkit writes goes through
/// this.
std::string csv_escape(std::string_view field, char delimiter = ',');

}  // namespace pdm
