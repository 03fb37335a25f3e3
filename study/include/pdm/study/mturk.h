#pragma once
// MTurk batch results CSV: the reader (as downloaded, and after spreadsheet re-saves) and a
// writer that produces the file the way MTurk does. Columns and answer fields:
// docs/formats.md "MTurk answers".
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/study/responses.h"

namespace pdm::study {

/// One data row of a batch results file.
struct MturkRow {
  SlotResponse response;
  long line = 0;  ///< line where the record starts in the file (1 = header)
  long row = 0;   ///< 1-based data row number
};

struct MturkBatch {
  std::vector<MturkRow> rows;
  std::string encoding;  ///< "utf-8", "utf-8-bom" or "windows-1252" (converted to UTF-8)
};

/// Parses a batch results CSV. Handles: a UTF-8 BOM, CRLF or LF, full or minimal quoting,
/// Windows-1252/Latin-1 bytes (converted), rows shorter than the header by the trailing empty
/// Approve/Reject cells, columns in any order (found by name), an extra unnamed index column,
/// `{}` for empty answers, answers packed as JSON in `Answer.taskAnswers`. Empty rating cells
/// are kept as missing (the assignment is then flagged incomplete by the importer). Throws
/// InputError "<file>:<line>: <column>: <what was expected> (row <n>)" for anything else: a
/// truncated or non-CSV file, a missing column, a rating outside 1..5, a bad status or date.
MturkBatch parse_mturk_batch_results(std::string_view bytes, std::string_view source);

/// Settings of the HIT-level columns the writer fills in (not read back by the importer).
struct MturkBatchOptions {
  std::string title = "Rate how pedestrians in short videos come across";
  /// "" = "Watch <n> short crowd videos and rate the highlighted pedestrian." (n per row).
  std::string description;
  std::string keywords = "video, rating, pedestrians, survey";
  std::string reward = "$0.50";
  std::int64_t creation_time_utc_s = 1583215737;  ///< Tue Mar 03 06:08:57 UTC 2020
  long batch_id = 1;
  std::string hit_type_id;            ///< "" = "3PDMTYPE<batch_id>"
  long original_hit_template_id = 0;  ///< > 0: added to RequesterAnnotation, as the site does
  std::string approval_rate = "100% (1/1)";  ///< the three *ApprovalRate cells
};

/// Makes answers that were never on MTurk (a synthetic rater panel) look like a real batch
/// download, drawn from `seed` alone: a 30-character HITTypeId, BatchId and
/// OriginalHitTemplateId in `options`; per row a 30-character HITId and, when empty,
/// AssignmentId; an AcceptTime 5 min to 5 days after creation and SubmitTime = AcceptTime +
/// work time (600 s when unset); approval rates "0% (0/0)" (new workers). With the default
/// creation time, AutoApprovalTime and Expiration fall after the US DST change of Mar 08 2020,
/// so rows mix PST and PDT as real batches do. Same responses and seed => same cells.
void make_synthetic_batch(std::span<SlotResponse> responses, MturkBatchOptions& options,
                          std::uint64_t seed);

/// The batch results text: MTurk's 27 fixed columns, Input.slot, Input.scenario, Input.videos,
/// the Answer.* columns (docs/formats.md) sorted in byte order, Approve, Reject; every field
/// quoted, CRLF between records and none after the last, data rows without the two empty
/// Approve/Reject cells. Missing values are written as empty cells. parse_mturk_batch_results
/// reads the text back to the same responses (docs/formats.md "MTurk answers").
std::string format_mturk_batch_results(std::span<const SlotResponse> responses,
                                       const MturkBatchOptions& options = {});
/// Writes format_mturk_batch_results(...) atomically to `path`.
void write_mturk_batch_results(const std::filesystem::path& path,
                               std::span<const SlotResponse> responses,
                               const MturkBatchOptions& options = {});

/// "Mon Mar 02 22:08:57 PST 2020" (US Pacific, PST/PDT by the US rules since 2007) <-> Unix s.
/// Also reads the zones UTC and GMT. nullopt when the text is not in that form.
std::optional<std::int64_t> parse_mturk_time(std::string_view text);
std::string format_mturk_time(std::int64_t utc_s);

}  // namespace pdm::study
