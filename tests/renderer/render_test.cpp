#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include "fixtures.h"
#include "pdm/common/error.h"
#include "pdm/renderer/renderer.h"
#include "testing.h"

namespace pdm::renderer {
namespace {

// The test's own pinhole projection of a simulation-frame point (x, y ground, z up) to pixel
// coordinates (x right, y down), from the camera's eye, target and vertical field of view.
std::array<double, 2> project(const Camera& cam, int width, int height, std::array<double, 3> p) {
  auto sub = [](std::array<double, 3> a, std::array<double, 3> b) {
    return std::array<double, 3>{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  };
  auto dotp = [](std::array<double, 3> a, std::array<double, 3> b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  auto cross = [](std::array<double, 3> a, std::array<double, 3> b) {
    return std::array<double, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                                 a[0] * b[1] - a[1] * b[0]};
  };
  auto unit = [&](std::array<double, 3> a) {
    const double n = std::sqrt(dotp(a, a));
    return std::array<double, 3>{a[0] / n, a[1] / n, a[2] / n};
  };
  const std::array<double, 3> eye{cam.eye_m[0], cam.eye_m[1], cam.eye_m[2]};
  const std::array<double, 3> target{cam.target_m[0], cam.target_m[1], cam.target_m[2]};
  const auto f = unit(sub(target, eye));
  const auto s = unit(cross(f, {0, 0, 1}));
  const auto u = cross(s, f);
  const auto d = sub(p, eye);
  const double t = std::tan(cam.vertical_fov_deg * M_PI / 360.0);
  const double aspect = static_cast<double>(width) / height;
  const double nx = dotp(d, s) / (dotp(d, f) * t * aspect), ny = dotp(d, u) / (dotp(d, f) * t);
  return {(nx + 1) / 2 * width, (1 - ny) / 2 * height};
}

bool is_red(std::array<std::uint8_t, 4> p) {
  return p[0] > 110 && p[0] > 3 * p[1] && p[0] > 3 * p[2];
}
bool is_yellow(std::array<std::uint8_t, 4> p) {
  return p[0] > 150 && p[1] > 120 && p[2] < 70 && p[1] > 2 * p[2];
}

struct Counts {
  int red_near = 0, yellow_near = 0, red_far = 0, yellow_far = 0;
};

// Red/yellow pixels within `radius_px` of the highlighted agent's projected position and
// everywhere else.
Counts count_colours(const Image& img, std::array<double, 2> centre, double radius_px) {
  Counts c;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto p = img.pixel(x, y);
      const bool near = std::hypot(x - centre[0], y - centre[1]) < radius_px;
      if (is_red(p)) (near ? c.red_near : c.red_far)++;
      if (is_yellow(p)) (near ? c.yellow_near : c.yellow_far)++;
    }
  return c;
}

class RenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    settings.width = 320;
    settings.height = 180;
  }
  Character character = Character::load_default();
  RenderScene scene = testing::three_agent_scene();
  RenderSettings settings;
};

TEST_F(RenderTest, HighlightedAgentHasRedShirtAndYellowDiskWhereItProjects) {
  const auto plan = plan_animation(scene, testing::three_agents(40), character, 30);
  Renderer renderer(settings, character);
  Image img;
  for (std::size_t frame : {0U, 35U}) {
    renderer.render(scene, plan, frame, img);
    const sim::Vec2 at = plan.at(frame, 0).position_m;
    const auto chest = project(scene.camera, img.width, img.height, {at.x, at.y, 1.25});
    const auto feet = project(scene.camera, img.width, img.height, {at.x, at.y, 0.0});
    // A 1.75 m figure spans |chest - feet| * 1.75 / 1.25 pixels; look within that of the chest.
    const double radius = std::hypot(chest[0] - feet[0], chest[1] - feet[1]) * 1.2;
    const Counts c = count_colours(img, chest, radius);
    EXPECT_GT(c.red_near, 15) << "frame " << frame;
    EXPECT_GT(c.yellow_near, 15) << "frame " << frame;
    EXPECT_EQ(c.red_far, 0) << "frame " << frame;
    EXPECT_EQ(c.yellow_far, 0) << "frame " << frame;
    // the shirt sits at the projected chest: a red pixel within a few pixels of it
    bool red_at_chest = false;
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx)
        red_at_chest |=
            is_red(img.pixel(static_cast<int>(chest[0]) + dx, static_cast<int>(chest[1]) + dy));
    EXPECT_TRUE(red_at_chest) << "frame " << frame;
  }
}

