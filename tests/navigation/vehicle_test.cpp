#include "pdm/navigation/vehicle.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "pdm/common/error.h"
#include "testing.h"

namespace pdm::navigation {
namespace {

const CrossingCase& find_case(const CrossingScenario& sc, const std::string& name) {
  for (const auto& c : sc.cases)
    if (c.name == name) return c;
  throw std::runtime_error("no case " + name);
}

std::vector<double> fingerprint(const CrossingResult& r) {
  return {static_cast<double>(r.decision),  r.min_clearance_m,
          r.min_speed_before_crossing_mps,  r.vehicle_clear_time_s,
          r.pedestrian_cleared_lane_time_s, r.max_lateral_offset_m};
}

TEST(Vehicle, StopsForDominantAndContinuesPastSubmissive) {
  const CrossingScenario sc = default_crossing_scenario();
  PlannerSettings pl;
  pl.safety_s = 0.5;
  const auto dom = run_crossing(sc, find_case(sc, "dominant"), pl);
  const auto sub = run_crossing(sc, find_case(sc, "submissive"), pl);
  EXPECT_EQ(dom.decision, Decision::stop);
  // A real stop: standing still before the stop line for a while, not a crawl.
  EXPECT_LT(dom.min_speed_before_crossing_mps, pl.standstill_mps);
  EXPECT_GT(dom.standstill_time_s, 0.5);
  EXPECT_GE(dom.stop_gap_m, pl.stop_line_offset_m - 1e-9);
  EXPECT_LT(dom.stop_gap_m, pl.stop_line_offset_m + 1.0);
  EXPECT_EQ(sub.decision, Decision::continue_);
  EXPECT_EQ(sub.standstill_time_s, 0.0);
  EXPECT_GT(sub.min_speed_before_crossing_mps, 0.8 * sc.vehicle_speed_mps);
  for (const auto* r : {&dom, &sub}) {
    EXPECT_FALSE(r->collision) << r->name;
    EXPECT_GT(r->min_clearance_m, pl.safety_margin_m) << r->name;
    EXPECT_EQ(r->emergency_steps, 0) << r->name;
    EXPECT_GE(r->vehicle_clear_time_s, 0.0) << r->name;
  }
}

TEST(Vehicle, SZeroIsDominanceBlind) {
  const CrossingScenario sc = default_crossing_scenario();
  PlannerSettings pl;
  pl.safety_s = 0.0;
  // Both pedestrians are treated as if they will walk on: the car yields to both.
  for (const auto& c : sc.cases)
    EXPECT_EQ(run_crossing(sc, c, pl).decision, Decision::stop) << c.name;
  // Two waiting (submissive) pedestrians that differ only in dominance give identical runs at
  // s = 0 ...
  CrossingCase a = find_case(sc, "submissive");
  CrossingCase b = a;
  a.dominance = 0.0;
  b.dominance = 0.45;
  EXPECT_EQ(fingerprint(run_crossing(sc, a, pl)), fingerprint(run_crossing(sc, b, pl)));
  // ... but not at s = 1, where the planner uses dominance (so the check above can fail).
  pl.safety_s = 1.0;
  EXPECT_NE(fingerprint(run_crossing(sc, a, pl)), fingerprint(run_crossing(sc, b, pl)));
}

TEST(Vehicle, WithoutTheStopProfileTheYieldIsACrawl) {
  // The check above can fail: with the plain speed term the car rolls up to the line instead.
  const CrossingScenario sc = default_crossing_scenario();
  PlannerSettings pl;
  pl.stop_at_line = false;
  const auto dom = run_crossing(sc, find_case(sc, "dominant"), pl);
  EXPECT_EQ(dom.decision, Decision::slow);
  EXPECT_GT(dom.min_speed_before_crossing_mps, pl.standstill_mps);
}

TEST(Vehicle, TraceFollowsTheRun) {
  const CrossingScenario sc = default_crossing_scenario();
  const auto r = run_crossing(sc, sc.cases[0], PlannerSettings{});
  ASSERT_GT(r.trace.size(), 10U);
  EXPECT_EQ(r.trace.front().time_s, 0.0);
  EXPECT_EQ(r.trace.front().vehicle_x_m, sc.vehicle_start_x_m);
  for (std::size_t k = 1; k < r.trace.size(); ++k) {
    EXPECT_NEAR(r.trace[k].time_s - r.trace[k - 1].time_s, sc.time_step_s, 1e-9);
    EXPECT_GE(r.trace[k].vehicle_x_m, r.trace[k - 1].vehicle_x_m - 1e-12);  // never reverses
  }
}

TEST(Vehicle, SweepIsDeterministicAndCoversEveryCase) {
  const CrossingScenario sc = default_crossing_scenario();
  const std::vector<double> s{0.0, 0.5, 1.0};
  const auto first = sweep_safety(sc, PlannerSettings{}, s);
  const auto second = sweep_safety(sc, PlannerSettings{}, s);
  ASSERT_EQ(first.size(), s.size() * sc.cases.size());
  EXPECT_EQ(crossing_results_csv(first), crossing_results_csv(second));
  for (const auto& r : first)
    EXPECT_FALSE(r.collision) << r.name << " s=" << r.safety_s;
}

TEST(Vehicle, CommittedScenarioFileGivesThePaperDecisions) {
  const auto path = pdm::testing::source_dir() / "scenarios/navigation/vehicle_crossing.toml";
  const CrossingScenario sc = load_crossing_scenario(path);
  ASSERT_EQ(sc.cases.size(), 2U);
  EXPECT_GT(find_case(sc, "dominant").dominance, 0.5);
  EXPECT_LT(find_case(sc, "submissive").dominance, 0.5);
  PlannerSettings pl;
  EXPECT_EQ(run_crossing(sc, find_case(sc, "dominant"), pl).decision, Decision::stop);
  EXPECT_EQ(run_crossing(sc, find_case(sc, "submissive"), pl).decision, Decision::continue_);
}

std::string load_error(const std::string& text) {
  const auto path = pdm::testing::temp_dir() / "bad.toml";
  std::ofstream(path) << text;
  try {
    load_crossing_scenario(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Vehicle, BadFilesGiveOneLineMessages) {
  const std::string head = "format = \"pdmkit-vehicle-crossing\"\nformat_version = 1\n";
  const std::string ped = "[[pedestrians]]\nname = \"p\"\ndominance = 0.7\n";
  EXPECT_NE(load_error("format_version = 1\n" + ped).find("format"), std::string::npos);
  std::string e = load_error(head + "[[pedestrians]]\nname = \"p\"\ndominance = 1.7\n");
  EXPECT_NE(e.find("bad.toml:5:13: pedestrians[0].dominance: expected a number in [0, 1], got 1.7"),
            std::string::npos)
      << e;
  e = load_error(head + ped + "speed = 3\n");
  EXPECT_NE(e.find("pedestrians[0].speed: unknown key"), std::string::npos) << e;
  e = load_error(head + "[vehicle]\nspeed_mps = \"fast\"\n" + ped);
  EXPECT_NE(
      e.find("bad.toml:4:13: vehicle.speed_mps: expected a number in (0, 1000], got \"fast\""),
      std::string::npos)
      << e;
  e = load_error(head + "duration_s = = 3\n");
  EXPECT_NE(e.find("bad.toml:3"), std::string::npos) << e;
  e = load_error(head);
  EXPECT_NE(e.find("pedestrians"), std::string::npos) << e;
  e = load_error(head + "[[pedestrians]]\nname = \"p\"\n");
  EXPECT_NE(e.find("exactly one of dominance"), std::string::npos) << e;
  e = load_error(head + "[[pedestrians]]\nname = \"p\"\nparameters = { neighbor_dist = 15 }\n");
  EXPECT_NE(e.find("parameters.max_neighbors: missing"), std::string::npos) << e;
  e = load_error(head + "[[pedestrians]]\nname = \"p\"\ndominance = 0.5\nstart_y_m = 0.0\n");
  EXPECT_NE(e.find("start_y_m"), std::string::npos) << e;
  EXPECT_THROW(load_crossing_scenario(pdm::testing::temp_dir() / "missing.toml"), InputError);
  // Crossing files go through the same guard as scenario files (common/toml.h): a non-ASCII
  // character that toml++ 3.3.0 would mishandle is refused before it parses.
  e = load_error(head + "name =-exl\"\xEF\xAE\xBF\"\n" + ped);
  EXPECT_NE(
      e.find("/bad.toml:3:12: TOML syntax error: non-ASCII character outside a string or comment"),
      std::string::npos)
      << e;
}

TEST(Vehicle, RejectsOutOfRangeSettings) {
  const CrossingScenario sc = default_crossing_scenario();
  PlannerSettings pl;
  pl.safety_s = 1.5;
  try {
    run_crossing(sc, sc.cases[0], pl);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s: expected a number in [0, 1]"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pdm::navigation
