// The MTurk batch writer and reader as a pair: what format_mturk_batch_results writes,
// parse_mturk_batch_results reads back unchanged (the property study_import_fuzz checks on
// arbitrary inputs), with the cases fuzzing found spelled out.
#include "pdm/study/mturk.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"

namespace pdm::study {
namespace {

SlotResponse assignment(const std::string& id) {
  SlotResponse r;
  r.assignment_id = id;
  r.participant = "W" + id;
  r.attention_passed = true;
  return r;
}

RatingAnswer answer(int position, const std::string& video, int value) {
  RatingAnswer a;
  a.position = position;
  a.video = video;
  for (auto& v : a.values)
    v = value;
  return a;
}

std::vector<SlotResponse> round_trip(const std::vector<SlotResponse>& responses) {
  const MturkBatch back =
      parse_mturk_batch_results(format_mturk_batch_results(responses), "rewritten.csv");
  std::vector<SlotResponse> out;
  for (const auto& row : back.rows)
    out.push_back(row.response);
  return out;
}

TEST(MturkWriter, EmptyBatchHasTheColumnsTheReaderRequires) {
  const std::string text = format_mturk_batch_results(std::vector<SlotResponse>{});
  const CsvTable table = parse_csv_table(text, "empty.csv", {});
  EXPECT_TRUE(table.rows.empty());
  for (const char* column : {"AssignmentId", "WorkerId", "AssignmentStatus", "Answer.r1_video",
                             "Answer.r1_submissive", "Answer.r1_withdrawn", "Answer.r1_dominant",
                             "Answer.r1_confident", "Answer.r1_plays", "Answer.attention_passed"})
    EXPECT_TRUE(table.column(column)) << column;
  EXPECT_TRUE(parse_mturk_batch_results(text, "empty.csv").rows.empty());
}

// A value a spreadsheet would run as a formula is written behind a ', which the reader removes;
// a value that itself starts with ' before such a value gets one more, so none changes.
TEST(MturkRoundTrip, FormulaLikeAndQuotedValuesComeBackUnchanged) {
  SlotResponse r = assignment("A1");
  r.ratings.push_back(answer(1, "=HYPERLINK(\"x\")", 3));
  r.ratings.push_back(answer(2, "'=x", 4));
  r.ratings.push_back(answer(3, "''+y", 5));
  r.attention_response = "-1";  // a plain number: not quoted
  r.age = "@age";
  r.gender = "'plain";  // a ' before text that is no formula stays as it is
  const std::string text = format_mturk_batch_results(std::vector<SlotResponse>{r});
  EXPECT_NE(text.find("\"'=HYPERLINK(\"\"x\"\")\""), std::string::npos);
  EXPECT_NE(text.find("\"''=x\""), std::string::npos);
  EXPECT_NE(text.find("\"-1\""), std::string::npos);
  const auto back = round_trip({r});
  ASSERT_EQ(back.size(), 1u);
  ASSERT_EQ(back[0].ratings.size(), 3u);
  EXPECT_EQ(back[0].ratings[0].video, "=HYPERLINK(\"x\")");
  EXPECT_EQ(back[0].ratings[1].video, "'=x");
  EXPECT_EQ(back[0].ratings[2].video, "''+y");
  EXPECT_EQ(back[0].attention_response, "-1");
  EXPECT_EQ(back[0].age, "@age");
  EXPECT_EQ(back[0].gender, "'plain");
}

// Rows with different positions (taskAnswers batches carry them per row): the header has
// r1..r<highest>, and a position whose cells are all empty is one the row does not have.
TEST(MturkRoundTrip, RowsKeepTheirOwnPositions) {
  SlotResponse two = assignment("A1"), one = assignment("A2"), third_only = assignment("A3");
  two.ratings = {answer(1, "V1", 1), answer(2, "V2", 2)};
  one.ratings = {answer(1, "V3", 3)};
  third_only.ratings = {answer(3, "V4", 4)};
  RatingAnswer video_only;  // a shown video without answers is kept (flagged incomplete later)
  video_only.position = 2;
  video_only.video = "V5";
  one.ratings.push_back(video_only);
  const auto back = round_trip({two, one, third_only});
  ASSERT_EQ(back.size(), 3u);
  const auto positions = [](const SlotResponse& r) {
    std::vector<std::pair<int, std::string>> out;
    for (const auto& a : r.ratings)
      out.emplace_back(a.position, a.video);
    return out;
  };
  using P = std::vector<std::pair<int, std::string>>;
  EXPECT_EQ(positions(back[0]), (P{{1, "V1"}, {2, "V2"}}));
  EXPECT_EQ(positions(back[1]), (P{{1, "V3"}, {2, "V5"}}));
  EXPECT_EQ(positions(back[2]), (P{{3, "V4"}}));
  EXPECT_FALSE(back[1].ratings[1].values[0]);
  EXPECT_EQ(back[2].ratings[0].values[3], 4);
}

TEST(MturkRoundTrip, ViewingDataIsWrittenWhenPresent) {
  SlotResponse r = assignment("A1");
  r.ratings = {answer(1, "V1", 2)};
  r.ratings[0].viewing.plays_ended = 2;
  r.ratings[0].viewing.duration_ms = 13680;
  const std::string text = format_mturk_batch_results(std::vector<SlotResponse>{r});
  EXPECT_NE(text.find("\"Answer.r1_plays_ended\""), std::string::npos);
  const auto back = round_trip({r});
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].ratings[0].viewing.plays_ended, 2);
  EXPECT_EQ(back[0].ratings[0].viewing.duration_ms, 13680);
  EXPECT_FALSE(back[0].ratings[0].viewing.seeks);
  SlotResponse plain = assignment("A2");
  plain.ratings = {answer(1, "V1", 2)};
  EXPECT_EQ(format_mturk_batch_results(std::vector<SlotResponse>{plain}).find("plays_ended"),
            std::string::npos);
}

