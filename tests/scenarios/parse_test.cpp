// Scenario files: the committed scenarios load as documented, and every kind of bad input gives
// one line naming the file, the line or key, and what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "pdm/scenarios/scenario.h"
#include "testing.h"

namespace pdm::scenarios {
namespace {

using ::testing::HasSubstr;

std::filesystem::path scenario_path(const std::string& name) {
  return pdm::testing::source_dir() / "scenarios" / (name + ".toml");
}

// A small valid scenario; the table-driven tests below break one thing at a time.
const std::string kValid = R"(format = "pdmkit-scenario"
format_version = 1
name = "tiny"
[simulation]
time_step_s = 0.1
duration_limit_s = 10.0
crowd_seed = 3
physics = "none"
body_radius_m = 0.25
[agent_defaults]
neighbor_dist_m = 15.0
max_neighbors = 10
time_horizon_s = 24.0
radius_m = 0.8
pref_speed_mps = 1.4
max_speed_mps = 2.5
time_horizon_obst_s = 2.0
[[obstacles]]
vertices = [[-1.0, 5.0], [1.0, 5.0], [1.0, 6.0], [-1.0, 6.0]]
[camera]
eye_m = [0.0, -10.0, 10.0]
target_m = [0.0, 0.0, 0.0]
vertical_fov_deg = 45.0
[[groups]]
role = "highlighted"
kind = "list"
agents = [{ start = [-5.0, 0.0], goal = [5.0, 0.0] }]
[[groups]]
role = "crowd"
kind = "grid"
origin = [-2.0, -3.0]
rows = 2
columns = 3
spacing_m = [2.0, -2.0]
goal_offset = [0.0, 20.0]
)";

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "fixture does not contain: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "bad.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ScenarioParse, ValidFixtureExpands) {
  const Scenario s = parse_scenario(kValid, "tiny.toml");
  EXPECT_EQ(s.name, "tiny");
  ASSERT_EQ(s.agents.size(), 7U);
  EXPECT_EQ(s.highlighted, 0U);
  EXPECT_EQ(s.agents[0].role, Role::highlighted);
  // Grid: row-major, column step x, row step y, goal = start + offset.
  EXPECT_EQ(s.agents[3].start, (sim::Vec2{2.0F, -3.0F}));
  EXPECT_EQ(s.agents[4].start, (sim::Vec2{-2.0F, -5.0F}));
  EXPECT_EQ(*s.agents[4].goal, (sim::Vec2{-2.0F, 15.0F}));
  EXPECT_FLOAT_EQ(s.agents[1].settings.time_horizon_s, 24.0F);
  EXPECT_FALSE(s.agents[1].settings.obstacle_radius_m.has_value());
  EXPECT_EQ(s.sha256, sha256_hex(kValid));
  EXPECT_EQ(s.obstacles.size(), 1U);
}

TEST(ScenarioParse, StudyScenariosLoadWithTheirCounts) {
  struct Expect {
    const char* name;
    std::size_t agents;
    std::size_t standing;
    bool walls;
  };
  for (const Expect e :
       {Expect{"pass_through", 41, 0, false}, Expect{"corridor", 6, 0, true},
        Expect{"standing_group", 6, 5, false}, Expect{"narrow_exit", 31, 0, true}}) {
    SCOPED_TRACE(e.name);
    const Scenario s = load_scenario(scenario_path(e.name));
    EXPECT_EQ(s.name, e.name);
    EXPECT_EQ(s.agents.size(), e.agents);
    std::size_t standing = 0;
    for (const auto& a : s.agents)
      standing += a.role == Role::standing ? 1 : 0;
    EXPECT_EQ(standing, e.standing);
    EXPECT_EQ(!s.obstacles.empty(), e.walls);
    EXPECT_EQ(s.highlighted_agent().role, Role::highlighted);
    EXPECT_FLOAT_EQ(s.time_step_s, 1.0F / 30.0F);
    EXPECT_EQ(s.sha256, sha256_file(scenario_path(e.name)));
    // The paper's defaults for everyone but where a file documents an exception.
    const auto& h = s.highlighted_agent().settings;
    EXPECT_FLOAT_EQ(h.neighbor_dist_m, 15.0F);
    EXPECT_EQ(h.max_neighbors, 10);
    EXPECT_FLOAT_EQ(h.time_horizon_s, 24.0F);
    EXPECT_FLOAT_EQ(h.radius_m, 0.8F);
    EXPECT_FLOAT_EQ(h.pref_speed_mps, 1.4F);
    EXPECT_TRUE(s.exit_line.has_value());
  }
}

