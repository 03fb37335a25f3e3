#pragma once
// `pdm stimuli build` / `pdm stimuli merge`: simulates and renders every entry of a stimulus
// manifest (docs/stimuli.md). Lives in pipeline/ because it needs the renderer, which study/ may
// not use (docs/architecture.md). Deterministic: same manifest + settings => identical files and
// manifest.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pdm/pipeline/stimulus_analysis.h"
#include "pdm/renderer/scene.h"
#include "pdm/scenarios/scenario.h"
#include "pdm/study/manifest.h"

namespace pdm::pipeline {

/// What the renderer needs from a scenario: walls, camera, agent roles, and ground reaching past
/// the action towards the horizon.
renderer::RenderScene render_scene_for(const scenarios::Scenario& scenario);

struct StimulusBuildOptions {
  std::filesystem::path set_dir;       ///< holds manifest.json; outputs go beside it
  renderer::RenderSettings settings;   ///< size of each half, MSAA, crf, preset, character
  int jobs = 0;                        ///< videos rendered at once; 0 = number of cores
  int shard_index = 1;                 ///< K of --shard K/N (1-based)
  int shard_count = 1;                 ///< N of --shard K/N; 1 = whole set, then merge
  bool frames = false;                 ///< also write set/frames/<id>/frame_NNNNN.png
  std::vector<std::string> overrides;  ///< scenario overrides for every entry ("duration=2")
  std::optional<std::filesystem::path> scenario_dir;  ///< none: the embedded study scenarios
  bool analyse = true;  ///< write set/analysis/ after a whole-set build
};

struct StimulusBuildSummary {
  std::size_t entries = 0;        ///< entries of this shard
  std::size_t built = 0;          ///< videos rendered now
  std::size_t skipped = 0;        ///< outputs already present with the recorded hash and settings
  long frames_rendered = 0;       ///< half-frames rendered (reference sequences + question halves)
  double wall_s = 0;              ///< elapsed time of the whole build, s
  double reference_render_s = 0;  ///< time spent in render_sequence (render + YUV), s
  long reference_frames = 0;      ///< frames rendered by render_sequence
  double reference_encode_s = 0;  ///< time spent encoding reference videos, s
  long reference_encoded_frames = 0;
  std::filesystem::path shard_file;          ///< set/shards/K-of-N.json
  bool merged = false;                       ///< the final manifest was written (whole-set build)
  std::optional<StimulusAnalysis> analysis;  ///< set/analysis/ results (whole-set build)
};

/// Builds the manifest's entries of shard K/N (entries with index % N == K - 1, manifest order).
/// Each finished video's SHA-256 and render settings go to set/shards/K-of-N.json at once, so an
/// interrupted build resumes; a whole-set build (N = 1) then merges into the manifest.
/// Throws InputError (bad manifest, scenario mismatch, missing character, bad options) or
/// RuntimeError (unwritable output).
StimulusBuildSummary build_stimuli(const StimulusBuildOptions& options);

struct MergeSummary {
  std::size_t entries = 0;
  std::size_t shard_files = 0;
};

/// Verifies every entry's video against a hash recorded in set/shards/*.json (or the manifest)
/// and writes the final manifest (video_sha256 and render settings per entry) atomically.
/// Throws InputError naming the entries that have no verified video.
MergeSummary merge_stimuli(const std::filesystem::path& set_dir);

/// The scenario an entry is simulated from: the embedded study scenario (or
/// `scenario_dir`/<scenario>.toml), checked against the entry's scenario_sha256, with the crowd
/// seed, `overrides` and the entry's five parameters applied.
scenarios::Scenario entry_scenario(const study::ManifestEntry& entry,
                                   const std::vector<std::string>& overrides,
                                   const std::optional<std::filesystem::path>& scenario_dir);

/// The render settings recorded per entry (compact JSON, sorted keys, no paths or times).
std::string render_settings_json(const renderer::RenderSettings& settings,
                                 const std::string& character_sha256,
                                 const std::vector<std::string>& overrides);

/// Overrides recorded in an entry's render settings JSON (empty when none).
std::vector<std::string> overrides_from_render_json(const std::string& render_json);

}  // namespace pdm::pipeline
