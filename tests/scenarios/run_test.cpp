// Running the study scenarios: safety invariants, liveness, determinism and the behaviour the
// perception study relies on. Numbers in comments were measured with this build.
#include "pdm/scenarios/run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "pdm/scenarios/scenario.h"
#include "pdm/scenarios/trajectory_io.h"
#include "testing.h"

namespace pdm::scenarios {
namespace {

// Bodies (0.25 m) may touch but not overlap by more than 1 cm; Box2D's linear slop is 0.5 cm.
constexpr double kBodyOverlapTolerance_m = 0.01;

Scenario study(const std::string& name, PhysicsMode physics = PhysicsMode::none) {
  Scenario s = load_scenario(pdm::testing::source_dir() / "scenarios" / (name + ".toml"));
  s.physics = physics;
  return s;
}

RunSummary run_all(const Scenario& s, int threads = 1) {
  RunOptions o;
  o.stop = StopRule::all_arrived;
  o.record_every_n_steps = 0;
  o.threads = threads;
  return run_scenario(s, o).summary;
}

struct Case {
  const char* name;
  PhysicsMode physics;
};

class StudyRun : public ::testing::TestWithParam<Case> {};

TEST_P(StudyRun, EveryoneArrivesWithoutOverlapOrWallPenetration) {
  const Scenario s = study(GetParam().name, GetParam().physics);
  const RunSummary r = run_all(s);
  EXPECT_TRUE(r.not_arrived.empty()) << r.not_arrived.size() << " agents still walking";
  ASSERT_TRUE(r.all_arrived_time_s.has_value());
  EXPECT_LT(*r.all_arrived_time_s, s.duration_limit_s);
  ASSERT_TRUE(r.highlighted_arrival_time_s.has_value());
  EXPECT_LE(r.max_body_overlap_m, kBodyOverlapTolerance_m);
  EXPECT_EQ(r.wall_crossings, 0);
  if (!s.obstacles.empty()) {
    EXPECT_GE(r.min_wall_clearance_m, -kBodyOverlapTolerance_m);
  }
  // The highlighted agent walks at least the straight distance, and not absurdly more.
  const double straight = std::hypot(s.highlighted_agent().goal->x - s.highlighted_agent().start.x,
                                     s.highlighted_agent().goal->y - s.highlighted_agent().start.y);
  EXPECT_GE(r.highlighted_path_length_m, straight - s.goal_tolerance_m - 1e-3);
  EXPECT_LT(r.highlighted_path_length_m, 1.5 * straight);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, StudyRun,
                         ::testing::Values(Case{"pass_through", PhysicsMode::none},
                                           Case{"pass_through", PhysicsMode::box2d},
                                           Case{"corridor", PhysicsMode::none},
                                           Case{"corridor", PhysicsMode::box2d},
                                           Case{"standing_group", PhysicsMode::none},
                                           Case{"standing_group", PhysicsMode::box2d},
                                           Case{"narrow_exit", PhysicsMode::none},
                                           Case{"narrow_exit", PhysicsMode::box2d}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.name) + "_" +
                                  std::string(to_string(info.param.physics));
                         });

// The question videos of Narrow Exit: the 12 variants `pdm stimuli design --seed 1` draws for it
// (manifest.csv: neighbor_dist, max_neighbors, planning_horizon, radius, pref_speed). Each one
// must get everybody out and to their goals before the limit, without overlaps or wall contact.
constexpr MotionParameters kNarrowExitDesignSeed1[] = {
    {25.481, 6, 20.732, 0.635, 1.27},   {24.857, 14, 12.457, 1.305, 1.328},
    {7.846, 35, 10.947, 0.482, 1.598},  {6.581, 33, 15.792, 0.655, 2.008},
    {18.989, 21, 13.083, 1.09, 2.118},  {9.363, 14, 6.126, 0.416, 1.378},
    {11.828, 33, 4.203, 0.98, 1.633},   {23.086, 10, 14.722, 0.635, 1.85},
    {15.056, 37, 13.551, 0.344, 1.373}, {11.962, 28, 10.865, 1.176, 1.625},
    {7.437, 7, 23.588, 1.161, 1.773},   {13.629, 7, 17.918, 0.461, 1.736}};

TEST(NarrowExit, EveryDesignVariantCompletes) {
  const Scenario base = study("narrow_exit");
  for (std::size_t v = 0; v < std::size(kNarrowExitDesignSeed1); ++v) {
    SCOPED_TRACE("NE-" + std::to_string(v + 1));
    Scenario s = base;
    set_highlighted_parameters(s, kNarrowExitDesignSeed1[v]);
    const RunSummary r = run_all(s);
    EXPECT_TRUE(r.not_arrived.empty()) << r.not_arrived.size() << " agents still walking";
    ASSERT_TRUE(r.highlighted_exit_time_s.has_value());
    // Measured 8.2-20.9 s; the clip must stay short enough to render and watch.
    EXPECT_LT(*r.highlighted_exit_time_s, 30.0);
    EXPECT_LE(r.max_body_overlap_m, kBodyOverlapTolerance_m);
    EXPECT_EQ(r.wall_crossings, 0);
  }
}

// Short planning horizon + high preferred speed (the paper's dominant direction) leaves sooner
// than the defaults: with the file's crowd, and on average over eight crowd seeds. Measured exits
// (s), seeds 41-48: defaults 20.7 16.9 23.6 11.9 15.2 19.5 14.0 19.1 (mean 17.6); horizon 1 s at
// 2.2 m/s 7.5 7.9 6.8 21.7 13.2 7.2 6.9 8.5 (mean 10.0). Single runs scatter (seed 44).
TEST(NarrowExit, ShortHorizonAndHighSpeedExitSooner) {
  const Scenario file = study("narrow_exit");
  const int seeds = 8;
  double sum_dominant = 0.0;
  double sum_reference = 0.0;
  int sooner = 0;
  for (int k = 0; k < seeds; ++k) {
    Scenario base = file;
    apply_override(base, "seed=" + std::to_string(file.crowd_seed + k));
    SCOPED_TRACE("seed " + std::to_string(base.crowd_seed));
    Scenario dominant = base;
    apply_override(dominant, "highlighted.planning_horizon=1");
    apply_override(dominant, "highlighted.pref_speed=2.2");
    RunOptions o;
    o.record_every_n_steps = 0;
    const RunSummary d = run_scenario(dominant, o).summary;
    const RunSummary ref = run_scenario(base, o).summary;
    ASSERT_TRUE(d.highlighted_exit_time_s.has_value());
    ASSERT_TRUE(ref.highlighted_exit_time_s.has_value());
    if (k == 0) {
      EXPECT_LT(*d.highlighted_exit_time_s, 0.75 * *ref.highlighted_exit_time_s);
    }
    sooner += *d.highlighted_exit_time_s < *ref.highlighted_exit_time_s ? 1 : 0;
    sum_dominant += *d.highlighted_exit_time_s;
    sum_reference += *ref.highlighted_exit_time_s;
  }
  EXPECT_GE(sooner, 6);
  EXPECT_LT(sum_dominant, 0.75 * sum_reference);  // clearly sooner, not by a step or two
}

// The doorway as a segment: an agent standing beside the opening, whose straight line to a point
// waypoint 1.2 m outside runs into the wall, heads along the wall for the opening and is through
// it sooner (measured 2.03 s; the point waypoint, which ORCA's wall constraint clips, 2.56 s).
TEST(NarrowExit, SegmentDoorwayLeadsAlongTheWall) {
  auto lone = [](const std::string& waypoint) {
    std::string text = read_file(pdm::testing::source_dir() / "scenarios" / "narrow_exit.toml");
    const std::string agents =
        "agents = [{ start = [-5.2, 0.0], waypoints = [{ from = [6.0, "
        "-0.8], to = [6.0, 0.8] }], goal = [9.0, -3.0] }]";
    const auto at = text.find(agents);
    if (at == std::string::npos) {
      ADD_FAILURE() << "narrow_exit.toml no longer lists the highlighted agent as expected";
      return RunSummary{};
    }
    text.replace(
        at, agents.size(),
        "agents = [{ start = [5.6, 3.0], waypoints = [" + waypoint + "], goal = [9.0, -3.0] }]");
    // Only the highlighted agent: drop the crowd group (the file's last table).
    text = text.substr(0, text.find("[[groups]]\nname = \"crowd\""));
    Scenario s = parse_scenario(text, "lone.toml");
    apply_override(s, "duration=15");
    return run_all(s);
  };
  const RunSummary segment = lone("{ from = [6.0, -0.8], to = [6.0, 0.8] }");
  ASSERT_TRUE(segment.highlighted_exit_time_s.has_value());
  const RunSummary point = lone("[7.2, 0.0]");
  EXPECT_LT(*segment.highlighted_exit_time_s, point.highlighted_exit_time_s.value_or(15.0) - 0.25);
  // About the straight 2.5 m to the opening at 1.4 m/s (1.8 s).
  EXPECT_LT(*segment.highlighted_exit_time_s, 2.3);
  EXPECT_EQ(segment.wall_crossings, 0);
}

TEST(StandingGroup, ShortHorizonWalksAMoreDirectPath) {
  Scenario base = study("standing_group");
  Scenario short_horizon = base;
  apply_override(short_horizon, "highlighted.planning_horizon=1");
  const RunSummary a = run_all(short_horizon);
  const RunSummary b = run_all(base);
  EXPECT_LT(a.highlighted_path_length_m, b.highlighted_path_length_m);
  // It also passes closer to the group.
  EXPECT_LT(a.highlighted_min_center_distance_m, b.highlighted_min_center_distance_m);
}

TEST(StandingGroup, StandingAgentsYieldButStayNearby) {
  const Scenario s = study("standing_group");
  RunOptions o;
  o.stop = StopRule::all_arrived;
  const RunResult r = run_scenario(s, o);
  const auto& t = r.trajectory;
  double max_move = 0.0;
  for (std::size_t a = 0; a < s.agents.size(); ++a) {
    if (s.agents[a].role != Role::standing) continue;
    const sim::Vec2 p = t.position(t.frame_count() - 1, a);
    max_move = std::max(max_move, static_cast<double>(std::hypot(p.x - s.agents[a].start.x,
                                                                 p.y - s.agents[a].start.y)));
  }
  EXPECT_GT(max_move, 0.0);  // reciprocal: they do give way
  EXPECT_LT(max_move, 2.0);  // but they do not walk off
}

// All 2^5 corners of the paper's parameter box complete (everyone arrives before the limit).
void expect_corners_complete(const std::string& name) {
  const Scenario base = study(name);
  for (int corner = 0; corner < 32; ++corner) {
    MotionParameters p{};
    for (std::size_t k = 0; k < kMotionParameterCount; ++k)
      p[k] = (corner >> k & 1) ? kMotionParameters[k].max : kMotionParameters[k].min;
    Scenario s = base;
    set_highlighted_parameters(s, p);
    const RunSummary r = run_all(s);
    EXPECT_TRUE(r.not_arrived.empty()) << name << " corner " << corner;
    EXPECT_LE(r.max_body_overlap_m, kBodyOverlapTolerance_m) << name << " corner " << corner;
    EXPECT_EQ(r.wall_crossings, 0) << name << " corner " << corner;
  }
}

TEST(ParameterBox, StandingGroupCornersComplete) {
  expect_corners_complete("standing_group");
}
TEST(ParameterBox, CorridorCornersComplete) {
  expect_corners_complete("corridor");
}
TEST(ParameterBox, NarrowExitCornersComplete) {
  expect_corners_complete("narrow_exit");
}

std::string csv_hash(const Scenario& s, int threads) {
  RunOptions o;
  o.threads = threads;
  return sha256_hex(trajectory_csv(s, run_scenario(s, o)));
}

TEST(Determinism, TwoRunsAndThreadCountsGiveIdenticalTrajectories) {
  for (const char* name : {"pass_through", "narrow_exit"}) {
    SCOPED_TRACE(name);
    Scenario s = study(name);
    apply_override(s, "duration=4");
    const std::string one = csv_hash(s, 1);
    EXPECT_EQ(one, csv_hash(s, 1));
    EXPECT_EQ(one, csv_hash(s, 2));
    apply_override(s, "physics=box2d");
    const std::string box = csv_hash(s, 1);
    EXPECT_EQ(box, csv_hash(s, 2));
    EXPECT_NE(box, one);
  }
}

TEST(Determinism, PreferredVelocityNoiseIsSeededAndActive) {
  Scenario s = study("narrow_exit");
  apply_override(s, "duration=4");
  const std::string noisy = csv_hash(s, 1);
  Scenario quiet = s;
  quiet.pref_velocity_noise_mps = 0.0F;
  EXPECT_NE(noisy, csv_hash(quiet, 1));
  apply_override(s, "seed=7");  // the noise follows the crowd seed
  EXPECT_NE(noisy, csv_hash(s, 1));
}

TEST(Determinism, SeedChangesTheCrowd) {
  Scenario s = study("pass_through");
  apply_override(s, "duration=3");
  const std::string a = csv_hash(s, 1);
  apply_override(s, "seed=99");
  EXPECT_NE(a, csv_hash(s, 1));
}

TEST(TrajectoryCsv, HeaderAndRowsFollowTheFormat) {
  Scenario s = study("corridor");
  apply_override(s, "duration=1");
  RunOptions o;
  o.record_every_n_steps = 3;
  o.stop = StopRule::duration_limit;
  const RunResult r = run_scenario(s, o);
  const auto path = pdm::testing::temp_dir() / "traj.csv";
  write_trajectory_csv(path, s, r);
  const std::string text = read_file(path);
  EXPECT_TRUE(text.starts_with("# pdmkit trajectories format_version=1 tool=pdm "));
  EXPECT_NE(text.find("scenario=corridor scenario_sha256=" + s.sha256 + " seed=23"),
            std::string::npos);
  EXPECT_NE(text.find(" dt=0.033333335 physics=none highlighted=0 record_every=3\n"),
            std::string::npos);
  EXPECT_NE(text.find("\nframe,time,agent,x,y,vx,vy\n0,0,0,-9.5,1.2,0,0\n"), std::string::npos);
  // 30 steps recorded every 3rd plus the start: 11 frames of 6 agents.
  EXPECT_EQ(r.trajectory.frame_count(), 11U);
  std::size_t rows = 0;
  for (char c : text)
    rows += c == '\n' ? 1 : 0;
  EXPECT_EQ(rows, 4U + 11U * 6U);
}

TEST(Summary, ArrivalWithinGraceEndsTheRun) {
  const Scenario s = study("standing_group");
  RunOptions o;
  o.record_every_n_steps = 0;
  const RunSummary r = run_scenario(s, o).summary;
  ASSERT_TRUE(r.highlighted_arrival_time_s.has_value());
  EXPECT_NEAR(r.simulated_time_s, *r.highlighted_arrival_time_s + s.arrival_grace_s, 0.05);
  ASSERT_TRUE(r.highlighted_exit_time_s.has_value());
  EXPECT_LT(*r.highlighted_exit_time_s, *r.highlighted_arrival_time_s);
  const std::string text = format_summary(s, r);
  EXPECT_NE(text.find("highlighted arrival:"), std::string::npos);
}

}  // namespace
}  // namespace pdm::scenarios
