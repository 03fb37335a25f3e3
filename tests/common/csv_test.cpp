#include "pdm/common/csv.h"

#include <gtest/gtest.h>

#include "pdm/common/error.h"

namespace pdm {
namespace {

TEST(Csv, QuotedFieldsCrlfBomAndEmbeddedNewlines) {
  const std::string text =
      "\xEF\xBB\xBF\"a\",\"b\",\"c\"\r\n\"1\",\"x, y\",\"say "
      "\"\"hi\"\"\"\r\n\"2\",\"two\nlines\",\"\"\r\n";
  const auto table = parse_csv_table(text, "t.csv");
  ASSERT_EQ(table.header.size(), 3u);
  EXPECT_EQ(table.header[0], "a");
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.rows[0].fields[1], "x, y");
  EXPECT_EQ(table.rows[0].fields[2], "say \"hi\"");
  EXPECT_EQ(table.rows[0].line, 2);
  EXPECT_EQ(table.rows[1].fields[1], "two\nlines");
  EXPECT_EQ(table.rows[1].fields[2], "");
  EXPECT_EQ(*table.column("c"), 2u);
}

TEST(Csv, ShortRowsKeepTheirFieldCount) {
  const auto table = parse_csv_table("a,b,c,Approve,Reject\n1,2,3\n", "t.csv");
  ASSERT_EQ(table.rows.size(), 1u);
  EXPECT_EQ(table.rows[0].fields.size(), 3u);
}

TEST(Csv, UnterminatedQuoteNamesFileAndLine) {
  try {
    parse_csv_records("a,b\n1,\"open\n2,3\n", "bad.csv");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "bad.csv:2: unterminated quoted field (file ends inside quotes)");
  }
}

TEST(Csv, EscapeRoundTrips) {
  const std::string field = "he said \"x, y\"";
  const auto records = parse_csv_records(csv_escape(field) + "\n", "t");
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].fields[0], field);
}

}  // namespace
}  // namespace pdm
