#pragma once
// Optional physical layer (Box2D): agents become circle bodies of their *body* radius (about
// 0.25 m, not the ORCA radius, which is personal space), walls become static bodies, and each
// step the ORCA velocity drives the body. No body ever passes through a wall.
#include <memory>
#include <span>

#include "pdm/sim/vector2.h"

namespace pdm::sim {

class World;

struct PhysicsSettings {
  float body_radius_m = 0.25F;  ///< drawn/physical body radius, > 0
};

class PhysicsLayer {
 public:
  /// Creates a body for every agent already in `world`. `world` must outlive the layer.
  PhysicsLayer(World& world, PhysicsSettings settings = {});
  ~PhysicsLayer();
  PhysicsLayer(const PhysicsLayer&) = delete;
  PhysicsLayer& operator=(const PhysicsLayer&) = delete;

  /// Adds a static wall body for a polygon (counter-clockwise) or a segment (2 vertices).
  void add_wall(std::span<const Vec2> vertices);
  /// ORCA velocities from the frozen state, bodies driven by them, Box2D step, state written back.
  void step();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pdm::sim
