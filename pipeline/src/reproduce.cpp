// `pdm reproduce`: the stage runner (markers, resume, failure naming) and every stage but the
// report (reproduce_report.cpp).
#include "pdm/pipeline/reproduce.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <thread>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/progress.h"
#include "pdm/common/sha256.h"
#include "pdm/common/text.h"
#include "pdm/identify/run.h"
#include "pdm/navigation/crowd.h"
#include "pdm/navigation/vehicle.h"
#include "pdm/pipeline/fit.h"
#include "pdm/pipeline/stimulus_analysis.h"
#include "pdm/pipeline/stimulus_build.h"
#include "pdm/pipeline/stimulus_design.h"
#include "pdm/pipeline/synthetic_ratings.h"
#include "pdm/regression/model.h"
#include "pdm/regression/panel.h"
#include "pdm/report/identify_figure.h"
#include "pdm/report/navigation_figure.h"
#include "pdm/scenarios/study.h"
#include "pdm/study/design.h"
#include "pdm/study/import.h"
#include "pdm/study/labels.h"
#include "pdm/study/plan.h"
#include "pdm/study/site.h"
#include "reproduce_internal.h"

#ifndef PDM_REPRODUCE_SOURCE_DIR
#define PDM_REPRODUCE_SOURCE_DIR ""
#endif

namespace pdm::pipeline {

using namespace pdm::report;  // figures and documents

namespace fs = std::filesystem;
using namespace reproduce_detail;

namespace reproduce_detail {

RunSizes run_sizes(bool quick) {
  RunSizes s;
  if (quick) {
    s.width = 192;
    s.height = 108;
    s.msaa = 1;
    s.overrides = {"duration=6"};
    s.bootstrap = 200;
    s.navigation_seeds = 2;
    s.eth_frames = 120;
  }
  return s;
}

const std::vector<std::string>& navigation_scenarios() {
  static const std::vector<std::string> names{"robot_crossing", "robot_corridor"};
  return names;
}

Json read_json_file(const fs::path& path) {
  const std::string text = read_file(path);
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    throw InputError(path.string(), 0, "", std::string("invalid JSON: ") + e.what());
  }
}

}  // namespace reproduce_detail

