#include "pdm/study/import.h"

#include <gtest/gtest.h>

#include <set>

#include "db_probe.h"
#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/study/mturk.h"
#include "pdm/study/plan.h"
#include "study_fixtures.h"

namespace pdm::study {
namespace {

namespace fs = std::filesystem;

fs::path fixture(const std::string& name) {
  return test::data_dir() / "import" / name;
}

// A database holding the fixture stimulus set and the hand-made 9-slot plan.
struct Study {
  fs::path dir = pdm::testing::temp_dir();
  fs::path db = dir / "study.db";
  Study() {
    write_manifest(dir / "set", test::fixture_manifest(7));
    ImportOptions o = options();
    o.set = dir / "set";
    o.plan = fixture("plan.csv");
    import_files({}, o);
  }
  ImportOptions options() const {
    ImportOptions o;
    o.db = db;
    return o;
  }
  ImportReport import(std::vector<fs::path> files) const { return import_files(files, options()); }
  std::string error_of(const std::string& name) const {
    try {
      import({fixture(name)});
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
};

TEST(Import, RawDownloadQuirks) {
  Study s;
  const ImportReport r = s.import({fixture("batch_raw.csv")});
  ASSERT_EQ(r.files.size(), 1u);
  EXPECT_EQ(r.files[0].kind, "mturk-batch-results");
  EXPECT_EQ(r.files[0].encoding, "utf-8");
  EXPECT_EQ(r.files[0].assignments_added, 5);
  EXPECT_EQ(r.assignments, 5);
  EXPECT_EQ(r.included, 1);  // only A1
  EXPECT_TRUE(r.videos_checked);
  EXPECT_EQ(test::query(s.db, "SELECT assignment_id, reason FROM exclusions ORDER BY 1, 2"),
            (std::vector<std::string>{"A2|attention_failed", "A3|rejected", "A4|duplicate_worker",
                                      "A5|incomplete"}));
  EXPECT_EQ(test::scalar(s.db, "SELECT detail FROM exclusions WHERE assignment_id = 'A5'"),
            "1 of 2 videos fully rated");
  EXPECT_EQ(test::scalar(s.db, "SELECT count(*) FROM responses"), "39");
  // A1's answers, position by position (items in the CSV's sorted column order differ).
  EXPECT_EQ(
      test::query(s.db,
                  "SELECT position, video, item, value FROM responses WHERE assignment_id = "
                  "'A1' ORDER BY position, item"),
      (std::vector<std::string>{"1|PT-03|confident|4", "1|PT-03|dominant|5", "1|PT-03|submissive|2",
                                "1|PT-03|withdrawn|1", "2|PT-01|confident|4", "2|PT-01|dominant|5",
                                "2|PT-01|submissive|1", "2|PT-01|withdrawn|2"}));
  EXPECT_EQ(test::query(s.db, "SELECT position, plays FROM positions WHERE assignment_id = 'A1'"),
            (std::vector<std::string>{"1|1", "2|2"}));
  // PST and PDT dates to UTC; `{}` as empty; a quoted cell with CRLF and doubled quotes.
  EXPECT_EQ(test::scalar(s.db,
                         "SELECT accept_time_utc, work_time_s, age, status FROM assignments "
                         "WHERE assignment_id = 'A2'"),
            "1583662200|930||Submitted");
  EXPECT_EQ(
      test::scalar(s.db, "SELECT attention_response FROM assignments WHERE assignment_id = 'A5'"),
      "I chose \"agree\"\r\nbecause, well");
  EXPECT_EQ(
      test::scalar(s.db, "SELECT requester_feedback FROM assignments WHERE assignment_id = 'A3'"),
      "Answers did not match the check, \"sorry\".");
  EXPECT_EQ(test::scalar(s.db, "SELECT age FROM assignments WHERE assignment_id = 'A3'"), "INDIA");
  const std::string table = format_import_report(r);
  EXPECT_NE(table.find("duplicate_worker: 1"), std::string::npos) << table;
  EXPECT_NE(table.find("W1 first seen in A1"), std::string::npos) << table;
}

TEST(Import, SpreadsheetResaveWindows1252AndIndexColumn) {
  Study s;
  const ImportReport r = s.import({fixture("batch_resaved_cp1252.csv"), fixture("batch_bom.csv")});
  ASSERT_EQ(r.files.size(), 2u);
  EXPECT_EQ(r.files[0].encoding, "windows-1252");
  EXPECT_EQ(r.files[1].encoding, "utf-8-bom");
  EXPECT_EQ(r.assignments, 3);
  EXPECT_EQ(r.included, 3);
  EXPECT_EQ(test::scalar(s.db,
                         "SELECT gender, requester_feedback, slot FROM assignments WHERE "
                         "assignment_id = 'A6'"),
            "f\xC3\xA9minin|Thanks \xE2\x80\x93 good work|6");
  EXPECT_EQ(test::query(s.db,
                        "SELECT video, item, value FROM responses WHERE assignment_id = 'A6' "
                        "AND position = 2 ORDER BY item"),
            (std::vector<std::string>{"C-09|confident|2", "C-09|dominant|2", "C-09|submissive|4",
                                      "C-09|withdrawn|4"}));
  EXPECT_EQ(test::scalar(s.db,
                         "SELECT group_concat(video) FROM (SELECT video FROM positions WHERE "
                         "assignment_id = 'A9' ORDER BY position)"),
            "C-05,C-02");
}

TEST(Import, TaskAnswersJsonColumn) {
  Study s;
  const ImportReport r = s.import({fixture("batch_taskanswers.csv")});
  EXPECT_EQ(r.assignments, 1);
  EXPECT_EQ(r.included, 1);
  EXPECT_EQ(test::query(
                s.db, "SELECT video, item, value FROM responses WHERE position = 2 ORDER BY item"),
            (std::vector<std::string>{"SG-02|confident|1", "SG-02|dominant|1", "SG-02|submissive|5",
                                      "SG-02|withdrawn|4"}));
  EXPECT_EQ(test::scalar(s.db, "SELECT attention_passed, age, gender, slot FROM assignments"),
            "1|41|female|7");
}

TEST(Import, SiteExportsLabAndProlific) {
  Study s;
  const ImportReport r = s.import({fixture("site_prolific.json"), fixture("site_lab.json")});
  EXPECT_EQ(r.files[0].kind, "site-export");
  EXPECT_EQ(r.assignments, 3);
  EXPECT_EQ(test::query(s.db,
                        "SELECT assignment_id, source, participant, slot FROM assignments "
                        "ORDER BY file_id, row"),
            (std::vector<std::string>{"site:X1|prolific|P123|8", "site:L01:9|lab|L01|9",
                                      "site:L02:9|lab|L02|9"}));
  EXPECT_EQ(test::query(s.db, "SELECT assignment_id, reason FROM exclusions"),
            (std::vector<std::string>{"site:L02:9|attention_failed"}));
  EXPECT_EQ(test::query(s.db,
                        "SELECT position, video, value FROM responses WHERE assignment_id = "
                        "'site:X1' AND item = 'dominant' ORDER BY position"),
            (std::vector<std::string>{"1|NE-03|2", "2|NE-04|5"}));
  EXPECT_EQ(test::scalar(s.db, "SELECT age FROM assignments WHERE participant = 'L02'"), "forty");
}

TEST(Import, SameFileTwiceAndSameAssignmentsInAnotherFileChangeNothing) {
  Study s;
  s.import({fixture("batch_raw.csv")});
  const auto before = test::dump(s.db);
  const ImportReport again = s.import({fixture("batch_raw.csv")});
  ASSERT_EQ(again.files.size(), 1u);
  EXPECT_TRUE(again.files[0].already_imported);
  EXPECT_EQ(test::dump(s.db), before);
  // The same assignments re-downloaded (other bytes: LF line ends) are recognised by id.
  std::string text = read_file(fixture("batch_raw.csv"));
  std::string lf;
  for (size_t i = 0; i < text.size(); ++i)
    if (!(text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n' && text[i + 2] == '"'))
      lf.push_back(text[i]);
  write_file_atomic(s.dir / "redownload.csv", lf);
  const ImportReport re = s.import({s.dir / "redownload.csv"});
  EXPECT_FALSE(re.files[0].already_imported);
  EXPECT_EQ(re.files[0].assignments_added, 0);
  EXPECT_EQ(re.files[0].assignments_already_present, 5);
  EXPECT_EQ(test::scalar(s.db, "SELECT count(*) FROM responses"), "39");
  EXPECT_EQ(test::scalar(s.db, "SELECT count(*) FROM import_files"), "2");
}

// import_files.path never holds an absolute path: relative to the database's folder for files
// under it, the bare name otherwise; so two copies of a run folder record the same rows.
TEST(Import, StoresPathsRelativeToTheDatabaseFolder) {
  const fs::path root = pdm::testing::temp_dir();
  const fs::path outside = root / "downloads" / "Batch_7_batch_results.csv";
  fs::create_directories(outside.parent_path());
  fs::copy_file(fixture("batch_raw.csv"), outside);
  std::vector<std::string> rows[2];
  for (int copy = 0; copy < 2; ++copy) {
    const fs::path run = root / ("run" + std::to_string(copy)) / "deep";
    fs::create_directories(run / "ratings");
    fs::copy_file(fixture("batch_resaved_cp1252.csv"), run / "ratings" / "batch.csv");
    ImportOptions o;
    o.db = run / "study.db";
    const ImportReport r =
        import_files(std::vector<fs::path>{run / "ratings/batch.csv", outside}, o);
    ASSERT_EQ(r.files.size(), 2u);
    EXPECT_EQ(r.files[0].path, (run / "ratings/batch.csv").string());  // messages: as given
    EXPECT_EQ(r.files[0].stored_path, "ratings/batch.csv");
    EXPECT_EQ(r.files[1].stored_path, "Batch_7_batch_results.csv");
    rows[copy] = test::query(o.db, "SELECT path, sha256, kind FROM import_files ORDER BY id");
  }
  ASSERT_EQ(rows[0].size(), 2u);
  EXPECT_EQ(rows[0][0].substr(0, 18), "ratings/batch.csv|");
  EXPECT_EQ(rows[0], rows[1]);
}

TEST(Import, BadInputNamesFileRowAndColumnAndLeavesDatabaseIntact) {
  Study s;
  s.import({fixture("batch_resaved_cp1252.csv")});
  const auto before = test::dump(s.db);
  struct Case {
    const char* file;
    const char* expected;  // substring of the one-line message
  };
  const Case cases[] = {
      {"bad_truncated_quote.csv", "bad_truncated_quote.csv:4: unterminated quoted field"},
      {"bad_truncated_row.csv",
       "bad_truncated_row.csv:4: Answer.attention_response: missing: the row has"},
      {"bad_not_csv.png", "bad_not_csv.png: not a text file"},
      {"bad_not_csv.txt", "bad_not_csv.txt:1: AssignmentId: missing column"},
      {"bad_missing_column.csv", "bad_missing_column.csv:1: Answer.r2_dominant: missing column"},
      {"bad_likert7.csv",
       "bad_likert7.csv:5: Answer.r2_dominant: expected an integer 1..5, got \"7\" (row 4)"},
      {"bad_unknown_video.csv",
       "bad_unknown_video.csv:3: Answer.r1_video: unknown video id \"C-13\""},
      {"bad_site_value.json",
       "bad_site_value.json: ratings[0].dominant: expected an integer 1..5, got 0"},
  };
  for (const auto& c : cases) {
    const std::string e = s.error_of(c.file);
    EXPECT_NE(e.find(c.expected), std::string::npos) << c.file << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << "one line: " << e;
    EXPECT_EQ(test::dump(s.db), before) << c.file;
  }
  // The unknown video is reported with its row too.
  EXPECT_NE(s.error_of("bad_unknown_video.csv").find("(row 2)"), std::string::npos);
}

TEST(Import, VideoOutsideThePlanSlotIsRejected) {
  Study s;
  std::string text = read_file(fixture("batch_bom.csv"));
  const auto pos = text.find(",C-05,");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 6, ",C-07,");  // a corridor video, but not one of slot 2's
  write_file_atomic(s.dir / "offplan.csv", text);
  try {
    s.import({s.dir / "offplan.csv"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "offplan.csv:2: Answer.r1_video: video \"C-07\" is not in plan slot 2"),
              std::string::npos)
        << e.what();
  }
}

// responses -> write_mturk_batch_results -> import => exactly the answers.
TEST(Import, RoundTripThroughWrittenBatchResults) {
  const fs::path dir = pdm::testing::temp_dir();
  const Manifest m = test::fixture_manifest(9);
  write_manifest(dir / "set", m);
  PlanOptions po;
  po.participants = 24;
  const Plan plan = make_plan(m, po);
  write_plan(dir / "plan.csv", plan);
  std::vector<SlotResponse> responses;
  std::uint64_t state = 12345;
  auto next = [&state](int n) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<int>((state >> 33) % static_cast<std::uint64_t>(n));
  };
  for (const auto& slot : plan.slots) {
    SlotResponse r;
    r.assignment_id = "3ASSIGN" + std::to_string(slot.slot);
    r.participant = "AWORKER" + std::to_string(slot.slot);
    r.status = slot.slot % 5 == 0 ? "Approved" : "Submitted";
    r.slot = slot.slot;
    r.scenario = slot.scenario;
    r.input_videos = slot.videos;
    r.attention_passed = slot.slot != 3;
    r.attention_response = "Strongly, \"really\" agree";
    r.age = std::to_string(20 + slot.slot);
    r.gender = "female";
    r.work_time_s = 300 + slot.slot;
    for (size_t k = 0; k < slot.videos.size(); ++k) {
      RatingAnswer a;
      a.position = static_cast<int>(k) + 1;
      a.video = slot.videos[k];
      for (auto& v : a.values)
        v = 1 + next(5);
      a.plays = next(3);
      r.ratings.push_back(a);
    }
    responses.push_back(r);
  }
  write_mturk_batch_results(dir / "batch.csv", responses);

  const std::string text = read_file(dir / "batch.csv");
  EXPECT_TRUE(text.starts_with("\"HITId\",\"HITTypeId\",\"Title\""));
  EXPECT_FALSE(text.ends_with("\n"));
  EXPECT_NE(
      text.find("\"Last7DaysApprovalRate\",\"Input.slot\",\"Input.scenario\",\"Input.videos\","
                "\"Answer.age\",\"Answer.attention_passed\""),
      std::string::npos);
  EXPECT_NE(text.find("\"Answer.slot\",\"Approve\",\"Reject\"\r\n"), std::string::npos);
  const auto header_fields = parse_csv_table(text, "batch.csv", {}).header.size();
  EXPECT_EQ(header_fields, 27u + 3u + 6u * 6u + 5u + 2u);
  for (const auto& row : parse_csv_table(text, "batch.csv", {}).rows)
    EXPECT_EQ(row.fields.size(), header_fields - 2);

  ImportOptions o;
  o.db = dir / "study.db";
  o.set = dir / "set";
  o.plan = dir / "plan.csv";
  const ImportReport r = import_files(std::vector<fs::path>{dir / "batch.csv"}, o);
  EXPECT_EQ(r.assignments, 24);
  EXPECT_EQ(r.included, 23);  // slot 3 failed its attention check
  std::vector<std::string> expected;
  for (const auto& resp : responses)
    for (const auto& a : resp.ratings)
      for (size_t i = 0; i < 4; ++i)
        expected.push_back(resp.participant + "|" + std::to_string(resp.slot) + "|" +
                           std::to_string(a.position) + "|" + a.video + "|" +
                           std::string(kRatingItems[i]) + "|" + std::to_string(*a.values[i]));
  std::sort(expected.begin(), expected.end());
  auto got =
      test::query(o.db, "SELECT participant, slot, position, video, item, value FROM responses");
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, expected);
  // And the parser gives back every other field.
  const MturkBatch back = parse_mturk_batch_results(text, "batch.csv");
  ASSERT_EQ(back.rows.size(), responses.size());
  for (size_t i = 0; i < responses.size(); ++i) {
    const SlotResponse& a = responses[i];
    const SlotResponse& b = back.rows[i].response;
    EXPECT_EQ(b.assignment_id, a.assignment_id);
    EXPECT_EQ(b.status, a.status);
    EXPECT_EQ(b.attention_passed, a.attention_passed);
    EXPECT_EQ(b.attention_response, a.attention_response);
    EXPECT_EQ(b.age, a.age);
    EXPECT_EQ(b.work_time_s, a.work_time_s);
    EXPECT_EQ(b.input_videos, a.input_videos);
    ASSERT_EQ(b.ratings.size(), a.ratings.size());
    for (size_t k = 0; k < a.ratings.size(); ++k) {
      EXPECT_EQ(b.ratings[k].values, a.ratings[k].values);
      EXPECT_EQ(b.ratings[k].plays, a.ratings[k].plays);
    }
  }
}

TEST(MturkTime, PacificTimeBothWays) {
  EXPECT_EQ(parse_mturk_time("Mon Mar 02 22:08:57 PST 2020"), 1583215737);
  EXPECT_EQ(format_mturk_time(1583215737), "Mon Mar 02 22:08:57 PST 2020");
  EXPECT_EQ(parse_mturk_time("Sun Mar 08 03:10:00 PDT 2020"), 1583662200);
  // US daylight-saving changes of 2020: 2020-03-08 10:00 UTC and 2020-11-01 09:00 UTC.
  EXPECT_EQ(format_mturk_time(1583661599), "Sun Mar 08 01:59:59 PST 2020");
  EXPECT_EQ(format_mturk_time(1583661600), "Sun Mar 08 03:00:00 PDT 2020");
  EXPECT_EQ(format_mturk_time(1604221199), "Sun Nov 01 01:59:59 PDT 2020");
  EXPECT_EQ(format_mturk_time(1604221200), "Sun Nov 01 01:00:00 PST 2020");
  for (std::int64_t t : {1583661599LL, 1583661600LL, 1604221199LL, 1604221200LL, 1700000000LL})
    EXPECT_EQ(parse_mturk_time(format_mturk_time(t)), t);
  EXPECT_FALSE(parse_mturk_time("2020-03-02 22:08:57"));
  EXPECT_FALSE(parse_mturk_time("Mon Mar 02 22:08:57 CET 2020"));
  EXPECT_FALSE(parse_mturk_time("Mon Foo 02 22:08:57 PST 2020"));
}

// Synthetic answers dressed as a real download: MTurk-like ids and times from the seed alone.
TEST(MturkWriter, SyntheticBatchHasRealisticSeededCells) {
  auto make = [](std::uint64_t seed) {
    std::vector<SlotResponse> rows(40);
    for (size_t n = 0; n < rows.size(); ++n) {
      rows[n].participant = "AW" + std::to_string(n);
      rows[n].slot = static_cast<int>(n) + 1;
      rows[n].input_videos = {"C-01", "C-02"};
      rows[n].work_time_s = 400 + static_cast<long>(n);
      rows[n].attention_passed = true;
      rows[n].ratings.push_back({1, "C-01", {1, 2, 3, 4}, 1});
    }
    MturkBatchOptions o;
    make_synthetic_batch(rows, o, seed);
    return format_mturk_batch_results(rows, o);
  };
  const std::string text = make(8);
  EXPECT_EQ(text, make(8));
  EXPECT_NE(text, make(9));
  const auto table = parse_csv_table(text, "batch.csv", {});
  ASSERT_EQ(table.rows.size(), 40u);
  const auto col = [&](size_t row, const char* name) {
    return table.rows[row].fields[*table.column(name)];
  };
  const MturkBatch back = parse_mturk_batch_results(text, "batch.csv");
  std::set<std::string> hits, assignments;
  bool pst = false, pdt = false;
  for (size_t n = 0; n < 40; ++n) {
    EXPECT_EQ(table.rows[n].fields.size(), table.header.size() - 2);  // as raw downloads
    EXPECT_EQ(col(n, "HITId").size(), 30u);
    EXPECT_EQ(col(n, "HITTypeId"), col(0, "HITTypeId"));
    EXPECT_EQ(col(n, "HITTypeId").size(), 30u);
    EXPECT_TRUE(col(n, "RequesterAnnotation").starts_with("BatchId:"))
        << col(n, "RequesterAnnotation");
    EXPECT_NE(col(n, "RequesterAnnotation").find(";OriginalHitTemplateId:"), std::string::npos);
    EXPECT_EQ(col(n, "Last30DaysApprovalRate"), "0% (0/0)");
    EXPECT_EQ(col(n, "Description"),
              "Watch 2 short crowd videos and rate the highlighted pedestrian.");
    hits.insert(col(n, "HITId"));
    const SlotResponse& r = back.rows[n].response;
    assignments.insert(r.assignment_id);
    EXPECT_EQ(r.assignment_id.size(), 30u);
    ASSERT_TRUE(r.accept_time_utc_s && r.submit_time_utc_s);
    EXPECT_GE(*r.accept_time_utc_s, MturkBatchOptions{}.creation_time_utc_s + 300);
    EXPECT_LT(*r.accept_time_utc_s,
              MturkBatchOptions{}.creation_time_utc_s + 300 + std::int64_t{5} * 86400);
    EXPECT_EQ(*r.submit_time_utc_s - *r.accept_time_utc_s, 400 + static_cast<long>(n));
    EXPECT_EQ(r.work_time_s, 400 + static_cast<long>(n));
    for (const char* t : {"AcceptTime", "AutoApprovalTime"}) {
      pst = pst || col(n, t).find(" PST ") != std::string::npos;
      pdt = pdt || col(n, t).find(" PDT ") != std::string::npos;
    }
  }
  EXPECT_EQ(hits.size(), 40u);
  EXPECT_EQ(assignments.size(), 40u);
  EXPECT_TRUE(pst && pdt);  // the batch spans the DST change of Mar 08 2020
}

}  // namespace
}  // namespace pdm::study
