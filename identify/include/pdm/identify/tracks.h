#pragma once
// Observed pedestrian tracks and their import from the ETH/UCY text formats, PeTrack / Juelich
// archive text and CSV, in metres, centimetres or millimetres, or in pixels with a homography.
//
// Whatever the source, the result is a TrackSet: the sorted list of annotated frames with their
// times, and one track per pedestrian id, each a frame-sorted list of ground-plane positions in
// metres. Import sorts unsorted rows, drops exact duplicates, keeps gaps (a pedestrian may be
// missing from some frames), and reports nonsense (non-finite numbers, negative frames,
// conflicting duplicates, implausible jumps, a median walking speed no person has) as
// pdm::InputError naming file, line and field. validate_tracks checks a TrackSet built by hand.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/identify/homography.h"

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

/// Throws InputError naming the first broken invariant of the TrackSet contract: one finite,
/// strictly increasing time per frame; frame numbers strictly ascending; tracks sorted by id with
/// unique ids, each with at least one point; points with frame_index < frames.size(), strictly
/// increasing, finite positions; nominal_dt_s finite and >= 0.
void validate_tracks(const TrackSet& tracks);

enum class TrackFormat { automatic, eth, xy4, csv, petrack };

/// Parses "auto", "eth", "xy4", "csv" or "petrack"; throws InputError otherwise.
TrackFormat parse_track_format(std::string_view name);
std::string_view track_format_name(TrackFormat format);

enum class LengthUnit { m, cm, mm };
/// Parses "m", "cm" or "mm"; throws InputError otherwise.
LengthUnit parse_length_unit(std::string_view name);
std::string_view length_unit_name(LengthUnit unit);

struct ImportOptions {
  TrackFormat format = TrackFormat::automatic;
  /// Frame-number rate (frames per second), > 0. ETH default: 15 (seq_eth numbers frames at 15/s
  /// and annotates every 6th, i.e. every 0.4 s). PeTrack: required, t = frame / fps. For
  /// xy4/csv without a time column: when set, t = frame / fps; when unset,
  /// t = (frame - first) / frame_step * dt_s.
  std::optional<double> fps;
  /// Unit of the positions (after the homography, if any). Unset: metres, or for PeTrack the unit
  /// its "# id frame x/cm ..." header names; a set unit that contradicts that header is an error.
  std::optional<LengthUnit> units;
  /// When set, the file's x, y columns are pixels (a, b) and the ground position is H [a b 1]^T.
  std::optional<Homography> homography;
  /// Time between consecutive annotations (s) for xy4/csv without fps or a time column.
  double dt_s = 0.4;
  /// Column names for CSV (empty = the first present of the usual names: frame; time/t/time_s;
  /// agent/id/ped/ped_id/pedestrian; x/pos_x; y/pos_y).
  std::map<std::string, std::string> csv_columns;
  /// A pedestrian moving faster than this between two consecutive annotations is reported as a
  /// tracking error (m/s).
  double max_plausible_speed_mps = 12.0;
  /// A median speed over all consecutive annotations above this is reported as a wrong unit or
  /// time base (cm read as m gives ~130 m/s), not used (m/s).
  double max_median_speed_mps = 5.0;
};

/// Detects the format from the text: a PeTrack header comment ("# id frame x..." or a comment
/// naming PeTrack) above the first data line: petrack; a comma in the first data line: CSV; 8
/// numeric columns: ETH obsmat; 4 numeric columns: xy4. Throws InputError when it cannot tell.
TrackFormat detect_track_format(std::string_view text, std::string_view source);

/// Parses trajectories from text; `source` names the file in messages.
TrackSet parse_tracks(std::string_view text, std::string_view source, const ImportOptions& options);

/// Keeps only frames at least min_step_s after the previously kept one (the first frame is
/// kept); tracks left without points are dropped; the input is checked with validate_tracks.
/// The estimator's process noise, particle likelihood and evidence window are tuned for
/// annotations 0.4 s apart (ETH/BIWI); denser input (e.g. the simulator's 30 fps) is thinned to
/// that rate before estimation.
TrackSet subsample_tracks(const TrackSet& tracks, double min_step_s);
/// Reads and parses a trajectory file.
TrackSet read_tracks(const std::filesystem::path& path, const ImportOptions& options);

}  // namespace pdm::identify