TEST_F(RenderTest, WithoutHighlightNoRedOrYellowAnywhere) {
  scene.agents[0].role = AgentRole::crowd;
  const auto plan = plan_animation(scene, testing::three_agents(10), character, 30);
  Renderer renderer(settings, character);
  Image img;
  renderer.render(scene, plan, 5, img);
  const Counts c = count_colours(img, {-1000, -1000}, 1);
  EXPECT_EQ(c.red_far, 0);
  EXPECT_EQ(c.yellow_far, 0);
}

TEST_F(RenderTest, SameInputsGivePixelIdenticalFrames) {
  const auto plan = plan_animation(scene, testing::three_agents(20), character, 30);
  Image a, b, c;
  {
    Renderer first(settings, character);
    first.render(scene, plan, 12, a);
    first.render(scene, plan, 3, c);
    first.render(scene, plan, 12, b);  // same renderer, after another frame
  }
  EXPECT_EQ(a.rgba, b.rgba);
  Renderer second(settings, character);
  second.render(scene, plan, 12, c);
  EXPECT_EQ(a.rgba, c.rgba);
}

// Each frame redraws only the agents' screen rectangle over a background drawn once; the pixels
// must be those of drawing the whole frame, with and without MSAA, in every frame (agents
// entering, crossing and leaving the rectangle) and after the scene's camera changes.
TEST_F(RenderTest, AgentRectangleRedrawEqualsFullRedraw) {
  const auto plan = plan_animation(scene, testing::three_agents(40), character, 30);
  for (const int msaa : {4, 1}) {
    settings.msaa_samples = msaa;
    Renderer partial(settings, character), full(settings, character);
    full.set_full_redraw(true);
    Image a, b;
    std::size_t differing = 0;
    for (std::size_t f = 0; f < plan.frame_count(); f += 3) {
      partial.render(scene, plan, f, a);
      full.render(scene, plan, f, b);
      differing += a.rgba != b.rgba;
    }
    EXPECT_EQ(differing, 0U) << "msaa " << msaa;
    RenderScene moved = scene;
    moved.camera.eye_m[0] += 1.5F;  // a new camera: the background must be redrawn
    partial.render(moved, plan, 10, a);
    full.render(moved, plan, 10, b);
    EXPECT_EQ(a.rgba, b.rgba) << "msaa " << msaa;
    partial.render(scene, plan, 10, a);
    EXPECT_NE(a.rgba, b.rgba) << "the camera change must show";
  }
}

TEST_F(RenderTest, FramesDoNotDependOnLlvmpipeThreadCount) {
  std::set<std::string> hashes;
  for (const char* threads : {"0", "1", "3"}) {
    const std::string cmd = std::string("LP_NUM_THREADS=") + threads + " " + PDM_FRAME_HASH_TOOL;
    std::FILE* pipe = popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    char line[128] = {};
    const bool got = std::fgets(line, sizeof line, pipe) != nullptr;
    ASSERT_EQ(pclose(pipe), 0) << cmd;
    ASSERT_TRUE(got);
    ASSERT_EQ(std::string(line).size(), 65U) << line;  // 64 hex digits + newline
    hashes.insert(line);
  }
  EXPECT_EQ(hashes.size(), 1U);
}

