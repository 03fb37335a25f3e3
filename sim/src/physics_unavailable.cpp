// PhysicsLayer of a build without Box2D (PDM_WITH_BOX2D=OFF, e.g. a lean runtime-only install):
// the API exists so that callers link, and using it says clearly what is missing.
#include <stdexcept>

#include "pdm/sim/physics.h"
#include "pdm/sim/world.h"

namespace pdm::sim {

struct PhysicsLayer::Impl {};

PhysicsLayer::PhysicsLayer(World& /*world*/, PhysicsSettings /*settings*/) {
  throw std::invalid_argument(
      "physics: this pdmkit was built without Box2D (PDM_WITH_BOX2D=OFF); use physics = \"none\"");
}

PhysicsLayer::~PhysicsLayer() = default;

void PhysicsLayer::add_wall(std::span<const Vec2> /*vertices*/) {}

void PhysicsLayer::step() {}

}  // namespace pdm::sim
