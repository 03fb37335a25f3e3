#pragma once
// A synthetic rater panel (regression's rater model, docs/model.md) written as an MTurk batch
// results file (study's format): what `pdm study simulate-raters` and `pdm reproduce` produce
// when no real ratings are given. Here because study and regression may not use each other
// (docs/architecture.md).
#include <cstdint>
#include <string>

#include "pdm/regression/model.h"
#include "pdm/regression/panel.h"
#include "pdm/study/manifest.h"
#include "pdm/study/plan.h"

namespace pdm::pipeline {

struct SyntheticBatch {
  regression::Panel panel;  ///< the simulated participants, one per plan slot
  std::string csv;          ///< MTurk batch results text (study::format_mturk_batch_results)
  int careless = 0;         ///< participants drawn as careless
};

/// Simulates one participant per slot of `plan` rating the question videos of `manifest` under
/// the `truth` model and `raters`, with seeded worker ids and accept/submit times. Same inputs
/// and seed => the same bytes.
SyntheticBatch synthetic_mturk_batch(const study::Manifest& manifest, const study::Plan& plan,
                                     const regression::Model& truth,
                                     const regression::RaterModel& raters, std::uint64_t seed);

}  // namespace pdm::pipeline
