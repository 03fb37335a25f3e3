#include "pdm/identify/tracks.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>
#include <string>

#include "pdm/common/csv.h"
#include "pdm/common/enum_names.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/stats.h"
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

// Where the fields of a whitespace-separated format sit (0-based columns).
struct ColumnLayout {
  std::size_t min_columns, max_columns, frame, id, x, y;
  const char* expected;
};

ColumnLayout column_layout(TrackFormat format) {
  switch (format) {
    case TrackFormat::eth:  // obsmat: frame id x z y vx vz vy
      return {8, 8, 0, 1, 2, 4, "8 columns (frame id x z y vx vz vy, ETH obsmat)"};
    case TrackFormat::petrack:  // id frame x y z, then optional numeric extras
      return {4, 12, 1, 0, 2, 3, "4 to 12 columns (id frame x y [z ...], PeTrack)"};
    default:
      return {4, 4, 0, 1, 2, 3, "4 columns (frame id x y)"};
  }
}

std::vector<RawRow> parse_whitespace_rows(std::string_view text, std::string_view source,
                                          TrackFormat format) {
  const ColumnLayout layout = column_layout(format);
  std::vector<RawRow> rows;
  for_each_data_line(text, [&](const std::vector<std::string_view>& fields, long line) {
    if (fields.size() < layout.min_columns || fields.size() > layout.max_columns)
      throw InputError(std::string(source), line, "",
                       "expected " + std::string(layout.expected) + ", got " +
                           std::to_string(fields.size()) + " columns");
    RawRow row;
    row.line = line;
    row.frame = integer_field(fields[layout.frame], source, line, "frame");
    check_frame(row.frame, source, line);
    row.id = integer_field(fields[layout.id], source, line, "id");
    row.x_m = number_field(fields[layout.x], source, line, "x");
    row.y_m = number_field(fields[layout.y], source, line, "y");
    for (std::size_t c = 0; c < fields.size(); ++c)
      (void)number_field(fields[c], source, line, "column " + std::to_string(c + 1));
    rows.push_back(row);
  });
  return rows;
}

// The body of a comment line, lower-cased ("# id frame x/cm" -> "id frame x/cm"), or nothing.
std::optional<std::string> comment_body(std::string_view row) {
  if (row.empty() || row.front() != '#') return std::nullopt;
  return lower(trim(row.substr(1)));
}

bool is_petrack_header(const std::string& body) {
  return body.rfind("id frame", 0) == 0 || body.find("petrack") != std::string::npos;
}

struct DeclaredUnit {
  LengthUnit unit;
  long line;
};