TEST(ScenarioParse, StandingGroupHasNoGoalsAndARing) {
  const Scenario s = load_scenario(scenario_path("standing_group"));
  double cx = 0.0;
  for (const auto& a : s.agents)
    if (a.role == Role::standing) {
      EXPECT_FALSE(a.goal.has_value());
      EXPECT_NEAR(std::hypot(a.start.x, a.start.y), 0.8, 0.05);
      cx += a.start.x;
    }
  // Straight 16 m walk at the group.
  EXPECT_FLOAT_EQ(s.highlighted_agent().goal->x - s.highlighted_agent().start.x, 16.0F);
  EXPECT_NEAR(cx / 5.0, 0.0, 0.1);
}

TEST(ScenarioParse, CircleMatchesRvo2Example) {
  const Scenario s = load_scenario(pdm::testing::source_dir() / "scenarios/examples/circle.toml");
  ASSERT_EQ(s.agents.size(), 250U);
  EXPECT_FLOAT_EQ(s.time_step_s, 0.25F);
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    // RVO2 examples/Circle.cpp: 200.0f * Vector2(std::cos(i * 2.0f * M_PI / 250.0f), ...).
    const double angle = static_cast<double>(static_cast<float>(i) * 2.0F) * M_PI / 250.0F;
    const float x = 200.0F * static_cast<float>(std::cos(angle));
    const float y = 200.0F * static_cast<float>(std::sin(angle));
    ASSERT_EQ(s.agents[i].start.x, x) << i;
    ASSERT_EQ(s.agents[i].start.y, y) << i;
    ASSERT_EQ(s.agents[i].goal->x, -x) << i;
    ASSERT_EQ(s.agents[i].goal->y, -y) << i;
    EXPECT_FLOAT_EQ(s.agents[i].settings.radius_m, 1.5F);
  }
  EXPECT_EQ(s.highlighted, 0U);
}

TEST(ScenarioParse, SeedMovesJitteredCrowdOnly) {
  const Scenario a = load_scenario(scenario_path("pass_through"));
  Scenario b = a;
  apply_override(b, "seed=18");
  EXPECT_EQ(b.crowd_seed, 18U);
  EXPECT_EQ(a.highlighted_agent().start, b.highlighted_agent().start);
  int moved = 0;
  for (std::size_t i = 0; i < a.agents.size(); ++i)
    moved += a.agents[i].start == b.agents[i].start ? 0 : 1;
  EXPECT_EQ(moved, 40);
  // Same seed again: the same crowd, bit for bit.
  apply_override(b, "seed=17");
  for (std::size_t i = 0; i < a.agents.size(); ++i)
    EXPECT_EQ(a.agents[i].start, b.agents[i].start);
}

TEST(ScenarioParse, RandomInRectKeepsSeparationAndIsSeeded) {
  const std::string text = replace_once(kValid, R"(kind = "grid"
origin = [-2.0, -3.0]
rows = 2
columns = 3
spacing_m = [2.0, -2.0])",
                                        R"(kind = "random_in_rect"
count = 12
min = [-3.0, -8.0]
max = [3.0, -2.0]
min_separation_m = 1.2)");
  const Scenario s = parse_scenario(text, "rect.toml");
  ASSERT_EQ(s.agents.size(), 13U);
  for (std::size_t i = 1; i < s.agents.size(); ++i) {
    EXPECT_GE(s.agents[i].start.x, -3.0F);
    EXPECT_LE(s.agents[i].start.y, -2.0F);
    for (std::size_t j = i + 1; j < s.agents.size(); ++j)
      EXPECT_GE(std::hypot(s.agents[i].start.x - s.agents[j].start.x,
                           s.agents[i].start.y - s.agents[j].start.y),
                1.2F);
  }
  const Scenario again = parse_scenario(text, "rect.toml");
  for (std::size_t i = 0; i < s.agents.size(); ++i)
    EXPECT_EQ(s.agents[i].start, again.agents[i].start);
}

