#pragma once
// The study plan: who sees what. One slot per participant: one scenario and `per_participant`
// of its question videos in presentation order. Format: docs/formats.md "Study plan".
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/study/manifest.h"

namespace pdm::study {

struct PlanSlot {
  int slot = 0;                     ///< 1-based slot number
  std::string scenario;             ///< scenario id
  std::vector<std::string> videos;  ///< question video ids in presentation order
};

struct Plan {
  std::uint64_t seed = 0;
  std::vector<PlanSlot> slots;  ///< ordered by slot number (1..n)
  /// The slot with this number, or nullptr.
  const PlanSlot* find(int slot) const;
};

struct PlanOptions {
  int participants = 390;            ///< number of slots
  int per_participant = 6;           ///< question videos per slot
  std::uint64_t seed = 1;            ///< seeds block construction and presentation order
  long improve_iterations = 200000;  ///< local-search swap proposals (pair-balance polishing)
};

/// Builds a plan: slots go round-robin over the manifest's scenarios; within a scenario each
/// slot is a block of `per_participant` videos chosen least-rated-first (so every video gets
/// floor or ceil of the mean count, also for every prefix of slots), ties broken towards the
/// videos seen least often with the block's members, then a count-preserving swap search lowers
/// the variance of pair counts. Presentation order is shuffled per slot. Deterministic in seed.
Plan make_plan(const Manifest& manifest, const PlanOptions& options);

/// Balance figures of a plan.
struct PlanBalance {
  int min_ratings = 0, max_ratings = 0;  ///< ratings per question video (all scenarios)
  int min_pair = 0, max_pair = 0;        ///< co-occurrences per video pair within a scenario
  double pair_sd = 0;                    ///< standard deviation of pair counts (population)
  int videos = 0, pairs = 0;
};
PlanBalance plan_balance(const Plan& plan, const Manifest& manifest);

/// Writes plan.csv atomically (comment line with provenance, then `slot,scenario,videos`).
void write_plan(const std::filesystem::path& path, const Plan& plan);
std::string plan_csv_text(const Plan& plan);

/// Reads plan.csv; checks slots (1..n, unique), columns and per-slot duplicates.
Plan read_plan(const std::filesystem::path& path);
/// Also checks every video id is a question video of the slot's scenario in `manifest`.
Plan read_plan(const std::filesystem::path& path, const Manifest& manifest);

}  // namespace pdm::study
