// Parity with the reference library: RVO2 2.0.3's Blocks example (100 agents, four square blocks,
// 2000 steps) run through World must reproduce RVO2's own trajectories
// (../shared/data/rvo2/blocks.csv.gz) bit for bit, position and velocity of every agent at every
// step. The scenario and its preferred-velocity generator are specified in blocks.scenario.md
// beside the data; the test fails (it does not skip) when ../shared is missing.
#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/common/csv.h"
#include "pdm/sim/world.h"
#include "testing.h"

namespace pdm::sim {
namespace {

constexpr int kAgents = 100;
constexpr int kSteps = 2000;

// The scenario's 32-bit LCG: state 12345, s = s * 1664525 + 1013904223, draw (s >> 8) * 2^-24.
struct Lcg {
  std::uint32_t state = 12345U;
  float next() {
    state = state * 1664525U + 1013904223U;
    return static_cast<float>(state >> 8) * 0x1.0p-24F;
  }
};

struct BlocksScene {
  World world;
  std::vector<Vec2> goals;
};

BlocksScene make_blocks(int threads = 1) {
  BlocksScene scene{World(WorldSettings{0.25F, threads}), {}};
  AgentSettings settings;
  settings.neighbor_dist_m = 15.0F;
  settings.max_neighbors = 10;
  settings.time_horizon_s = 5.0F;
  settings.time_horizon_obst_s = 5.0F;
  settings.radius_m = 2.0F;
  settings.max_speed_mps = 2.0F;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      const auto a = static_cast<float>(55 + 10 * i);
      const auto b = static_cast<float>(55 + 10 * j);
      const Vec2 starts[4] = {{a, b}, {-a, b}, {a, -b}, {-a, -b}};
      const Vec2 goals[4] = {{-75.0F, -75.0F}, {75.0F, -75.0F}, {-75.0F, 75.0F}, {75.0F, 75.0F}};
      for (int k = 0; k < 4; ++k) {
        scene.world.add_agent(starts[k], settings);
        scene.goals.push_back(goals[k]);
      }
    }
  }
  const std::vector<std::vector<Vec2>> blocks{
      {{-10.0F, 40.0F}, {-40.0F, 40.0F}, {-40.0F, 10.0F}, {-10.0F, 10.0F}},
      {{10.0F, 40.0F}, {10.0F, 10.0F}, {40.0F, 10.0F}, {40.0F, 40.0F}},
      {{10.0F, -40.0F}, {40.0F, -40.0F}, {40.0F, -10.0F}, {10.0F, -10.0F}},
      {{-10.0F, -40.0F}, {-10.0F, -10.0F}, {-40.0F, -10.0F}, {-40.0F, -40.0F}}};
  for (const auto& block : blocks)
    scene.world.add_obstacle(block);
  return scene;
}

// The examples' rule (normalise by multiplying with 1/sqrt when farther than 1 m), then the
// LCG nudge, agents in index order.
Vec2 preferred_velocity(Vec2 position, Vec2 goal, Lcg& lcg) {
  Vec2 d = goal - position;
  const float s = d.x * d.x + d.y * d.y;
  if (s > 1.0F) {
    const float inv = 1.0F / std::sqrt(s);
    d = Vec2(d.x * inv, d.y * inv);
  }
  const float u1 = lcg.next();
  const float u2 = lcg.next();
  return {d.x + (u1 - 0.5F) * 0.0002F, d.y + (u2 - 0.5F) * 0.0002F};
}

void set_preferred_velocities(BlocksScene& scene, Lcg& lcg) {
  for (std::uint32_t i = 0; i < kAgents; ++i) {
    const AgentId id{i};
    scene.world.set_pref_velocity(
        id, preferred_velocity(scene.world.position(id), scene.goals[i], lcg));
  }
}

float parse_float(const std::string& field, long line) {
  float value = 0.0F;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (ec != std::errc() || end != field.data() + field.size()) {
    ADD_FAILURE() << "blocks.csv line " << line << ": '" << field << "' is not a float";
  }
  return value;
}