namespace {

constexpr const char* kMarkerFormat = "pdmkit-reproduce-stage";

std::string dump(const Json& j) {
  return j.dump(2) + "\n";
}

void write_json(const fs::path& path, const Json& j) {
  write_file_atomic(path, dump(j));
}

bool hidden(const fs::path& p) {
  const std::string name = p.filename().string();
  return !name.empty() && name.front() == '.';
}

/// SHA-256 of a file, or of a folder's sorted listing "relative path, file SHA-256" (files
/// whose name starts with '.' are temporary and left out; `exclude` names left out as well).
std::string path_sha256(const fs::path& path, const std::vector<std::string>& exclude = {}) {
  if (fs::is_regular_file(path)) return sha256_file(path);
  if (!fs::is_directory(path)) return "";
  std::vector<std::pair<std::string, fs::path>> files;
  for (auto it = fs::recursive_directory_iterator(path); it != fs::recursive_directory_iterator();
       ++it) {
    if (hidden(it->path())) {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file()) continue;
    const std::string rel = fs::relative(it->path(), path).generic_string();
    if (std::find(exclude.begin(), exclude.end(), rel) != exclude.end()) continue;
    files.emplace_back(rel, it->path());
  }
  std::sort(files.begin(), files.end());
  std::string listing;
  for (const auto& [rel, p] : files)
    listing += rel + "\t" + sha256_file(p) + "\n";
  return "tree:" + sha256_hex(listing);
}

int cores() {
  return static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
}

struct StageResult {
  std::vector<std::string> outputs;  ///< relative to the run folder (files or folders)
  std::vector<std::string> exclude;  ///< names inside output folders not hashed (wall-clock)
  bool skipped = false;
  std::string note;
};

struct Context {
  ReproduceOptions options;
  RunSizes sizes;
  fs::path run;
  int jobs = 1;
  std::optional<fs::path> eth;  ///< resolved ETH file, if any
  fs::path source_dir = PDM_REPRODUCE_SOURCE_DIR;
  fs::path at(const std::string& rel) const { return run / rel; }
};

struct Stage {
  std::string name;
  std::string title;
  std::function<Json(const Context&)> options;
  std::function<std::vector<std::string>(const Context&)> inputs;        ///< run-relative
  std::function<std::vector<fs::path>(const Context&)> external_inputs;  ///< outside the run
  std::function<StageResult(Context&)> run;
};

// ---------------------------------------------------------------------------------- stages

study::Manifest read_set_manifest(const Context& c) {
  return study::read_manifest(c.at("set/manifest.json"));
}

StageResult stage_design(Context& c) {
  StimulusDesignJob job;  // the paper's set: the four study scenarios x 12 questions
  job.design.seed = c.options.seed;
  job.out = c.at("design");
  const study::Manifest m = design_stimulus_set(job);
  return {{"design/manifest.json", "design/manifest.csv"},
          {},
          false,
          std::to_string(m.entries.size()) + " entries"};
}

StageResult stage_build(Context& c) {
  const fs::path set = c.at("set");
  const std::string design_sha = sha256_file(c.at("design/manifest.json"));
  // A set folder from another design holds videos under the same ids with other parameters:
  // start it afresh. The same design resumes (the build skips every recorded video).
  const fs::path stamp = set / "design.sha256";
  if (fs::exists(set) && (!fs::exists(stamp) || read_file(stamp) != design_sha + "\n"))
    fs::remove_all(set);
  write_file_atomic(stamp, design_sha + "\n");
  write_file_atomic(set / "manifest.json", read_file(c.at("design/manifest.json")));
  write_file_atomic(set / "manifest.csv", read_file(c.at("design/manifest.csv")));
  StimulusBuildOptions o;
  o.set_dir = set;
  o.settings.width = c.sizes.width;
  o.settings.height = c.sizes.height;
  o.settings.msaa_samples = c.sizes.msaa;
  o.jobs = c.jobs;
  o.overrides = c.sizes.overrides;
  o.analyse = false;
  const StimulusBuildSummary s = build_stimuli(o);
  if (!s.merged) throw RuntimeError("the stimulus build did not merge its manifest");
  // The marker's note must not depend on interruptions: the counts of this invocation go to
  // stderr only.
  if (c.options.progress)
    std::fprintf(stderr, "build: %zu videos rendered now, %zu already built\n", s.built, s.skipped);
  return {{"set/manifest.json", "set/manifest.csv", "set/videos", "set/trajectories"},
          {},
          false,
          std::to_string(s.entries) + " videos, " + std::to_string(c.sizes.width) + "x" +
              std::to_string(c.sizes.height) + " per half"};
}

StageResult stage_plan(Context& c) {
  const study::Manifest m = read_set_manifest(c);
  study::PlanOptions o;
  o.participants = c.sizes.participants;
  o.seed = c.options.seed;
  const study::Plan plan = study::make_plan(m, o);
  study::write_plan(c.at("plan.csv"), plan);
  const study::PlanBalance b = study::plan_balance(plan, m);
  return {{"plan.csv"},
          {},
          false,
          std::to_string(plan.slots.size()) + " participant slots; ratings per video " +
              std::to_string(b.min_ratings) + ".." + std::to_string(b.max_ratings)};
}

StageResult stage_site(Context& c) {
  study::SiteOptions o;
  o.set_dir = c.at("set");
  o.plan_path = c.at("plan.csv");
  o.out_dir = c.at("site");
  const study::SiteSummary s = study::build_site(o);
  return {{"site"},
          {},
          false,
          std::to_string(s.slots) + " slots, " + std::to_string(s.videos) + " videos, " +
              std::to_string(s.warnings.size()) + " warnings for going live"};
}

StageResult stage_ratings(Context& c) {
  Json summary;
  if (!c.options.ratings.empty()) {
    summary["synthetic"] = false;
    Json files = Json::array();
    for (const auto& f : c.options.ratings)
      files.push_back({{"file", f.filename().string()}, {"sha256", sha256_file(f)}});
    summary["files"] = files;
    write_json(c.at("ratings/summary.json"), summary);
    return {{"ratings/summary.json"},
            {},
            false,
            std::to_string(c.options.ratings.size()) + " real export file(s)"};
  }
  const study::Manifest m = read_set_manifest(c);
  const study::Plan plan = study::read_plan(c.at("plan.csv"), m);
  const regression::RaterModel raters;
  const SyntheticBatch batch =
      synthetic_mturk_batch(m, plan, regression::load_model("paper"), raters, c.options.seed);
  write_file_atomic(c.at("ratings/synthetic_batch_results.csv"), batch.csv);
  const regression::Panel& panel = batch.panel;
  const int careless = batch.careless;
  summary["synthetic"] = true;
  summary["truth"] = "paper";
  summary["participants"] = panel.participants.size();
  summary["careless"] = careless;
  summary["seed"] = c.options.seed;
  summary["rater_model"] = {{"video_sd", raters.video_sd},
                            {"leniency_sd", raters.leniency_sd},
                            {"concentration", raters.concentration},
                            {"careless_share", raters.careless_share}};
  write_json(c.at("ratings/summary.json"), summary);
  return {{"ratings/synthetic_batch_results.csv", "ratings/summary.json"},
          {},
          false,
          std::to_string(panel.participants.size()) + " synthetic participants (" +
              std::to_string(careless) + " careless)"};
}

std::string reliability_csv(const study::Labels& l) {
  std::string out = "scope,videos,ratings,raters,cronbach_alpha,icc1,icc1k,k0\n";
  const auto opt = [](const std::optional<double>& v) { return v ? format_double(*v) : ""; };
  for (const auto& r : l.reliability)
    out += r.scope + "," + std::to_string(r.videos) + "," + std::to_string(r.ratings) + "," +
           std::to_string(r.raters) + "," + opt(r.cronbach_alpha) + "," + opt(r.icc1) + "," +
           opt(r.icc1k) + "," + format_double(r.k0) + "\n";
  return out;
}

StageResult stage_import(Context& c) {
  // Import and label into a temporary database, renamed into place when complete, so a killed
  // run never leaves a half-filled study.db.
  const fs::path db = c.at("study.db");
  const fs::path tmp = c.at(".study.db.tmp-" + std::to_string(::getpid()));
  fs::remove(tmp);
  std::vector<fs::path> files = c.options.ratings;
  if (files.empty()) files.push_back(c.at("ratings/synthetic_batch_results.csv"));
  study::ImportOptions io;
  io.db = tmp;
  io.set = c.at("set");
  io.plan = c.at("plan.csv");
  const study::ImportReport r = study::import_files(files, io);
  study::LabelOptions lo;
  lo.db = tmp;
  lo.labels_csv = c.at("labels/labels.csv");
  lo.ratings_csv = c.at("labels/ratings.csv");
  const study::Labels labels = study::make_labels(lo);
  write_file_atomic(c.at("labels/reliability.csv"), reliability_csv(labels));
  Json summary;
  summary["assignments"] = r.assignments;
  summary["included"] = r.included;
  Json reasons = Json::object();
  for (const auto& [reason, n] : r.by_reason)
    reasons[reason] = n;
  summary["excluded_by_reason"] = reasons;
  summary["videos_labelled"] = labels.videos.size();
  summary["videos_unrated"] = labels.unrated.size();
  write_json(c.at("labels/summary.json"), summary);
  fs::rename(tmp, db);
  return {{"study.db", "labels/labels.csv", "labels/ratings.csv", "labels/reliability.csv",
           "labels/summary.json"},
          {},
          false,
          std::to_string(r.assignments) + " assignments (" + std::to_string(r.included) +
              " included), " + std::to_string(labels.videos.size()) + " labelled videos"};
}

Json interval_json(double lo, double hi) {
  return Json::array({lo, hi});
}

StageResult stage_fit(Context& c) {
  FitJob job;
  job.labels_path = c.at("labels/labels.csv").string();
  job.ratings_path = c.at("labels/ratings.csv").string();
  job.bootstrap_replicates = c.sizes.bootstrap;
  job.seed = c.options.seed;
  job.out_dir = c.at("fit");
  job.compare_models = true;  // the report's section "Rater-aware models"
  const FitSummary s = run_fit(job);
  Json coefficients = Json::array();
  for (size_t j = 0; j < s.fit.coefficients.size(); ++j) {
    const auto& k = s.fit.coefficients[j];
    Json row{{"key", k.key},
             {"estimate", k.estimate},
             {"std_error", k.std_error},
             {"ci_t", interval_json(k.ci_low, k.ci_high)}};
    if (s.bootstrap_videos)
      row["ci_bootstrap_videos"] =
          interval_json(s.bootstrap_videos->ci_low[j], s.bootstrap_videos->ci_high[j]);
    if (s.bootstrap_raters)
      row["ci_bootstrap_raters"] =
          interval_json(s.bootstrap_raters->ci_low[j], s.bootstrap_raters->ci_high[j]);
    coefficients.push_back(row);
  }
  const regression::Dataset data = regression::read_labels_csv(job.labels_path);
  Json videos = Json::array();
  for (size_t i = 0; i < data.rows.size(); ++i)
    videos.push_back({{"video", data.rows[i].video},
                      {"scenario", data.rows[i].scenario},
                      {"d", data.rows[i].d},
                      {"fitted", s.fit.fitted[i]},
                      {"loocv", s.loocv.predicted[i]}});
  Json summary{{"n", s.fit.n},
               {"coefficients", coefficients},
               {"r2_uncentred", s.fit.r2_uncentred},
               {"r2_centred", s.fit.r2_centred},
               {"sigma", s.fit.sigma},
               {"loocv_mae", s.loocv.mae},
               {"loocv_rmse", s.loocv.rmse},
               {"bootstrap_replicates", c.sizes.bootstrap},
               {"confidence", job.options.confidence},
               {"videos", videos},
               {"rater_models", comparison_to_json(*s.comparison)}};
  write_json(c.at("fit/summary.json"), summary);
  return {{"fit"},
          {},
          false,
          "n = " + std::to_string(s.fit.n) + ", LOOCV MAE " + format_fixed(s.loocv.mae, 3)};
}

StageResult stage_analyses(Context& c) {
  const StimulusAnalysis a = analyse_stimuli(c.at("set"));
  Json rows = Json::array();
  for (const auto& r : a.exit_times) {
    Json row{{"id", r.id}, {"reference", r.reference}, {"dominance", r.dominance}};
    row["exit_time_s"] = r.exit_time_s ? Json(*r.exit_time_s) : Json(nullptr);
    rows.push_back(row);
  }
  Json summary{{"exit_times", rows},
               {"most_dominant", a.most_dominant_id},
               {"most_submissive", a.most_submissive_id}};
  summary["exit_ratio"] = a.exit_ratio ? Json(*a.exit_ratio) : Json(nullptr);
  write_json(c.at("analyses/summary.json"), summary);
  return {{"set/analysis", "analyses/summary.json"},
          {},
          false,
          a.exit_ratio ? "most dominant exits in " + format_fixed(*a.exit_ratio, 2) +
                             " x the most submissive's time"
                       : "no narrow-exit time ratio (an extreme variant did not exit)"};
}

/// The first `frames` distinct frame numbers of an ETH obsmat file (the file is frame-sorted).
std::string eth_subset(const std::string& text, int frames) {
  std::string out;
  std::string last;
  int seen = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    const auto fields = split_whitespace(line);
    if (fields.empty()) continue;
    const std::string frame(fields[0]);
    if (frame != last) {
      if (++seen > frames) break;
      last = frame;
    }
    out += line + "\n";
  }
  return out;
}

