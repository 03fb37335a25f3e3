#include "pdm/identify/tracks.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>
#include <string>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"

namespace pdm::identify {
namespace {

struct RawRow {
  std::int64_t frame = 0;
  std::optional<double> time_s;
  std::int64_t id = 0;
  double x_m = 0;
  double y_m = 0;
  long line = 0;
};

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

double number_field(std::string_view text, std::string_view source, long line,
                    std::string_view field) {
  const auto value = parse_double(text);
  if (!value)
    throw InputError(std::string(source), line, std::string(field),
                     "expected a number, got '" + std::string(trim(text)) + "'");
  if (!std::isfinite(*value))
    throw InputError(std::string(source), line, std::string(field),
                     "expected a finite number, got '" + std::string(trim(text)) + "'");
  return *value;
}

// Frame numbers and ids are integers, but ETH writes them as floats ("7.8000000e+02").
std::int64_t integer_field(std::string_view text, std::string_view source, long line,
                           std::string_view field) {
  const double value = number_field(text, source, line, field);
  if (value != std::floor(value) || std::fabs(value) > 9.0e15)
    throw InputError(std::string(source), line, std::string(field),
                     "expected an integer, got '" + std::string(trim(text)) + "'");
  return static_cast<std::int64_t>(value);
}

void check_frame(std::int64_t frame, std::string_view source, long line) {
  if (frame < 0)
    throw InputError(std::string(source), line, "frame",
                     "expected a frame number >= 0, got " + std::to_string(frame));
}

// Calls `fn(fields, line)` for every non-blank, non-comment line of a whitespace-separated file.
template <typename Fn>
void for_each_data_line(std::string_view text, Fn&& fn) {
  long line = 0;
  std::size_t pos = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++line;
    std::string_view row = text.substr(pos, end - pos);
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    pos = end + 1;
    const std::string_view trimmed = trim(row);
    if (trimmed.empty() || trimmed.front() == '#') continue;
    fn(split_whitespace(trimmed), line);
  }
}

std::vector<RawRow> parse_whitespace_rows(std::string_view text, std::string_view source,
                                          TrackFormat format) {
  const std::size_t columns = format == TrackFormat::eth ? 8 : 4;
  // obsmat: frame id x z y vx vz vy; xy4: frame id x y.
  const std::size_t y_column = format == TrackFormat::eth ? 4 : 3;
  const char* expected = format == TrackFormat::eth
                             ? "8 columns (frame id x z y vx vz vy, ETH obsmat)"
                             : "4 columns (frame id x y)";
  std::vector<RawRow> rows;
  for_each_data_line(text, [&](const std::vector<std::string_view>& fields, long line) {
    if (fields.size() != columns)
      throw InputError(std::string(source), line, "",
                       "expected " + std::string(expected) + ", got " +
                           std::to_string(fields.size()) + " columns");
    RawRow row;
    row.line = line;
    row.frame = integer_field(fields[0], source, line, "frame");
    check_frame(row.frame, source, line);
    row.id = integer_field(fields[1], source, line, "id");
    row.x_m = number_field(fields[2], source, line, "x");
    row.y_m = number_field(fields[y_column], source, line, "y");
    for (std::size_t c = 0; c < fields.size(); ++c)
      (void)number_field(fields[c], source, line, "column " + std::to_string(c + 1));
    rows.push_back(row);
  });
  return rows;
}

std::optional<std::size_t> find_column(const CsvTable& table, const ImportOptions& options,
                                       const std::string& key,
                                       std::initializer_list<std::string_view> defaults,
                                       std::string_view source) {
  std::vector<std::string> names;
  if (auto it = options.csv_columns.find(key); it != options.csv_columns.end())
    names.push_back(lower(it->second));
  else
    for (auto name : defaults)
      names.emplace_back(name);
  for (const auto& name : names)
    for (std::size_t c = 0; c < table.header.size(); ++c)
      if (lower(trim(table.header[c])) == name) return c;
  if (options.csv_columns.count(key))
    throw InputError(std::string(source), 1, key,
                     "no column named '" + options.csv_columns.at(key) + "' in the header");
  return std::nullopt;
}

std::vector<RawRow> parse_csv_rows(std::string_view text, std::string_view source,
                                   const ImportOptions& options) {
  const CsvTable table = parse_csv_table(text, source);
  const auto frame_col = find_column(table, options, "frame", {"frame", "frame_id"}, source);
  const auto time_col = find_column(table, options, "time", {"time", "t", "time_s"}, source);
  const auto id_col = find_column(table, options, "id",
                                  {"agent", "id", "ped", "ped_id", "pedestrian", "track"}, source);
  const auto x_col = find_column(table, options, "x", {"x", "pos_x", "x_m"}, source);
  const auto y_col = find_column(table, options, "y", {"y", "pos_y", "y_m"}, source);
  const std::string header_hint = " (columns: frame or time, agent/id, x, y)";
  if (!frame_col && !time_col)
    throw InputError(std::string(source), 1, "header",
                     "expected a 'frame' or 'time' column" + header_hint);
  if (!id_col)
    throw InputError(std::string(source), 1, "header", "expected an id column" + header_hint);
  if (!x_col || !y_col)
    throw InputError(std::string(source), 1, "header",
                     "expected 'x' and 'y' columns" + header_hint);

  std::vector<RawRow> rows;
  rows.reserve(table.rows.size());
  for (const auto& record : table.rows) {
    auto field = [&](std::size_t c, std::string_view name) -> std::string_view {
      if (c >= record.fields.size())
        throw InputError(std::string(source), record.line, std::string(name),
                         "missing (row has " + std::to_string(record.fields.size()) +
                             " fields, header has " + std::to_string(table.header.size()) + ")");
      return record.fields[c];
    };
    RawRow row;
    row.line = record.line;
    if (frame_col) {
      row.frame = integer_field(field(*frame_col, table.header[*frame_col]), source, record.line,
                                table.header[*frame_col]);
      check_frame(row.frame, source, record.line);
    }
    if (time_col) {
      row.time_s = number_field(field(*time_col, table.header[*time_col]), source, record.line,
                                table.header[*time_col]);
      if (*row.time_s < 0)
        throw InputError(std::string(source), record.line, table.header[*time_col],
                         "expected a time >= 0 s, got " + format_double(*row.time_s));
    }
    row.id = integer_field(field(*id_col, table.header[*id_col]), source, record.line,
                           table.header[*id_col]);
    row.x_m = number_field(field(*x_col, table.header[*x_col]), source, record.line,
                           table.header[*x_col]);
    row.y_m = number_field(field(*y_col, table.header[*y_col]), source, record.line,
                           table.header[*y_col]);
    rows.push_back(row);
  }
  if (!frame_col) {
    // Frames from the distinct times, in order.
    std::vector<double> times;
    for (const auto& row : rows)
      times.push_back(*row.time_s);
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());
    for (auto& row : rows)
      row.frame = std::lower_bound(times.begin(), times.end(), *row.time_s) - times.begin();
  }
  return rows;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

TrackSet build_tracks(std::vector<RawRow> rows, std::string_view source, TrackFormat format,
                      const ImportOptions& options) {
  if (rows.empty()) throw InputError(std::string(source), 0, "", "no trajectory rows found");
  std::stable_sort(rows.begin(), rows.end(), [](const RawRow& a, const RawRow& b) {
    return a.id != b.id ? a.id < b.id : a.frame < b.frame;
  });
  TrackSet set;
  set.source = std::string(source);
  // Drop exact duplicates; a second, different position for the same (id, frame) is an error.
  std::vector<RawRow> unique;
  unique.reserve(rows.size());
  for (const auto& row : rows) {
    if (!unique.empty() && unique.back().id == row.id && unique.back().frame == row.frame) {
      const RawRow& first = unique.back();
      if (std::fabs(first.x_m - row.x_m) > 1e-6 || std::fabs(first.y_m - row.y_m) > 1e-6)
        throw InputError(std::string(source), row.line, "x,y",
                         "pedestrian " + std::to_string(row.id) + " at frame " +
                             std::to_string(row.frame) + " has a second, different position (" +
                             "first at line " + std::to_string(first.line) + ")");
      ++set.dropped_duplicates;
      continue;
    }
    unique.push_back(row);
  }

  // Frame list and time of every frame.
  std::vector<std::int64_t> frames;
  for (const auto& row : unique)
    frames.push_back(row.frame);
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  set.frames = frames;
  set.times_s.assign(frames.size(), 0.0);
  auto frame_index = [&](std::int64_t frame) {
    return static_cast<std::size_t>(std::lower_bound(frames.begin(), frames.end(), frame) -
                                    frames.begin());
  };
  const bool has_time = unique.front().time_s.has_value();
  if (has_time) {
    // Checked in file order so that the message names the later of two conflicting lines.
    std::vector<long> time_line(frames.size(), 0);
    std::vector<const RawRow*> in_file_order;
    for (const auto& row : unique)
      in_file_order.push_back(&row);
    std::sort(in_file_order.begin(), in_file_order.end(),
              [](const RawRow* a, const RawRow* b) { return a->line < b->line; });
    for (const RawRow* row : in_file_order) {
      const std::size_t f = frame_index(row->frame);
      if (time_line[f] == 0) {
        set.times_s[f] = *row->time_s;
        time_line[f] = row->line;
      } else if (std::fabs(set.times_s[f] - *row->time_s) > 1e-6) {
        throw InputError(std::string(source), row->line, "time",
                         "frame " + std::to_string(row->frame) + " has time " +
                             format_double(*row->time_s) + " here but " +
                             format_double(set.times_s[f]) + " at line " +
                             std::to_string(time_line[f]));
      }
    }
    for (std::size_t f = 1; f < frames.size(); ++f)
      if (!(set.times_s[f] > set.times_s[f - 1]))
        throw InputError(std::string(source), time_line[f], "time",
                         "frame " + std::to_string(frames[f]) + " is not later than frame " +
                             std::to_string(frames[f - 1]) + " (times must increase with frames)");
  } else {
    const double fps = options.fps.value_or(format == TrackFormat::eth ? 15.0 : 0.0);
    if (fps > 0) {
      for (std::size_t f = 0; f < frames.size(); ++f)
        set.times_s[f] = static_cast<double>(frames[f]) / fps;
    } else {
      // The annotation step in frame numbers: the GCD of frame increments within tracks.
      std::int64_t step = 0;
      for (std::size_t r = 1; r < unique.size(); ++r)
        if (unique[r].id == unique[r - 1].id)
          step = std::gcd(step, unique[r].frame - unique[r - 1].frame);
      if (step == 0) step = 1;
      if (!(options.dt_s > 0)) throw InputError("--dt: expected a time step > 0 s");
      for (std::size_t f = 0; f < frames.size(); ++f)
        set.times_s[f] = static_cast<double>(frames[f] - frames.front()) /
                         static_cast<double>(step) * options.dt_s;
    }
  }

  // Tracks, with the plausibility check on consecutive annotations.
  std::vector<double> increments;
  for (std::size_t r = 0; r < unique.size(); ++r) {
    const RawRow& row = unique[r];
    if (set.tracks.empty() || set.tracks.back().id != row.id) set.tracks.push_back({row.id, {}});
    Track& track = set.tracks.back();
    const std::size_t f = frame_index(row.frame);
    if (!track.points.empty()) {
      const TrackPoint& prev = track.points.back();
      const double dt = set.times_s[f] - set.times_s[prev.frame_index];
      const double dist = std::hypot(row.x_m - prev.x_m, row.y_m - prev.y_m);
      if (dist > options.max_plausible_speed_mps * dt)
        throw InputError(
            std::string(source), row.line, "x,y",
            "pedestrian " + std::to_string(row.id) + " moves " + format_fixed(dist, 2) + " m in " +
                format_fixed(dt, 3) + " s since line " + std::to_string(unique[r - 1].line) +
                "; expected at most " + format_fixed(options.max_plausible_speed_mps, 1) +
                " m/s (tracking error or wrong time base?)");
      increments.push_back(dt);
    }
    track.points.push_back({f, row.x_m, row.y_m});
  }
  set.nominal_dt_s = increments.empty() ? options.dt_s : median(increments);
  return set;
}

}  // namespace

