#include "pdm/common/csv.h"

#include "pdm/common/error.h"

namespace pdm {

std::optional<size_t> CsvTable::column(std::string_view name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  return std::nullopt;
}

std::vector<CsvRecord> parse_csv_records(std::string_view text, std::string_view source,
                                         const CsvOptions& options) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<CsvRecord> records;
  size_t i = 0;
  long line = 1;
  const size_t n = text.size();
  while (i < n) {
    // Record start: skip comment lines and blank lines.
    if (options.comment && text[i] == *options.comment) {
      while (i < n && text[i] != '\n')
        ++i;
      if (i < n) ++i;
      ++line;
      continue;
    }
    if (options.skip_blank_lines && (text[i] == '\n' || text[i] == '\r')) {
      if (text[i] == '\r' && i + 1 < n && text[i + 1] == '\n') ++i;
      ++i;
      ++line;
      continue;
    }
    CsvRecord record;
    record.line = line;
    std::string field;
    bool record_done = false;
    while (!record_done) {
      field.clear();
      if (i < n && text[i] == '"') {
        const long quote_line = line;
        ++i;
        while (true) {
          if (i >= n)
            throw InputError(std::string(source), quote_line, "",
                             "unterminated quoted field (file ends inside quotes)");
          const char c = text[i];
          if (c == '"') {
            if (i + 1 < n && text[i + 1] == '"') {
              field.push_back('"');
              i += 2;
              continue;
            }
            ++i;
            break;
          }
          if (c == '\n') ++line;
          field.push_back(c);
          ++i;
        }
        // After a closing quote only a delimiter or a line end may follow.
        if (i < n && text[i] != options.delimiter && text[i] != '\n' && text[i] != '\r')
          throw InputError(std::string(source), line, "",
                           "unexpected character after closing quote");
      } else {
        while (i < n && text[i] != options.delimiter && text[i] != '\n' && text[i] != '\r') {
          if (text[i] == '"')
            field.push_back('"');  // a stray quote inside an unquoted field
          else
            field.push_back(text[i]);
          ++i;
        }
      }
      record.fields.push_back(field);
      if (i >= n) {
        record_done = true;
      } else if (text[i] == options.delimiter) {
        ++i;
      } else {  // line end
        if (text[i] == '\r' && i + 1 < n && text[i + 1] == '\n') ++i;
        ++i;
        ++line;
        record_done = true;
      }
    }
    records.push_back(std::move(record));
  }
  return records;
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

std::string csv_escape(std::string_view field, char delimiter) {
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
