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

TEST(Csv, FormulaLikeCellsAreNeutralised) {
  // OWASP's CSV injection triggers: = + - @ tab CR at the start of a cell.
  EXPECT_EQ(csv_escape("=HYPERLINK(\"http://x\",\"y\")"),
            "\"'=HYPERLINK(\"\"http://x\"\",\"\"y\"\")\"");
  EXPECT_EQ(csv_escape("+1+2"), "'+1+2");
  EXPECT_EQ(csv_escape("-2+3"), "'-2+3");
  EXPECT_EQ(csv_escape("@SUM(A1)"), "'@SUM(A1)");
  EXPECT_EQ(csv_escape("\tx"), "'\tx");
  EXPECT_EQ(csv_escape("\rx"), "\"'\rx\"");
  // Plain numbers keep their sign; ordinary text is unchanged.
  EXPECT_EQ(csv_escape("-1.5"), "-1.5");
  EXPECT_EQ(csv_escape("+3"), "+3");
  EXPECT_EQ(csv_escape("-2.5e-3"), "-2.5e-3");
  EXPECT_EQ(csv_escape("PT-02"), "PT-02");
  EXPECT_EQ(csv_escape(""), "");
  EXPECT_TRUE(csv_formula_like("-"));
  EXPECT_TRUE(csv_formula_like("-e5"));
  EXPECT_FALSE(csv_formula_like("a=b"));
  // The neutralised cell reads back as the text with its leading quote.
  const auto records = parse_csv_records(csv_escape("=1+1") + "\n", "t");
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].fields[0], "'=1+1");
}

}  // namespace
}  // namespace pdm
