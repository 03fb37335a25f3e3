// `pdm render SCENARIO -o video.mp4`: simulates the reference run (scenario defaults) and the
// question run (with --set overrides of the highlighted agent) and renders the side-by-side
// stimulus (reference left, question right); pipeline/render.h does the work.
#include "pdm/pipeline/render.h"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "options.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

struct RenderArgs {
  pipeline::RenderJob job;
  RenderFlags render;
  std::string frames_dir;
};

void run_render(RenderArgs& a) {
  a.render.apply_to(a.job.settings);
  if (!a.frames_dir.empty()) a.job.frames_dir = a.frames_dir;
  const auto summary = pipeline::render_scenario_stimulus(a.job);
  std::printf("rendered %s: %zu frames (%.2f s) at %dx%d, reference left, question right\n",
              a.job.out.c_str(), summary.frame_count, summary.duration_s, summary.width,
              summary.height);
}

}  // namespace

void register_render(CLI::App& app) {
  auto [cmd, args] = add_verb<RenderArgs>(app, "render", run_render);
  auto& job = args.job;
  cmd->add_option("scenario", job.scenario, "scenario file (.toml)")->required();
  cmd->add_option("--set", job.question_overrides,
                  "override for the question run, e.g. highlighted.pref_speed=2.0 (repeatable)");
  add_render_options(cmd, args.render);
  cmd->add_option("--frames", args.frames_dir, "also write every composite frame as PNG here");
  cmd->add_option("-o,--out", job.out, "output MP4")->required();
}

}  // namespace pdm::cli