TEST_F(RenderTest, AntiAliasingSmoothsEdges) {
  const auto plan = plan_animation(scene, testing::three_agents(10), character, 30);
  Image aa, hard;
  Renderer(settings, character).render(scene, plan, 0, aa);
  settings.msaa_samples = 1;
  Renderer(settings, character).render(scene, plan, 0, hard);
  // MSAA creates in-between colours at edges: more distinct colours than without.
  auto distinct = [](const Image& img) {
    std::set<std::uint32_t> colours;
    for (std::size_t i = 0; i < img.rgba.size(); i += 4)
      colours.insert(img.rgba[i] << 16 | img.rgba[i + 1] << 8 | img.rgba[i + 2]);
    return colours.size();
  };
  EXPECT_GT(distinct(aa), distinct(hard));
}

TEST(AnimationPlan, InterpolatesBetweenSamplesAndMatchesWalkRateToSpeed) {
  const Character character = Character::load_default();
  RenderScene scene;
  scene.agents = {{AgentRole::crowd, 0, {}}, {AgentRole::standing, 1, {}}};
  sim::Trajectory t;  // 10 Hz samples, 30 fps video
  t.agent_count = 2;
  for (int k = 0; k <= 20; ++k) {
    t.times_s.push_back(k * 0.1);
    const float x = k <= 10 ? 0.14F * k : 1.4F;  // 1.4 m/s for 1 s, then stops
    t.positions.insert(t.positions.end(), {{x, 0.0F}, {0.0F, 2.0F}});
    t.velocities.insert(t.velocities.end(), {{}, {}});
  }
  const auto plan = plan_animation(scene, t, character, 30);
  ASSERT_EQ(plan.frame_count(), 61U);
  EXPECT_NEAR(plan.at(1, 0).position_m.x, 0.14F / 3, 1e-5F);  // between samples 0 and 1
  EXPECT_NEAR(plan.at(20, 0).position_m.x, 0.14F * 20 / 3, 1e-5F);
  // walk phase advances speed / stride cycles per second: no foot sliding
  const double expected = 1.4 / 30 / character.stride_m();
  double step = plan.at(21, 0).pose.walk_phase - plan.at(20, 0).pose.walk_phase;
  step -= std::floor(step);
  EXPECT_NEAR(step, expected, 1e-6);
  EXPECT_GT(plan.at(25, 0).pose.walk_weight, 0.99);
  EXPECT_NEAR(plan.at(25, 0).heading_rad, 0.0F, 1e-3F);
  // after stopping: idle pose, heading kept
  EXPECT_LT(plan.at(60, 0).pose.walk_weight, 0.01);
  EXPECT_NEAR(plan.at(60, 0).heading_rad, 0.0F, 1e-3F);
  EXPECT_EQ(plan.at(60, 1).pose.walk_weight, 0.0);
}

TEST(AnimationPlan, HeadingTurnsSmoothlyTowardsTheNewDirection) {
  const Character character = Character::load_default();
  RenderScene scene;
  scene.agents = {{AgentRole::crowd, 0, {}}};
  sim::Trajectory t;
  t.agent_count = 1;
  sim::Vec2 p{0, 0};
  for (int f = 0; f <= 60; ++f) {
    t.times_s.push_back(f / 30.0);
    t.positions.push_back(p);
    t.velocities.push_back({});
    p += f < 30 ? sim::Vec2{0.05F, 0.0F} : sim::Vec2{0.0F, 0.05F};  // +x, then +y
  }
  const auto plan = plan_animation(scene, t, character, 30);
  const float before = plan.at(29, 0).heading_rad, just_after = plan.at(33, 0).heading_rad,
              later = plan.at(60, 0).heading_rad;
  EXPECT_NEAR(before, 0.0F, 1e-3F);
  EXPECT_GT(just_after, 0.05F);  // turning...
  EXPECT_LT(just_after, 1.2F);   // ...but not snapped
  EXPECT_NEAR(later, static_cast<float>(M_PI / 2), 0.05F);
}

TEST(AnimationPlan, AgentCountMismatchIsAnInputError) {
  const Character character = Character::load_default();
  RenderScene scene;
  scene.agents.resize(2);
  EXPECT_THROW((void)plan_animation(scene, testing::three_agents(5), character, 30), InputError);
}

}  // namespace
}  // namespace pdm::renderer
