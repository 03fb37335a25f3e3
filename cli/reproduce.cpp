// `pdm reproduce`: the paper's study end to end (results/reproduce.h, docs/reproduce.md):
// stimuli, site, plan, ratings, import, labels, fit, analyses, identification, navigation,
// vehicle and the report; resumable stage by stage.
#include "pdm/pipeline/reproduce.h"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "verbs.h"

namespace pdm::cli {

namespace {

/// The run's options, with the paths as the command line gives them (defaults: the options').
struct ReproduceArgs {
  pipeline::ReproduceOptions options;
  std::string run = options.run_dir.string();
  std::vector<std::string> ratings;
  std::string eth;
  bool quiet = false;
};

void run_reproduce(const ReproduceArgs& a) {
  pipeline::ReproduceOptions o = a.options;
  o.run_dir = a.run;
  for (const auto& f : a.ratings)
    o.ratings.emplace_back(f);
  if (!a.eth.empty()) o.eth = a.eth;
  o.progress = !a.quiet;
  const pipeline::ReproduceSummary s = pipeline::run_reproduce(o);
  int reused = 0, skipped = 0;
  for (const auto& st : s.stages) {
    reused += st.reused ? 1 : 0;
    skipped += st.skipped ? 1 : 0;
  }
  std::printf("reproduce: %zu stages (%d reused from an earlier run, %d skipped)\n",
              s.stages.size(), reused, skipped);
  for (const auto& st : s.stages)
    std::printf("  %-11s %s%s\n", st.name.c_str(),
                st.reused ? "reused" : (st.skipped ? "skipped: " : "done: "),
                st.reused ? "" : st.note.c_str());
  std::printf("report: %s (and report.md beside it)\n", s.report_index.string().c_str());
}

}  // namespace

void register_reproduce(CLI::App& app) {
  auto [cmd, a] = add_verb<ReproduceArgs>(app, "reproduce", run_reproduce);
  cmd->add_option("-o,--output", a.run, "run folder (stages/, set/, site/, fit/, report/, ...)")
      ->capture_default_str();
  cmd->add_flag("--quick", a.options.quick,
                "the same stages at small size (192x108 halves, 6 s clips, 200 bootstrap "
                "replicates, 120 ETH frames, 2 navigation runs per scenario)");
  cmd->add_option("--seed", a.options.seed, "seed of every seeded stage")->capture_default_str();
  cmd->add_option("--jobs,-j", a.options.jobs,
                  "videos rendered at once and worker threads (0 = cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  cmd->add_option("--ratings", a.ratings,
                  "real rating exports (MTurk batch results CSVs, site export JSON) instead of "
                  "the synthetic panel")
      ->check(CLI::ExistingFile);
  cmd->add_option("--eth", a.eth,
                  "ETH obsmat.txt for the identification stage (default: "
                  "../shared/data/trajectories/eth/obsmat.txt if present)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("-q,--quiet", a.quiet, "no progress output");
}

}  // namespace pdm::cli
