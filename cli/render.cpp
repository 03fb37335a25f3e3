// `pdm render SCENARIO -o video.mp4`: simulates the reference run (scenario defaults) and the
// question run (with --set overrides of the highlighted agent) and renders the side-by-side
// stimulus (reference left, question right).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/pipeline/stimulus_build.h"
#include "pdm/renderer/video.h"
#include "pdm/scenarios/run.h"
#include "pdm/scenarios/scenario.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

struct RenderArgs {
  std::string scenario;
  std::vector<std::string> sets;
  std::string size = "960x540";
  std::string frames_dir;
  std::string character;
  bool no_aa = false;
  int crf = 20;
  std::string preset = "veryfast";
  std::string out;
};

renderer::RenderSettings settings_from(const RenderArgs& a) {
  renderer::RenderSettings s;
  const auto x = a.size.find('x');
  if (x == std::string::npos)
    throw InputError("", 0, "--size", "expected WIDTHxHEIGHT, e.g. 960x540, got '" + a.size + "'");
  const auto w = parse_int(a.size.substr(0, x)), h = parse_int(a.size.substr(x + 1));
  if (!w || !h || *w <= 0 || *h <= 0 || *w > 8192 || *h > 8192 || *w % 2 != 0 || *h % 2 != 0)
    throw InputError("", 0, "--size",
                     "expected WIDTHxHEIGHT with even sizes up to 8192, got '" + a.size + "'");
  s.width = static_cast<int>(*w);
  s.height = static_cast<int>(*h);
  s.msaa_samples = a.no_aa ? 1 : 4;
  s.crf = a.crf;
  s.preset = a.preset;
  s.character = a.character;
  return s;
}

void run_render(const RenderArgs& a) {
  const renderer::RenderSettings settings = settings_from(a);
  const scenarios::Scenario reference = scenarios::load_scenario(a.scenario);
  scenarios::Scenario question = reference;
  for (const auto& assignment : a.sets)
    scenarios::apply_override(question, assignment);
  const renderer::Character character = settings.character.empty()
                                            ? renderer::Character::load_default()
                                            : renderer::Character::load(settings.character);
  const auto reference_run = scenarios::run_scenario(reference);
  const auto question_run = scenarios::run_scenario(question);
  const auto reference_frames = renderer::render_sequence(
      pipeline::render_scene_for(reference), reference_run.trajectory, settings, &character);
  renderer::StimulusOptions options;
  options.character = &character;
  if (!a.frames_dir.empty()) options.frames_dir = a.frames_dir;
  const auto summary =
      renderer::render_stimulus(pipeline::render_scene_for(question), question_run.trajectory,
                                reference_frames, settings, a.out, options);
  std::printf("rendered %s: %zu frames (%.2f s) at %dx%d, reference left, question right\n",
              a.out.c_str(), summary.frame_count, summary.duration_s, summary.width,
              summary.height);
}

}  // namespace

void register_render(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand(
      "render", "simulate a scenario's reference and question runs and render the stimulus MP4");
  cmd->add_option("scenario", args->scenario, "scenario file (.toml)")->required();
  cmd->add_option("--set", args->sets,
                  "override for the question run, e.g. highlighted.pref_speed=2.0 (repeatable)");
  cmd->add_option("--size", args->size, "size of each half, WIDTHxHEIGHT (even numbers)")
      ->capture_default_str();
  cmd->add_option("--frames", args->frames_dir, "also write every composite frame as PNG here");
  cmd->add_option("--character", args->character,
                  "character model (glTF/GLB/FBX); default: the project's own");
  cmd->add_flag("--no-aa", args->no_aa, "turn off 4x multisample anti-aliasing");
  cmd->add_option("--crf", args->crf, "x264 constant rate factor")
      ->capture_default_str()
      ->check(CLI::Range(0, 51));
  cmd->add_option("--preset", args->preset, "x264 preset")->capture_default_str();
  cmd->add_option("-o,--out", args->out, "output MP4")->required();
  cmd->callback([args] { run_render(*args); });
}

}  // namespace pdm::cli
