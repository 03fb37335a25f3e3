#include "pdm/identify/synthetic.h"

#include <cmath>
#include <random>

#include "pdm/common/error.h"
#include "pdm/sim/world.h"

namespace pdm::identify {
namespace {

constexpr float kInteractingMps = 0.1F;  // velocity change that counts as avoiding someone

// Uniform [0, 1) and standard normal draws from raw 64-bit integers (portable across libraries).
struct Draws {
  std::mt19937_64 engine;
  double uniform() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
};

}  // namespace

SyntheticCrowd simulate_synthetic_crowd(const SyntheticCrowdSettings& s) {
  if (s.agents < 1 || s.record_every < 1 || !(s.sim_dt_s > 0) || !(s.duration_s > 0))
    throw InputError("synthetic crowd: agents, record_every, sim_dt_s and duration_s must be > 0");
  Draws draws{std::mt19937_64(s.seed)};
  sim::World world(sim::WorldSettings{static_cast<float>(s.sim_dt_s), 1});
  SyntheticCrowd crowd;
  const double half = s.side_m / 2.0;
  for (int i = 0; i < s.agents; ++i) {
    MotionParameters p{};
    for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
      const auto& info = kMotionParameters[k];
      p[k] = info.min + (info.max - info.min) * draws.uniform();
      if (info.integer) p[k] = std::round(p[k]);
    }
    crowd.truth.push_back(p);
    // Side 0: west -> east, 1: east -> west, 2: south -> north, 3: north -> south.
    const int side = i % 4;
    const double lateral = (draws.uniform() - 0.5) * s.side_m * 0.8;
    const double depth = half + 1.0 + s.stagger_m * draws.uniform();
    const double goal_depth = half + 200.0;  // never reached: agents keep walking
    sim::Vec2 start, goal;
    switch (side) {
      case 0:
        start = {float(-depth), float(lateral)}, goal = {float(goal_depth), float(lateral)};
        break;
      case 1:
        start = {float(depth), float(lateral)}, goal = {float(-goal_depth), float(lateral)};
        break;
      case 2:
        start = {float(lateral), float(-depth)}, goal = {float(lateral), float(goal_depth)};
        break;
      default:
        start = {float(lateral), float(depth)}, goal = {float(lateral), float(-goal_depth)};
        break;
    }
    sim::AgentSettings a;
    a.neighbor_dist_m = static_cast<float>(p[0]);
    a.max_neighbors = static_cast<int>(p[1]);
    a.time_horizon_s = static_cast<float>(p[2]);
    a.time_horizon_obst_s = static_cast<float>(p[2]);
    a.radius_m = static_cast<float>(p[3]);
    a.pref_speed_mps = static_cast<float>(p[4]);
    a.max_speed_mps = s.max_speed_mps;
    const auto id = world.add_agent(start, a);
    world.set_goal(id, goal);
  }
  const auto steps = static_cast<long>(std::llround(s.duration_s / s.sim_dt_s));
  TrackSet& set = crowd.tracks;
  set.source = "synthetic";
  set.tracks.resize(static_cast<std::size_t>(s.agents));
  crowd.interaction_s.assign(static_cast<std::size_t>(s.agents), 0.0);
  for (int i = 0; i < s.agents; ++i)
    set.tracks[static_cast<std::size_t>(i)].id = i;
  for (long step = 0; step <= steps; ++step) {
    if (step % s.record_every == 0) {
      const std::size_t f = set.frames.size();
      set.frames.push_back(step / s.record_every);
      set.times_s.push_back(static_cast<double>(step) * s.sim_dt_s);
      for (int i = 0; i < s.agents; ++i) {
        const sim::Vec2 q = world.position(sim::AgentId{static_cast<std::uint32_t>(i)});
        set.tracks[static_cast<std::size_t>(i)].points.push_back(
            {f, q.x + s.noise_m * draws.normal(), q.y + s.noise_m * draws.normal()});
      }
    }
    if (step < steps) {
      world.step();
      for (int i = 0; i < s.agents; ++i) {
        const sim::AgentId id{static_cast<std::uint32_t>(i)};
        sim::Vec2 pref = world.pref_velocity(id);
        if (sim::abs_sq(pref) > s.max_speed_mps * s.max_speed_mps)
          pref = sim::normalize(pref) * s.max_speed_mps;
        if (sim::abs_sq(world.velocity(id) - pref) > kInteractingMps * kInteractingMps)
          crowd.interaction_s[static_cast<std::size_t>(i)] += s.sim_dt_s;
      }
    }
  }
  set.nominal_dt_s = s.sim_dt_s * s.record_every;
  return crowd;
}

}  // namespace pdm::identify
