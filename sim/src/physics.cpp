#include "pdm/sim/physics.h"

#include <box2d/box2d.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry.h"
#include "pdm/common/text.h"
#include "pdm/sim/world.h"

namespace pdm::sim {
namespace {

// Each World step is split into this many Box2D steps, re-applying the ORCA velocity each time,
// so contacts push back within the step and no body moves more than a fraction of its radius.
constexpr int kSubSteps = 4;
constexpr int kVelocityIterations = 8;
constexpr int kPositionIterations = 3;

b2Vec2 to_b2(Vec2 v) {
  return {v.x, v.y};
}

bool is_convex_ccw(std::span<const Vec2> polygon) {
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 prev = polygon[(i + n - 1) % n];
    const Vec2 next = polygon[(i + 1) % n];
    if (detail::left_of(prev, polygon[i], next) <= 0.0F) return false;
  }
  return true;
}

}  // namespace

struct PhysicsLayer::Impl {
  World& world;
  PhysicsSettings settings;
  b2World b2world{b2Vec2(0.0F, 0.0F)};
  std::vector<b2Body*> bodies;  // owned by b2world; index = agent index

  Impl(World& w, PhysicsSettings s) : world(w), settings(s) {}

  void sync_bodies() {
    for (std::size_t i = bodies.size(); i < world.agent_count(); ++i) {
      const AgentId id{static_cast<std::uint32_t>(i)};
      b2BodyDef def;
      def.type = b2_dynamicBody;
      def.position = to_b2(world.position(id));
      def.linearVelocity = to_b2(world.velocity(id));
      def.fixedRotation = true;
      def.bullet = true;  // continuous collision also against other agents
      b2Body* body = b2world.CreateBody(&def);
      b2CircleShape circle;
      circle.m_radius = settings.body_radius_m;
      b2FixtureDef fixture;
      fixture.shape = &circle;
      fixture.density = 1.0F;
      fixture.friction = 0.0F;
      fixture.restitution = 0.0F;
      body->CreateFixture(&fixture);
      bodies.push_back(body);
    }
  }
};

PhysicsLayer::PhysicsLayer(World& world, PhysicsSettings settings) {
  if (!(settings.body_radius_m > 0.0F) || !std::isfinite(settings.body_radius_m)) {
    throw std::invalid_argument(
        "PhysicsSettings.body_radius_m = " + format_float(settings.body_radius_m) +
        ": expected a finite number > 0");
  }
  impl_ = std::make_unique<Impl>(world, settings);
  impl_->sync_bodies();
}

PhysicsLayer::~PhysicsLayer() = default;

void PhysicsLayer::add_wall(std::span<const Vec2> vertices) {
  if (vertices.size() < 2) {
    throw std::invalid_argument("add_wall: expected at least 2 vertices, got " +
                                std::to_string(vertices.size()));
  }
  b2BodyDef def;  // static by default
  b2Body* body = impl_->b2world.CreateBody(&def);
  std::vector<b2Vec2> points;
  for (const Vec2 v : vertices)
    points.push_back(to_b2(v));
  if (vertices.size() == 2) {
    b2EdgeShape edge;
    edge.SetTwoSided(points[0], points[1]);
    body->CreateFixture(&edge, 0.0F);
  } else if (vertices.size() <= b2_maxPolygonVertices && is_convex_ccw(vertices)) {
    // A solid convex polygon: a body can never end up inside it.
    b2PolygonShape polygon;
    polygon.Set(points.data(), static_cast<int32>(points.size()));
    body->CreateFixture(&polygon, 0.0F);
  } else {
    // Any other outline (concave, or a clockwise room boundary): every edge two-sided.
    for (std::size_t i = 0; i < points.size(); ++i) {
      b2EdgeShape edge;
      edge.SetTwoSided(points[i], points[(i + 1) % points.size()]);
      body->CreateFixture(&edge, 0.0F);
    }
  }
}

void PhysicsLayer::step() {
  Impl& p = *impl_;
  p.sync_bodies();
  p.world.compute_new_velocities();
  const float dt = p.world.time_step_s() / static_cast<float>(kSubSteps);
  for (int sub = 0; sub < kSubSteps; ++sub) {
    for (std::size_t i = 0; i < p.bodies.size(); ++i) {
      p.bodies[i]->SetLinearVelocity(to_b2(p.world.new_velocity({static_cast<std::uint32_t>(i)})));
    }
    p.b2world.Step(dt, kVelocityIterations, kPositionIterations);
  }
  for (std::size_t i = 0; i < p.bodies.size(); ++i) {
    const AgentId id{static_cast<std::uint32_t>(i)};
    const b2Vec2 pos = p.bodies[i]->GetPosition();
    const b2Vec2 vel = p.bodies[i]->GetLinearVelocity();
    p.world.set_position(id, Vec2(pos.x, pos.y));
    p.world.set_velocity(id, Vec2(vel.x, vel.y));
  }
  p.world.advance_clock();
}

}  // namespace pdm::sim
