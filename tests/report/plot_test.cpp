// Charts and reports: valid PNG/SVG, deterministic bytes, base64, document rendering.
#include "pdm/report/plot.h"

#include <gtest/gtest.h>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/report/report.h"
#include "testing.h"

namespace pdm::report {
namespace {

Chart sample_chart() {
  Chart c;
  c.x_label = "time t (s)";
  c.y_label = "speed (m/s)";
  Series pts{"measured",
             SeriesKind::points,
             {0, 1, 2, 3},
             {0.5, 1.1, 1.3, 1.2},
             {0.4, 1.0, 1.1, 1.0},
             {0.6, 1.2, 1.5, 1.4},
             {}};
  Series line{"model", SeriesKind::line, {0, 1, 2, 3}, {0.6, 1.0, 1.25, 1.3}, {}, {}, {}};
  c.series = {pts, line};
  c.reference_lines = {{0, 1.0, "1 m/s"}};
  return c;
}

TEST(Plot, PngIsAValidImageAndDeterministic) {
  const auto a = render_png(sample_chart());
  const auto b = render_png(sample_chart());
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(a.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(a, b);
  Chart other = sample_chart();
  other.series[0].y[2] = 0.2;
  EXPECT_NE(render_png(other), a);
}

TEST(Plot, SvgIsDeterministicWithinAndAcrossRenders) {
  // cairo numbers surfaces and glyphs with process-wide counters; the writer renumbers them.
  const auto a = render_svg(sample_chart());
  (void)render_png(sample_chart());
  const auto b = render_svg(sample_chart());
  EXPECT_EQ(a, b);
  EXPECT_NE(a.find("<svg"), std::string::npos);
  EXPECT_NE(a.find("</svg>"), std::string::npos);
}

TEST(Plot, BarsWithCategoriesRender) {
  Chart c;
  c.x_label = "video";
  c.y_label = "d";
  c.x_categories = {"PT-01", "PT-02", "PT-03"};
  c.series = {{"user", SeriesKind::bars, {0, 1, 2}, {0.2, 0.5, 0.9}, {}, {}, {}},
              {"pdm", SeriesKind::bars, {0, 1, 2}, {0.25, 0.4, 0.8}, {}, {}, {}}};
  EXPECT_GT(render_png(c).size(), 1000u);
}

TEST(Plot, RefusesMismatchedSeries) {
  Chart c = sample_chart();
  c.series[0].y.pop_back();
  EXPECT_THROW((void)render_png(c), InputError);
  c = sample_chart();
  c.width_px = 10;
  EXPECT_THROW((void)render_svg(c), InputError);
}

TEST(Report, Base64MatchesRfc4648Vectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
}

TEST(Report, WritesMarkdownHtmlAndFigures) {
  Document doc;
  doc.title = "Test <report>";
  doc.heading("Numbers");
  doc.paragraph("A `code` span & text.");
  doc.table({{"a", "b|c"}, {{"1", "2"}}, {false, true}});
  doc.figure({"speed", "Speed over time, in m/s.", sample_chart()});
  const auto dir = pdm::testing::temp_dir();
  const auto files = write_report(doc, dir);
  ASSERT_EQ(files.size(), 4u);
  const auto md = read_file(dir / "report.md");
  const auto html = read_file(dir / "report.html");
  EXPECT_NE(md.find("| a | b\\|c |"), std::string::npos) << md;
  EXPECT_NE(md.find("![speed](figures/speed.png)"), std::string::npos);
  EXPECT_NE(html.find("<title>Test &lt;report&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<code>code</code> span &amp; text"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,iVBORw0KGgo"), std::string::npos);
  EXPECT_NE(html.find("<figcaption>Speed over time, in m/s.</figcaption>"), std::string::npos);
  EXPECT_EQ(read_file(dir / "figures" / "speed.png"), render_png(sample_chart()));
}

}  // namespace
}  // namespace pdm::report
