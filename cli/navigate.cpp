// `pdm navigate SCENARIO`: robots among the scenario's pedestrians, re-estimating the
// pedestrians' dominance online and taking complementary parameters; social-navigation metrics
// over seeded runs, and optionally CSV tables and a top-down figure.
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/navigation/crowd.h"
#include "pdm/report/navigation_figure.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

// Accepts "2", "2s" or "2.5 s".
double parse_seconds(const std::string& text, const std::string& option) {
  std::string_view v = trim(text);
  if (!v.empty() && v.back() == 's') v.remove_suffix(1);
  const auto value = parse_double(trim(v));
  if (!value || *value <= 0.0)
    throw InputError("", 0, option,
                     "expected a time in seconds > 0 (e.g. 2 or 2s), got '" + text + "'");
  return *value;
}

struct NavigateOptions {
  std::string scenario;
  navigation::CrowdSettings settings;
  std::string update_every = format_double(navigation::CrowdSettings{}.update_every_s) + "s";
  std::string out_dir;
  std::string estimator = "identify";
  double fov_deg =
      navigation::CrowdSettings{}.weighting.field_of_view_rad * 180.0 / std::numbers::pi;
};

// Runs, seeds and the observation the robots get. Defaults: the values CrowdSettings holds.
void add_run_options(CLI::App& cmd, NavigateOptions& o) {
  cmd.add_option("--robots", o.settings.robots,
                 "robots: the highlighted agent, then the agents of the group \"robots\"");
  cmd.add_option("--seeds", o.settings.seeds,
                 "seeded runs (pedestrian parameters and noise per seed)");
  cmd.add_option("--first-seed", o.settings.first_seed, "seed of the first run");
  cmd.add_option("--update-every", o.update_every, "re-estimation and re-planning period");
  cmd.add_option("--noise", o.settings.noise_m, "tracking noise sigma, m");
  cmd.add_option("--observe-every", o.settings.observe_every_s,
                 "tracking interval of the observed tracks, s")
      ->check(CLI::Range(0.01, 10.0));
  cmd.add_option("--window", o.settings.window_s, "observation window given to the estimator, s");
  cmd.add_option("--threads", o.settings.threads, "runs in parallel (results do not depend on it)");
  cmd.add_option("--estimator", o.estimator,
                 "how the robots perceive the pedestrians' dominance: identify (the runtime on "
                 "the noisy tracks), prior (the prior mean for everyone), oracle (the brute-force "
                 "posterior from the exact states, docs/identify.md)")
      ->check(CLI::IsMember({"identify", "prior", "oracle"}));
}

// How d_des is formed and followed.
void add_planning_options(CLI::App& cmd, NavigateOptions& o) {
  cmd.add_option("--smoothing", o.settings.smoothing,
                 "d_des smoothing over updates, in [0, 1]: 1 = newest only, 0 = running mean")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--distance-scale", o.settings.weighting.distance_scale_m,
                 "weight pedestrians by exp(-distance / scale) in d_des (m); 0 = all equal, as in "
                 "the paper")
      ->check(CLI::Range(0.0, 1000.0));
  cmd.add_option("--fov", o.fov_deg,
                 "field of view for d_des, degrees: pedestrians outside +-fov/2 of the heading "
                 "weigh --outside-weight; 0 = all equal, as in the paper")
      ->check(CLI::Range(0.0, 360.0));
  cmd.add_option("--outside-weight", o.settings.weighting.outside_weight,
                 "weight of pedestrians outside the field of view, in [0, 1]")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--settle", o.settings.settle_s,
                 "complementarity gaps are averaged from this time on, s (default: after the "
                 "second update)")
      ->check(CLI::Range(0.0, 3600.0));
  cmd.add_option("--guide-lookahead", o.settings.guide_lookahead_m,
                 "robots follow the straight start-goal segment by pure pursuit with this "
                 "look-ahead, m; 0 = head straight for the goal")
      ->check(CLI::Range(0.0, 100.0));
}

