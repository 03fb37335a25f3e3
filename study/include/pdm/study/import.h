#pragma once
// `pdm study import`: rating exports (MTurk batch results CSVs, the study site's JSON exports)
// into the study database (SQLite). Schema: docs/formats.md "Study database". Exclusions are
// flags (kept, reported), never deletions. Each file is imported in one transaction; a file
// already imported (same SHA-256) or an assignment already present changes nothing.
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/study/responses.h"

namespace pdm::study {

struct ImportOptions {
  std::filesystem::path db = "study.db";
  std::optional<std::filesystem::path> set;   ///< stimulus set (manifest) stored before importing
  std::optional<std::filesystem::path> plan;  ///< plan.csv stored before importing
};

struct FileImport {
  std::string path;         ///< as given (what messages and the report table show)
  std::string stored_path;  ///< as recorded: relative to the database's folder, else file name
  std::string sha256;
  std::string kind;      ///< "mturk-batch-results" or "site-export"
  std::string encoding;  ///< as detected (MTurk CSVs)
  bool already_imported = false;
  int assignments_added = 0;
  int assignments_already_present = 0;  ///< same assignment id imported from another file
};

/// One flag on an assignment. Reasons: rejected, duplicate_worker, attention_failed, incomplete.
struct Exclusion {
  std::string assignment_id;
  std::string participant;
  std::string reason;
  std::string detail;
};

struct ImportReport {
  std::vector<FileImport> files;
  int assignments = 0;                   ///< in the database after the import
  int included = 0;                      ///< assignments without any flag
  std::vector<Exclusion> exclusions;     ///< every flag in the database, by assignment order
  std::map<std::string, int> by_reason;  ///< flagged assignments per reason
  bool videos_checked = false;  ///< the database held a manifest or plan to check video ids
};

/// Imports `files` in order (stores --set/--plan first). Throws InputError naming file, row
/// and column on bad input; files imported before the failing one stay imported, the failing
/// one leaves no trace.
ImportReport import_files(std::span<const std::filesystem::path> files,
                          const ImportOptions& options);

/// The table printed after an import: files, then flag counts, then the flagged assignments.
std::string format_import_report(const ImportReport& report, size_t max_flag_rows = 40);

/// Parses a study-site export (docs/formats.md "Site export"): one JSON object, or an array of
/// them. Errors name the file, the record and the JSON field.
std::vector<SlotResponse> parse_site_export(std::string_view bytes, std::string_view source);

}  // namespace pdm::study