StageResult stage_identify(Context& c) {
  if (!c.eth) {
    Json summary{{"skipped", true},
                 {"reason",
                  "no ETH data: ../shared/data/trajectories/eth/obsmat.txt not found (give --eth "
                  "PATH)"}};
    write_json(c.at("identify/summary.json"), summary);
    return {{"identify/summary.json"}, {}, true, summary["reason"].get<std::string>()};
  }
  identify::IdentifyRunOptions o;
  o.input = *c.eth;
  if (c.sizes.eth_frames > 0) {
    o.input = c.at("identify/input/obsmat.txt");
    write_file_atomic(o.input, eth_subset(read_file(*c.eth), c.sizes.eth_frames));
  }
  o.import.format = identify::TrackFormat::eth;
  o.estimator.seed = c.options.seed;
  o.estimator.threads = c.jobs;
  o.out_dir = c.at("identify/out");
  o.progress = c.options.progress;
  o.draw_tracks = identify_tracks_png;
  const identify::IdentifyRunReport r = identify::run_identify(o);
  const auto& peds = r.result.pedestrians;
  std::vector<double> d;
  int identified_any = 0;
  for (const auto& p : peds) {
    d.push_back(p.dominance);
    bool any = false;
    for (const auto& e : p.parameters)
      any = any || e.identifiability == identify::Identifiability::identified;
    identified_any += any ? 1 : 0;
  }
  std::sort(d.begin(), d.end());
  const auto q = [&](double p) {
    return d.empty() ? 0.0
                     : d[static_cast<size_t>(std::llround(p * static_cast<double>(d.size() - 1)))];
  };
  Json summary{{"skipped", false},
               {"source", "ETH seq_eth obsmat.txt"},
               {"source_sha256", sha256_file(*c.eth)},
               {"frames_used", c.sizes.eth_frames},
               {"tracks", r.tracks},
               {"frames", r.frames},
               {"pedestrians", peds.size()},
               {"with_identified_parameter", identified_any},
               {"dominance_quantiles", Json::array({q(0), q(0.25), q(0.5), q(0.75), q(1)})}};
  write_json(c.at("identify/summary.json"), summary);
  std::vector<std::string> outputs{"identify/out", "identify/summary.json"};
  if (c.sizes.eth_frames > 0) outputs.push_back("identify/input/obsmat.txt");
  return {
      outputs,
      {"timing.csv"},
      false,
      std::to_string(peds.size()) + " pedestrians over " + std::to_string(r.frames) + " frames"};
}