TrackSet subsample_tracks(const TrackSet& tracks, double min_step_s) {
  // A small tolerance so that 12 frames of 1/30 s written as floats count as 0.4 s.
  const double threshold = min_step_s * (1.0 - 1e-3);
  std::vector<std::int64_t> new_index(tracks.frames.size(), -1);
  TrackSet out;
  out.source = tracks.source;
  out.dropped_duplicates = tracks.dropped_duplicates;
  for (std::size_t k = 0; k < tracks.frames.size(); ++k) {
    if (!out.times_s.empty() && tracks.times_s[k] - out.times_s.back() < threshold) continue;
    new_index[k] = static_cast<std::int64_t>(out.frames.size());
    out.frames.push_back(tracks.frames[k]);
    out.times_s.push_back(tracks.times_s[k]);
  }
  for (const Track& track : tracks.tracks) {
    Track kept{track.id, {}};
    for (const TrackPoint& p : track.points)
      if (new_index[p.frame_index] >= 0)
        kept.points.push_back({static_cast<std::size_t>(new_index[p.frame_index]), p.x_m, p.y_m});
    if (!kept.points.empty()) out.tracks.push_back(std::move(kept));
  }
  std::vector<double> increments;
  for (std::size_t k = 1; k < out.times_s.size(); ++k)
    increments.push_back(out.times_s[k] - out.times_s[k - 1]);
  out.nominal_dt_s = increments.empty() ? tracks.nominal_dt_s : median(std::move(increments));
  return out;
}

