#include "pdm/pipeline/fit.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/progress.h"
#include "pdm/common/sha256.h"
#include "pdm/common/stats.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"
#include "pdm/report/report.h"
#include "pdm/study/labels.h"

namespace pdm::pipeline {

using namespace pdm::report;  // figures and documents

using namespace pdm::regression;

namespace {

/// Variance of a label from rater sampling: var over raters of the per-rater d / n raters.
std::optional<double> mean_label_noise_variance(const Dataset& data,
                                                std::span<const Rating> ratings) {
  std::map<std::pair<std::string, std::string>, std::array<int, 4>> per_rater;
  std::map<std::pair<std::string, std::string>, std::array<int, 4>> seen;
  for (const auto& r : ratings) {
    auto& v = per_rater[{r.video, r.participant}];
    v[static_cast<size_t>(r.item)] = r.value;
    seen[{r.video, r.participant}][static_cast<size_t>(r.item)] = 1;
  }
  std::map<std::string, std::vector<double>> by_video;
  for (const auto& [key, items] : per_rater) {
    const auto& s = seen[key];
    if (s[0] && s[1] && s[2] && s[3])
      by_video[key.first].push_back(dominance_label(items[0], items[1], items[2], items[3]));
  }
  double total = 0;
  int videos = 0;
  for (const auto& row : data.rows) {
    auto it = by_video.find(row.video);
    if (it == by_video.end() || it->second.size() < 2) continue;
    const auto& v = it->second;
    total += mean_and_variance(v).variance / static_cast<double>(v.size());
    ++videos;
  }
  if (videos == 0) return std::nullopt;
  return total / videos;
}

std::string loocv_csv(const Dataset& data, const FitResult& f, const LoocvResult& cv) {
  std::string out = "# pdmkit loocv format_version=1 tool=pdm " + std::string(version()) +
                    "\n"
                    "video,scenario,d,fitted,loocv_predicted,loocv_abs_error,leverage\n";
  for (size_t i = 0; i < data.rows.size(); ++i) {
    const auto& r = data.rows[i];
    out += csv_escape(r.video) + "," + csv_escape(r.scenario) + "," + format_double(r.d) + "," +
           format_double(f.fitted[i]) + "," + format_double(cv.predicted[i]) + "," +
           format_double(cv.abs_error[i]) + "," + format_double(f.leverage[i]) + "\n";
  }
  return out;
}

/// Fits the rater-aware models the job asks for and fills the comparison.
void fit_rater_models(const FitJob& job, const Dataset& data, std::span<const Rating> ratings,
                      FitSummary& s) {
  const bool want_mixed = job.compare_models || job.model == ModelKind::mixed;
  const bool want_ordinal = job.compare_models || job.model == ModelKind::ordinal;
  if (!want_mixed && !want_ordinal) return;
  if (!job.ratings_path)
    throw InputError("", 0, "--model",
                     "the mixed and ordinal models fit the individual answers: give --ratings "
                     "FILE or --db study.db");
  const RaterData rd = join_ratings(data, ratings);
  ModelComparison cmp;
  cmp.confidence = job.options.confidence;
  cmp.videos = static_cast<int>(data.rows.size());
  cmp.raters = static_cast<int>(rd.raters.size());
  cmp.rater_video_cells = static_cast<int>(rd.cells.size());
  cmp.answers = 4 * cmp.rater_video_cells;
  cmp.models.push_back(compared_ols(s.fit, s.loocv));
  Progress progress("rater-aware models", (want_mixed ? 1 : 0) + (want_ordinal ? 1 : 0));
  const bool intercept = job.options.form == FitForm::intercept;
  if (want_mixed) {
    const MixedOptions o{intercept, job.options.confidence};
    s.mixed = fit_mixed(rd, o);
    s.mixed_loocv = leave_one_video_out_mixed(rd, o);
    cmp.models.push_back(compared_mixed(*s.mixed, *s.mixed_loocv));
    progress.advance();
  }
  if (want_ordinal) {
    const OrdinalOptions o{job.options.confidence};
    s.ordinal = fit_ordinal(rd, o);
    s.ordinal_loocv = leave_one_video_out_ordinal(rd, o);
    cmp.models.push_back(compared_ordinal(*s.ordinal, *s.ordinal_loocv));
    progress.advance();
  }
  s.comparison = std::move(cmp);
}

Model written_model(const FitJob& job, const FitSummary& s, const Dataset& data,
                    std::span<const Rating> ratings, std::span<const ScenarioFit> scenarios) {
  if (job.model == ModelKind::mixed)
    return model_from_mixed(*s.mixed, join_ratings(data, ratings), &*s.mixed_loocv);
  if (job.model == ModelKind::ordinal)
    return model_from_ordinal(*s.ordinal, join_ratings(data, ratings), &*s.ordinal_loocv);
  return model_from_fit(s.fit, data, &s.loocv, scenarios);
}

void validate_model_choice(const FitJob& job) {
  if (job.model == ModelKind::ols) return;
  if (job.options.form == FitForm::ridge)
    throw InputError("", 0, "--form",
                     "ridge is an OLS form; the mixed and ordinal models take "
                     "no_intercept (or intercept for mixed)");
  if (job.model == ModelKind::ordinal && job.options.form == FitForm::intercept)
    throw InputError("", 0, "--form",
                     "the ordinal model has no intercept: its thresholds carry the level");
  if (job.per_scenario)
    throw InputError("", 0, "--per-scenario", "per-scenario fits are OLS fits (--model ols)");
}

/// With a study database: its labels and ratings, written beside the report.
FitJob with_labels_from_database(FitJob job) {
  if (!job.study_db) {
    if (job.labels_path.empty())
      throw InputError("", 0, "pdm fit", "give --labels FILE or --db study.db");
    return job;
  }
  study::LabelOptions label_options;
  label_options.db = *job.study_db;
  label_options.labels_csv = job.out_dir / "labels.csv";
  label_options.ratings_csv = job.out_dir / "ratings.csv";
  study::make_labels(label_options);
  job.labels_path = label_options.labels_csv->string();
  if (!job.ratings_path) job.ratings_path = label_options.ratings_csv->string();
  return job;
}

/// The labels and (optionally) ratings a fit reads.
struct FitInputs {
  Dataset data;
  std::vector<Rating> ratings;
  std::string ratings_sha256;
};

FitInputs read_inputs(const FitJob& job) {
  FitInputs in;
  in.data = read_labels_csv(job.labels_path);
  if (job.ratings_path) {
    const std::string text = read_file(*job.ratings_path);
    in.ratings = parse_ratings_csv(text, *job.ratings_path);
    in.ratings_sha256 = sha256_hex(text);
  }
  return in;
}

void run_bootstraps(const FitJob& job, const FitInputs& in, FitSummary& s) {
  if (job.bootstrap_replicates <= 0) return;
  const BootstrapOptions boot{job.bootstrap_replicates, job.seed, job.options.confidence};
  Progress progress("bootstrap", job.ratings_path ? 2 : 1);
  s.bootstrap_videos = bootstrap_videos(in.data, job.options, boot);
  progress.advance();
  if (job.ratings_path) {
    s.bootstrap_raters = bootstrap_raters(in.data, in.ratings, job.options, boot);
    progress.advance();
  }
}

/// Everything the fit computes; nothing is written.
FitSummary compute_fit(const FitJob& job, const FitInputs& in) {
  FitSummary s;
  s.fit = fit(in.data, job.options);
  s.loocv = leave_one_out(in.data, job.options);
  run_bootstraps(job, in, s);
  if (job.per_scenario) s.per_scenario = fit_per_scenario(in.data, job.options);
  if (job.ratings_path) {
    s.rater_variance = mean_label_noise_variance(in.data, in.ratings);
    s.residual_variance = s.fit.sigma * s.fit.sigma;
  }
  fit_rater_models(job, in.data, in.ratings, s);
  return s;
}

report::FitReportInputs report_inputs(const FitJob& job, const FitInputs& in, const Model& model) {
  report::FitReportInputs r;
  r.labels_name = std::filesystem::path(job.labels_path).filename().string();
  if (job.ratings_path) {
    r.ratings_name = std::filesystem::path(*job.ratings_path).filename().string();
    r.ratings_sha256 = in.ratings_sha256;
    r.rating_rows = in.ratings.size();
    std::set<std::string> participants;
    for (const auto& rating : in.ratings)
      participants.insert(rating.participant);
    r.participants = participants.size();
  }
  r.options = job.options;
  r.bootstrap_replicates = job.bootstrap_replicates;
  r.seed = job.seed;
  r.model = job.model;
  r.model_form = model_form_text(model);
  return r;
}

/// model.json, loocv.csv and the report (report.md, report.html, figures/).
void write_fit(const FitJob& job, const FitInputs& in, FitSummary& s) {
  Model model = written_model(job, s, in.data, in.ratings, s.per_scenario);
  model.name = "fit of " + std::filesystem::path(job.labels_path).filename().string();
  const auto model_path = job.out_dir / "model.json";
  write_file_atomic(model_path, model_to_json(model));
  const auto loocv_path = job.out_dir / "loocv.csv";
  write_file_atomic(loocv_path, loocv_csv(in.data, s.fit, s.loocv));
  const report::Document doc =
      report::fit_report_document(in.data, report_inputs(job, in, model), s);
  s.written = {model_path, loocv_path};
  const auto report_files = write_report(doc, job.out_dir);
  s.written.insert(s.written.end(), report_files.begin(), report_files.end());
}

}  // namespace

FitSummary run_fit(const FitJob& requested) {
  const FitJob job = with_labels_from_database(requested);
  validate_model_choice(job);
  if (job.bootstrap_replicates < 0 || job.bootstrap_replicates == 1)
    throw InputError("--bootstrap: expected 0 (off) or at least 2 replicates");
  const FitInputs in = read_inputs(job);
  ensure_writable_directory(job.out_dir);
  FitSummary s = compute_fit(job, in);
  write_fit(job, in, s);
  return s;
}

}  // namespace pdm::pipeline
