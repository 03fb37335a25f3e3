#include "pdm/pipeline/render.h"

#include "pdm/pipeline/stimulus_build.h"
#include "pdm/scenarios/run.h"
#include "pdm/scenarios/scenario.h"

namespace pdm::pipeline {

renderer::StimulusSummary render_scenario_stimulus(const RenderJob& job) {
  const scenarios::Scenario reference = scenarios::load_scenario(job.scenario);
  scenarios::Scenario question = reference;
  for (const auto& assignment : job.question_overrides)
    scenarios::apply_override(question, assignment);
  const renderer::Character character = job.settings.character.empty()
                                            ? renderer::Character::load_default()
                                            : renderer::Character::load(job.settings.character);

  const auto reference_run = scenarios::run_scenario(reference);
  const auto question_run = scenarios::run_scenario(question);

  const auto reference_frames = renderer::render_sequence(
      render_scene_for(reference), reference_run.trajectory, job.settings, &character);
  renderer::StimulusOptions options;
  options.character = &character;
  options.frames_dir = job.frames_dir;
  return renderer::render_stimulus(render_scene_for(question), question_run.trajectory,
                                   reference_frames, job.settings, job.out, options);
}

}  // namespace pdm::pipeline