StageResult stage_navigation(Context& c) {
  Json summary = Json::array();
  std::vector<std::string> outputs;
  for (const auto& name : navigation_scenarios()) {
    const fs::path file = c.source_dir / "scenarios" / "navigation" / (name + ".toml");
    if (!fs::exists(file))
      throw InputError(file.string(), 0, "", "navigation scenario file not found");
    navigation::CrowdSettings s;
    s.seeds = c.sizes.navigation_seeds;
    s.first_seed = c.options.seed;
    s.threads = c.jobs;
    const navigation::CrowdSummary r =
        navigation::run_crowd(file, s, navigation::identify_estimator(s.noise_m));
    const std::string dir = "navigation/" + name;
    write_file_atomic(c.at(dir + "/runs.csv"), navigation::crowd_runs_csv(r));
    write_file_atomic(c.at(dir + "/complementarity.csv"), navigation::crowd_complementarity_csv(r));
    write_crowd_figure(r, c.at(dir + "/figure"));
    Json first = Json::array();
    for (const auto& smp : r.runs_detail.front().samples)
      if (smp.robot == 0)
        first.push_back(
            Json::array({smp.time_s, smp.d_robot, smp.d_des_estimated, smp.d_des_true}));
    Json entry = {{"scenario", name}, {"runs", r.runs}, {"robots", r.robots_per_run}};
    // Outcome, proximity and complementarity, as the report's navigation table reads them.
    entry.update({{"success_rate", r.success_rate},
                  {"collision_rate", r.collision_rate},
                  {"time_to_goal_median_s", r.time_to_goal_median_s},
                  {"path_length_ratio_median", r.path_length_ratio_median}});
    entry.update({{"min_distance_min_m", r.min_distance_min_m},
                  {"min_distance_median_m", r.min_distance_median_m},
                  {"intimate_time_mean_s", r.intimate_time_mean_s},
                  {"personal_time_mean_s", r.personal_time_mean_s}});
    entry.update(
        {{"gap_estimated_mean", r.gap_estimated_mean}, {"gap_true_mean", r.gap_true_mean}});
    entry["first_run_samples"] = first;
    summary.push_back(entry);
    outputs.push_back(dir);
  }
  write_json(c.at("navigation/summary.json"), summary);
  outputs.push_back("navigation/summary.json");
  return {outputs,
          {},
          false,
          std::to_string(navigation_scenarios().size()) + " scenarios x " +
              std::to_string(c.sizes.navigation_seeds) + " seeded runs"};
}