// One known time: it is kept and the other cell stays empty (no time is made up that could fall
// before the Unix epoch or before the known one).
TEST(MturkRoundTrip, OneKnownTimeIsKeptAndTheOtherStaysEmpty) {
  SlotResponse r = assignment("A1");
  r.ratings = {answer(1, "V1", 2)};
  r.submit_time_utc_s = 60;  // Wed Dec 31 16:01:00 PST 1969
  r.work_time_s = 600;
  EXPECT_EQ(format_mturk_time(60), "Wed Dec 31 16:01:00 PST 1969");
  const auto back = round_trip({r});
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].submit_time_utc_s, 60);
  EXPECT_FALSE(back[0].accept_time_utc_s);
  EXPECT_EQ(back[0].work_time_s, 600);
}

std::string error_of(const std::string& text) {
  try {
    parse_mturk_batch_results(text, "batch.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(MturkReader, RefusesWhatCannotBeWrittenBack) {
  const std::string head =
      "AssignmentId,WorkerId,AssignmentStatus,WorkTimeInSeconds,Answer.taskAnswers\n";
  EXPECT_EQ(error_of(head + "A,W,Submitted,,\"{\"\"r1_video\"\":\"\"a\\u0000b\"\"}\"\n"),
            "batch.csv:2: Answer.taskAnswers[r1_video]: a NUL character (\\u0000) in the JSON "
            "answer (row 1)");
  EXPECT_EQ(error_of(head + "A,W,Submitted,31536001,\"{\"\"r1_video\"\":\"\"a\"\"}\"\n"),
            "batch.csv:2: WorkTimeInSeconds: expected an integer 0..31536000, got \"31536001\" "
            "(row 1)");
  EXPECT_EQ(error_of(head + "A,W,Submitted,31536000,\"{\"\"r1_video\"\":\"\"a\"\"}\"\n"),
            "(no error)");
  EXPECT_EQ(error_of("AssignmentId,WorkerId,AssignmentStatus,AcceptTime,SubmitTime,"
                     "Answer.taskAnswers\nA,W,Submitted,Mon Mar 09 10:15:00 PDT 2026,"
                     "Mon Mar 08 10:21:30 PDT 2826,\"{\"\"r1_video\"\":\"\"a\"\"}\"\n"),
            "batch.csv:2: SubmitTime: more than a year (MTurk's longest assignment) after "
            "AcceptTime \"Mon Mar 09 10:15:00 PDT 2026\" (row 1)");
}

}  // namespace
}  // namespace pdm::study
