// Cleaning a study from the database alone: viewing data from the server and from site
// exports, the default exclusion rules (a session that skips through the videos), a rules
// file, manual exclusion, the participant list, imports in any order, and formula-like ids
// through import -> labels --ratings.
#include <gtest/gtest.h>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/study/labels.h"
#include "pdm/study/mturk.h"
#include "pdm/study/progress.h"
#include "server_fixtures.h"

namespace pdm::study {
namespace {

namespace fs = std::filesystem;
using test::answer_body;
using test::complete_body;
using test::count;
using test::Json;
using test::post;
using test::prolific_join;

constexpr std::int64_t kNow = 2000000000;

// One server session; `edit` changes each answer before it is sent.
void session(StudyService& s, const test::ServerStudy& st, int n,
             const std::function<void(Json&)>& edit) {
  const Json j = Json::parse(s.handle(post("/api/session", prolific_join(n))).body);
  for (int pos = 1; pos <= 6; ++pos) {
    Json a = answer_body(j["token"], pos, st.video(j["slot"], pos));
    edit(a);
    ASSERT_EQ(s.handle(post("/api/answer", a)).status, 200);
  }
  ASSERT_EQ(s.handle(post("/api/complete", complete_body(j["token"]))).status, 200);
}

const ParticipantStatus& find(const StudyProgress& p, const std::string& id) {
  for (const auto& x : p.participants)
    if (x.participant == id) return x;
  throw std::runtime_error("no participant " + id);
}

// Acceptance (issue 17): a session that skips through the videos (each answered in ~2 s,
// the video seeked to its end so `ended` fires) is flagged by the default rules from the
// database alone, and the participant list gives the reason.
TEST(StudyRules, SkipThroughSessionIsFlaggedByTheDefaultRules) {
  test::ServerStudy st;
  {
    StudyService s(st.options());
    session(s, st, 1, [](Json&) {});  // careful
    session(s, st, 2, [](Json& a) {   // skips: seeks to the end, answers after 2 s
      a["viewing"]["seeks"] = 1;
      a["viewing"]["time_on_screen_ms"] = 2100;
      a["viewing"]["response_time_ms"] = 900;
    });
    session(s, st, 3, [](Json& a) {  // never lets a video end
      a["viewing"]["plays_ended"] = 0;
    });
    session(s, st, 4, [](Json& a) {  // one answer for everything
      for (auto& [item, value] : a["answers"].items())
        value = 3;
    });
  }
  const StudyProgress p = read_progress(st.db, kNow);
  EXPECT_EQ(find(p, test::hex24(1)).status, "completed");
  const ParticipantStatus& skipper = find(p, test::hex24(2));
  EXPECT_EQ(skipper.status, "flagged");
  ASSERT_EQ(skipper.reasons.size(), 1u);
  EXPECT_EQ(skipper.reasons[0],
            "too_fast: 6 of 6 videos answered before they could have been watched");
  EXPECT_EQ(find(p, test::hex24(3)).reasons,
            std::vector<std::string>{"not_watched: 6 of 6 videos never played to their end"});
  EXPECT_EQ(find(p, test::hex24(4)).reasons,
            std::vector<std::string>{
                "straight_lining: the same answer (3) to every item of every video"});
  EXPECT_EQ(p.completed, 1);
  EXPECT_EQ(p.flagged, 3);
  const std::string table = format_participants(p);
  EXPECT_NE(table.find(test::hex24(2)), std::string::npos);
  EXPECT_NE(table.find("too_fast: 6 of 6"), std::string::npos);
  // Flagged sessions stay out of the labels.
  LabelOptions lo;
  lo.db = st.db;
  const Labels l = make_labels(lo);
  int ratings = 0;
  for (const auto& v : l.videos)
    ratings += v.n_raters;
  EXPECT_EQ(ratings, 6);
}

TEST(StudyRules, RulesFileChangesTheThresholds) {
  test::ServerStudy st;
  {
    StudyService s(st.options());
    session(s, st, 1, [](Json& a) {
      a["viewing"]["time_on_screen_ms"] = 10000;  // under the 13.7 s video
    });
  }
  EXPECT_EQ(read_progress(st.db, kNow).flagged, 1);
  const fs::path rules = st.dir / "rules.toml";
  write_file_atomic(rules, "too_fast_fraction = 0.5\nmax_unwatched_videos = 0\n");
  const ExclusionRules r = read_exclusion_rules(rules);
  EXPECT_EQ(r.too_fast_fraction, 0.5);
  EXPECT_EQ(r.max_unwatched_videos, 0);
  EXPECT_EQ(r.max_too_fast_videos, 1);  // default kept
  set_exclusion_rules(st.db, r);
  EXPECT_EQ(read_progress(st.db, kNow).flagged, 0);
  EXPECT_EQ(stored_exclusion_rules(st.db).too_fast_fraction, 0.5);
  write_file_atomic(rules, "too_fast_fraction = 0.5\nmax_videos = 2\n");
  try {
    read_exclusion_rules(rules);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(rules.string() + ":2: max_videos: unknown key", 0), 0u)
        << e.what();
  }
  write_file_atomic(rules, "max_too_fast_videos = -1\n");
  EXPECT_THROW(read_exclusion_rules(rules), InputError);
}

TEST(StudyRules, ManualExclusionKeepsTheAnswers) {
  test::ServerStudy st;
  {
    StudyService s(st.options());
    session(s, st, 1, [](Json&) {});
    session(s, st, 2, [](Json&) {});
  }
  EXPECT_EQ(exclude_participant(st.db, test::hex24(2), "asked to withdraw"), 1);
  StudyProgress p = read_progress(st.db, kNow);
  EXPECT_EQ(find(p, test::hex24(2)).reasons,
            std::vector<std::string>{"excluded: asked to withdraw"});
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM responses"), 48);
  LabelOptions lo;
  lo.db = st.db;
  int raters = 0;
  for (const auto& v : make_labels(lo).videos)
    raters += v.n_raters;
  EXPECT_EQ(raters, 6);
  exclude_participant(st.db, test::hex24(2), "");
  EXPECT_EQ(read_progress(st.db, kNow).completed, 2);
  EXPECT_THROW(exclude_participant(st.db, "nobody", "x"), InputError);
}

// Site exports carry the same viewing object; the participant id here is a spreadsheet
// formula, which must reach ratings.csv and the participants CSV as text.
TEST(StudyRules, SiteExportViewingDataAndFormulaIdsThroughImportAndLabels) {
  test::ServerStudy st(8, 6);
  const std::string formula = "=HYPERLINK(\"http://x\",\"y\")";
  Json ratings = Json::array();
  for (int pos = 1; pos <= 6; ++pos)
    ratings.push_back({{"position", pos},
                       {"video", st.video(3, pos)},
                       {"submissive", 2},
                       {"withdrawn", 3},
                       {"dominant", 4},
                       {"confident", 5},
                       {"viewing",
                        {{"plays_started", 1},
                         {"plays_ended", 0},
                         {"time_on_screen_ms", 1500},
                         {"response_time_ms", 700},
                         {"seeks", 2},
                         {"duration_ms", 13700}}}});
  const Json exported{{"format", "pdmkit-site-export"},
                      {"format_version", 1},
                      {"mode", "local"},
                      {"participant", formula},
                      {"study_id", "-2+3"},
                      {"session_id", "@SUM(A1)"},
                      {"slot", 3},
                      {"scenario", st.plan.find(3)->scenario},
                      {"ratings", ratings},
                      {"attention", {{"passed", true}, {"response", "+cmd|' /C calc'!A0"}}},
                      {"demographics", {{"age", 30}, {"gender", "female"}}}};
  write_file_atomic(st.dir / "export.json", exported.dump());
  ImportOptions io;
  io.db = st.db;
  import_files(std::vector<fs::path>{st.dir / "export.json"}, io);
  EXPECT_EQ(test::query(st.db,
                        "SELECT plays, plays_ended, time_on_screen_ms, response_time_ms, seeks, "
                        "duration_ms FROM positions WHERE position = 1"),
            std::vector<std::string>{"1|0|1500|700|2|13700"});
  EXPECT_EQ(test::query(st.db, "SELECT study_id, session_id FROM assignments"),
            std::vector<std::string>{"-2+3|@SUM(A1)"});
  const StudyProgress p = read_progress(st.db, kNow);
  ASSERT_EQ(p.participants.size(), 1u);
  EXPECT_EQ(p.participants[0].status, "flagged");
  EXPECT_EQ(p.participants[0].reasons.size(), 2u);  // too_fast, not_watched

  LabelOptions lo;
  lo.db = st.db;
  lo.include_excluded = true;
  lo.ratings_csv = st.dir / "ratings.csv";
  make_labels(lo);
  const std::string csv = read_file(*lo.ratings_csv);
  const auto table = parse_csv_table(csv, "ratings.csv");
  ASSERT_EQ(table.rows.size(), 24u);
  for (const auto& row : table.rows)
    EXPECT_EQ(row.fields[0], "'" + formula);  // text, never a live formula
  EXPECT_EQ(csv.find("\n=H"), std::string::npos);
  EXPECT_EQ(csv.find(",=H"), std::string::npos);
  const auto people = parse_csv_table(participants_csv(p), "participants.csv");
  ASSERT_EQ(people.rows.size(), 1u);
  EXPECT_EQ(people.rows[0].fields[0], "'" + formula);
  EXPECT_EQ(people.rows[0].fields[2], "'-2+3");
  for (const auto& row : table.rows)
    for (const auto& cell : row.fields)
      EXPECT_FALSE(csv_formula_like(cell)) << cell;
  for (const auto& row : people.rows)
    for (const auto& cell : row.fields)
      EXPECT_FALSE(csv_formula_like(cell)) << cell;
}

// Exports imported before --set/--plan: the later set and plan re-check them, and a plan that
// does not fit the imported answers is refused without being stored.
TEST(StudyRules, ImportsInAnyOrderRecheckWhatIsStored) {
  test::ServerStudy st(8, 6);  // for its set and plan files
  const fs::path dir = st.dir / "order";
  fs::create_directories(dir);
  Json ratings = Json::array();
  for (int pos = 1; pos <= 6; ++pos)
    ratings.push_back({{"position", pos},
                       {"video", st.video(2, pos)},
                       {"submissive", 2},
                       {"withdrawn", 3},
                       {"dominant", 4},
                       {"confident", 5}});
  const Json exported{{"format", "pdmkit-site-export"}, {"format_version", 1}, {"mode", "local"},
                      {"participant", "LAB-01"},        {"slot", 2},           {"ratings", ratings},
                      {"attention", {{"passed", true}}}};
  write_file_atomic(dir / "export.json", exported.dump());
  ImportOptions io;
  io.db = dir / "study.db";
  import_files(std::vector<fs::path>{dir / "export.json"}, io);
  LabelOptions lo;
  lo.db = io.db;
  EXPECT_THROW(make_labels(lo), InputError);  // no stimulus set yet
  // A plan whose slot 2 holds other videos: refused, nothing stored.
  Plan wrong = st.plan;
  std::swap(wrong.slots[1], wrong.slots[2]);
  std::swap(wrong.slots[1].slot, wrong.slots[2].slot);
  write_plan(dir / "wrong_plan.csv", wrong);
  io.set = st.set;
  io.plan = dir / "wrong_plan.csv";
  try {
    import_files({}, io);
    FAIL() << "expected the stored answers to be re-checked";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not in plan slot 2"), std::string::npos) << e.what();
  }
  EXPECT_EQ(count(io.db, "SELECT count(*) FROM plan_slots"), 0);
  EXPECT_EQ(count(io.db, "SELECT count(*) FROM stimuli"), 0);
  io.plan = st.plan_csv;
  import_files({}, io);
  EXPECT_EQ(count(io.db, "SELECT count(*) FROM plan_slots"), 8);
  EXPECT_EQ(test::query(io.db, "SELECT expected_videos FROM assignments"),
            std::vector<std::string>{"6"});
  const Labels l = make_labels(lo);
  int raters = 0;
  for (const auto& v : l.videos)
    raters += v.n_raters;
  EXPECT_EQ(raters, 6);
}

// The page's viewing fields in MTurk's flat answers (Answer.r<k>_plays_ended, ...) reach the
// same positions columns; batches without them leave NULLs.
TEST(StudyRules, MturkBatchViewingFields) {
  SlotResponse r;
  r.assignment_id = "3ASSIGNMENT0001";
  r.participant = "A1B2C3D4E5F6G7";
  r.hit_id = "3HIT0001";
  r.slot = 1;
  RatingAnswer a;
  a.position = 1;
  a.video = "PT-01";
  a.values = {1, 2, 3, 4};
  a.plays = 1;
  r.ratings.push_back(a);
  r.attention_passed = true;
  const std::string plain = format_mturk_batch_results(std::vector<SlotResponse>{r});
  EXPECT_FALSE(parse_mturk_batch_results(plain, "plain.csv")
                   .rows[0]
                   .response.ratings[0]
                   .viewing.plays_ended.has_value());
  // Append the five viewing columns to the header and the row.
  const size_t eol = plain.find("\r\n");
  ASSERT_NE(eol, std::string::npos);
  std::string header = plain.substr(0, eol), row = plain.substr(eol + 2);
  while (!row.empty() && (row.back() == '\n' || row.back() == '\r'))
    row.pop_back();
  // Before the trailing Approve/Reject columns, which a downloaded row leaves out.
  std::string extra;
  for (const char* f :
       {"plays_ended", "time_on_screen_ms", "response_time_ms", "seeks", "duration_ms"})
    extra += std::string(",\"Answer.r1_") + f + "\"";
  const size_t approve = header.find(",\"Approve\"");
  ASSERT_NE(approve, std::string::npos);
  header.insert(approve, extra);
  row += ",\"0\",\"1500\",\"600\",\"2\",\"13700\"";
  const auto batch = parse_mturk_batch_results(header + "\r\n" + row + "\r\n", "viewing.csv");
  const ViewingData& v = batch.rows.at(0).response.ratings.at(0).viewing;
  EXPECT_EQ(v.plays_ended, 0);
  EXPECT_EQ(v.time_on_screen_ms, 1500);
  EXPECT_EQ(v.response_time_ms, 600);
  EXPECT_EQ(v.seeks, 2);
  EXPECT_EQ(v.duration_ms, 13700);
  row.replace(row.rfind("\"13700\""), 7, "\"-5\"");
  EXPECT_THROW(parse_mturk_batch_results(header + "\r\n" + row + "\r\n", "bad.csv"), InputError);
}

// A schema 1 database (before viewing data and server sessions) is upgraded in place on first
// use: the new columns appear, the rows stay.
TEST(StudyRules, SchemaOneDatabaseIsUpgradedInPlace) {
  const fs::path dir = pdm::testing::temp_dir();
  const fs::path db = dir / "v1.db";
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.string().c_str(), &h), SQLITE_OK);
  const char* v1 = R"sql(
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
INSERT INTO meta VALUES ('schema_version', '1');
CREATE TABLE import_files (
  id INTEGER PRIMARY KEY, path TEXT NOT NULL, sha256 TEXT NOT NULL UNIQUE, kind TEXT NOT NULL,
  encoding TEXT NOT NULL, records INTEGER NOT NULL, assignments_added INTEGER NOT NULL,
  assignments_already_present INTEGER NOT NULL);