StageResult stage_vehicle(Context& c) {
  navigation::PlannerSettings planner;
  const navigation::VehicleReport r =
      navigation::run_vehicle_report("", planner, navigation::default_safety_sweep());
  write_file_atomic(c.at("vehicle/sweep.csv"), navigation::crossing_results_csv(r.sweep));
  Json rows = Json::array();
  for (const auto& x : r.sweep)
    rows.push_back({{"case", x.name},
                    {"dominance", x.dominance},
                    {"s", x.safety_s},
                    {"decision", navigation::to_string(x.decision)},
                    {"min_clearance_m", x.min_clearance_m},
                    {"min_speed_before_crossing_mps", x.min_speed_before_crossing_mps},
                    {"collision", x.collision}});
  Json summary{{"scenario", r.scenario.name},
               {"vehicle_speed_mps", r.scenario.vehicle_speed_mps},
               {"chosen_s", planner.safety_s},
               {"sweep", rows}};
  write_json(c.at("vehicle/summary.json"), summary);
  return {{"vehicle/sweep.csv", "vehicle/summary.json"},
          {},
          false,
          std::to_string(r.sweep.size()) + " crossing runs"};
}

StageResult stage_report(Context& c) {
  const fs::path dir = c.at("report");
  // Files of an older report (other scenarios, figures) must not survive; timing.* is rewritten
  // at the end of every invocation.
  if (fs::exists(dir))
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name != "timing.md" && name != "timing.html") fs::remove_all(e.path());
    }
  write_reproduce_report(c.run, c.options);
  return {{"report"}, {"timing.md", "timing.html"}, false, "report/index.html, report/report.md"};
}

