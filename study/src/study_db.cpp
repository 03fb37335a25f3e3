#include "study_db.h"

#include "pdm/common/error.h"

namespace pdm::study::detail {

namespace {

// Schema 1 lacked the viewing columns, the platform's study/session ids, the server's sessions
// and manual exclusions. kSchema's CREATE ... IF NOT EXISTS adds the new tables; this adds the
// new columns to the two tables schema 1 already had.
void upgrade_from_v1(Db& db) {
  Transaction t(db);
  for (const char* column : {"study_id TEXT", "session_id TEXT"})
    db.exec(std::string("ALTER TABLE assignments ADD COLUMN ") + column);
  for (const char* column : {"plays_ended INTEGER", "time_on_screen_ms INTEGER",
                             "response_time_ms INTEGER", "seeks INTEGER", "duration_ms INTEGER"})
    db.exec(std::string("ALTER TABLE positions ADD COLUMN ") + column);
  Stmt put(db, "UPDATE meta SET value = ?1 WHERE key = 'schema_version'");
  put.bind(1, std::to_string(kStudyDbSchemaVersion)).run();
  t.commit();
}

const char* const kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS stimuli (
  id TEXT PRIMARY KEY, scenario TEXT NOT NULL, role TEXT NOT NULL, crowd_seed INTEGER NOT NULL,
  scenario_sha256 TEXT NOT NULL, neighbor_dist REAL NOT NULL, max_neighbors REAL NOT NULL,
  planning_horizon REAL NOT NULL, radius REAL NOT NULL, pref_speed REAL NOT NULL,
  x1 REAL NOT NULL, x2 REAL NOT NULL, x3 REAL NOT NULL, x4 REAL NOT NULL, x5 REAL NOT NULL,
  video TEXT NOT NULL, video_sha256 TEXT, ord INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS plan_slots (
  slot INTEGER PRIMARY KEY, scenario TEXT NOT NULL, videos TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS import_files (
  id INTEGER PRIMARY KEY, path TEXT NOT NULL, sha256 TEXT NOT NULL UNIQUE, kind TEXT NOT NULL,
  encoding TEXT NOT NULL, records INTEGER NOT NULL, assignments_added INTEGER NOT NULL,
  assignments_already_present INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS assignments (
  assignment_id TEXT PRIMARY KEY, file_id INTEGER NOT NULL REFERENCES import_files(id),
  row INTEGER NOT NULL, line INTEGER NOT NULL, source TEXT NOT NULL, participant TEXT NOT NULL,
  hit_id TEXT, status TEXT NOT NULL, slot INTEGER, scenario TEXT, expected_videos INTEGER,
  accept_time_utc INTEGER, submit_time_utc INTEGER, work_time_s INTEGER,
  attention_passed INTEGER, attention_response TEXT, age TEXT, gender TEXT,
  requester_feedback TEXT, study_id TEXT, session_id TEXT);
CREATE TABLE IF NOT EXISTS positions (
  assignment_id TEXT NOT NULL REFERENCES assignments(assignment_id), position INTEGER NOT NULL,
  video TEXT, plays INTEGER, plays_ended INTEGER, time_on_screen_ms INTEGER,
  response_time_ms INTEGER, seeks INTEGER, duration_ms INTEGER,
  PRIMARY KEY (assignment_id, position));
CREATE TABLE IF NOT EXISTS responses (
  file_id INTEGER NOT NULL REFERENCES import_files(id), row INTEGER NOT NULL,
  assignment_id TEXT NOT NULL REFERENCES assignments(assignment_id), participant TEXT NOT NULL,
  slot INTEGER, video TEXT NOT NULL, position INTEGER NOT NULL, item TEXT NOT NULL,
  value INTEGER NOT NULL CHECK (value BETWEEN 1 AND 5),
  PRIMARY KEY (assignment_id, position, item));
CREATE TABLE IF NOT EXISTS exclusions (
  assignment_id TEXT NOT NULL REFERENCES assignments(assignment_id), reason TEXT NOT NULL,
  detail TEXT NOT NULL, PRIMARY KEY (assignment_id, reason));
CREATE TABLE IF NOT EXISTS manual_exclusions (
  participant TEXT PRIMARY KEY, reason TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS sessions (
  assignment_id TEXT PRIMARY KEY REFERENCES assignments(assignment_id),
  token TEXT NOT NULL UNIQUE, platform TEXT NOT NULL, participant TEXT NOT NULL,
  slot INTEGER NOT NULL, started_utc INTEGER NOT NULL, last_seen_utc INTEGER NOT NULL,
  completed_utc INTEGER, UNIQUE (platform, participant));
CREATE INDEX IF NOT EXISTS assignments_by_slot ON assignments (slot);
CREATE INDEX IF NOT EXISTS sessions_by_slot ON sessions (slot);
CREATE TABLE IF NOT EXISTS labels (
  video TEXT PRIMARY KEY, scenario TEXT NOT NULL, n_raters INTEGER NOT NULL,
  mean_submissive REAL, mean_withdrawn REAL, mean_dominant REAL, mean_confident REAL,
  d REAL, d_ci_low REAL, d_ci_high REAL, include_excluded INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS reliability (
  scope TEXT PRIMARY KEY, videos INTEGER NOT NULL, ratings INTEGER NOT NULL,
  raters INTEGER NOT NULL, cronbach_alpha REAL, icc1 REAL, icc1k REAL, k0 REAL);
)sql";

}  // namespace

void ensure_study_schema(Db& db) {
  db.exec(kSchema);
  Stmt get(db, "SELECT value FROM meta WHERE key = 'schema_version'");
  if (get.step()) {
    if (get.text(0) == "1") {
      get.reset();
      upgrade_from_v1(db);
      return;
    }
    if (get.text(0) != std::to_string(kStudyDbSchemaVersion))
      throw InputError(db.path(), 0, "schema_version",
                       "expected study database schema " + std::to_string(kStudyDbSchemaVersion) +
                           ", found " + get.text(0));
  } else {
    Stmt put(db, "INSERT INTO meta (key, value) VALUES ('schema_version', ?1)");
    put.bind(1, std::to_string(kStudyDbSchemaVersion)).run();
  }
}

}  // namespace pdm::study::detail
