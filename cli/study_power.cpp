// `pdm study power`: how many participants a study needs, by simulation with the synthetic rater
// panel (regression/power.h): a table, a figure and, for a target interval width, the smallest
// participant count that reaches it.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/progress.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"
#include "pdm/regression/power.h"
#include "pdm/report/report.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

struct PowerArgs {
  std::string participants = "50,100,150,200,250,300,390,500";
  std::string videos = "12";
  int per_participant = 6;
  int studies = 100;
  std::string truth = "paper";
  std::string model = "ols";
  std::string form = "no_intercept";
  regression::RaterModel raters;
  std::uint64_t seed = 1;
  int jobs = 0;
  std::vector<std::string> targets;
  std::string out = "power";
  bool quiet = false;
};

std::vector<int> parse_counts(const std::string& text, const std::string& option) {
  std::vector<int> out;
  for (auto field : split(text, ',')) {
    const auto v = parse_int(trim(field));
    if (!v || *v < 1 || *v > 1000000)
      throw InputError(
          "", 0, option,
          "expected a comma-separated list of counts >= 1, got '" + std::string(field) + "'");
    out.push_back(static_cast<int>(*v));
  }
  return out;
}

struct Target {
  std::string key;
  double width = 0;
};

Target parse_target(const std::string& text, const std::vector<std::string>& keys) {
  const auto eq = text.find('=');
  const std::string key = text.substr(0, eq);
  double width = 0;  // stays 0 (refused below) when the value is missing or not a number
  if (eq != std::string::npos)
    if (const auto value = parse_double(text.substr(eq + 1))) width = *value;
  if (std::find(keys.begin(), keys.end(), key) == keys.end() || !(width > 0))
    throw InputError("", 0, "--target",
                     "expected KEY=WIDTH with a coefficient key (neighbor_dist, max_neighbors, "
                     "planning_horizon, radius, pref_speed, intercept with --form intercept) and a "
                     "width > 0, got '" +
                         text + "'");
  return {key, width};
}

std::string power_csv(const regression::PowerResult& r, const PowerArgs& a) {
  std::string out = "# pdmkit study-power format_version=1 tool=pdm ";
  out.append(version()).append(" seed=").append(std::to_string(a.seed));
  out.append(" studies=").append(std::to_string(a.studies)).append(" model=").append(a.model);
  out.append("\nparticipants,videos_per_scenario");
  for (const auto& k : r.keys)
    out.append(",width_").append(k).append(",width_sd_").append(k);
  out.append(",loocv_mae,loocv_mae_sd\n");
  for (const auto& c : r.cells) {
    out.append(std::to_string(c.participants)).append(",");
    out.append(std::to_string(c.videos_per_scenario));
    for (size_t k = 0; k < r.keys.size(); ++k)
      out.append(",")
          .append(format_double(c.mean_width[k]))
          .append(",")
          .append(format_double(c.sd_width[k]));
    out.append(",").append(format_double(c.mean_loocv_mae)).append(",");
    out.append(format_double(c.sd_loocv_mae)).append("\n");
  }
  return out;
}

report::Figure width_figure(const regression::PowerResult& r, const std::vector<Target>& targets) {
  report::Chart chart;
  chart.x_label = "participants (6 videos each)";
  chart.y_label = "expected 95 % interval width (dominance per normalised unit)";
  size_t colour = 0;
  for (size_t k = 0; k < r.keys.size(); ++k) {
    for (int v : {r.cells.front().videos_per_scenario}) {
      report::Series sim{r.keys[k] + " (simulated)", report::SeriesKind::points, {}, {}, {}, {},
                         report::palette(colour)};
      report::Series fit{"", report::SeriesKind::line, {}, {}, {}, {}, report::palette(colour)};
      for (const auto& c : r.cells)
        if (c.videos_per_scenario == v) {
          sim.x.push_back(c.participants);
          sim.y.push_back(c.mean_width[k]);
        }
      const auto& curve = r.curve(r.keys[k], v);
      const double lo = sim.x.front(), hi = sim.x.back();
      for (int i = 0; i <= 40; ++i) {
        const double n = lo + (hi - lo) * i / 40.0;
        fit.x.push_back(n);
        fit.y.push_back(curve.predict(n));
      }
      chart.series.push_back(sim);
      chart.series.push_back(fit);
      ++colour;
    }
  }
  for (const auto& t : targets)
    chart.reference_lines.push_back({0, t.width, "target " + t.key});
  chart.y_min = 0;
  return {"power_widths",
          "Expected width of the 95 % interval of each coefficient (points: mean over the "
          "simulated studies of each participant count; lines: the fitted curve w² = a + b / "
          "participants) against the number of participants, for the first videos-per-scenario "
          "value of the grid. Dashed: the --target widths.",
          chart};
}

