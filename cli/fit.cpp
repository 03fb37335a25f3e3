// `pdm fit`: fit the Pedestrian Dominance Model to study labels, cross-validate, bootstrap, and
// write model.json plus a report (results/fit_report.h).
#include "pdm/regression/fit.h"

#include <cstdio>
#include <filesystem>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/pipeline/fit.h"
#include "pdm/study/labels.h"
#include "verbs.h"

namespace pdm::cli {

void register_fit(CLI::App& app) {
  struct Options {
    std::string labels, ratings, db, form = "no_intercept", out, model = "ols";
    bool compare = false;
    double lambda = 0;
    bool per_scenario = false;
    int bootstrap = 1000;
    std::uint64_t seed = 1;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "fit", "fit the PDM (d = D . x) to per-video labels; LOOCV, bootstrap, model.json, report");
  auto* labels = cmd->add_option("--labels", o->labels, "labels CSV (pdm study labels)");
  auto* db = cmd->add_option("--db", o->db,
                             "study database (pdm study import): labels and ratings are computed "
                             "from it and written beside the report as labels.csv, ratings.csv");
  labels->excludes(db);
  db->excludes(labels);
  cmd->add_option("--ratings", o->ratings,
                  "long ratings CSV participant,video,item,value (enables the rater bootstrap "
                  "and the rater/video error split)");
  cmd->add_option("--form", o->form, "no_intercept (the paper's) | intercept | ridge")
      ->capture_default_str();
  cmd->add_option("--lambda", o->lambda, "ridge penalty (form ridge only)");
  cmd->add_option("--model", o->model,
                  "model written to model.json: ols (the paper's least squares on the labels) | "
                  "mixed (REML mixed model of per-rater d, random rater and video intercepts) | "
                  "ordinal (cumulative link mixed model of the answers); mixed and ordinal need "
                  "--ratings or --db and add a side-by-side comparison to the report")
      ->capture_default_str();
  cmd->add_flag("--compare", o->compare,
                "fit all three models and compare them in the report (needs ratings)");
  cmd->add_flag("--per-scenario", o->per_scenario, "also fit each scenario on its own videos");
  cmd->add_option("--bootstrap", o->bootstrap, "bootstrap replicates (0 = off)")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "bootstrap seed")->capture_default_str();
  cmd->add_option("-o,--out", o->out, "output folder (model.json, report.md/html, figures/)")
      ->required();
  cmd->callback([o] {
    pipeline::FitJob job;
    if (o->db.empty() && o->labels.empty())
      throw InputError("", 0, "pdm fit", "give --labels FILE or --db study.db");
    if (!o->db.empty()) {
      // The labels come from the study database, as `pdm study labels` computes them; writing
      // them beside the report keeps the fit reproducible from files alone.
      study::LabelOptions label_options;
      label_options.db = o->db;
      label_options.labels_csv = std::filesystem::path(o->out) / "labels.csv";
      label_options.ratings_csv = std::filesystem::path(o->out) / "ratings.csv";
      study::make_labels(label_options);
      job.labels_path = label_options.labels_csv->string();
      job.ratings_path = label_options.ratings_csv->string();
    } else {
      job.labels_path = o->labels;
    }
    if (!o->ratings.empty()) job.ratings_path = o->ratings;
    job.options.form = regression::parse_form(o->form);
    job.model = regression::parse_model_kind(o->model);
    job.compare_models = o->compare;
    job.options.lambda = o->lambda;
    job.per_scenario = o->per_scenario;
    job.bootstrap_replicates = o->bootstrap;
    job.seed = o->seed;
    job.out_dir = o->out;
    const auto s = pipeline::run_fit(job);
    std::printf("fit %s: n=%d, R2 (uncentred) %s, LOOCV MAE %s (accuracy %s %%)\n",
                std::string(regression::form_name(s.fit.form)).c_str(), s.fit.n,
                format_fixed(s.fit.r2_uncentred, 3).c_str(), format_fixed(s.loocv.mae, 4).c_str(),
                format_fixed(100 * (1 - s.loocv.mae), 1).c_str());
    for (const auto& c : s.fit.coefficients)
      std::printf("  %-17s %8s  (SE %s)\n", c.key.c_str(), format_fixed(c.estimate, 4).c_str(),
                  format_fixed(c.std_error, 4).c_str());
    if (s.comparison)
      for (const auto& m : s.comparison->models) {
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
    std::printf("wrote %zu files to %s\n", s.written.size(), o->out.c_str());
  });
}

}  // namespace pdm::cli