// The unit a PeTrack column header declares ("# id frame x/cm y/cm z/cm"), if any.
std::optional<DeclaredUnit> petrack_declared_unit(std::string_view text) {
  std::optional<DeclaredUnit> found;
  long line = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  for (std::string_view rest = text; !rest.empty() && !found;) {
    const std::size_t end = std::min(rest.find('\n'), rest.size());
    const std::string_view row = trim(rest.substr(0, end));
    rest.remove_prefix(std::min(end + 1, rest.size()));
    ++line;
    const auto body = comment_body(row);
    if (!body || body->rfind("id frame", 0) != 0) continue;
    const std::size_t slash = body->find("x/");
    if (slash == std::string::npos) continue;
    const std::string token = body->substr(slash + 2, body->find(' ', slash) - slash - 2);
    if (token == "m" || token == "cm" || token == "mm") found = {parse_length_unit(token), line};
  }
  return found;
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

/// The CSV columns the rows are read from (frame or time; id, x, y).
struct CsvColumns {
  std::optional<std::size_t> frame, time, id, x, y;
};

CsvColumns find_csv_columns(const CsvTable& table, const ImportOptions& options,
                            std::string_view source) {
  CsvColumns c;
  c.frame = find_column(table, options, "frame", {"frame", "frame_id"}, source);
  c.time = find_column(table, options, "time", {"time", "t", "time_s"}, source);
  c.id = find_column(table, options, "id", {"agent", "id", "ped", "ped_id", "pedestrian", "track"},
                     source);
  c.x = find_column(table, options, "x", {"x", "pos_x", "x_m"}, source);
  c.y = find_column(table, options, "y", {"y", "pos_y", "y_m"}, source);
  const std::string header_hint = " (columns: frame or time, agent/id, x, y)";
  if (!c.frame && !c.time)
    throw InputError(std::string(source), 1, "header",
                     "expected a 'frame' or 'time' column" + header_hint);
  if (!c.id)
    throw InputError(std::string(source), 1, "header", "expected an id column" + header_hint);
  if (!c.x || !c.y)
    throw InputError(std::string(source), 1, "header",
                     "expected 'x' and 'y' columns" + header_hint);
  return c;
}

RawRow read_csv_row(const CsvTable& table, const CsvRecord& record, const CsvColumns& cols,
                    std::string_view source) {
  auto field = [&](std::size_t c) -> std::string_view {
    if (c >= record.fields.size())
      throw InputError(std::string(source), record.line, table.header[c],
                       "missing (row has " + std::to_string(record.fields.size()) +
                           " fields, header has " + std::to_string(table.header.size()) + ")");
    return record.fields[c];
  };
  auto number = [&](std::size_t c) {
    return number_field(field(c), source, record.line, table.header[c]);
  };
  RawRow row;
  row.line = record.line;
  if (cols.frame) {
    row.frame = integer_field(field(*cols.frame), source, record.line, table.header[*cols.frame]);
    check_frame(row.frame, source, record.line);
  }
  if (cols.time) {
    row.time_s = number(*cols.time);
    if (*row.time_s < 0)
      throw InputError(std::string(source), record.line, table.header[*cols.time],
                       "expected a time >= 0 s, got " + format_double(*row.time_s));
  }
  row.id = integer_field(field(*cols.id), source, record.line, table.header[*cols.id]);
  row.x_m = number(*cols.x);
  row.y_m = number(*cols.y);
  return row;
}

/// Frames from the distinct times, in order (a CSV with a time column but no frame column).
void number_frames_by_time(std::vector<RawRow>& rows) {
  std::vector<double> times;
  for (const auto& row : rows)
    times.push_back(*row.time_s);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  for (auto& row : rows)
    row.frame = std::lower_bound(times.begin(), times.end(), *row.time_s) - times.begin();
}

std::vector<RawRow> parse_csv_rows(std::string_view text, std::string_view source,
                                   const ImportOptions& options) {
  const CsvTable table = parse_csv_table(text, source);
  const CsvColumns cols = find_csv_columns(table, options, source);
  std::vector<RawRow> rows;
  rows.reserve(table.rows.size());
  for (const auto& record : table.rows)
    rows.push_back(read_csv_row(table, record, cols, source));
  if (!cols.frame) number_frames_by_time(rows);
  return rows;
}

double metres_per(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::cm:
      return 0.01;
    case LengthUnit::mm:
      return 0.001;
    case LengthUnit::m:
      break;
  }
  return 1.0;
}

// The unit of the file's positions: --units, else a PeTrack header's, else metres.
LengthUnit resolve_unit(std::string_view text, std::string_view source, TrackFormat format,
                        const ImportOptions& options) {
  if (format != TrackFormat::petrack) return options.units.value_or(LengthUnit::m);
  const auto declared = petrack_declared_unit(text);
  if (declared && options.units && *options.units != declared->unit)
    throw InputError(std::string(source), declared->line, "header",
                     "declares positions in " + std::string(length_unit_name(declared->unit)) +
                         " but --units " + std::string(length_unit_name(*options.units)) +
                         " was given (drop --units or correct it)");
  if (options.units) return *options.units;
  return declared ? declared->unit : LengthUnit::m;
}

// Pixels through the homography (when given), then the length unit to metres.
void convert_to_metres(std::vector<RawRow>& rows, std::string_view source, LengthUnit unit,
                       const std::optional<Homography>& homography) {
  const double scale = metres_per(unit);
  for (RawRow& row : rows) {
    if (homography) {
      const auto world = homography->apply(row.x_m, row.y_m);
      if (!world)
        throw InputError(std::string(source), row.line, "x,y",
                         "pixel (" + format_double(row.x_m) + ", " + format_double(row.y_m) +
                             ") maps to infinity under the homography (third component 0; "
                             "wrong matrix or a transposed one?)");
      row.x_m = (*world)[0];
      row.y_m = (*world)[1];
    }
    row.x_m *= scale;
    row.y_m *= scale;
  }
}

