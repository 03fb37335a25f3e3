#pragma once
// Synthetic studies for the rater-aware model tests: the study of `pdm reproduce --quick`
// (its committed stimulus manifest and plan, the paper's model as truth, seed 1) and freshly
// drawn ones, as joined RaterData.
#include <cstdint>
#include <filesystem>
#include <string>

#include "pdm/regression/mixed.h"
#include "pdm/regression/panel.h"

namespace pdm::regression::testing {

/// The quick reproduce run's ratings, regenerated with the panel from
/// tests/reproduce/reference/tables/manifest.json and plan.csv (the run's synthetic stage does the
/// same). `labels` receives the label of every video for a cross-check.
RaterData quick_run_study();

/// uniform_design(per_scenario) + balanced_plan(participants x per_participant) + panel.
RaterData synthetic_study(int per_scenario, int participants, int per_participant,
                          const Model& truth, const RaterModel& raters, std::uint64_t seed);

/// rater,video,x1..x5,d,submissive,withdrawn,dominant,confident (rater_models_reference.R).
void write_cells_csv(const RaterData& data, const std::filesystem::path& path);

}  // namespace pdm::regression::testing