void print_summary(const navigation::CrowdSummary& summary,
                   const navigation::CrowdSettings& settings) {
  const auto f = [](double v, int d) { return format_fixed(v, d); };
  std::printf("scenario %s: %d runs x %d robot(s), update every %s s, noise %s m\n",
              summary.scenario.c_str(), summary.runs, summary.robots_per_run,
              format_double(settings.update_every_s).c_str(),
              format_double(settings.noise_m).c_str());
  std::printf("success rate          %s\n", f(summary.success_rate, 3).c_str());
  std::printf("collision rate        %s   (body overlap: centre distance < 2 x body radius)\n",
              f(summary.collision_rate, 3).c_str());
  std::printf("time to goal          %s s median (successful runs)\n",
              f(summary.time_to_goal_median_s, 2).c_str());
  std::printf("path length ratio     %s median\n", f(summary.path_length_ratio_median, 3).c_str());
  std::printf("min distance          %s m smallest, %s m median (centre to centre)\n",
              f(summary.min_distance_min_m, 3).c_str(),
              f(summary.min_distance_median_m, 3).c_str());
  std::printf(
      "intrusions            %s s intimate (< 0.45 m), %s s personal (< 1.2 m) per run, mean\n",
      f(summary.intimate_time_mean_s, 3).c_str(), f(summary.personal_time_mean_s, 3).c_str());
}

void print_complementarity(const navigation::CrowdSummary& summary,
                           const navigation::CrowdSettings& settings) {
  const auto f = [](double v, int d) { return format_fixed(v, d); };
  std::printf("complementarity       mean |d_robot - d_des| from t = %s s on:\n",
              format_double(settings.settle_s).c_str());
  std::printf(
      "  (a) planner         %s to the d_des it was given (%s just before each re-plan); "
      "unreachable at %d of %d updates\n",
      f(summary.gap_estimated_mean, 4).c_str(), f(summary.gap_before_update_mean, 4).c_str(),
      summary.unreachable_updates, summary.updates);
  std::printf(
      "  (b) true d_des      %s (worst run %s); signed bias of d_des(est) - d_des(true) "
      "%s\n",
      f(summary.gap_true_mean, 4).c_str(), f(summary.gap_true_max, 4).c_str(),
      f(summary.bias_true_mean, 4).c_str());
  std::printf("  (c) perceived       %s = |identify(robot's own track) - d_robot|\n",
              f(summary.gap_perceived_mean, 4).c_str());
  std::printf("estimator             per pedestrian d_est - d_true: %s mean, %s mean absolute\n",
              f(summary.pedestrian_error_mean, 4).c_str(),
              f(summary.pedestrian_abs_error_mean, 4).c_str());
}

void write_outputs(const navigation::CrowdSummary& summary, const std::string& out_dir) {
  const std::filesystem::path dir = out_dir;
  ensure_writable_directory(dir);
  write_file_atomic(dir / "runs.csv", navigation::crowd_runs_csv(summary));
  write_file_atomic(dir / "complementarity.csv", navigation::crowd_complementarity_csv(summary));
  report::write_crowd_figure(summary, dir / "figure");
  std::printf("wrote %s/{runs.csv,complementarity.csv,figure.png,figure.svg}\n", out_dir.c_str());
}

void run_navigate(NavigateOptions& opt) {
  opt.settings.update_every_s = parse_seconds(opt.update_every, "--update-every");
  opt.settings.weighting.field_of_view_rad = opt.fov_deg * std::numbers::pi / 180.0;
  const auto summary = navigation::run_crowd(
      opt.scenario, opt.settings, navigation::named_estimator(opt.estimator, opt.settings.noise_m));
  print_summary(summary, opt.settings);
  print_complementarity(summary, opt.settings);
  if (!opt.out_dir.empty()) write_outputs(summary, opt.out_dir);
}

}  // namespace

void register_navigate(CLI::App& app) {
  auto [cmd, opt] = add_verb<NavigateOptions>(app, "navigate", run_navigate);
  cmd->option_defaults()->always_capture_default();
  cmd->add_option("scenario", opt.scenario,
                  "scenario file (e.g. scenarios/navigation/robot_crossing.toml)")
      ->required()
      ->check(CLI::ExistingFile);
  add_run_options(*cmd, opt);
  add_planning_options(*cmd, opt);
  cmd->add_option(
      "-o,--out", opt.out_dir,
      "write runs.csv, complementarity.csv and figure.png/.svg (first run) to this folder");
}

}  // namespace pdm::cli
