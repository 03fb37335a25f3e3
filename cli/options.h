#pragma once
// Option parsing shared by several verbs: values of the form AxB (frame sizes, shards) and the
// text of a settings struct's default, so that a default is written only in its settings struct.
#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

#include "pdm/regression/panel.h"
#include "pdm/renderer/scene.h"

namespace pdm::cli {

/// "AxB" (or "A/B", with `separator`) as two integers in 1..100000; InputError naming `field`
/// and `expected` otherwise.
std::pair<int, int> parse_pair(const std::string& text, char separator, const std::string& field,
                               const std::string& expected);

/// "WIDTHxHEIGHT" with even sizes up to 8192 into `settings`; InputError naming `field`.
void parse_frame_size(const std::string& text, const std::string& field,
                      renderer::RenderSettings& settings);

/// "WIDTHxHEIGHT" of `settings` (the text of the --size default).
std::string frame_size_text(const renderer::RenderSettings& settings);

/// The options of a stimulus render (frame size, character, anti-aliasing, x264 encoding),
/// defaults from renderer::RenderSettings.
struct RenderFlags {
  std::string size = frame_size_text(renderer::RenderSettings{});
  std::string character;
  bool no_aa = false;
  int crf = renderer::RenderSettings{}.crf;
  std::string preset = renderer::RenderSettings{}.preset;

  /// Into `settings`: the parsed --size (InputError naming --size), MSAA off with --no-aa, the
  /// character and the encoder settings.
  void apply_to(renderer::RenderSettings& settings) const;
};
/// --size, --character, --no-aa, --crf and --preset of `cmd`, bound to `flags`.
void add_render_options(CLI::App* cmd, RenderFlags& flags);

/// SET: the stimulus set folder holding manifest.json (required).
void add_set_argument(CLI::App* cmd, std::string& set);
/// --plan: the study plan CSV written by `pdm study plan` (required).
void add_plan_option(CLI::App* cmd, std::string& plan);
/// --db: the study database (its default is the field's value).
void add_database_option(CLI::App* cmd, std::string& db);
/// --scenario-dir: a folder of <scenario>.toml files to read instead of the built-in study ones.
void add_scenario_dir_option(CLI::App* cmd, std::string& dir);

/// The rater panel's options (--careless, --video-sd, --leniency-sd, --concentration) as one
/// group of `cmd`, bound to `raters` (defaults: its fields' initial values).
void add_rater_panel_options(CLI::App* cmd, regression::RaterModel& raters);

/// The items joined by commas (the text of a list option's default).
std::string comma_list(const std::vector<std::string>& items);

}  // namespace pdm::cli