CREATE TABLE assignments (
  assignment_id TEXT PRIMARY KEY, file_id INTEGER NOT NULL REFERENCES import_files(id),
  row INTEGER NOT NULL, line INTEGER NOT NULL, source TEXT NOT NULL, participant TEXT NOT NULL,
  hit_id TEXT, status TEXT NOT NULL, slot INTEGER, scenario TEXT, expected_videos INTEGER,
  accept_time_utc INTEGER, submit_time_utc INTEGER, work_time_s INTEGER,
  attention_passed INTEGER, attention_response TEXT, age TEXT, gender TEXT,
  requester_feedback TEXT);
CREATE TABLE positions (
  assignment_id TEXT NOT NULL REFERENCES assignments(assignment_id), position INTEGER NOT NULL,
  video TEXT, plays INTEGER, PRIMARY KEY (assignment_id, position));
INSERT INTO import_files VALUES (1, 'b.csv', 'ab', 'mturk-batch-results', 'utf-8', 1, 1, 0);
INSERT INTO assignments VALUES ('A1', 1, 1, 2, 'mturk', 'W1', 'H1', 'Submitted', 1, 'pass_through',
  1, NULL, NULL, NULL, 1, 'x', '30', 'female', '');
INSERT INTO positions VALUES ('A1', 1, 'PT-01', 2);
)sql";
  ASSERT_EQ(sqlite3_exec(h, v1, nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(h);
  ImportOptions io;
  io.db = db;
  import_files({}, io);
  EXPECT_EQ(test::query(db, "SELECT value FROM meta WHERE key = 'schema_version'"),
            std::vector<std::string>{"2"});
  EXPECT_EQ(
      test::query(db,
                  "SELECT assignment_id, video, plays, plays_ended, time_on_screen_ms, seeks, "
                  "duration_ms FROM positions"),
      std::vector<std::string>{"A1|PT-01|2|NULL|NULL|NULL|NULL"});
  EXPECT_EQ(test::query(db, "SELECT participant, study_id, session_id FROM assignments"),
            std::vector<std::string>{"W1|NULL|NULL"});
  EXPECT_EQ(count(db, "SELECT count(*) FROM sessions"), 0);
  import_files({}, io);  // a second open changes nothing
  EXPECT_EQ(test::query(db, "SELECT value FROM meta WHERE key = 'schema_version'"),
            std::vector<std::string>{"2"});
}

}  // namespace
}  // namespace pdm::study
