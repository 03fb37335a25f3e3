#pragma once
// Cleaning and watching a study in the study database: exclusion rules over the viewing data,
// manual exclusions, the participant list for approving and paying, and progress per slot,
// scenario and video (`pdm study participants|exclude|status`, the server's admin page).
// Schema: docs/formats.md "Study database".
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pdm::study {

/// Flags computed from the viewing data of each rated video (positions without viewing data
/// are not judged). A flag excludes the assignment from labels unless --include-excluded.
struct ExclusionRules {
  /// A video is "too fast" when its time on screen is below this fraction of its duration, or
  /// below min_time_on_screen_s when the duration is unknown.
  double too_fast_fraction = 1.0;
  double min_time_on_screen_s = 3.0;
  int max_too_fast_videos = 1;   ///< flag too_fast above this many too-fast videos
  int max_unwatched_videos = 1;  ///< flag not_watched above this many videos without an `ended`
  bool straight_lining = true;   ///< flag identical answers to every item of every video
  int straight_lining_min_videos = 3;
};

/// Reads a rules file (TOML, keys as the fields above; absent keys keep their defaults). Errors
/// name the file, line and key.
ExclusionRules read_exclusion_rules(const std::filesystem::path& path);
/// Stores the rules in the database (meta `exclusion_rules`) and recomputes every flag.
void set_exclusion_rules(const std::filesystem::path& db, const ExclusionRules& rules);
/// The rules the database holds (defaults when none were stored).
ExclusionRules stored_exclusion_rules(const std::filesystem::path& db);

/// Marks every assignment of `participant` excluded (flag `excluded`, with the reason); the
/// answers stay. `reason` empty: removes the manual exclusion. Returns the assignments affected;
/// throws InputError when the database has no such participant.
int exclude_participant(const std::filesystem::path& db, const std::string& participant,
                        const std::string& reason);

struct ParticipantStatus {
  std::string participant;
  std::string platform;  ///< prolific, mturk, lab (server); mturk, prolific, local (imports)
  std::string assignment_id;
  std::string study_id;  ///< Prolific STUDY_ID, MTurk HITId
  int slot = 0;
  std::string scenario;
  /// completed, running (server session inside its timeout), abandoned (timed out), flagged
  /// (completed, with flags), incomplete (an imported assignment short of answers)
  std::string status;
  std::vector<std::string> reasons;  ///< "reason: detail" per flag
  int answered = 0, expected = 0;    ///< fully rated videos / videos of the slot
  std::optional<std::int64_t> started_utc, finished_utc;
  std::optional<std::int64_t> seconds;  ///< finished - started
};

struct VideoProgress {
  std::string video, scenario;
  int planned = 0;  ///< slots of the plan holding it
  int rated = 0;    ///< fully rated by an unflagged, completed assignment
};

struct SlotProgress {
  int slot = 0;
  std::string scenario;
  int completed = 0;  ///< unflagged completed assignments
  int running = 0;
};

struct ScenarioProgress {
  std::string scenario;
  int slots = 0, slots_completed = 0, completions = 0;
};

struct StudyProgress {
  int slots = 0, slots_completed = 0;
  int completed = 0, running = 0, abandoned = 0, flagged = 0, incomplete = 0;
  std::optional<double> median_seconds;  ///< over completed participants
  std::vector<SlotProgress> per_slot;
  std::vector<ScenarioProgress> per_scenario;
  std::vector<VideoProgress> per_video;
  std::vector<ParticipantStatus> participants;  ///< in arrival / import order
};

/// Recomputes the flags with the stored rules, then reads everything. `now_utc` and the
/// server's timeout (meta `serve_timeout_s`, 3600 s when absent) decide running vs abandoned.
StudyProgress read_progress(const std::filesystem::path& db, std::int64_t now_utc);

/// Plain-text report of `pdm study status`.
std::string format_progress(const StudyProgress& progress, bool per_slot);
/// JSON of the admin page (`/admin/status.json`).
std::string progress_json(const StudyProgress& progress);
/// HTML of the admin page (`/admin/status`), every value escaped.
std::string progress_html(const StudyProgress& progress);
/// CSV (participant,platform,study_id,assignment_id,slot,status,answered,expected,seconds,
/// reasons) for approving/paying; every cell through csv_escape.
std::string participants_csv(const StudyProgress& progress);
/// Table for the terminal.
std::string format_participants(const StudyProgress& progress);

}  // namespace pdm::study