// cm read as m makes people walk at ~130 m/s: report it with the likely fix instead of using it.
void check_median_speed(const std::vector<double>& speeds, std::string_view source, LengthUnit unit,
                        const ImportOptions& options) {
  if (speeds.empty()) return;
  const double speed = median(speeds);
  const double limit = options.max_median_speed_mps;
  if (!(speed > limit)) return;
  std::string hint;
  if (unit == LengthUnit::m && speed / 100 <= limit)
    hint = "positions in cm read as metres? pass --units cm";
  else if (unit != LengthUnit::mm && speed * 0.001 / metres_per(unit) <= limit)
    hint = "positions in mm read as " + std::string(length_unit_name(unit)) + "? pass --units mm";
  else
    hint = "wrong --units?";
  throw InputError(std::string(source), 0, "x,y",
                   "median walking speed " + format_fixed(speed, 1) + " m/s over " +
                       std::to_string(speeds.size()) + " steps is above " + format_fixed(limit, 1) +
                       " m/s: " + hint + " (or pixels without --homography, or a wrong --fps)");
}

// Rows sorted by (id, frame); exact duplicates dropped (counted in `set`); a second, different
// position for the same (id, frame) is an error.
std::vector<RawRow> drop_duplicates(const std::vector<RawRow>& rows, std::string_view source,
                                    TrackSet& set) {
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

  return unique;
}

std::size_t index_of_frame(const std::vector<std::int64_t>& frames, std::int64_t frame) {
  return static_cast<std::size_t>(std::lower_bound(frames.begin(), frames.end(), frame) -
                                  frames.begin());
}

// Times from the rows' own time column: one time per frame, increasing with the frames.
void times_from_column(const std::vector<RawRow>& unique, std::string_view source, TrackSet& set) {
  const auto& frames = set.frames;
  auto frame_index = [&](std::int64_t frame) { return index_of_frame(frames, frame); };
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
}

// Times from the frame numbers: frame / fps, or the annotation step (GCD of the increments
// within tracks) times --dt.
void times_from_frames(const std::vector<RawRow>& unique, TrackFormat format,
                       const ImportOptions& options, TrackSet& set) {
  const auto& frames = set.frames;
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
      set.times_s[f] = static_cast<double>(frames[f] - frames.front()) / static_cast<double>(step) *
                       options.dt_s;
  }
}

// Tracks, then the plausibility checks on consecutive annotations.
void fill_tracks(const std::vector<RawRow>& unique, std::string_view source, LengthUnit unit,
                 const ImportOptions& options, TrackSet& set) {
  auto frame_index = [&](std::int64_t frame) { return index_of_frame(set.frames, frame); };
  // The median speed (units, time base) is checked before single jumps (tracking errors).
  struct Step {
    double dist_m, dt_s;
    std::size_t row;
  };
  std::vector<Step> steps;
  for (std::size_t r = 0; r < unique.size(); ++r) {
    const RawRow& row = unique[r];
    if (set.tracks.empty() || set.tracks.back().id != row.id) set.tracks.push_back({row.id, {}});
    Track& track = set.tracks.back();
    const std::size_t f = frame_index(row.frame);
    if (!track.points.empty()) {
      const TrackPoint& prev = track.points.back();
      steps.push_back({std::hypot(row.x_m - prev.x_m, row.y_m - prev.y_m),
                       set.times_s[f] - set.times_s[prev.frame_index], r});
    }
    track.points.push_back({f, row.x_m, row.y_m});
  }
  std::vector<double> increments, speeds;
  for (const Step& step : steps) {
    increments.push_back(step.dt_s);
    speeds.push_back(step.dist_m / step.dt_s);
  }
  check_median_speed(speeds, source, unit, options);
  for (const Step& step : steps)
    if (step.dist_m > options.max_plausible_speed_mps * step.dt_s) {
      const RawRow& row = unique[step.row];
      throw InputError(std::string(source), row.line, "x,y",
                       "pedestrian " + std::to_string(row.id) + " moves " +
                           format_fixed(step.dist_m, 2) + " m in " + format_fixed(step.dt_s, 3) +
                           " s since line " + std::to_string(unique[step.row - 1].line) +
                           "; expected at most " +
                           format_fixed(options.max_plausible_speed_mps, 1) +
                           " m/s (tracking error or wrong time base?)");
    }
  const bool dt_usable = std::isfinite(options.dt_s) && options.dt_s > 0;
  set.nominal_dt_s = !increments.empty() ? median(increments) : dt_usable ? options.dt_s : 0.0;
}