std::size_t TrackSet::point_count() const {
  std::size_t n = 0;
  for (const auto& t : tracks)
    n += t.points.size();
  return n;
}

TrackFormat parse_track_format(std::string_view name) {
  if (name == "auto") return TrackFormat::automatic;
  if (name == "eth") return TrackFormat::eth;
  if (name == "xy4") return TrackFormat::xy4;
  if (name == "csv") return TrackFormat::csv;
  throw InputError("--format: expected auto, eth, xy4 or csv, got '" + std::string(name) + "'");
}

std::string_view track_format_name(TrackFormat format) {
  switch (format) {
    case TrackFormat::automatic:
      return "auto";
    case TrackFormat::eth:
      return "eth";
    case TrackFormat::xy4:
      return "xy4";
    case TrackFormat::csv:
      return "csv";
  }
  return "auto";
}

TrackFormat detect_track_format(std::string_view text, std::string_view source) {
  std::optional<TrackFormat> found;
  long first_line = 0;
  std::size_t columns = 0;
  bool numeric = true;
  // Comment lines may sit above a CSV header; look at the first data line only.
  long line = 0;
  std::size_t pos = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  while (pos < text.size() && !found) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++line;
    const std::string_view row = trim(text.substr(pos, end - pos));
    pos = end + 1;
    if (row.empty() || row.front() == '#') continue;
    first_line = line;
    if (row.find(',') != std::string_view::npos) {
      found = TrackFormat::csv;
      break;
    }
    const auto fields = split_whitespace(row);
    columns = fields.size();
    for (auto f : fields)
      numeric = numeric && parse_double(f).has_value();
    if (!numeric) break;
    if (columns == 8) found = TrackFormat::eth;
    if (columns == 4) found = TrackFormat::xy4;
    break;
  }
  if (found) return *found;
  if (first_line == 0) throw InputError(std::string(source), 0, "", "no trajectory rows found");
  throw InputError(std::string(source), first_line, "",
                   numeric ? "cannot detect the format from " + std::to_string(columns) +
                                 " numeric columns (expected 8 for ETH obsmat, 4 for frame id x "
                                 "y, or a CSV header); pass --format"
                           : "cannot detect the format (not CSV and not numeric columns); pass "
                             "--format");
}

TrackSet parse_tracks(std::string_view text, std::string_view source,
                      const ImportOptions& options) {
  TrackFormat format = options.format;
  if (format == TrackFormat::automatic) format = detect_track_format(text, source);
  std::vector<RawRow> rows = format == TrackFormat::csv
                                 ? parse_csv_rows(text, source, options)
                                 : parse_whitespace_rows(text, source, format);
  return build_tracks(std::move(rows), source, format, options);
}

TrackSet read_tracks(const std::filesystem::path& path, const ImportOptions& options) {
  return parse_tracks(read_file(path), path.string(), options);
}

}  // namespace pdm::identify
