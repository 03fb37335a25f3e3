#pragma once
// The study database's schema (docs/formats.md "Study database") and the pieces import and
// labels share.
#include "sqlite_db.h"

namespace pdm::study::detail {

inline constexpr int kStudyDbSchemaVersion = 1;

/// Creates the tables when absent; refuses a database of another schema version.
void ensure_study_schema(Db& db);

}  // namespace pdm::study::detail
