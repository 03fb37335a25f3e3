// `pdm study plan|import|labels`: the study plan, imports of rating exports into the study
// database, and per-video dominance labels. (`study site` and `study simulate-raters` live in
// their own files.)
#include <cstdio>
#include <filesystem>

#include "options.h"
#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/study/import.h"
#include "pdm/study/labels.h"
#include "pdm/study/plan.h"
#include "pdm/study/progress.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

struct PlanArgs {
  std::string set;
  int participants = 390;
  int per_participant = 6;
  std::uint64_t seed = 1;
  std::string out = "plan.csv";
};

void run_plan(const PlanArgs& a) {
  const study::Manifest m = study::read_manifest(a.set);
  study::PlanOptions o;
  o.participants = a.participants;
  o.per_participant = a.per_participant;
  o.seed = a.seed;
  const study::Plan plan = study::make_plan(m, o);
  study::write_plan(a.out, plan);
  const study::PlanBalance b = study::plan_balance(plan, m);
  std::printf("plan: %d slots x %d videos over %d question videos (seed %llu) -> %s\n",
              a.participants, a.per_participant, b.videos, static_cast<unsigned long long>(a.seed),
              a.out.c_str());
  std::printf("ratings per video: min %d, max %d\n", b.min_ratings, b.max_ratings);
  std::printf("pair co-occurrence within a scenario (%d pairs): min %d, max %d, sd %s\n", b.pairs,
              b.min_pair, b.max_pair, format_fixed(b.pair_sd, 3).c_str());
}

void register_plan(CLI::App& study) {
  auto [cmd, args] = add_verb<PlanArgs>(study, "plan", run_plan);
  cmd->add_option("set", args.set, "stimulus set folder (manifest.json) or manifest file")
      ->required();
  cmd->add_option("--participants", args.participants, "participant slots")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--per-participant", args.per_participant, "question videos per slot")
      ->capture_default_str()
      ->check(CLI::Range(1, 99));
  cmd->add_option("--seed", args.seed, "seed for blocks and presentation order")
      ->capture_default_str();
  cmd->add_option("-o,--out", args.out, "plan CSV")->capture_default_str();
}

struct ImportArgs {
  std::vector<std::string> files;
  std::string db = "study.db";
  std::string set;
  std::string plan;
  std::string rules;
};

void run_import(const ImportArgs& a) {
  study::ImportOptions o;
  o.db = a.db;
  if (!a.set.empty()) o.set = a.set;
  if (!a.plan.empty()) o.plan = a.plan;
  const std::vector<std::filesystem::path> files(a.files.begin(), a.files.end());
  if (!a.rules.empty()) {
    const study::ExclusionRules rules = study::read_exclusion_rules(a.rules);
    study::import_files({}, o);  // creates the database when absent
    study::set_exclusion_rules(a.db, rules);
  }
  const study::ImportReport r = study::import_files(files, o);
  std::fputs(study::format_import_report(r).c_str(), stdout);
}

void register_import(CLI::App& study) {
  auto [cmd, args] = add_verb<ImportArgs>(study, "import", run_import);
  cmd->add_option("files", args.files, "batch results CSVs and/or site export JSON files");
  cmd->add_option("--db", args.db, "study database (SQLite; created when absent)")
      ->capture_default_str();
  cmd->add_option("--set", args.set, "stimulus set folder or manifest to store and check against");
  cmd->add_option("--plan", args.plan, "plan.csv to store and check slots/videos against");
  cmd->add_option("--rules", args.rules,
                  "exclusion rules (TOML: too fast, not watched, straight-lining) to store");
}

struct LabelArgs {
  std::string db = "study.db";
  bool include_excluded = false;
  std::string out = "labels.csv";
  std::string ratings;
  std::string rules;
};

std::string opt(const std::optional<double>& v) {
  return v ? format_fixed(*v, 3) : "-";
}

void run_labels(const LabelArgs& a) {
  study::LabelOptions o;
  o.db = a.db;
  o.include_excluded = a.include_excluded;
  o.labels_csv = a.out;
  if (!a.ratings.empty()) o.ratings_csv = a.ratings;
  if (!a.rules.empty()) o.rules = study::read_exclusion_rules(a.rules);
  const study::Labels l = study::make_labels(o);
  std::printf("labels: %zu videos -> %s%s; %zu videos without ratings\n", l.videos.size(),
              a.out.c_str(), a.include_excluded ? " (flagged assignments included)" : "",
              l.unrated.size());
  std::printf(
      "d: 95%% CI is t-based over raters' own d; reliability: Cronbach's alpha of the four "
      "items (Submissive, Withdrawn reversed), one-way random ICC over videos of "
      "per-rater d: ICC(1) single rating, ICC(1,k) video mean (k0 = effective raters)\n");
  std::printf("%-16s %6s %8s %7s %7s %8s %9s %6s\n", "scope", "videos", "ratings", "raters",
              "alpha", "ICC(1)", "ICC(1,k)", "k0");
  for (const auto& r : l.reliability)
    std::printf("%-16s %6d %8d %7d %7s %8s %9s %6s\n", r.scope.c_str(), r.videos, r.ratings,
                r.raters, opt(r.cronbach_alpha).c_str(), opt(r.icc1).c_str(), opt(r.icc1k).c_str(),
                format_fixed(r.k0, 1).c_str());
  if (!a.ratings.empty()) std::printf("ratings (long form) -> %s\n", a.ratings.c_str());
}

void register_labels(CLI::App& study) {
  auto [cmd, args] = add_verb<LabelArgs>(study, "labels", run_labels);
  add_database_option(cmd, args.db);
  cmd->add_flag("--include-excluded", args.include_excluded,
                "also use flagged assignments (rejected, duplicate, failed attention, incomplete)");
  cmd->add_option("-o,--out", args.out, "labels CSV")->capture_default_str();
  cmd->add_option("--ratings", args.ratings,
                  "also write the ratings in long form (participant,video,item,value)");
  cmd->add_option("--rules", args.rules,
                  "exclusion rules file (TOML; stored in the database and applied from then on)");
}

}  // namespace

void register_study(CLI::App& study) {
  register_plan(study);
  register_import(study);
  register_labels(study);
}

}  // namespace pdm::cli