// ---------------------------------------------------------------------------- the pipeline

// ------------------------------------------------------------ stage options and inputs
// What each stage's marker records: the options that change its outputs and its input files.

Json no_options(const Context&) {
  return Json::object();
}
Json seed_option(const Context& c) {
  return Json{{"seed", c.options.seed}};
}
Json build_options(const Context& c) {
  return Json{{"width", c.sizes.width},
              {"height", c.sizes.height},
              {"msaa", c.sizes.msaa},
              {"overrides", c.sizes.overrides}};
}
Json plan_options(const Context& c) {
  return Json{{"seed", c.options.seed}, {"participants", c.sizes.participants}};
}
Json ratings_options(const Context& c) {
  return Json{{"seed", c.options.seed}, {"real", !c.options.ratings.empty()}};
}
Json import_options(const Context& c) {
  return Json{{"real", !c.options.ratings.empty()}};
}
Json fit_options(const Context& c) {
  return Json{
      {"seed", c.options.seed}, {"bootstrap", c.sizes.bootstrap}, {"models", "ols mixed ordinal"}};
}
Json identify_options(const Context& c) {
  return Json{{"seed", c.options.seed},
              {"eth_frames", c.sizes.eth_frames},
              {"eth", c.eth ? sha256_file(*c.eth) : std::string("absent")}};
}
Json navigation_options(const Context& c) {
  return Json{{"seed", c.options.seed}, {"seeds", c.sizes.navigation_seeds}};
}
Json report_options(const Context& c) {
  return Json{{"seed", c.options.seed}, {"quick", c.options.quick}};
}

