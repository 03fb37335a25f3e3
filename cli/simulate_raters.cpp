// `pdm study simulate-raters`: a synthetic MTurk batch for a stimulus set and plan, from a
// truth model and the rater model of docs/model.md.
#include <cstdio>

#include "options.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/pipeline/synthetic_ratings.h"
#include "pdm/regression/panel.h"
#include "pdm/study/manifest.h"
#include "pdm/study/plan.h"
#include "verbs.h"

namespace pdm::cli {

namespace {

struct RaterPanelArgs {
  std::string set, plan, truth = "paper", out;
  std::uint64_t seed = 1;
  regression::RaterModel raters;
};

void run_simulate_raters(const RaterPanelArgs& o) {
  const auto manifest = study::read_manifest(o.set);
  const auto plan = study::read_plan(o.plan, manifest);
  const pipeline::SyntheticBatch batch = pipeline::synthetic_mturk_batch(
      manifest, plan, regression::load_model(o.truth), o.raters, o.seed);
  write_file_atomic(o.out, batch.csv);
  std::size_t videos = 0;
  for (const auto& e : manifest.entries)
    videos += e.role == study::VideoRole::question ? 1 : 0;
  std::printf("simulated %zu participants (%d careless) over %zu videos, seed %llu -> %s\n",
              batch.panel.participants.size(), batch.careless, videos,
              static_cast<unsigned long long>(o.seed), o.out.c_str());
}

}  // namespace

void register_simulate_raters(CLI::App& study) {
  auto [cmd, o] = add_verb<RaterPanelArgs>(study, "simulate-raters", run_simulate_raters);
  cmd->add_option("set", o.set, "stimulus set folder (or its manifest.json)")->required();
  add_plan_option(cmd, o.plan);
  cmd->add_option("--truth", o.truth, "truth model: paper or a model.json")->capture_default_str();
  cmd->add_option("--seed", o.seed, "panel seed")->capture_default_str();
  add_rater_panel_options(cmd, o.raters);
  cmd->add_option("-o,--out", o.out, "batch results CSV to write")->required();
}

}  // namespace pdm::cli