// x, y, vx, vy bit patterns, [step][agent][4], from the reference CSV.
std::vector<std::uint32_t> load_reference_bits(const std::filesystem::path& csv_gz) {
  const testing::ShellResult unzip = testing::run_shell("gzip -dc '" + csv_gz.string() + "'");
  EXPECT_EQ(unzip.rc, 0) << unzip.out.substr(0, 200);
  const CsvTable table = parse_csv_table(unzip.out, csv_gz.string());
  const std::vector<std::string> header{"step", "agent", "x", "y", "vx", "vy"};
  EXPECT_EQ(table.header, header);
  EXPECT_EQ(table.rows.size(), static_cast<std::size_t>((kSteps + 1) * kAgents));
  std::vector<std::uint32_t> bits(static_cast<std::size_t>((kSteps + 1) * kAgents * 4));
  for (const CsvRecord& row : table.rows) {
    if (row.fields.size() != 6) {
      ADD_FAILURE() << "blocks.csv line " << row.line << ": expected 6 fields";
      continue;
    }
    const int step = std::stoi(row.fields[0]);
    const int agent = std::stoi(row.fields[1]);
    if (step < 0 || step > kSteps || agent < 0 || agent >= kAgents) {
      ADD_FAILURE() << "blocks.csv line " << row.line << ": step/agent out of range";
      continue;
    }
    const auto base = (static_cast<std::size_t>(step) * kAgents + agent) * 4;
    for (std::size_t c = 0; c < 4; ++c)
      bits[base + c] = std::bit_cast<std::uint32_t>(parse_float(row.fields[2 + c], row.line));
  }
  return bits;
}

// Runs Blocks for kSteps and counts components whose bits differ from `reference` (stops at the
// first differing step; reports the first few differences).
std::size_t count_mismatches(const std::vector<std::uint32_t>& reference, int threads) {
  BlocksScene scene = make_blocks(threads);
  Lcg lcg;
  std::size_t mismatches = 0;
  for (int step = 0; step <= kSteps && mismatches == 0; ++step) {
    if (step > 0) {
      set_preferred_velocities(scene, lcg);
      scene.world.step();
    }
    for (std::uint32_t i = 0; i < kAgents; ++i) {
      const Vec2 p = scene.world.position({i});
      const Vec2 v = scene.world.velocity({i});
      const std::uint32_t got[4] = {
          std::bit_cast<std::uint32_t>(p.x), std::bit_cast<std::uint32_t>(p.y),
          std::bit_cast<std::uint32_t>(v.x), std::bit_cast<std::uint32_t>(v.y)};
      const std::size_t base = (static_cast<std::size_t>(step) * kAgents + i) * 4;
      for (std::size_t c = 0; c < 4; ++c) {
        if (got[c] == reference[base + c]) continue;
        if (++mismatches <= 5) {
          ADD_FAILURE() << "step " << step << " agent " << i << " component " << c << ": got "
                        << std::bit_cast<float>(got[c]) << ", RVO2 "
                        << std::bit_cast<float>(reference[base + c]);
        }
      }
    }
  }
  return mismatches;
}

TEST(Rvo2Parity, LcgAndFirstPreferredVelocitiesMatchTheSpecification) {
  Lcg lcg;
  EXPECT_EQ(lcg.next(), 0x1.4e47p-6F);
  EXPECT_EQ(lcg.state, 87628868U);
  EXPECT_EQ(lcg.next(), 0x1.0f1e8p-6F);
  EXPECT_EQ(lcg.next(), 0x1.161884p-1F);
  EXPECT_EQ(lcg.next(), 0x1.451224p-1F);
  EXPECT_EQ(lcg.state, 2726892157U);

  BlocksScene scene = make_blocks();
  Lcg fresh;
  set_preferred_velocities(scene, fresh);
  EXPECT_EQ(scene.world.pref_velocity({0}), Vec2(-0x1.6a1678p-1F, -0x1.6a1692p-1F));
  EXPECT_EQ(scene.world.pref_velocity({1}), Vec2(0x1.6a0b08p-1F, -0x1.6a065cp-1F));
  EXPECT_EQ(scene.world.obstacle_vertex_count(), 16U);  // processObstacles splits no edge
}

TEST(Rvo2Parity, BlocksTrajectoriesAreBitIdenticalToRvo2ForAllSteps) {
  const auto shared = testing::shared_dir();
  ASSERT_TRUE(shared.has_value()) << "../shared (with data/rvo2/blocks.csv.gz) must sit beside "
                                     "the checkout: this parity test needs RVO2's trajectories";
  const std::vector<std::uint32_t> reference =
      load_reference_bits(*shared / "data" / "rvo2" / "blocks.csv.gz");
  ASSERT_FALSE(::testing::Test::HasFailure());

  for (const int threads : {1, 2}) {
    SCOPED_TRACE("threads = " + std::to_string(threads));
    EXPECT_EQ(count_mismatches(reference, threads), 0U);
  }
}

}  // namespace
}  // namespace pdm::sim