using Inputs = std::vector<std::string>;
Inputs no_inputs(const Context&) {
  return {};
}
Inputs import_inputs(const Context& c) {
  Inputs in{"set/manifest.json", "plan.csv", "ratings/summary.json"};
  if (c.options.ratings.empty()) in.push_back("ratings/synthetic_batch_results.csv");
  return in;
}
Inputs report_inputs(const Context&) {
  return {"design/manifest.json",
          "set/manifest.json",
          "plan.csv",
          "ratings/summary.json",
          "labels",
          "fit",
          "set/analysis",
          "analyses/summary.json",
          "identify/summary.json",
          "navigation/summary.json",
          "vehicle/summary.json"};
}
/// Inputs that do not depend on the options.
std::function<Inputs(const Context&)> fixed_inputs(Inputs inputs) {
  return [inputs = std::move(inputs)](const Context&) { return inputs; };
}

std::vector<fs::path> no_external_inputs(const Context&) {
  return {};
}
std::vector<fs::path> rating_exports(const Context& c) {
  return c.options.ratings;
}
std::vector<fs::path> navigation_files(const Context& c) {
  std::vector<fs::path> files;
  for (const auto& n : navigation_scenarios())
    files.push_back(c.source_dir / "scenarios" / "navigation" / (n + ".toml"));
  return files;
}

std::vector<Stage> make_stages() {
  return {
      {"design", "design the stimulus set (4 scenarios x 12 + references)", seed_option, no_inputs,
       no_external_inputs, stage_design},
      {"build", "build the stimulus videos", build_options, fixed_inputs({"design/manifest.json"}),
       no_external_inputs, stage_build},
      {"plan", "plan the participants", plan_options, fixed_inputs({"set/manifest.json"}),
       no_external_inputs, stage_plan},
      {"site", "build the study site", no_options,
       fixed_inputs({"set/manifest.json", "set/videos", "plan.csv"}), no_external_inputs,
       stage_site},
      {"ratings", "ratings (synthetic panel or real exports)", ratings_options,
       fixed_inputs({"set/manifest.json", "plan.csv"}), rating_exports, stage_ratings},
      {"import", "import the ratings into study.db; labels", import_options, import_inputs,
       rating_exports, stage_import},
      {"fit", "fit the PDM (LOOCV, bootstrap)", fit_options,
       fixed_inputs({"labels/labels.csv", "labels/ratings.csv"}), no_external_inputs, stage_fit},
      {"analyses", "narrow-exit times and trajectories", no_options,
       fixed_inputs({"set/manifest.json", "set/trajectories"}), no_external_inputs, stage_analyses},
      {"identify", "identification on the ETH sequence", identify_options, no_inputs,
       no_external_inputs, stage_identify},
      {"navigation", "robot navigation demonstrations", navigation_options, no_inputs,
       navigation_files, stage_navigation},
      {"vehicle", "vehicle at a crossing", no_options, no_inputs, no_external_inputs,
       stage_vehicle},
      {"report", "write the report", report_options, report_inputs, no_external_inputs,
       stage_report},
  };
}

std::optional<fs::path> find_eth(const ReproduceOptions& o, const fs::path& source_dir) {
  if (o.eth) {
    if (!fs::is_regular_file(*o.eth)) throw InputError(o.eth->string(), 0, "--eth", "no such file");
    return o.eth;
  }
  const fs::path rel = fs::path("..") / "shared" / "data" / "trajectories" / "eth" / "obsmat.txt";
  if (fs::is_regular_file(rel)) return rel;
  if (!source_dir.empty() && fs::is_regular_file(source_dir / rel)) return source_dir / rel;
  return std::nullopt;
}

Json hashes(const fs::path& base, const std::vector<std::string>& rel,
            const std::vector<std::string>& exclude = {}) {
  Json out = Json::object();
  for (const auto& r : rel)
    out[r] = path_sha256(base / r, exclude);
  return out;
}

Json external_hashes(const std::vector<fs::path>& files) {
  Json out = Json::array();
  for (const auto& f : files) {
    if (!fs::is_regular_file(f)) throw InputError(f.string(), 0, "", "no such file");
    out.push_back({{"file", f.filename().string()}, {"sha256", sha256_file(f)}});
  }
  return out;
}

