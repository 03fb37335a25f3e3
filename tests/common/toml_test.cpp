#include "pdm/common/toml.h"

#include <gtest/gtest.h>

#include <string>

#include "pdm/common/error.h"

namespace pdm {
namespace {

std::string parse_error(const std::string& text) {
  try {
    (void)parse_toml(text, "f.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Found by the scenario fuzzer: toml++ 3.3.0 scans `-exl"` and the code point after it as one
// bare value and reaches TOML_UNREACHABLE on U+FBBF (bytes EF AE BF).
TEST(Toml, QuoteInsideABareValueDoesNotOpenAString) {
  EXPECT_EQ(parse_error("s =-exl\"\xEF\xAE\xBF"),
            "f.toml:1:9: TOML syntax error: non-ASCII character outside a string or comment");
  EXPECT_EQ(parse_error("s =-exl\"\xEF\xAE\xBF\"\n"),
            "f.toml:1:9: TOML syntax error: non-ASCII character outside a string or comment");
  // The same class: a quote right after a number, a boolean or a float inside an array.
  EXPECT_EQ(parse_error("x = 1\"\xC3\xA9\"\n"),
            "f.toml:1:7: TOML syntax error: non-ASCII character outside a string or comment");
  EXPECT_EQ(parse_error("x = true'\xC3\xA9'\n"),
            "f.toml:1:10: TOML syntax error: non-ASCII character outside a string or comment");
  EXPECT_EQ(parse_error("x = [1, 2.\"\xC3\xA9\"]\n"),
            "f.toml:1:12: TOML syntax error: non-ASCII character outside a string or comment");
}

// Found by the scenario fuzzer: `""""` ends a multi-line string with one quote inside it, so the
// text after it is outside any string (toml++ reaches TOML_UNREACHABLE on the U+00A7 there).
TEST(Toml, QuotesJustInsideTheClosingDelimiterEndTheString) {
  EXPECT_EQ(parse_error("s= \"\"\"  \xC2\xA7#\"\"\"\"  \xC2\xA7#\"\"\"\"\"\"\"1\n"),
            "f.toml:1:17: TOML syntax error: non-ASCII character outside a string or comment");
  EXPECT_EQ(parse_error("s= \'\'\'a\'\'\'\'\'  \xC2\xA7\n"),
            "f.toml:1:15: TOML syntax error: non-ASCII character outside a string or comment");
  const toml::table t = parse_toml("a = \"\"\"x\"\"\"\"\"\nb = \'\'\'y\'\'\'\'\n", "ok.toml");
  EXPECT_EQ(t["a"].value<std::string>(), "x\"\"");
  EXPECT_EQ(t["b"].value<std::string>(), "y\'");
}

TEST(Toml, NonAsciiInStringsCommentsAndQuotedKeysIsAccepted) {
  const toml::table t = parse_toml(
      "a.\"\xC3\xA9\" = 1  # caf\xC3\xA9\n"
      "s = \"\xC3\xA9\"\nl = '\xC3\xA9'\n"
      "v = [\"\xC3\xA9\",\n  '\xC3\xA9', 2]\n"
      "t = { \"\xC3\xA9\" = \"\xC3\xA9\", k = 1.5 }\n"
      "m = \"\"\"\n\xC3\xA9\"\"\"\n",
      "ok.toml");
  EXPECT_EQ(t["a"]["\xC3\xA9"].value<int>(), 1);
  EXPECT_EQ(t["s"].value<std::string>(), "\xC3\xA9");
  EXPECT_EQ(t["l"].value<std::string>(), "\xC3\xA9");
  EXPECT_EQ(t["v"][1].value<std::string>(), "\xC3\xA9");
  EXPECT_EQ(t["t"]["\xC3\xA9"].value<std::string>(), "\xC3\xA9");
  EXPECT_EQ(t["m"].value<std::string>(), "\xC3\xA9");
}

TEST(Toml, SyntaxErrorsAreOneLineWithLineAndColumn) {
  const std::string e = parse_error("a = 1\nb = = 2\n");
  EXPECT_EQ(e.rfind("f.toml:2:", 0), 0U) << e;
  EXPECT_NE(e.find("TOML syntax error"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

std::string reader_error(const std::string& text, void (*read)(const TomlReader&)) {
  const toml::table t = parse_toml(text, "f.toml");
  try {
    read(TomlReader("f.toml", t, "top"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Toml, ReaderErrorsNameFileLineColumnKeyAndExpectation) {
  EXPECT_EQ(reader_error("x = -1\n",
                         [](const TomlReader& r) {
                           r.number("x", {0.0, 10.0, true});
                         }),
            "f.toml:1:5: top.x: expected a number in (0, 10], got -1");
  EXPECT_EQ(reader_error("x = 'a'\n", [](const TomlReader& r) { r.integer("x", 1, 3); }),
            "f.toml:1:5: top.x: expected an integer in [1, 3], got \"a\"");
  EXPECT_EQ(reader_error("\nx = 2\n",
                         [](const TomlReader& r) {
                           r.only_keys({"y", "z"});
                         }),
            "f.toml:2:1: top.x: unknown key (expected one of: y, z)");
  EXPECT_EQ(reader_error("y = 1\n", [](const TomlReader& r) { r.string("x"); }),
            "f.toml:1:1: top.x: missing required key (expected a string)");
  EXPECT_EQ(reader_error("x = 1\n", [](const TomlReader& r) { r.optional_boolean("x"); }),
            "f.toml:1:5: top.x: expected true or false, got 1");
  EXPECT_EQ(reader_error("x = 'c'\n",
                         [](const TomlReader& r) {
                           r.choice("x", {"a", "b"});
                         }),
            "f.toml:1:5: top.x: expected one of \"a\", \"b\", got \"c\"");
  EXPECT_EQ(reader_error("x = [1, 2]\n",
                         [](const TomlReader& r) {
                           r.numbers_of(*r.find("x"), "x", 3, "[x, y, z]", {-1.0, 1.0});
                         }),
            "f.toml:1:5: top.x: expected [x, y, z], got an array of 2");
}

TEST(Toml, ReaderReadsTypedValues) {
  const toml::table t = parse_toml("n = 3\nf = 2.5\ns = 'b'\nb = true\n[sub]\nk = 1\n", "f.toml");
  const TomlReader r("f.toml", t, "");
  EXPECT_EQ(r.number("n", {0.0, 5.0}), 3.0);
  EXPECT_EQ(r.number("f", {0.0, 5.0}), 2.5);
  EXPECT_EQ(r.integer("n", 0, 5), 3);
  EXPECT_EQ(r.choice("s", {"a", "b"}), 1U);
  EXPECT_EQ(r.optional_boolean("b"), true);
  EXPECT_EQ(r.optional_number("missing", {0.0, 1.0}), std::nullopt);
  const TomlReader sub = r.child(r.subtable("sub"), "sub", r.key_path("sub"));
  EXPECT_EQ(sub.integer("k", 0, 1), 1);
  EXPECT_EQ(sub.key_path("k"), "sub.k");
}

}  // namespace
}  // namespace pdm
