#pragma once
// The stimulus manifest: one entry per video of a stimulus set (12 question videos and one
// reference video per scenario). Written by `pdm stimuli design`, completed by `pdm stimuli
// build`, read by the renderer, the study site, the importer and the regression. Format:
// docs/formats.md "Stimulus manifest".
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/common/motion_parameters.h"

namespace pdm::study {

enum class VideoRole { question, reference };

std::string_view to_string(VideoRole role);

/// One video of the stimulus set.
struct ManifestEntry {
  std::string id;        ///< "PT-03" or "PT-ref" (docs/formats.md "Identifiers")
  std::string scenario;  ///< scenario id, e.g. "pass_through"
  VideoRole role = VideoRole::question;
  std::string scenario_sha256;   ///< SHA-256 of the scenario file the video was simulated from
  std::uint64_t crowd_seed = 0;  ///< the scenario's own seed (same for reference and questions)
  MotionParameters parameters = default_motion_parameters();  ///< highlighted agent, paper units
  MotionParameters x{};    ///< normalised parameters (common/motion_parameters.h)
  std::string video;       ///< path relative to the set folder, "videos/PT-03.mp4"
  std::string trajectory;  ///< path relative to the set folder, "trajectories/PT-03.csv"
  std::optional<std::string> video_sha256;  ///< filled by `pdm stimuli build`
  std::optional<std::string> render_json;   ///< render settings as compact JSON text, or none
};

struct Manifest {
  std::string tool_version;
  std::uint64_t seed = 0;           ///< design seed
  std::string sampler = "uniform";  ///< "uniform" or "lhs"
  int per_scenario = 12;            ///< question videos per scenario
  std::vector<ManifestEntry> entries;

  /// Entry with this id, or nullptr.
  const ManifestEntry* find(std::string_view id) const;
  /// Scenario ids in order of first appearance.
  std::vector<std::string> scenarios() const;
  /// Question entries of one scenario, in manifest order.
  std::vector<const ManifestEntry*> questions(std::string_view scenario) const;
};

/// Reads `path` (a manifest.json, or a set folder holding one). Validates every field (ids,
/// roles, hashes, parameters inside the paper's ranges, x consistent with the parameters);
/// throws InputError naming the file, the entry and the field.
Manifest read_manifest(const std::filesystem::path& path);

/// Parses manifest JSON text; `source` names the file in error messages.
Manifest parse_manifest(std::string_view json_text, std::string_view source);

/// Writes `dir`/manifest.json and `dir`/manifest.csv atomically (byte-stable for equal input).
void write_manifest(const std::filesystem::path& dir, const Manifest& manifest);

/// The two texts write_manifest writes (JSON, CSV).
std::string manifest_json_text(const Manifest& manifest);
std::string manifest_csv_text(const Manifest& manifest);

/// Two-letter-ish video id prefix of a scenario id: pass_through -> "PT", corridor -> "C",
/// standing_group -> "SG", narrow_exit -> "NE"; other ids: upper-case initials of '_' parts.
std::string scenario_code(std::string_view scenario_id);

/// "PT-03" for (pass_through, 3); "PT-ref" for the reference.
std::string question_video_id(std::string_view scenario_id, int index);
std::string reference_video_id(std::string_view scenario_id);

}  // namespace pdm::study
