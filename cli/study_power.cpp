// `pdm study power`: how many participants a study needs, by simulation with the synthetic rater
// panel; pipeline/study_power.h does the work (power.csv, the report, the target counts).
#include "pdm/pipeline/study_power.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "options.h"
#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/regression/fit.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

std::string counts_text(const std::vector<int>& counts) {
  std::vector<std::string> items;
  for (int c : counts)
    items.push_back(std::to_string(c));
  return comma_list(items);
}

struct PowerArgs {
  pipeline::StudyPowerJob job;
  std::string participants = counts_text(regression::PowerOptions{}.participants);
  std::string videos = counts_text(regression::PowerOptions{}.videos_per_scenario);
  std::string model = "ols";
  std::string form = "no_intercept";
  int jobs = 0;
  std::vector<std::string> targets;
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

pipeline::PowerTarget parse_target(const std::string& text, const std::vector<std::string>& keys) {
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

void parse_power_args(PowerArgs& a) {
  auto& o = a.job.options;
  o.participants = parse_counts(a.participants, "--participants");
  o.videos_per_scenario = parse_counts(a.videos, "--videos-per-scenario");
  o.truth = regression::load_model(a.job.truth_name);
  if (a.model != "ols" && a.model != "mixed")
    throw InputError("", 0, "--model", "expected ols|mixed, got '" + a.model + "'");
  o.model = a.model == "ols" ? regression::PowerModel::ols : regression::PowerModel::mixed;
  const auto form = regression::parse_form(a.form);
  if (form == regression::FitForm::ridge)
    throw InputError("", 0, "--form", "expected no_intercept|intercept");
  o.intercept = form == regression::FitForm::intercept;
  o.threads =
      a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const auto keys = regression::coefficient_keys(o.intercept);
  for (const auto& t : a.targets)
    a.job.targets.push_back(parse_target(t, keys));
  a.job.progress = !a.quiet;
}

void print_power(const pipeline::StudyPowerSummary& s, const std::filesystem::path& out) {
  const auto& r = s.result;
  std::printf("%12s %6s", "participants", "videos");
  for (const auto& k : r.keys)
    std::printf(" %16s", k.c_str());
  std::printf(" %10s\n", "LOOCV MAE");
  for (const auto& c : r.cells) {
    std::printf("%12d %6d", c.participants, 4 * c.videos_per_scenario);
    for (double w : c.mean_width)
      std::printf(" %16s", format_fixed(w, 4).c_str());
    std::printf(" %10s\n", format_fixed(c.mean_loocv_mae, 4).c_str());
  }
  for (const auto& line : s.target_lines)
    std::printf("%s\n", line.c_str());
  std::printf("wrote power.csv and %zu report files to %s\n", s.report_files.size(), out.c_str());
}

void run_power(PowerArgs& a) {
  parse_power_args(a);
  print_power(pipeline::run_study_power(a.job), a.job.out);
}

}  // namespace

void register_study_power(CLI::App& study) {
  auto [cmd, a] = add_verb<PowerArgs>(study, "power", run_power);
  cmd->add_option("--participants", a.participants, "participant counts (comma-separated)")
      ->capture_default_str();
  cmd->add_option("--videos-per-scenario", a.videos, "videos per scenario (comma-separated)")
      ->capture_default_str();
  cmd->add_option("--per-participant", a.job.options.per_participant,
                  "question videos per participant")
      ->capture_default_str()
      ->check(CLI::Range(1, 99));
  cmd->add_option("--studies", a.job.options.studies, "simulated studies per grid cell")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--truth", a.job.truth_name, "truth model: paper or a model.json")
      ->capture_default_str();
  cmd->add_option("--model", a.model, "ols (the paper's fit) | mixed (LMM; much slower)")
      ->capture_default_str();
  cmd->add_option("--form", a.form, "no_intercept | intercept")->capture_default_str();
  add_rater_panel_options(cmd, a.job.options.raters);
  cmd->add_option("--seed", a.job.options.seed, "seed of the simulated studies")
      ->capture_default_str();
  cmd->add_option("--jobs", a.jobs, "worker threads (0 = cores; results do not depend on it)")
      ->capture_default_str();
  cmd->add_option("--target", a.targets,
                  "KEY=WIDTH, e.g. planning_horizon=0.1: print the smallest participant count "
                  "whose expected 95 % interval width is at most WIDTH (repeatable)");
  cmd->add_option("-o,--out", a.job.out, "output folder (power.csv, power.md/html, figures/)")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", a.quiet, "no progress output");
}

}  // namespace pdm::cli