void run_power(const PowerArgs& a) {
  regression::PowerOptions o;
  o.participants = parse_counts(a.participants, "--participants");
  o.videos_per_scenario = parse_counts(a.videos, "--videos-per-scenario");
  o.per_participant = a.per_participant;
  o.studies = a.studies;
  o.truth = regression::load_model(a.truth);
  o.raters = a.raters;
  if (a.model != "ols" && a.model != "mixed")
    throw InputError("", 0, "--model", "expected ols|mixed, got '" + a.model + "'");
  o.model = a.model == "ols" ? regression::PowerModel::ols : regression::PowerModel::mixed;
  const auto form = regression::parse_form(a.form);
  if (form == regression::FitForm::ridge)
    throw InputError("", 0, "--form", "expected no_intercept|intercept");
  o.intercept = form == regression::FitForm::intercept;
  o.seed = a.seed;
  o.threads =
      a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<Target> targets;
  const auto keys =
      o.intercept ? std::vector<std::string>{"intercept"} : std::vector<std::string>{};
  std::vector<std::string> all_keys = keys;
  for (const auto& info : kMotionParameters)
    all_keys.emplace_back(info.key);
  for (const auto& t : a.targets)
    targets.push_back(parse_target(t, all_keys));
  ensure_writable_directory(a.out);
  Progress::set_quiet(a.quiet);
  Progress progress(
      "simulated studies",
      static_cast<long>(o.participants.size() * o.videos_per_scenario.size()) * o.studies);
  const auto r = regression::study_power(o, [&] { progress.advance(); });
  progress.finish();

  const std::filesystem::path out(a.out);
  write_file_atomic(out / "power.csv", power_csv(r, a));
  report::Document doc;
  doc.title = "Study size: expected precision by simulation";
  report::Table t{{"participants", "videos/scenario"}, {}, {}};
  for (const auto& k : r.keys)
    t.header.push_back("width " + k);
  t.header.emplace_back("LOOCV MAE");
  std::printf("%12s %6s", "participants", "videos");
  for (const auto& k : r.keys)
    std::printf(" %16s", k.c_str());
  std::printf(" %10s\n", "LOOCV MAE");
  for (const auto& c : r.cells) {
    std::vector<std::string> row{std::to_string(c.participants),
                                 std::to_string(c.videos_per_scenario)};
    std::printf("%12d %6d", c.participants, 4 * c.videos_per_scenario);
    for (double w : c.mean_width) {
      row.push_back(format_fixed(w, 4));
      std::printf(" %16s", format_fixed(w, 4).c_str());
    }
    row.push_back(format_fixed(c.mean_loocv_mae, 4));
    std::printf(" %10s\n", format_fixed(c.mean_loocv_mae, 4).c_str());
    t.rows.push_back(row);
  }
  t.right_align.assign(t.header.size(), true);
  doc.paragraph(std::to_string(a.studies) +
                " simulated studies per row (synthetic rater panel, "
                "truth " +
                a.truth + ", seed " + std::to_string(a.seed) + ", model " + a.model +
                "): mean width of the 95 % interval of each coefficient and mean LOOCV MAE.");
  doc.table(t);
  doc.figure(width_figure(r, targets));
  for (const auto& target : targets)
    for (int v : o.videos_per_scenario) {
      const auto& curve = r.curve(target.key, v);
      const auto n = curve.participants_for(target.width);
      std::string line = target.key + " width <= " + format_double(target.width) + " with " +
                         std::to_string(4 * v) + " videos: ";
      line += n ? std::to_string(*n) + " participants"
                : "not reachable by participants alone (limit " +
                      format_fixed(std::sqrt(std::max(0.0, curve.a)), 4) +
                      " from video-level variation): add videos";
      std::printf("%s\n", line.c_str());
      doc.paragraph(line + " (curve w² = " + format_double(curve.a) + " + " +
                    format_double(curve.b) + " / participants).");
    }
  const auto files = report::write_report(doc, out, "power");
  std::printf("wrote power.csv and %zu report files to %s\n", files.size(), a.out.c_str());
}

}  // namespace

void register_study_power(CLI::App& app) {
  CLI::App& study = noun(app, "study", "the perception study: plan, site, imports, labels");
  auto a = std::make_shared<PowerArgs>();
  auto* cmd = study.add_subcommand(
      "power", "plan a study's size: expected interval widths and LOOCV MAE by simulation");
  cmd->add_option("--participants", a->participants, "participant counts (comma-separated)")
      ->capture_default_str();
  cmd->add_option("--videos-per-scenario", a->videos, "videos per scenario (comma-separated)")
      ->capture_default_str();
  cmd->add_option("--per-participant", a->per_participant, "question videos per participant")
      ->capture_default_str()
      ->check(CLI::Range(1, 99));
  cmd->add_option("--studies", a->studies, "simulated studies per grid cell")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--truth", a->truth, "truth model: paper or a model.json")->capture_default_str();
  cmd->add_option("--model", a->model, "ols (the paper's fit) | mixed (LMM; much slower)")
      ->capture_default_str();
  cmd->add_option("--form", a->form, "no_intercept | intercept")->capture_default_str();
  cmd->add_option("--video-sd", a->raters.video_sd, "panel: per-video effect sd")
      ->capture_default_str();
  cmd->add_option("--leniency-sd", a->raters.leniency_sd, "panel: rater leniency sd")
      ->capture_default_str();
  cmd->add_option("--concentration", a->raters.concentration, "panel: Beta concentration")
      ->capture_default_str();
  cmd->add_option("--careless", a->raters.careless_share, "panel: share of careless raters")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "seed of the simulated studies")->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "worker threads (0 = cores; results do not depend on it)")
      ->capture_default_str();
  cmd->add_option("--target", a->targets,
                  "KEY=WIDTH, e.g. planning_horizon=0.1: print the smallest participant count "
                  "whose expected 95 % interval width is at most WIDTH (repeatable)");
  cmd->add_option("-o,--out", a->out, "output folder (power.csv, power.md/html, figures/)")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", a->quiet, "no progress output");
  cmd->callback([a] { run_power(*a); });
}

}  // namespace pdm::cli
