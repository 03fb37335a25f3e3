#pragma once
// `pdm identify` as one library call: import, estimate, write the outputs.
//
// Outputs in the output folder (docs/identify.md): pedestrians.csv (one row per pedestrian:
// parameters with spread and identifiability, dominance with a 90 % interval), frames.csv
// (frame, time, id, x, y, d, d_sd), tracks.png (top view coloured by dominance) and timing.csv
// (the paper's timing-table layout; wall-clock, so kept out of the byte-compared files).
#include <filesystem>
#include <string>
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
  bool progress = true;
};

struct IdentifyRunReport {
  IdentifyResult result;
  std::size_t tracks = 0;
  std::size_t frames = 0;
  std::vector<std::filesystem::path> files;
  std::string summary;  ///< the short text the CLI prints
};

IdentifyRunReport run_identify(const IdentifyRunOptions& options);

/// The per-pedestrian table as CSV (byte-stable for the same inputs and seed).
std::string pedestrians_csv(const IdentifyResult& result, const std::string& provenance);
/// The per-frame table as CSV.
std::string frames_csv(const IdentifyResult& result, const TrackSet& tracks,
                       const std::string& provenance);
/// Timing in the paper's table layout (Scenario, Analysed Pedestrians, Input Frames, average
/// time per frame for the motion model and for dominance, seconds).
std::string timing_csv(const IdentifyTiming& timing, const std::string& scenario);
/// Top-down PNG of the tracks, each segment coloured by the pedestrian's dominance at that frame.
std::string tracks_png(const IdentifyResult& result, const TrackSet& tracks);

}  // namespace pdm::identify