TrackSet build_tracks(std::vector<RawRow> rows, std::string_view source, TrackFormat format,
                      LengthUnit unit, const ImportOptions& options) {
  if (rows.empty()) throw InputError(std::string(source), 0, "", "no trajectory rows found");
  std::stable_sort(rows.begin(), rows.end(), [](const RawRow& a, const RawRow& b) {
    return a.id != b.id ? a.id < b.id : a.frame < b.frame;
  });
  TrackSet set;
  set.source = std::string(source);
  const std::vector<RawRow> unique = drop_duplicates(rows, source, set);
  for (const auto& row : unique)
    set.frames.push_back(row.frame);
  std::sort(set.frames.begin(), set.frames.end());
  set.frames.erase(std::unique(set.frames.begin(), set.frames.end()), set.frames.end());
  set.times_s.assign(set.frames.size(), 0.0);
  if (unique.front().time_s.has_value())
    times_from_column(unique, source, set);
  else
    times_from_frames(unique, format, options, set);
  fill_tracks(unique, source, unit, options, set);
  return set;
}

std::string indexed(std::string_view name, std::size_t k) {
  std::string out(name);
  out += '[';
  out += std::to_string(k);
  out += ']';
  return out;
}

void validate_frames(const TrackSet& tracks, const std::string& source) {
  if (tracks.frames.size() != tracks.times_s.size())
    throw InputError(source, 0, "times_s",
                     "expected one time per frame (" + std::to_string(tracks.frames.size()) +
                         " frames), got " + std::to_string(tracks.times_s.size()) + " times");
  for (std::size_t k = 0; k < tracks.times_s.size(); ++k) {
    if (!std::isfinite(tracks.times_s[k]))
      throw InputError(source, 0, indexed("times_s", k),
                       "expected a finite time, got " + format_double(tracks.times_s[k]));
    if (k == 0) continue;
    if (!(tracks.times_s[k] > tracks.times_s[k - 1]))
      throw InputError(source, 0, indexed("times_s", k),
                       "expected times strictly increasing, got " +
                           format_double(tracks.times_s[k]) + " after " +
                           format_double(tracks.times_s[k - 1]));
    if (!(tracks.frames[k] > tracks.frames[k - 1]))
      throw InputError(source, 0, indexed("frames", k),
                       "expected frame numbers strictly ascending, got " +
                           std::to_string(tracks.frames[k]) + " after " +
                           std::to_string(tracks.frames[k - 1]));
  }
  if (!(std::isfinite(tracks.nominal_dt_s) && tracks.nominal_dt_s >= 0))
    throw InputError(source, 0, "nominal_dt_s",
                     "expected a finite step >= 0 s, got " + format_double(tracks.nominal_dt_s));
}

void validate_points(const Track& track, std::size_t t, std::size_t frame_count,
                     const std::string& source) {
  const std::string where =
      "tracks[" + std::to_string(t) + "] (id " + std::to_string(track.id) + ")";
  if (track.points.empty()) throw InputError(source, 0, where, "expected at least one point");
  for (std::size_t k = 0; k < track.points.size(); ++k) {
    const TrackPoint& p = track.points[k];
    const std::string field = where + ".points[" + std::to_string(k) + "]";
    if (p.frame_index >= frame_count)
      throw InputError(source, 0, field + ".frame_index",
                       "expected an index below the " + std::to_string(frame_count) +
                           " frames, got " + std::to_string(p.frame_index));
    if (k > 0 && !(p.frame_index > track.points[k - 1].frame_index))
      throw InputError(source, 0, field + ".frame_index",
                       "expected points sorted by frame, one per frame, got " +
                           std::to_string(p.frame_index) + " after " +
                           std::to_string(track.points[k - 1].frame_index));
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m))
      throw InputError(source, 0, field,
                       "expected a finite position, got (" + format_double(p.x_m) + ", " +
                           format_double(p.y_m) + ")");
  }
}

}  // namespace