struct BadCase {
  const char* label;
  std::string from;
  std::string to;
  const char* expect;  // a regex the one-line message must match
};

class ScenarioErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(ScenarioErrors, OneLineNamingWhereAndWhat) {
  const BadCase& c = GetParam();
  const std::string message = error_of(replace_once(kValid, c.from, c.to));
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_TRUE(message.starts_with("bad.toml:")) << message;
  EXPECT_TRUE(std::regex_search(message, std::regex(c.expect))) << message;
}

// Line numbers refer to kValid above (the replacement keeps the line count unless noted).
INSTANTIATE_TEST_SUITE_P(
    Table, ScenarioErrors,
    ::testing::Values(
        BadCase{"syntax", "name = \"tiny\"", "name = \"tiny",
                R"(^bad\.toml:3:\d+: TOML syntax error)"},
        BadCase{"syntax_table", "[camera]", "[camera", R"(^bad\.toml:20:\d+: TOML syntax error)"},
        BadCase{"wrong_format", "\"pdmkit-scenario\"", "\"other\"",
                R"(^bad\.toml:1:\d+: format: expected "pdmkit-scenario")"},
        BadCase{"future_version", "format_version = 1", "format_version = 2",
                R"(^bad\.toml:2:\d+: format_version: expected an integer in \[1, 1\], got 2)"},
        BadCase{"bad_name", "name = \"tiny\"", "name = \"Tiny Scenario\"",
                R"(^bad\.toml:3:\d+: name: expected 1-64 characters)"},
        BadCase{"unknown_top", "name = \"tiny\"", "name = \"tiny\"\nspeed = 3",
                R"(^bad\.toml:4:\d+: speed: unknown key \(expected one of: format,)"},
        BadCase{"unknown_nested", "physics = \"none\"", "physics = \"none\"\nphysic = 1",
                R"(^bad\.toml:9:\d+: simulation\.physic: unknown key)"},
        BadCase{
            "dt_type", "time_step_s = 0.1", "time_step_s = \"fast\"",
            R"(^bad\.toml:5:\d+: simulation\.time_step_s: expected a number in \(0, 10\], got "fast")"},
        BadCase{
            "dt_negative", "time_step_s = 0.1", "time_step_s = -0.1",
            R"(^bad\.toml:5:\d+: simulation\.time_step_s: expected a number in \(0, 10\], got -0\.1)"},
        BadCase{"dt_nan", "time_step_s = 0.1", "time_step_s = nan",
                R"(^bad\.toml:5:\d+: simulation\.time_step_s: expected a number)"},
        BadCase{"missing_duration", "duration_limit_s = 10.0\n", "",
                R"(^bad\.toml:4:\d+: simulation\.duration_limit_s: missing required key)"},
        BadCase{
            "physics_choice", "physics = \"none\"", "physics = \"bullet\"",
            R"(^bad\.toml:8:\d+: simulation\.physics: expected one of "none", "box2d", got "bullet")"},
        BadCase{"seed_negative", "crowd_seed = 3", "crowd_seed = -3",
                R"(^bad\.toml:7:\d+: simulation\.crowd_seed: expected an integer)"},
        BadCase{
            "seed_float", "crowd_seed = 3", "crowd_seed = 3.5",
            R"(^bad\.toml:7:\d+: simulation\.crowd_seed: expected an integer in \[0, \d+\], got 3\.5)"},
        BadCase{
            "radius_range", "radius_m = 0.8", "radius_m = -1",
            R"(^bad\.toml:14:\d+: agent_defaults\.radius_m: expected a number in \(0, 10\], got -1)"},
        BadCase{"max_neighbors_float", "max_neighbors = 10", "max_neighbors = 10.5",
                R"(^bad\.toml:12:\d+: agent_defaults\.max_neighbors: expected an integer)"},
        BadCase{"default_missing", "time_horizon_s = 24.0\n", "",
                R"(agent_defaults\.time_horizon_s: missing required key)"},
        BadCase{
            "pref_over_max", "pref_speed_mps = 1.4", "pref_speed_mps = 3.0",
            R"(groups\[0\] \(groups\[0\]\): agent 0: pref_speed_mps 3 exceeds max_speed_mps 2\.5)"},
        BadCase{"clockwise", "[[-1.0, 5.0], [1.0, 5.0], [1.0, 6.0], [-1.0, 6.0]]",
                "[[-1.0, 5.0], [-1.0, 6.0], [1.0, 6.0], [1.0, 5.0]]",
                R"(^bad\.toml:19:\d+: obstacles\[0\]\.vertices: polygon is clockwise)"},
        BadCase{
            "self_intersecting", "[[-1.0, 5.0], [1.0, 5.0], [1.0, 6.0], [-1.0, 6.0]]",
            "[[-1.0, 5.0], [1.0, 6.0], [1.0, 5.0], [-1.0, 6.0], [-2.0, 5.5]]",
            R"(obstacles\[0\]\.vertices: polygon (is self-intersecting|is clockwise|has zero area))"},
        BadCase{"bowtie", "[[-1.0, 5.0], [1.0, 5.0], [1.0, 6.0], [-1.0, 6.0]]",
                "[[-1.0, 5.0], [1.0, 5.0], [-0.5, 6.0], [0.5, 6.0], [-1.2, 5.5]]",
                R"(obstacles\[0\]\.vertices: polygon is self-intersecting \(edges)"},
        BadCase{"one_vertex", "[[-1.0, 5.0], [1.0, 5.0], [1.0, 6.0], [-1.0, 6.0]]", "[[-1.0, 5.0]]",
                R"(obstacles\[0\]\.vertices: expected 2 to 1000 \[x, y\] points)"},
        BadCase{"duplicate_vertex", "[[-1.0, 5.0], [1.0, 5.0], [1.0, 6.0], [-1.0, 6.0]]",
                "[[-1.0, 5.0], [1.0, 5.0], [1.0, 5.0], [-1.0, 6.0]]",
                R"(obstacles\[0\]\.vertices: vertices 1 and 2 coincide)"},
        BadCase{"degenerate_segment", "[[-1.0, 5.0], [1.0, 5.0], [1.0, 6.0], [-1.0, 6.0]]",
                "[[1.0, 5.0], [1.0, 5.0]]",
                R"(obstacles\[0\]\.vertices: the two points of a segment coincide)"},
        BadCase{
            "vertex_3d", "[[-1.0, 5.0], [1.0, 5.0], [1.0, 6.0], [-1.0, 6.0]]",
            "[[-1.0, 5.0, 0.0], [1.0, 5.0], [1.0, 6.0]]",
            R"(obstacles\[0\]\.vertices: expected \[x, y\] \(two numbers\), got an array of 3)"},
        BadCase{
            "no_highlighted", "role = \"highlighted\"", "role = \"crowd\"",
            R"(^bad\.toml: groups: expected exactly one agent with role "highlighted", found 0)"},
        BadCase{"two_highlighted", "role = \"crowd\"", "role = \"highlighted\"",
                R"(expected exactly one agent with role "highlighted", found 7)"},
        BadCase{
            "role_choice", "role = \"crowd\"", "role = \"robot\"",
            R"(^bad\.toml:29:\d+: groups\[1\]\.role: expected one of "crowd", "standing", "highlighted", got "robot")"},
        BadCase{
            "kind_choice", "kind = \"grid\"", "kind = \"hex\"",
            R"(^bad\.toml:30:\d+: groups\[1\]\.kind: expected one of "list", "ring", "grid", "random_in_rect")"},
        BadCase{"list_goal_missing", ", goal = [5.0, 0.0]", "",
                R"(^bad\.toml:27:\d+: groups\[0\]\.agents\[0\]\.goal: missing required key)"},
        BadCase{"standing_with_goal", "role = \"crowd\"", "role = \"standing\"",
                R"(^bad\.toml:35:\d+: groups\[1\]\.goal_offset: standing agents have no goal)"},
        BadCase{
            "grid_rows_zero", "rows = 2", "rows = 0",
            R"(^bad\.toml:32:\d+: groups\[1\]\.rows: expected an integer in \[1, 10000\], got 0)"},
        BadCase{"grid_too_big", "columns = 3", "columns = 9000",
                R"(groups\[1\]\.columns: rows \* columns must be at most 10000)"},
        BadCase{"grid_unknown_key", "rows = 2", "rows = 2\ncount = 4",
                R"(^bad\.toml:33:\d+: groups\[1\]\.count: unknown key)"},
        BadCase{
            "start_overlap", "spacing_m = [2.0, -2.0]", "spacing_m = [0.3, -2.0]",
            R"(groups\[1\] \(groups\[1\]\) agent 1: starts within two body radii \(0\.5 m\) of groups\[1\] \(groups\[1\]\) agent 0)"},
        BadCase{"start_in_wall", "start = [-5.0, 0.0]", "start = [0.0, 5.5]",
                R"(groups\[0\] \(groups\[0\]\): agent 0 starts inside obstacle)"},
        BadCase{"camera_fov", "vertical_fov_deg = 45.0", "vertical_fov_deg = 180.0",
                R"(^bad\.toml:23:\d+: camera\.vertical_fov_deg: expected a number in \(0, 179\])"},
        BadCase{"camera_missing", "[camera]", "[camera_]",
                R"(^bad\.toml:20:\d+: camera_: unknown key)"},
        BadCase{"camera_eye_2d", "eye_m = [0.0, -10.0, 10.0]", "eye_m = [0.0, -10.0]",
                R"(^bad\.toml:21:\d+: camera\.eye_m: expected \[x, y, z\])"},
        BadCase{"groups_not_array", "[[groups]]\nrole = \"crowd\"", "[extra]\nrole = \"crowd\"",
                R"(extra: unknown key|groups)"},
        BadCase{"exit_line_degenerate", "[camera]",
                "[exit_line]\nfrom = [1.0, 1.0]\nto = [1.0, 1.0]\n[camera]",
                R"(exit_line\.to: exit line end points coincide)"},
        BadCase{"settings_unknown", "goal_offset = [0.0, 20.0]",
                "goal_offset = [0.0, 20.0]\nsettings = { radius = 1.0 }",
                R"(groups\[1\]\.settings\.radius: unknown key)"},
        BadCase{
            "override_index", "goal_offset = [0.0, 20.0]",
            "goal_offset = [0.0, 20.0]\noverrides = [{ index = 6, settings = { radius_m = 0.5 } }]",
            R"(groups\[1\]\.overrides\[0\]\.index: expected an integer in \[0, 5\], got 6)"},
        BadCase{"huge_coordinate", "origin = [-2.0, -3.0]", "origin = [-2.0, 1e300]",
                R"(groups\[1\]\.origin: expected a number in \[-1000000, 1000000\])"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.label); });

