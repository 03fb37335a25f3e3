#pragma once
// Verb registration for the `pdm` command. Each verb file defines one register_* function that
// adds its subcommands (and options) to the app or to their noun; a command's summary and details
// are its section of docs/cli.md, embedded at build time. The callback parses nothing
// itself, calls one library function and prints a short summary. Errors are thrown as
// pdm::InputError (bad input) or pdm::RuntimeError and reported by main() as one line with exit
// status 1.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

namespace pdm::cli {

/// A command's text in docs/cli.md (embedded at build time): the summary line `pdm help` lists
/// and the details that `--help` prints below the options.
struct CommandHelp {
  std::string summary;
  std::string details;
};

/// The section `## pdm <path>` of docs/cli.md (path e.g. "study site"); std::logic_error when
/// it is missing or has no summary line.
CommandHelp command_help(const std::string& path);

/// Adds the subcommand `name` to `parent`, described by its section of docs/cli.md.
CLI::App* add_command(CLI::App& parent, const std::string& name);

/// Adds the noun subcommand `name` (e.g. "model"), which takes one of its verbs.
CLI::App& noun(CLI::App& app, const std::string& name);

/// A verb being declared: its subcommand, to add options to, and the value they bind to.
template <typename Options>
struct Verb {
  CLI::App* cmd;
  Options& options;
};

/// Adds the verb `name` to `parent` (add_command) with a fresh Options value for its options to
/// bind to; once the command line is parsed, CLI11 calls run(options).
template <typename Options, typename Run>
Verb<Options> add_verb(CLI::App& parent, const std::string& name, Run run) {
  auto options = std::make_shared<Options>();
  CLI::App* cmd = add_command(parent, name);
  cmd->callback([options, run] { run(*options); });
  return {cmd, *options};
}

// One line per verb file; the list in main.cpp calls them in this order. The `stimuli` and
// `study` verbs are added to that noun, which main.cpp creates; the others to the app.
void register_vehicle(CLI::App& app);            // vehicle.cpp: `vehicle`
void register_navigate(CLI::App& app);           // navigate.cpp: `navigate`
void register_stimuli(CLI::App& stimuli);        // stimuli.cpp: `stimuli design`
void register_stimuli_build(CLI::App& stimuli);  // stimuli_build.cpp: `stimuli build|merge|analyse`
void register_study(CLI::App& study);            // study.cpp: `study plan|import|labels`
void register_study_site(CLI::App& study);       // study_site.cpp: `study site`
void register_study_serve(
    CLI::App& study);                 // study_serve.cpp: `study serve|status|participants|exclude`
void register_fit(CLI::App& app);     // fit.cpp: `fit`
void register_model(CLI::App& app);   // model.cpp: `model predict|show`
void register_render(CLI::App& app);  // render.cpp: `render`
void register_simulate_raters(CLI::App& study);  // simulate_raters.cpp: `study simulate-raters`
void register_study_power(CLI::App& study);      // study_power.cpp: `study power`
void register_identify(CLI::App& app);           // identify.cpp: `identify`
void register_simulate(CLI::App& app);           // simulate.cpp: `simulate`
void register_reproduce(CLI::App& app);          // reproduce.cpp: `reproduce`
void register_cluster(CLI::App& app);            // cluster.cpp: `cluster slurm|merge-identify`
}  // namespace pdm::cli
