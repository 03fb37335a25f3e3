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

void register_vehicle(CLI::App& app) {
  struct Options {
    std::string scenario;
    navigation::PlannerSettings planner;
    std::vector<double> sweep{0.0, 0.25, 0.5, 0.75, 1.0};
    bool no_crossing_rule = false;
    std::string csv;
    std::string figure;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "vehicle",
      "autonomous vehicle at a pedestrian crossing: AutonoVi-style sampling planner with the "
      "dominance-aware proximity cost C_ped*exp(-s*d_i - |p_i - p_v|); runs the dominant and the "
      "submissive crossing cases and a sweep over s");
  cmd->add_option("scenario", opt->scenario,
                  "crossing file (docs/navigation.md); default: the built-in copy of "
                  "scenarios/navigation/vehicle_crossing.toml")
      ->check(CLI::ExistingFile);
  cmd->add_option("--s", opt->planner.safety_s,
                  "safety variable s in [0, 1]; 0 = dominance ignored")
      ->default_val(0.5)
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--sweep", opt->sweep, "s values for the sweep table")
      ->delimiter(',')
      ->default_str("0,0.25,0.5,0.75,1")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--c-ped", opt->planner.c_ped, "pedestrian proximity coefficient C_ped")
      ->default_val(5.0)
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option(
         "--margin", opt->planner.safety_margin_m,
         "hard safety margin, m: pedestrian centre to the vehicle body (+ stopping distance ahead)")
      ->default_val(1.0)
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_flag("--no-crossing-rule", opt->no_crossing_rule,
                "let the vehicle pass the stop line while a pedestrian is predicted on the road");
  cmd->add_option("--csv", opt->csv, "also write the sweep as CSV to this file");
  cmd->add_option("--figure", opt->figure,
                  "write the two cases at --s as a top-down figure: STEM.png and STEM.svg");
  cmd->callback([opt] {
    opt->planner.crossing_rule = !opt->no_crossing_rule;
    const auto report = navigation::run_vehicle_report(opt->scenario, opt->planner, opt->sweep);
    std::printf("scenario %s: vehicle %s m/s from x = %s m, safety margin %s m, C_ped %s\n",
                report.scenario.name.c_str(),
                format_double(report.scenario.vehicle_speed_mps).c_str(),
                format_double(report.scenario.vehicle_start_x_m).c_str(),
                format_double(opt->planner.safety_margin_m).c_str(),
                format_double(opt->planner.c_ped).c_str());
    std::printf("\nat s = %s:\n%s", format_double(opt->planner.safety_s).c_str(),
                navigation::crossing_results_table(report.chosen).c_str());
    std::printf(
        "\nsweep over s (proximity weight C_ped*e^(-s d): s > 0 LOWERS the cost of dominant "
        "pedestrians):\n%s",
        navigation::crossing_results_table(report.sweep).c_str());
    if (!opt->csv.empty()) {
      write_file_atomic(opt->csv, navigation::crossing_results_csv(report.sweep));
      std::printf("wrote %s\n", opt->csv.c_str());
    }
    if (!opt->figure.empty()) {
      report::write_crossing_figure(report, opt->figure);
      std::printf("wrote %s.png and %s.svg\n", opt->figure.c_str(), opt->figure.c_str());
    }
  });
}

}  // namespace pdm::cli
