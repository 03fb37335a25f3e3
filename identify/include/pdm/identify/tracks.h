#pragma once
// Observed pedestrian tracks and their import from the ETH/UCY text formats and from CSV.
//
// Whatever the source, the result is a TrackSet: the sorted list of annotated frames with their
// times, and one track per pedestrian id, each a frame-sorted list of ground-plane positions.
// Import sorts unsorted rows, drops exact duplicates, keeps gaps (a pedestrian may be missing
// from some frames), and reports nonsense (non-finite numbers, negative frames, conflicting
// duplicates, implausible jumps) as pdm::InputError naming file, line and field.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pdm::identify {

/// One annotated position of one pedestrian.
struct TrackPoint {
  std::size_t frame_index = 0;  ///< index into TrackSet::frames
  double x_m = 0;
  double y_m = 0;
};

struct Track {
  std::int64_t id = 0;
  std::vector<TrackPoint> points;  ///< sorted by frame_index, one per frame at most
};

struct TrackSet {
  std::string source;                ///< file name (for messages and provenance)
  std::vector<std::int64_t> frames;  ///< distinct annotated frame numbers, ascending
  std::vector<double> times_s;       ///< time of each frame, ascending
  std::vector<Track> tracks;         ///< sorted by id
  double nominal_dt_s = 0;           ///< the typical time between consecutive annotations
  std::size_t dropped_duplicates = 0;

  std::size_t point_count() const;
};

enum class TrackFormat { automatic, eth, xy4, csv };

/// Parses "auto", "eth", "xy4" or "csv"; throws InputError otherwise.
TrackFormat parse_track_format(std::string_view name);
std::string_view track_format_name(TrackFormat format);

struct ImportOptions {
  TrackFormat format = TrackFormat::automatic;
  /// Frame-number rate (frames per second). ETH default: 15 (seq_eth numbers frames at 15/s and
  /// annotates every 6th, i.e. every 0.4 s). For xy4/csv without a time column: when set,
  /// t = frame / fps; when unset, t = (frame - first) / frame_step * dt_s.
  std::optional<double> fps;
  /// Time between consecutive annotations (s) for xy4/csv without fps or a time column.
  double dt_s = 0.4;
  /// Column names for CSV (empty = the first present of the usual names: frame; time/t/time_s;
  /// agent/id/ped/ped_id/pedestrian; x/pos_x; y/pos_y).
  std::map<std::string, std::string> csv_columns;
  /// A pedestrian moving faster than this between two consecutive annotations is reported as a
  /// tracking error (m/s).
  double max_plausible_speed_mps = 12.0;
};

/// Detects the format from the text (CSV: commas or a header; 8 numeric columns: ETH obsmat;
/// 4 numeric columns: xy4). Throws InputError when it cannot tell.
TrackFormat detect_track_format(std::string_view text, std::string_view source);

/// Parses trajectories from text; `source` names the file in messages.
TrackSet parse_tracks(std::string_view text, std::string_view source, const ImportOptions& options);

/// Keeps only frames at least min_step_s after the previously kept one (the first frame is
/// kept); tracks left without points are dropped. The estimator's process noise, particle
/// likelihood and evidence window are tuned for annotations 0.4 s apart (ETH/BIWI); denser input
/// (e.g. the simulator's 30 fps) is thinned to that rate before estimation.
TrackSet subsample_tracks(const TrackSet& tracks, double min_step_s);
/// Reads and parses a trajectory file.
TrackSet read_tracks(const std::filesystem::path& path, const ImportOptions& options);

}  // namespace pdm::identify
