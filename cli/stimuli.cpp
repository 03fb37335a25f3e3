// `pdm stimuli design`: draws the highlighted agent's parameters for every question video and
// writes the stimulus manifest (set/manifest.json + manifest.csv).
#include <cstdio>
#include <filesystem>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/scenarios/study.h"
#include "pdm/study/design.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

struct DesignArgs {
  int per_scenario = 12;
  std::uint64_t seed = 1;
  std::string sampler = "uniform";
  std::string scenarios = "pass_through,corridor,standing_group,narrow_exit";
  std::string scenario_dir;  ///< empty: the study scenarios embedded in pdm
  std::string out;
};

// A scenario name resolves to <dir>/<name>.toml (or .json); a value holding a '/' or ending in
// .toml/.json is taken as a path.
std::filesystem::path scenario_file(const std::string& dir, std::string_view name) {
  const std::filesystem::path as_path(name);
  if (name.find('/') != std::string_view::npos || as_path.has_extension()) return as_path;
  for (const char* ext : {".toml", ".json"}) {
    auto p = std::filesystem::path(dir) / (std::string(name) + ext);
    if (std::filesystem::exists(p)) return p;
  }
  throw InputError("", 0, "--scenarios",
                   "no scenario file " + std::string(name) + ".toml in " + dir +
                       " (use --scenario-dir or give a path)");
}

// Without --scenario-dir a study scenario's name means the copy embedded in the binary, so the
// verb works from any folder (the same bytes as scenarios/<name>.toml, hence the same SHA-256).
study::ScenarioSource scenario_source(const std::string& dir, std::string_view name) {
  const bool is_path =
      name.find('/') != std::string_view::npos || std::filesystem::path(name).has_extension();
  if (dir.empty() && !is_path) {
    const scenarios::Scenario s = scenarios::load_study_scenario(name);
    return {std::string(name), s.sha256, s.crowd_seed};
  }
  return study::load_scenario_source(scenario_file(dir.empty() ? "." : dir, name));
}

void run_design(const DesignArgs& a) {
  study::DesignOptions o;
  o.per_scenario = a.per_scenario;
  o.seed = a.seed;
  o.sampler = a.sampler == "lhs" ? study::Sampler::latin_hypercube : study::Sampler::uniform;
  for (auto name : split(a.scenarios, ','))
    if (!trim(name).empty()) o.scenarios.push_back(scenario_source(a.scenario_dir, trim(name)));
  const study::Manifest m = study::design_stimuli(o);
  study::write_manifest(a.out, m);
  std::printf(
      "stimulus design: %zu scenarios x %d question videos + 1 reference each (%s, seed %llu)\n",
      o.scenarios.size(), a.per_scenario, m.sampler.c_str(),
      static_cast<unsigned long long>(a.seed));
  std::printf("wrote %s/manifest.json and manifest.csv (%zu entries)\n", a.out.c_str(),
              m.entries.size());
}

}  // namespace

void register_stimuli(CLI::App& app) {
  CLI::App& stimuli =
      noun(app, "stimuli", "stimulus sets: design the videos' parameters, build them");
  auto args = std::make_shared<DesignArgs>();
  auto* cmd = stimuli.add_subcommand(
      "design",
      "draw the highlighted agent's five parameters per question video; write the manifest");
  cmd->add_option("--per-scenario", args->per_scenario, "question videos per scenario")
      ->capture_default_str()
      ->check(CLI::Range(1, 99));
  cmd->add_option("--seed", args->seed, "design seed")->capture_default_str();
  cmd->add_option("--sampler", args->sampler, "uniform (as in the paper) or lhs (Latin hypercube)")
      ->capture_default_str()
      ->check(CLI::IsMember({"uniform", "lhs"}));
  cmd->add_option("--scenarios", args->scenarios, "comma-separated scenario names or files")
      ->capture_default_str();
  cmd->add_option("--scenario-dir", args->scenario_dir,
                  "folder holding <name>.toml scenario files (default: the study scenarios "
                  "embedded in pdm)");
  cmd->add_option("-o,--out", args->out, "output set folder (manifest.json, manifest.csv)")
      ->required();
  cmd->callback([args] { run_design(*args); });
}

}  // namespace pdm::cli
