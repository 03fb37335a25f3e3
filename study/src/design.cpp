#include "pdm/study/design.h"

#include <toml++/toml.h>

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/random.h"
#include "pdm/common/sha256.h"
#include "pdm/common/version.h"

namespace pdm::study {
namespace {

// The scenario's crowd seed: `crowd_seed` or `seed`, at the top level or in a top-level table
// (the study scenarios keep it in [simulation]).
constexpr std::array<std::string_view, 2> kSeedKeys{"crowd_seed", "seed"};

std::optional<std::uint64_t> toml_seed(const toml::table& table) {
  for (auto key : kSeedKeys)
    if (auto v = table[key].value<std::int64_t>(); v && *v >= 0)
      return static_cast<std::uint64_t>(*v);
  for (const auto& [name, node] : table)
    if (const auto* sub = node.as_table())
      for (auto key : kSeedKeys)
        if (auto v = (*sub)[key].value<std::int64_t>(); v && *v >= 0)
          return static_cast<std::uint64_t>(*v);
  return std::nullopt;
}

std::optional<std::uint64_t> json_seed(const nlohmann::json& j) {
  if (!j.is_object()) return std::nullopt;
  for (auto key : kSeedKeys)
    if (auto it = j.find(key); it != j.end() && it->is_number_unsigned())
      return it->get<std::uint64_t>();
  for (const auto& [name, value] : j.items())
    if (value.is_object())
      for (auto key : kSeedKeys)
        if (auto it = value.find(key); it != value.end() && it->is_number_unsigned())
          return it->get<std::uint64_t>();
  return std::nullopt;
}

// Dividing by an exact integer gives the double nearest to the decimal (1.126, where
// multiplying by 0.001 would give 1.1260000000000001).
double round_to_thousandths(double v) {
  return std::round(v * 1000.0) / 1000.0;
}

// Maps u in [0, 1) to parameter k's range, rounded as the design documents.
double parameter_value(size_t k, double u) {
  const auto& info = kMotionParameters[k];
  const double v = info.min + u * (info.max - info.min);
  const double r = info.integer ? std::round(v) : round_to_thousandths(v);
  return std::clamp(r, info.min, info.max);
}

std::vector<MotionParameters> draw(Sampler sampler, int n, Rng& rng) {
  std::vector<MotionParameters> out(static_cast<size_t>(n));
  if (sampler == Sampler::uniform) {
    for (auto& p : out)
      for (size_t k = 0; k < kMotionParameterCount; ++k)
        p[k] = parameter_value(k, rng.uniform01());
    return out;
  }
  // Latin hypercube: for each parameter, video i falls in stratum perm[i] of n equal strata.
  for (size_t k = 0; k < kMotionParameterCount; ++k) {
    std::vector<int> perm(static_cast<size_t>(n));
    std::iota(perm.begin(), perm.end(), 0);
    rng.shuffle(perm);
    for (size_t i = 0; i < out.size(); ++i)
      out[i][k] = parameter_value(k, (perm[i] + rng.uniform01()) / n);
  }
  return out;
}

}  // namespace

ScenarioSource load_scenario_source(const std::filesystem::path& file) {
  const std::string bytes = read_file(file);
  ScenarioSource s;
  s.id = file.stem().string();
  s.sha256 = sha256_hex(bytes);
  std::optional<std::uint64_t> seed;
  if (file.extension() == ".json") {
    auto j = nlohmann::json::parse(bytes, nullptr, false);
    if (j.is_discarded()) throw InputError(file.string(), 0, "", "not valid JSON");
    seed = json_seed(j);
  } else {
    try {
      const toml::table table = toml::parse(bytes, file.string());
      seed = toml_seed(table);
    } catch (const toml::parse_error& err) {
      throw InputError(file.string(), static_cast<long>(err.source().begin.line), "",
                       std::string(err.description()));
    }
  }
  if (!seed)
    throw InputError(file.string(), 0, "seed",
                     "missing: expected a non-negative integer seed (top level or in a table)");
  s.crowd_seed = *seed;
  return s;
}

Manifest design_stimuli(const DesignOptions& options) {
  if (options.per_scenario < 1 || options.per_scenario > 99)
    throw InputError("", 0, "--per-scenario", "expected 1..99");
  if (options.scenarios.empty()) throw InputError("", 0, "--scenarios", "no scenario given");
  Manifest m;
  m.tool_version = std::string(version());
  m.seed = options.seed;
  m.sampler = options.sampler == Sampler::uniform ? "uniform" : "lhs";
  m.per_scenario = options.per_scenario;
  for (const auto& s : options.scenarios) {
    for (const auto& e : m.entries)
      if (e.scenario == s.id) throw InputError("", 0, "--scenarios", "duplicate scenario " + s.id);
    auto entry_for = [&](std::string id, VideoRole role, const MotionParameters& p) {
      ManifestEntry e;
      e.id = std::move(id);
      e.scenario = s.id;
      e.role = role;
      e.scenario_sha256 = s.sha256;
      e.crowd_seed = s.crowd_seed;
      e.parameters = p;
      e.x = normalize_motion_parameters(p);
      e.video = "videos/" + e.id + ".mp4";
      e.trajectory = "trajectories/" + e.id + ".csv";
      return e;
    };
    m.entries.push_back(
        entry_for(reference_video_id(s.id), VideoRole::reference, default_motion_parameters()));
    Rng rng(stream_seed(options.seed, s.id));
    const auto draws = draw(options.sampler, options.per_scenario, rng);
    for (size_t i = 0; i < draws.size(); ++i)
      m.entries.push_back(entry_for(question_video_id(s.id, static_cast<int>(i) + 1),
                                    VideoRole::question, draws[i]));
  }
  return m;
}

}  // namespace pdm::study
