// The navigation figures drawn through report/ (cairo): PNG and SVG, deterministic bytes,
// a caption that names what is drawn, and clear errors for runs without frames or traces.
#include <gtest/gtest.h>

#include <string>

#include "pdm/common/error.h"
#include "pdm/report/navigation_figure.h"
#include "testing.h"

namespace pdm::report {
namespace {

navigation::CrowdSummary small_run() {
  navigation::CrowdSettings s;
  s.seeds = 1;
  const navigation::DominanceEstimator constant = [](const navigation::ObservedWindow& w,
                                                     std::uint64_t) {
    return std::vector<double>(w.positions.size(), 0.3);
  };
  return navigation::run_crowd(
      pdm::testing::source_dir() / "scenarios/navigation/robot_corridor.toml", s, constant);
}

TEST(NavigationFigure, CrowdFigureIsPngAndSvgAndDeterministic) {
  const auto summary = small_run();
  const std::string png = render_crowd_figure(summary, ImageFormat::png);
  ASSERT_GT(png.size(), 8U);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const std::string svg = render_crowd_figure(summary, ImageFormat::svg);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  // Same input, same bytes, even though cairo's surface counters moved on in between.
  EXPECT_EQ(render_crowd_figure(summary, ImageFormat::svg), svg);
  EXPECT_EQ(render_crowd_figure(summary, ImageFormat::png), png);
  const std::string caption = crowd_figure_caption(summary);
  EXPECT_NE(caption.find("robot_corridor, seed 1"), std::string::npos) << caption;
  EXPECT_NE(caption.find("5 pedestrians"), std::string::npos) << caption;
  // With the constant perception d_des = 0.7, which the caption reports for the robot.
  EXPECT_NE(caption.find("d_robot 0.70"), std::string::npos) << caption;
  // The corridor walls are part of the summary, so the figure can draw them.
  EXPECT_EQ(summary.obstacles.size(), 2U);
}

TEST(NavigationFigure, CrowdFigureNeedsFrames) {
  navigation::CrowdSummary empty;
  EXPECT_THROW(render_crowd_figure(empty, ImageFormat::png), InputError);
}

TEST(NavigationFigure, CrossingFigureHasOnePanelPerCase) {
  navigation::PlannerSettings planner;
  const auto report = navigation::run_vehicle_report({}, planner, {});
  ASSERT_EQ(report.chosen.size(), 2U);
  const std::string svg = render_crossing_figure(report, ImageFormat::svg);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_EQ(render_crossing_figure(report, ImageFormat::svg), svg);
  EXPECT_EQ(render_crossing_figure(report, ImageFormat::png).substr(1, 3), "PNG");
  auto broken = report;
  broken.chosen[0].trace.clear();
  EXPECT_THROW(render_crossing_figure(broken, ImageFormat::png), InputError);
}

}  // namespace
}  // namespace pdm::report
