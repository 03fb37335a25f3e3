// pdm: the pdmkit command. `pdm help` lists the verbs; every verb has --help.
#include <cstdio>
#include <exception>

#include "pdm/common/error.h"
#include "pdm/common/version.h"
#include "verbs.h"

namespace pdm::cli {

namespace {

void register_all(CLI::App& app) {
  // Verb registrations (one per verb file), in pipeline order: simulate, stimuli, study, model,
  // runtime. `pdm --help` lists them in this order.
  register_reproduce(app);
  register_simulate(app);
  CLI::App& stimuli = noun(app, "stimuli");
  register_stimuli(stimuli);
  register_stimuli_build(stimuli);
  register_render(app);
  CLI::App& study = noun(app, "study");
  register_study(study);
  register_study_site(study);
  register_study_serve(study);
  register_simulate_raters(study);
  register_study_power(study);
  register_fit(app);
  register_model(app);
  register_identify(app);
  register_navigate(app);
  register_vehicle(app);
  register_cluster(app);
}

}  // namespace

/// Builds the command line, runs the chosen verb and maps errors to exit codes: 2 for usage
/// errors, 1 for input and runtime errors.
int run(int argc, char** argv) {
  CLI::App app{
      "pdmkit: pedestrian dominance modelling — crowd simulation, stimulus videos, "
      "perception studies, the Pedestrian Dominance Model, and its runtime",
      "pdm"};
  app.set_version_flag("--version", std::string("pdm ") + std::string(pdm::version()));
  app.require_subcommand(1);
  app.fallthrough(false);
  add_command(app, "help")->callback([&app] { std::fputs(app.help().c_str(), stdout); });
  register_all(app);
  return report_errors("pdm", [&] {
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      // CLI11 prints usage errors (and --help/--version) itself; usage errors exit 2.
      const int code = app.exit(e);
      return code == 0 ? 0 : 2;
    }
    return 0;
  });
}

}  // namespace pdm::cli

int main(int argc, char** argv) {
  // Building the command line can throw too (allocation, CLI11's construction errors), and an
  // exception must not leave main.
  try {
    return pdm::cli::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pdm: error: %s\n", e.what());
  } catch (...) {
    std::fputs("pdm: error: unknown exception\n", stderr);
  }
  return 1;
}