void validate_tracks(const TrackSet& tracks) {
  const std::string source = tracks.source.empty() ? "TrackSet" : tracks.source;
  validate_frames(tracks, source);
  for (std::size_t t = 0; t < tracks.tracks.size(); ++t) {
    const Track& track = tracks.tracks[t];
    if (t > 0 && track.id == tracks.tracks[t - 1].id)
      throw InputError(source, 0, "tracks[" + std::to_string(t) + "]",
                       "expected unique ids, got id " + std::to_string(track.id) +
                           " twice (tracks[" + std::to_string(t - 1) + "] too)");
    if (t > 0 && track.id < tracks.tracks[t - 1].id)
      throw InputError(source, 0, "tracks[" + std::to_string(t) + "]",
                       "expected tracks sorted by id, got id " + std::to_string(track.id) +
                           " after " + std::to_string(tracks.tracks[t - 1].id));
    validate_points(track, t, tracks.frames.size(), source);
  }
}

TrackSet subsample_tracks(const TrackSet& tracks, double min_step_s) {
  validate_tracks(tracks);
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

constexpr EnumNames<TrackFormat, 5> kTrackFormatNames{{{{TrackFormat::automatic, "auto"},
                                                        {TrackFormat::eth, "eth"},
                                                        {TrackFormat::xy4, "xy4"},
                                                        {TrackFormat::csv, "csv"},
                                                        {TrackFormat::petrack, "petrack"}}}};
constexpr EnumNames<LengthUnit, 3> kLengthUnitNames{
    {{{LengthUnit::m, "m"}, {LengthUnit::cm, "cm"}, {LengthUnit::mm, "mm"}}}};

TrackFormat parse_track_format(std::string_view name) {
  return kTrackFormatNames.parse_or_throw(name, "--format");
}

std::string_view track_format_name(TrackFormat format) {
  return kTrackFormatNames.name(format);
}

LengthUnit parse_length_unit(std::string_view name) {
  return kLengthUnitNames.parse_or_throw(name, "--units");
}

std::string_view length_unit_name(LengthUnit unit) {
  return kLengthUnitNames.name(unit);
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
    if (const auto body = comment_body(row); body && is_petrack_header(*body))
      return TrackFormat::petrack;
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
                                 "y, a CSV header, or a PeTrack '# id frame x y z' header); pass "
                                 "--format"
                           : "cannot detect the format (not CSV and not numeric columns); pass "
                             "--format");
}

TrackSet parse_tracks(std::string_view text, std::string_view source,
                      const ImportOptions& options) {
  if (options.fps && !(std::isfinite(*options.fps) && *options.fps > 0))
    throw InputError("--fps: expected a frame rate > 0 frames/s, got " +
                     format_double(*options.fps));
  TrackFormat format = options.format;
  if (format == TrackFormat::automatic) format = detect_track_format(text, source);
  if (format == TrackFormat::petrack && !options.fps)
    throw InputError(std::string(source), 0, "",
                     "PeTrack frame numbers carry no time base: pass the recording's frame rate "
                     "with --fps (e.g. --fps 16)");
  const LengthUnit unit = resolve_unit(text, source, format, options);
  std::vector<RawRow> rows = format == TrackFormat::csv
                                 ? parse_csv_rows(text, source, options)
                                 : parse_whitespace_rows(text, source, format);
  convert_to_metres(rows, source, unit, options.homography);
  return build_tracks(std::move(rows), source, format, unit, options);
}

TrackSet read_tracks(const std::filesystem::path& path, const ImportOptions& options) {
  return parse_tracks(read_file(path), path.string(), options);
}

}  // namespace pdm::identify
