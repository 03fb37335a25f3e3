#pragma once
// The study database's schema (docs/formats.md "Study database") and the pieces import,
// labels, progress and the server share.
#include "pdm/study/progress.h"
#include "sqlite_db.h"

namespace pdm::study::detail {

inline constexpr int kStudyDbSchemaVersion = 2;

/// Creates the tables when absent, upgrades a schema 1 database in place (adds columns);
/// refuses a database of another schema version.
void ensure_study_schema(Db& db);

/// Recomputes every row of `exclusions` (import flags, manual exclusions, viewing rules) with
/// the stored rules. The caller holds a transaction.
void recompute_exclusions(Db& db);

/// The rules in meta `exclusion_rules` (defaults when absent) / stores them.
ExclusionRules load_exclusion_rules(Db& db);
void store_exclusion_rules(Db& db, const ExclusionRules& rules);

}  // namespace pdm::study::detail