/// The marker matches when options and inputs are the same and every output still has its
/// recorded hash.
bool marker_matches(const fs::path& marker, const Json& options, const Json& inputs,
                    const Json& external, const fs::path& run) {
  if (!fs::exists(marker)) return false;
  Json m;
  try {
    m = Json::parse(read_file(marker));
  } catch (const std::exception&) {
    return false;
  }
  if (m.value("format", "") != kMarkerFormat || m["options"] != options || m["inputs"] != inputs ||
      m["external_inputs"] != external)
    return false;
  const std::vector<std::string> exclude = m.value("exclude", std::vector<std::string>{});
  for (const auto& [rel, sha] : m["outputs"].items())
    if (path_sha256(run / rel, exclude) != sha.get<std::string>()) return false;
  return true;
}

/// Runs stage `i` of `n` unless its marker still matches; writes the marker after a run.
StageReport run_stage(Context& c, const Stage& st, int i, int n) {
  StageReport rep;
  rep.name = st.name;
  const bool progress = c.options.progress;
  const fs::path marker = c.at("stages/" + st.name + ".json");
  const Json opts = st.options(c);
  const Json inputs = hashes(c.run, st.inputs(c));
  const Json external = external_hashes(st.external_inputs(c));
  if (marker_matches(marker, opts, inputs, external, c.run)) {
    const Json m = read_json_file(marker);
    rep.reused = true;
    rep.skipped = m.value("skipped", false);
    rep.note = m.value("note", "");
    if (progress)
      std::fprintf(stderr, "[%d/%d] %s: done earlier, reused (%s)\n", i + 1, n, st.name.c_str(),
                   rep.note.c_str());
    return rep;
  }
  if (progress)
    std::fprintf(stderr, "[%d/%d] %s: %s ...\n", i + 1, n, st.name.c_str(), st.title.c_str());
  fs::remove(marker);
  const StageResult r = st.run(c);
  Json m{{"format", kMarkerFormat},
         {"version", 1},
         {"stage", st.name},
         {"options", opts},
         {"inputs", inputs},
         {"external_inputs", external},
         {"outputs", hashes(c.run, r.outputs, r.exclude)},
         {"exclude", r.exclude},
         {"skipped", r.skipped},
         {"note", r.note}};
  write_json(marker, m);
  rep.skipped = r.skipped;
  rep.note = r.note;
  if (progress)
    std::fprintf(stderr, "[%d/%d] %s: %s%s\n", i + 1, n, st.name.c_str(),
                 r.skipped ? "skipped: " : "", r.note.c_str());
  return rep;
}

Context make_context(const ReproduceOptions& options) {
  Context c;
  c.options = options;
  c.sizes = run_sizes(options.quick);
  c.run = options.run_dir;
  c.jobs = options.jobs > 0 ? options.jobs : cores();
  for (const auto& f : options.ratings)
    if (!fs::is_regular_file(f)) throw InputError(f.string(), 0, "--ratings", "no such file");
  c.eth = find_eth(options, c.source_dir);
  return c;
}

}  // namespace

const std::vector<std::string>& reproduce_stage_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& s : make_stages())
      n.push_back(s.name);
    return n;
  }();
  return names;
}

ReproduceSummary run_reproduce(const ReproduceOptions& options) {
  Context c = make_context(options);
  ensure_writable_directory(c.run);
  Progress::set_quiet(!options.progress);

  const std::vector<Stage> stages = make_stages();
  ReproduceSummary summary;
  TimingInfo timing;
  const int n = static_cast<int>(stages.size());
  Progress overall("reproduce stages", n);
  overall.set_unit_name("stages");
  for (int i = 0; i < n; ++i) {
    const Stage& st = stages[static_cast<size_t>(i)];
    const auto start = std::chrono::steady_clock::now();
    StageReport rep;
    try {
      rep = run_stage(c, st, i, n);
    } catch (const InputError& e) {
      throw InputError("stage '" + st.name + "' failed: " + e.what());
    } catch (const std::exception& e) {
      throw RuntimeError("stage '" + st.name + "' failed: " + e.what());
    }
    rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    summary.stages.push_back(rep);
    timing.stages.push_back(rep);
    overall.advance();
  }
  overall.finish();
  write_timing_report(c.run, timing);
  summary.report_index = c.at("report/index.html");
  return summary;
}

}  // namespace pdm::pipeline
