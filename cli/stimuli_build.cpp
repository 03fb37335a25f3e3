// `pdm stimuli build SET`, `pdm stimuli merge SET`, `pdm stimuli analyse SET`: render every entry
// of a stimulus manifest (resumable, parallel, shardable), merge shards into the final manifest,
// and write the exit-time and trajectory analyses (docs/stimuli.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "options.h"
#include "pdm/common/error.h"
#include "pdm/pipeline/stimulus_analysis.h"
#include "pdm/pipeline/stimulus_build.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

struct BuildArgs {
  std::string set;
  int jobs = 0;
  std::string shard;
  RenderFlags render;
  bool frames = false;
  bool quick = false;
  std::string scenario_dir;
  std::vector<std::string> sets;
};

pipeline::StimulusBuildOptions options_from(const BuildArgs& a) {
  pipeline::StimulusBuildOptions o;
  o.set_dir = a.set;
  o.jobs = a.jobs;
  if (!a.shard.empty()) {
    std::tie(o.shard_index, o.shard_count) = parse_pair(a.shard, '/', "--shard", "K/N, e.g. 1/4");
    if (o.shard_index > o.shard_count)
      throw InputError("", 0, "--shard", "K must be at most N, got '" + a.shard + "'");
  }
  RenderFlags render = a.render;
  if (a.quick) {  // preview quality: 480x270 per half, no anti-aliasing
    render.size = "480x270";
    render.no_aa = true;
  }
  render.apply_to(o.settings);
  o.frames = a.frames;
  o.overrides = a.sets;
  if (!a.scenario_dir.empty()) o.scenario_dir = a.scenario_dir;
  return o;
}

void print_analysis(const pipeline::StimulusAnalysis& an) {
  if (an.exit_ratio)
    std::printf(
        "narrow exit: most dominant %s exits in %.2f x the time of most submissive %s "
        "(%.0f %% sooner; paper: 54 %%)\n",
        an.most_dominant_id.c_str(), *an.exit_ratio, an.most_submissive_id.c_str(),
        100.0 * (1.0 - *an.exit_ratio));
  else if (!an.exit_times.empty())
    std::printf("narrow exit: no exit-time ratio (an extreme variant did not exit)\n");
  for (const auto& f : an.files)
    std::printf("wrote %s\n", f.c_str());
}

void run_build(const BuildArgs& a) {
  const auto o = options_from(a);
  const auto s = pipeline::build_stimuli(o);
  std::printf("stimuli build %d/%d: %zu entries, %zu built, %zu already done (%.1f s)\n",
              o.shard_index, o.shard_count, s.entries, s.built, s.skipped, s.wall_s);
  if (s.reference_render_s > 0)
    std::printf("reference halves: render %.1f fps (%ld frames), encode %.1f fps (%ld frames)\n",
                s.reference_frames / s.reference_render_s, s.reference_frames,
                s.reference_encode_s > 0 ? s.reference_encoded_frames / s.reference_encode_s : 0.0,
                s.reference_encoded_frames);
  if (s.analysis) print_analysis(*s.analysis);
  if (s.merged)
    std::printf("wrote %s/manifest.json and manifest.csv, analyses in %s/analysis/\n",
                a.set.c_str(), a.set.c_str());
  else
    std::printf("recorded in %s; run `pdm stimuli merge %s` when every shard is built\n",
                s.shard_file.c_str(), a.set.c_str());
}

void run_merge(const std::string& merge_set) {
  const auto s = pipeline::merge_stimuli(merge_set);
  std::printf("merged %zu entries from %zu shard files into %s/manifest.json\n", s.entries,
              s.shard_files, merge_set.c_str());
}

struct AnalyseArgs {
  std::string set;
  std::string scenario_dir;
};

void run_analyse(const AnalyseArgs& an) {
  pipeline::AnalysisOptions o;
  if (!an.scenario_dir.empty()) o.scenario_dir = an.scenario_dir;
  print_analysis(pipeline::analyse_stimuli(an.set, o));
}

}  // namespace

void register_stimuli_build(CLI::App& stimuli) {
  auto [cmd, args] = add_verb<BuildArgs>(stimuli, "build", run_build);
  add_set_argument(cmd, args.set);
  cmd->add_option("--jobs,-j", args.jobs, "videos rendered at once (0 = number of cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  cmd->add_option("--shard", args.shard,
                  "build only entries with index % N == K-1 (K/N, 1-based); then `stimuli merge`");
  add_render_options(cmd, args.render);
  cmd->add_flag("--quick", args.quick, "preview quality: 480x270 per half, no anti-aliasing");
  cmd->add_flag("--frames", args.frames, "also write every frame as PNG under SET/frames/<id>/");
  add_scenario_dir_option(cmd, args.scenario_dir);
  cmd->add_option("--set", args.sets,
                  "scenario override for every entry, e.g. duration=5 (repeatable; recorded)");

  auto [merge, merge_set] = add_verb<std::string>(stimuli, "merge", run_merge);
  merge->add_option("set", merge_set, "set folder holding manifest.json and shards/")->required();

  auto [analyse, an] = add_verb<AnalyseArgs>(stimuli, "analyse", run_analyse);
  add_set_argument(analyse, an.set);
  add_scenario_dir_option(analyse, an.scenario_dir);
}

}  // namespace pdm::cli