TEST(ScenarioParse, NonAsciiThatTomlppMishandlesIsRejectedCleanly) {
  // toml++ 3.3.0 hits TOML_UNREACHABLE on these (upstream #190; the first found by our fuzzer).
  EXPECT_EQ(error_of("aI= [[\xcf\xaf\x06"),
            "bad.toml:1:7: TOML syntax error: non-ASCII character outside a string or comment");
  EXPECT_EQ(error_of("s = \"\"\"\\\n\xc2\xa7\"\"\"\n"),
            "bad.toml:2:1: TOML syntax error: non-ASCII character right after a line-ending "
            "backslash in a multi-line string");
  EXPECT_EQ(error_of("s = \"\"\"\\\xc2\xa7\"\"\"\n"),
            "bad.toml:1:8: TOML syntax error: non-ASCII character after a backslash (not a TOML "
            "escape)");
  EXPECT_EQ(error_of("s = \"\"\"\\ \xc2\xa7\"\"\"\n"),
            "bad.toml:1:8: TOML syntax error: non-ASCII character after a backslash (not a TOML "
            "escape)");
  // A quote in the middle of an unquoted value does not open a string (found by the fuzzer:
  // toml++ scans the code point after it, U+FBBF here, as part of the value).
  EXPECT_EQ(error_of("s =-exl\"\xef\xae\xbf"),
            "bad.toml:1:9: TOML syntax error: non-ASCII character outside a string or comment");
  EXPECT_EQ(error_of("s = \"\\\xc2\xa7\"\n"),
            "bad.toml:1:6: TOML syntax error: non-ASCII character after a backslash (not a TOML "
            "escape)");
  // Non-ASCII inside strings and comments stays allowed.
  const std::string text = replace_once(kValid, "name = \"tiny\"",
                                        "name = \"tiny\"  # \xc2\xa7 comment\n"
                                        "description = \"caf\xc3\xa9 \xc2\xa7\"");
  EXPECT_EQ(parse_scenario(text, "ok.toml").description, "caf\xc3\xa9 \xc2\xa7");
}

