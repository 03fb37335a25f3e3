#pragma once
// `pdm render`: one stimulus video from a scenario file. The reference run uses the scenario as
// written, the question run the same scenario with overrides of the highlighted agent; both are
// simulated and rendered side by side (reference left, question right) into one MP4.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pdm/renderer/scene.h"
#include "pdm/renderer/video.h"

namespace pdm::pipeline {

struct RenderJob {
  std::filesystem::path scenario;                   ///< scenario file (.toml)
  std::vector<std::string> question_overrides;      ///< e.g. "highlighted.pref_speed=2.0"
  renderer::RenderSettings settings;                ///< size of each half, MSAA, crf, preset
  std::optional<std::filesystem::path> frames_dir;  ///< also write every composite frame here
  std::filesystem::path out;                        ///< output MP4
};

/// Simulates the reference and question runs and renders the stimulus to `job.out`.
renderer::StimulusSummary render_scenario_stimulus(const RenderJob& job);

}  // namespace pdm::pipeline
