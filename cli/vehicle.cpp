// `pdm vehicle [SCENARIO]`: the dominance-aware vehicle at a pedestrian crossing (the paper's two
// cases), at one safety value s and as a sweep over s.
#include "pdm/navigation/vehicle.h"

#include <cstdio>
#include <string>
#include <vector>

#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/report/navigation_figure.h"
#include "verbs.h"

namespace pdm::cli {

namespace {

struct VehicleOptions {
  std::string scenario;
  navigation::PlannerSettings planner;
  std::vector<double> sweep = navigation::default_safety_sweep();
  bool no_crossing_rule = !navigation::PlannerSettings{}.crossing_rule;
  std::string csv;
  std::string figure;
};

// The planner's knobs. Defaults: the values PlannerSettings holds.
void add_planner_options(CLI::App& cmd, VehicleOptions& o) {
  cmd.add_option("--s", o.planner.safety_s, "safety variable s in [0, 1]; 0 = dominance ignored")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--sweep", o.sweep, "s values for the sweep table")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--c-ped", o.planner.c_ped, "pedestrian proximity coefficient C_ped")
      ->check(CLI::Range(0.0, 1e6));
  cmd.add_option(
         "--margin", o.planner.safety_margin_m,
         "hard safety margin, m: pedestrian centre to the vehicle body (+ stopping distance ahead)")
      ->check(CLI::Range(0.0, 10.0));
  cmd.add_flag("--no-crossing-rule", o.no_crossing_rule,
               "let the vehicle pass the stop line while a pedestrian is predicted on the road");
}

void print_report(const navigation::VehicleReport& report,
                  const navigation::PlannerSettings& planner) {
  std::printf("scenario %s: vehicle %s m/s from x = %s m, safety margin %s m, C_ped %s\n",
              report.scenario.name.c_str(),
              format_double(report.scenario.vehicle_speed_mps).c_str(),
              format_double(report.scenario.vehicle_start_x_m).c_str(),
              format_double(planner.safety_margin_m).c_str(), format_double(planner.c_ped).c_str());
  std::printf("\nat s = %s:\n%s", format_double(planner.safety_s).c_str(),
              navigation::crossing_results_table(report.chosen).c_str());
  std::printf(
      "\nsweep over s (proximity weight C_ped*e^(-s d): s > 0 LOWERS the cost of dominant "
      "pedestrians):\n%s",
      navigation::crossing_results_table(report.sweep).c_str());
}

void run_vehicle(VehicleOptions& opt) {
  opt.planner.crossing_rule = !opt.no_crossing_rule;
  const auto report = navigation::run_vehicle_report(opt.scenario, opt.planner, opt.sweep);
  print_report(report, opt.planner);
  if (!opt.csv.empty()) {
    write_file_atomic(opt.csv, navigation::crossing_results_csv(report.sweep));
    std::printf("wrote %s\n", opt.csv.c_str());
  }
  if (!opt.figure.empty()) {
    report::write_crossing_figure(report, opt.figure);
    std::printf("wrote %s.png and %s.svg\n", opt.figure.c_str(), opt.figure.c_str());
  }
}

}  // namespace

void register_vehicle(CLI::App& app) {
  auto [cmd, opt] = add_verb<VehicleOptions>(app, "vehicle", run_vehicle);
  cmd->option_defaults()->always_capture_default();
  cmd->add_option("scenario", opt.scenario,
                  "crossing file (docs/navigation.md); default: the built-in copy of "
                  "scenarios/navigation/vehicle_crossing.toml")
      ->check(CLI::ExistingFile);
  add_planner_options(*cmd, opt);
  cmd->add_option("--csv", opt.csv, "also write the sweep as CSV to this file");
  cmd->add_option("--figure", opt.figure,
                  "write the two cases at --s as a top-down figure: STEM.png and STEM.svg");
}

}  // namespace pdm::cli