TEST(ScenarioParse, WaypointsArePointsOrSegments) {
  const Scenario s = parse_scenario(
      replace_once(kValid, "goal = [5.0, 0.0] }",
                   "goal = [5.0, 0.0], waypoints = [[0.0, 1.0], { from = [2.0, -1.0], to = "
                   "[2.0, 1.0] }] }"),
      "ok.toml");
  const auto& w = s.agents[0].waypoints;
  ASSERT_EQ(w.size(), 2U);
  EXPECT_FALSE(w[0].is_segment());
  EXPECT_EQ(w[0].from, (sim::Vec2{0.0F, 1.0F}));
  EXPECT_TRUE(w[1].is_segment());
  EXPECT_EQ(w[1].from, (sim::Vec2{2.0F, -1.0F}));
  EXPECT_EQ(w[1].to, (sim::Vec2{2.0F, 1.0F}));
  EXPECT_EQ(s.pref_velocity_noise_mps, 0.0F);  // off unless the file asks for it
  // The study's doorway: a segment from wall to wall (its ends on the walls are allowed).
  const Scenario ne = load_scenario(scenario_path("narrow_exit"));
  ASSERT_EQ(ne.highlighted_agent().waypoints.size(), 1U);
  EXPECT_TRUE(ne.highlighted_agent().waypoints[0].is_segment());
  EXPECT_GT(ne.pref_velocity_noise_mps, 0.0F);
}

