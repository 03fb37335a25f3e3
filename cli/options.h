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

/// The rater panel's options (--careless, --video-sd, --leniency-sd, --concentration) as one
/// group of `cmd`, bound to `raters` (defaults: its fields' initial values).
void add_rater_panel_options(CLI::App* cmd, regression::RaterModel& raters);

/// The items joined by commas (the text of a list option's default).
std::string comma_list(const std::vector<std::string>& items);

}  // namespace pdm::cli
