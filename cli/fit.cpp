// `pdm fit`: fit the Pedestrian Dominance Model to study labels, cross-validate, bootstrap, and
// write model.json plus a report; pipeline/fit.h does the work.
#include "pdm/regression/fit.h"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "pdm/common/text.h"
#include "pdm/pipeline/fit.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

struct FitArgs {
  pipeline::FitJob job;
  std::string ratings, db, out;
  std::string form{regression::form_name(regression::FitOptions{}.form)};
  std::string model{regression::model_kind_name(pipeline::FitJob{}.model)};
};

void print_rater_models(const report::ModelComparison& comparison) {
  for (const auto& m : comparison.models) {
    if (m.kind == "ols") continue;
    std::printf("%s: LOOCV MAE %s (leave one video out)\n", m.kind.c_str(),
                format_fixed(m.loocv_mae, 4).c_str());
    for (const auto& c : m.coefficients)
      std::printf("  %-17s %8s  [%s, %s]\n", c.key.c_str(), format_fixed(c.estimate, 4).c_str(),
                  format_fixed(c.ci_low, 4).c_str(), format_fixed(c.ci_high, 4).c_str());
    for (const auto& v : m.variances)
      std::printf("  sd %-15s %8s  (%s %% of the variance)\n", v.group.c_str(),
                  format_fixed(v.sd, 4).c_str(), format_fixed(100 * v.share, 1).c_str());
  }
}

void print_fit(const pipeline::FitSummary& s, const std::string& out) {
  std::printf("fit %s: n=%d, R2 (uncentred) %s, LOOCV MAE %s (accuracy %s %%)\n",
              std::string(regression::form_name(s.fit.form)).c_str(), s.fit.n,
              format_fixed(s.fit.r2_uncentred, 3).c_str(), format_fixed(s.loocv.mae, 4).c_str(),
              format_fixed(100 * (1 - s.loocv.mae), 1).c_str());
  for (const auto& c : s.fit.coefficients)
    std::printf("  %-17s %8s  (SE %s)\n", c.key.c_str(), format_fixed(c.estimate, 4).c_str(),
                format_fixed(c.std_error, 4).c_str());
  if (s.comparison) print_rater_models(*s.comparison);
  std::printf("wrote %zu files to %s\n", s.written.size(), out.c_str());
}

void run_fit(FitArgs& a) {
  auto& job = a.job;
  if (!a.db.empty()) job.study_db = a.db;
  if (!a.ratings.empty()) job.ratings_path = a.ratings;
  job.options.form = regression::parse_form(a.form);
  job.model = regression::parse_model_kind(a.model);
  job.out_dir = a.out;
  print_fit(pipeline::run_fit(job), a.out);
}

}  // namespace

void register_fit(CLI::App& app) {
  auto [cmd, a] = add_verb<FitArgs>(app, "fit", run_fit);
  auto& job = a.job;
  auto* labels = cmd->add_option("--labels", job.labels_path, "labels CSV (pdm study labels)");
  auto* db = cmd->add_option("--db", a.db,
                             "study database (pdm study import): labels and ratings are computed "
                             "from it and written beside the report as labels.csv, ratings.csv");
  labels->excludes(db);
  db->excludes(labels);
  cmd->add_option("--ratings", a.ratings,
                  "long ratings CSV participant,video,item,value (enables the rater bootstrap "
                  "and the rater/video error split)");
  cmd->add_option("--form", a.form, "no_intercept (the paper's) | intercept | ridge")
      ->capture_default_str();
  cmd->add_option("--lambda", job.options.lambda, "ridge penalty (form ridge only)");
  cmd->add_option("--model", a.model,
                  "model written to model.json: ols (the paper's least squares on the labels) | "
                  "mixed (REML mixed model of per-rater d, random rater and video intercepts) | "
                  "ordinal (cumulative link mixed model of the answers); mixed and ordinal need "
                  "--ratings or --db and add a side-by-side comparison to the report")
      ->capture_default_str();
  cmd->add_flag("--compare", job.compare_models,
                "fit all three models and compare them in the report (needs ratings)");
  cmd->add_flag("--per-scenario", job.per_scenario, "also fit each scenario on its own videos");
  cmd->add_option("--bootstrap", job.bootstrap_replicates, "bootstrap replicates (0 = off)")
      ->capture_default_str();
  cmd->add_option("--seed", job.seed, "bootstrap seed")->capture_default_str();
  cmd->add_option("-o,--out", a.out, "output folder (model.json, report.md/html, figures/)")
      ->required();
}

}  // namespace pdm::cli