TEST(ScenarioParse, BadWaypointsAndNoiseNameTheKey) {
  auto with_waypoints = [](const std::string& list) {
    return error_of(replace_once(kValid, "goal = [5.0, 0.0] }",
                                 "goal = [5.0, 0.0], waypoints = " + list + " }"));
  };
  EXPECT_THAT(with_waypoints("[{ from = [2.0, 1.0], to = [2.0, 1.0] }]"),
              HasSubstr("bad.toml:27:92: groups[0].agents[0].waypoints[0].to: segment end points "
                        "coincide"));
  EXPECT_THAT(with_waypoints("[{ from = [2.0, 1.0], too = [2.0, 2.0] }]"),
              HasSubstr("waypoints[0].too: unknown key (expected one of: from, to)"));
  EXPECT_THAT(with_waypoints("[{ from = [2.0, 1.0] }]"),
              HasSubstr("waypoints[0].to: missing required key"));
  EXPECT_THAT(with_waypoints("[[1.0, 2.0, 3.0]]"), HasSubstr("waypoints: expected [x, y]"));
  // A segment whose midpoint is inside a wall (the obstacle spans x -1..1, y 5..6).
  EXPECT_THAT(with_waypoints("[{ from = [0.0, 5.2], to = [0.0, 5.8] }]"),
              HasSubstr("has a waypoint inside obstacle"));
  EXPECT_THAT(error_of(replace_once(kValid, "physics = \"none\"",
                                    "physics = \"none\"\npref_velocity_noise_mps = 2")),
              HasSubstr("simulation.pref_velocity_noise_mps: expected a number in [0, 1], got 2"));
  EXPECT_THAT(error_of(replace_once(kValid, "physics = \"none\"",
                                    "physics = \"none\"\nwaypoint_tolerance_m = 0")),
              HasSubstr("simulation.waypoint_tolerance_m: expected a number in (0, 100]"));
}

TEST(ScenarioParse, MissingFileNamesThePath) {
  try {
    load_scenario("/nonexistent/pt.toml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/pt.toml"));
  }
}

TEST(ScenarioParse, EveryTruncationFailsCleanly) {
  // Cutting a valid file anywhere must give an InputError or a valid scenario, never a crash.
  const std::string text = read_file(scenario_path("narrow_exit"));
  int errors = 0;
  for (std::size_t cut = 0; cut < text.size(); cut += 7) {
    try {
      parse_scenario(text.substr(0, cut), "cut.toml");
    } catch (const InputError& e) {
      ++errors;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  EXPECT_GT(errors, 0);
}

}  // namespace
}  // namespace pdm::scenarios
