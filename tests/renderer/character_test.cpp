#include "pdm/renderer/character.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "pdm/common/error.h"
#include "testing.h"

namespace pdm::renderer {
namespace {

struct Extent {
  float min_y = 1e9F, max_y = -1e9F;
};

Extent extent(const SkinnedVertices& v) {
  Extent e;
  for (const auto& p : v.positions_m)
    e.min_y = std::min(e.min_y, p[1]), e.max_y = std::max(e.max_y, p[1]);
  return e;
}

// Largest vertex displacement between two poses, and how many vertices moved more than 2 cm.
std::pair<double, std::size_t> motion(const Character& c, const PoseState& a, const PoseState& b) {
  SkinnedVertices va, vb;
  c.skin(a, va);
  c.skin(b, vb);
  double largest = 0;
  std::size_t moved = 0;
  for (std::size_t i = 0; i < va.positions_m.size(); ++i) {
    const double d = std::hypot(va.positions_m[i][0] - vb.positions_m[i][0],
                                va.positions_m[i][1] - vb.positions_m[i][1],
                                va.positions_m[i][2] - vb.positions_m[i][2]);
    largest = std::max(largest, d);
    moved += d > 0.02 ? 1 : 0;
  }
  return {largest, moved};
}

std::string error_of(const std::filesystem::path& path) {
  try {
    (void)Character::load(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DefaultCharacter, LoadsWithWalkAndIdleClips) {
  const Character c = Character::load_default();
  EXPECT_EQ(c.walk_clip(), "walk");
  EXPECT_EQ(c.idle_clip(), "idle");
  EXPECT_GE(c.triangle_count(), 300U);
  EXPECT_LE(c.triangle_count(), 1000U);
  // the generator's walk: 0.62 m ankle sweep during a 60 % stance -> 1.033 m per 1 s cycle
  EXPECT_NEAR(c.walk_cycle_s(), 1.0, 1e-6);
  EXPECT_NEAR(c.stride_m(), 0.62 / 0.6, 0.02);
  SkinnedVertices idle;
  c.skin({0.0, 0.0, 0.0}, idle);
  const Extent e = extent(idle);
  EXPECT_NEAR(e.min_y, 0.0F, 1e-4F);
  EXPECT_NEAR(e.max_y, 1.75F, 1e-3F);
}

TEST(DefaultCharacter, WalkPosesDifferOverTheCycleAndFeetStayOnTheGround) {
  const Character c = Character::load_default();
  const auto [largest, moved] = motion(c, {0.0, 1.0, 0.0}, {0.5, 1.0, 0.0});
  EXPECT_GT(largest, 0.3);  // legs swap
  for (double phase = 0; phase < 1; phase += 0.1) {
    SkinnedVertices v;
    c.skin({phase, 1.0, 0.0}, v);
    EXPECT_NEAR(extent(v).min_y, 0.0F, 0.02F) << "phase " << phase;  // a foot is always down
  }
}

TEST(DefaultCharacter, ShirtTrousersAndSkinRegionsComeFromMaterials) {
  const Character c = Character::load_default();
  const auto& r = c.regions();
  for (Region want : {Region::shirt, Region::trousers, Region::skin, Region::material})
    EXPECT_TRUE(std::find(r.begin(), r.end(), want) != r.end()) << static_cast<int>(want);
}

TEST(CharacterErrors, MissingModelIsOneLineErrorNamingTheFile) {
  const auto path = pdm::testing::temp_dir() / "nope.glb";
  const std::string message = error_of(path);
  EXPECT_NE(message.find("nope.glb"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(CharacterErrors, CorruptModelIsOneLineErrorNamingTheFile) {
  const auto path = pdm::testing::temp_dir() / "broken.glb";
  {
    std::ofstream out(path, std::ios::binary);
    constexpr char kHeader[] = "glTF\x02\x00\x00\x00 this is not a model";
    out.write(kHeader, sizeof kHeader - 1);
  }
  const std::string message = error_of(path);
  EXPECT_NE(message.find("broken.glb"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(ThirdPartyCharacters, CesiumManWalkAnimates) {
  PDM_REQUIRE_SHARED();
  const Character c =
      Character::load(*pdm::testing::shared_dir() / "assets/cesium-man/CesiumMan.glb");
  EXPECT_FALSE(c.walk_clip().empty());
  EXPECT_NEAR(c.walk_cycle_s(), 2.0, 1e-3);  // 2000 ticks at 1000 ticks/s
  SkinnedVertices rest;
  c.skin({0.0, 0.0, 0.0}, rest);
  EXPECT_NEAR(extent(rest).max_y - extent(rest).min_y, 1.75F, 1e-3F);  // Z-up file, scaled
  const auto [largest, moved] = motion(c, {0.0, 1.0, 0.0}, {0.5, 1.0, 0.0});
  EXPECT_GT(largest, 0.2);
  EXPECT_GT(moved, c.vertex_count() / 4);
}

TEST(ThirdPartyCharacters, RobotExpressiveRigidPartsFollowTheirNodes) {
  PDM_REQUIRE_SHARED();
  const Character c =
      Character::load(*pdm::testing::shared_dir() / "assets/robot-expressive/RobotExpressive.glb");
  EXPECT_EQ(c.walk_clip(), "Walking");  // not WalkJump or Running
  EXPECT_EQ(c.idle_clip(), "Idle");
  EXPECT_EQ(c.clip_names().size(), 14U);
  const auto [largest, moved] = motion(c, {0.0, 1.0, 0.0}, {0.5, 1.0, 0.0});
  EXPECT_GT(largest, 0.2);
  // The 4 skinned hand meshes hold 1,108 of 7,068 vertices; if rigid parts were frozen at
  // most those could move.
  EXPECT_GT(moved, c.vertex_count() / 2);
}

}  // namespace
}  // namespace pdm::renderer
