#pragma once
// `pdm identify` as one library call: import, estimate, write the outputs.
//
// Outputs in the output folder (docs/identify.md): pedestrians.csv (one row per pedestrian:
// parameters with spread and identifiability, dominance with a 90 % interval), frames.csv
// (frame, time, id, x, y, d, d_sd), tracks.png (top view coloured by dominance, when a drawing
// function is given: report::identify_tracks_png, so that cairo stays out of the runtime) and
// timing.csv (the paper's timing-table layout; wall-clock, so kept out of the byte-compared files).
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/identify/estimator.h"
#include "pdm/identify/tracks.h"

namespace pdm::identify {

struct IdentifyRunOptions {
  std::filesystem::path input;
  ImportOptions import;
  EstimatorSettings estimator;
  std::string model = "paper";  ///< "paper" or a model file
  std::filesystem::path out_dir;
  bool progress = true;  ///< progress lines on stderr for this call (no process-wide state)
  /// Draws tracks.png from the result; unset: no tracks.png. `pdm identify` passes
  /// report::identify_tracks_png.
  std::function<std::string(const IdentifyResult&, const TrackSet&)> draw_tracks;
};

struct IdentifyRunReport {
  IdentifyResult result;
  std::size_t tracks = 0;
  std::size_t frames = 0;
  std::vector<std::filesystem::path> files;
  std::string summary;  ///< the short text the CLI prints
};

IdentifyRunReport run_identify(const IdentifyRunOptions& options);

/// The two comment lines that open pedestrians.csv and frames.csv: format and tool version, the
/// input's file name and SHA-256 of its bytes, the model's name and the estimator settings.
std::string identify_provenance(const std::string& source_name, std::string_view source_text,
                                const std::string& model_name, const EstimatorSettings& settings);
/// The per-pedestrian table as CSV (byte-stable for the same inputs and seed).
std::string pedestrians_csv(const IdentifyResult& result, const std::string& provenance);
/// The per-frame table as CSV.
std::string frames_csv(const IdentifyResult& result, const TrackSet& tracks,
                       const std::string& provenance);
/// Timing in the paper's table layout (Scenario, Analysed Pedestrians, Input Frames, average
/// time per frame for the motion model and for dominance, seconds).
std::string timing_csv(const IdentifyTiming& timing, const std::string& scenario);

}  // namespace pdm::identify
