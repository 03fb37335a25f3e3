// Helper for the determinism test: renders one fixed frame and prints its SHA-256, so the test
// can run it under different LP_NUM_THREADS values (llvmpipe reads the variable once per
// process).
#include <cstdio>
#include <string_view>

#include "fixtures.h"
#include "pdm/common/sha256.h"
#include "pdm/renderer/renderer.h"

int main() {
  using namespace pdm::renderer;
  const Character character = Character::load_default();
  const RenderScene scene = testing::three_agent_scene();
  const auto plan = plan_animation(scene, testing::three_agents(20), character, 30);
  RenderSettings settings;
  settings.width = 256;
  settings.height = 144;
  Renderer renderer(settings, character);
  Image image;
  renderer.render(scene, plan, 12, image);
  const std::string_view bytes(reinterpret_cast<const char*>(image.rgba.data()), image.rgba.size());
  std::printf("%s\n", pdm::sha256_hex(bytes).c_str());
  return 0;
}
