#include "pdm/regression/dataset.h"

#include <cmath>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "pdm/common/text.h"

namespace pdm::regression {

double dominance_label(double mean_submissive, double mean_withdrawn, double mean_dominant,
                       double mean_confident) {
  return ((mean_dominant + mean_confident + 6.0 - mean_submissive + 6.0 - mean_withdrawn) - 4.0) /
         16.0;
}

std::map<std::string, ItemMeans> item_means(std::span<const Rating> ratings) {
  std::map<std::string, std::array<double, 4>> sums;
  std::map<std::string, ItemMeans> out;
  for (const auto& r : ratings) {
    const auto j = static_cast<size_t>(r.item);
    sums[r.video][j] += r.value;
    out[r.video].count[j] += 1;
  }
  for (auto it = out.begin(); it != out.end();) {
    auto& m = it->second;
    bool complete = true;
    for (size_t j = 0; j < 4; ++j) {
      if (m.count[j] == 0)
        complete = false;
      else
        m.mean[j] = sums[it->first][j] / m.count[j];
    }
    it = complete ? std::next(it) : out.erase(it);
  }
  return out;
}

namespace {

size_t require_column(const CsvTable& table, std::string_view name, std::string_view source) {
  auto c = table.column(name);
  if (!c)
    throw InputError(std::string(source), 1, std::string(name),
                     "missing column (header must name it)");
  return *c;
}

const std::string& field(const CsvRecord& row, size_t column, std::string_view name,
                         std::string_view source) {
  if (column >= row.fields.size())
    throw InputError(std::string(source), row.line, std::string(name),
                     "row has " + std::to_string(row.fields.size()) + " fields, too few");
  return row.fields[column];
}

double finite_number(const CsvRecord& row, size_t column, std::string_view name,
                     std::string_view source) {
  const auto& text = field(row, column, name, source);
  auto v = parse_double(text);
  if (!v || !std::isfinite(*v))
    throw InputError(std::string(source), row.line, std::string(name),
                     "expected a finite number, got '" + text + "'");
  return *v;
}

}  // namespace

Dataset parse_labels_csv(std::string_view text, std::string_view source) {
  const CsvTable table = parse_csv_table(text, source);
  Dataset data;
  data.source = std::string(source);
  data.sha256 = sha256_hex(text);
  const size_t c_video = require_column(table, "video", source);
  const size_t c_scenario = require_column(table, "scenario", source);
  const size_t c_d = require_column(table, "d", source);
  std::array<size_t, kMotionParameterCount> c_param{};
  for (size_t k = 0; k < kMotionParameterCount; ++k)
    c_param[k] = require_column(table, kMotionParameters[k].key, source);
  std::map<std::string, long> seen;
  for (const auto& row : table.rows) {
    Observation o;
    o.line = row.line;
    o.video = field(row, c_video, "video", source);
    if (o.video.empty()) throw InputError(data.source, row.line, "video", "empty video id");
    if (auto [it, fresh] = seen.emplace(o.video, row.line); !fresh)
      throw InputError(data.source, row.line, "video",
                       "duplicate video id '" + o.video + "' (first on line " +
                           std::to_string(it->second) + ")");
    o.scenario = field(row, c_scenario, "scenario", source);
    o.d = finite_number(row, c_d, "d", source);
    for (size_t k = 0; k < kMotionParameterCount; ++k)
      o.parameters[k] = finite_number(row, c_param[k], kMotionParameters[k].key, source);
    data.rows.push_back(std::move(o));
  }
  return data;
}

Dataset read_labels_csv(const std::string& path) {
  return parse_labels_csv(read_file(path), path);
}

std::vector<Rating> parse_ratings_csv(std::string_view text, std::string_view source) {
  const CsvTable table = parse_csv_table(text, source);
  const size_t c_p = require_column(table, "participant", source);
  const size_t c_v = require_column(table, "video", source);
  const size_t c_i = require_column(table, "item", source);
  const size_t c_x = require_column(table, "value", source);
  std::vector<Rating> out;
  out.reserve(table.rows.size());
  for (const auto& row : table.rows) {
    Rating r;
    r.participant = field(row, c_p, "participant", source);
    r.video = field(row, c_v, "video", source);
    const auto& item = field(row, c_i, "item", source);
    bool found = false;
    for (size_t j = 0; j < kItemKeys.size(); ++j)
      if (item == kItemKeys[j]) {
        r.item = static_cast<Item>(j);
        found = true;
      }
    if (!found)
      throw InputError(std::string(source), row.line, "item",
                       "expected submissive|withdrawn|dominant|confident, got '" + item + "'");
    const auto& value = field(row, c_x, "value", source);
    auto v = parse_int(value);
    if (!v || *v < 1 || *v > 5)
      throw InputError(std::string(source), row.line, "value",
                       "expected an integer 1..5, got '" + value + "'");
    r.value = static_cast<int>(*v);
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<Rating> read_ratings_csv(const std::string& path) {
  return parse_ratings_csv(read_file(path), path);
}

}  // namespace pdm::regression
