#include "pdm/identify/synthetic.h"

#include <cmath>
#include <random>
#include <utility>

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

// Standing groups: every third agent stands, in groups of three around four spots.
bool stands(const SyntheticCrowdSettings& s, int i) {
  return s.family == SceneFamily::standing_groups && i % 3 == 2;
}

// Start and goal of agent i (draws from `d`).
std::pair<sim::Vec2, sim::Vec2> place(const SyntheticCrowdSettings& s, int i, Draws& d) {
  const double half = s.side_m / 2.0;
  const double goal_depth = half + 200.0;  // never reached: walkers keep walking
  if (stands(s, i)) {
    const int group = (i / 3) % 4;
    const double cx = (group % 2 == 0 ? -0.25 : 0.25) * s.side_m;
    const double cy = (group < 2 ? -0.25 : 0.25) * s.side_m;
    const double angle = 6.283185307179586 * d.uniform();
    const sim::Vec2 at{float(cx + 1.2 * std::cos(angle)), float(cy + 1.2 * std::sin(angle))};
    return {at, at};
  }
  if (s.family == SceneFamily::corridor) {
    // A band 4 m wide along x; half walk east, half west, packed along the band.
    const double x = (d.uniform() - 0.5) * s.side_m, y = (d.uniform() - 0.5) * 4.0;
    const float goal_x = float(i % 2 == 0 ? goal_depth : -goal_depth);
    return {{float(x), float(y)}, {goal_x, float(y)}};
  }
  // Side 0: west -> east, 1: east -> west, 2: south -> north, 3: north -> south. Crossing jam:
  // two flows only (west -> east, south -> north), narrow and close behind each other.
  const bool jam = s.family == SceneFamily::crossing_jam;
  const int side = jam ? (i % 2) * 2 : i % 4;
  const double lateral = (d.uniform() - 0.5) * s.side_m * (jam ? 0.3 : 0.8);
  const double depth = (jam ? 2.0 : half + 1.0) + s.stagger_m * d.uniform();
  switch (side) {
    case 0:
      return {{float(-depth), float(lateral)}, {float(goal_depth), float(lateral)}};
    case 1:
      return {{float(depth), float(lateral)}, {float(-goal_depth), float(lateral)}};
    case 2:
      return {{float(lateral), float(-depth)}, {float(lateral), float(goal_depth)}};
    default:
      return {{float(lateral), float(depth)}, {float(lateral), float(-goal_depth)}};
  }
}

// Draws every agent's parameters (uniform over the study box) and places it in the world.
void add_agents(const SyntheticCrowdSettings& s, Draws& draws, sim::World& world,
                SyntheticCrowd& crowd) {
  for (int i = 0; i < s.agents; ++i) {
    MotionParameters p{};
    for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
      const auto& info = kMotionParameters[k];
      p[k] = info.min + (info.max - info.min) * draws.uniform();
      if (info.integer) p[k] = std::round(p[k]);
    }
    crowd.truth.push_back(p);
    const auto [start, goal] = place(s, i, draws);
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
    crowd.standing.push_back(stands(s, i));
    crowd.goals.push_back({goal.x, goal.y});
  }
}

// Entering/leaving: positions are recorded only inside the view square.
bool in_view(const SyntheticCrowdSettings& s, sim::Vec2 q) {
  const double half = s.side_m / 2.0;
  return s.family != SceneFamily::entering_leaving ||
         (std::fabs(q.x) <= half && std::fabs(q.y) <= half);
}

// One recorded frame: every agent's position plus noise (drawn for every agent, in view or not).
void record_frame(const SyntheticCrowdSettings& s, long step, const sim::World& world, Draws& draws,
                  TrackSet& set) {
  const std::size_t f = set.frames.size();
  set.frames.push_back(step / s.record_every);
  set.times_s.push_back(static_cast<double>(step) * s.sim_dt_s);
  for (int i = 0; i < s.agents; ++i) {
    const sim::Vec2 q = world.position(sim::AgentId{static_cast<std::uint32_t>(i)});
    const double nx = s.noise_m * draws.normal(), ny = s.noise_m * draws.normal();
    if (!in_view(s, q)) continue;
    set.tracks[static_cast<std::size_t>(i)].points.push_back({f, q.x + nx, q.y + ny});
  }
}

// After a simulator step: who was held back by neighbours, who walked free (in view).
void tally_interactions(const SyntheticCrowdSettings& s, const sim::World& world,
                        SyntheticCrowd& crowd) {
  for (int i = 0; i < s.agents; ++i) {
    const sim::AgentId id{static_cast<std::uint32_t>(i)};
    sim::Vec2 pref = world.pref_velocity(id);
    if (sim::abs_sq(pref) > s.max_speed_mps * s.max_speed_mps)
      pref = sim::normalize(pref) * s.max_speed_mps;
    if (sim::abs_sq(world.velocity(id) - pref) > kInteractingMps * kInteractingMps)
      crowd.interaction_s[static_cast<std::size_t>(i)] += s.sim_dt_s;
    else if (sim::abs_sq(pref) > 0.25F && in_view(s, world.position(id)))
      crowd.free_walking_s[static_cast<std::size_t>(i)] += s.sim_dt_s;
  }
}

}  // namespace

SyntheticCrowd simulate_synthetic_crowd(const SyntheticCrowdSettings& s) {
  if (s.agents < 1 || s.record_every < 1 || !(s.sim_dt_s > 0) || !(s.duration_s > 0))
    throw InputError("synthetic crowd: agents, record_every, sim_dt_s and duration_s must be > 0");
  Draws draws{std::mt19937_64(s.seed)};
  sim::World world(sim::WorldSettings{static_cast<float>(s.sim_dt_s), 1});
  SyntheticCrowd crowd;
  add_agents(s, draws, world, crowd);
  const auto steps = static_cast<long>(std::llround(s.duration_s / s.sim_dt_s));
  TrackSet& set = crowd.tracks;
  set.source = "synthetic";
  set.tracks.resize(static_cast<std::size_t>(s.agents));
  crowd.interaction_s.assign(static_cast<std::size_t>(s.agents), 0.0);
  crowd.free_walking_s.assign(static_cast<std::size_t>(s.agents), 0.0);
  for (int i = 0; i < s.agents; ++i)
    set.tracks[static_cast<std::size_t>(i)].id = i;
  for (long step = 0; step <= steps; ++step) {
    if (step % s.record_every == 0) record_frame(s, step, world, draws, set);
    if (step < steps) {
      world.step();
      tally_interactions(s, world, crowd);
    }
  }
  set.nominal_dt_s = s.sim_dt_s * s.record_every;
  if (s.family == SceneFamily::entering_leaving) {
    // Agents never inside the view leave no track; the others keep their index as id.
    std::vector<Track> seen;
    for (Track& t : set.tracks)
      if (!t.points.empty()) seen.push_back(std::move(t));
    set.tracks = std::move(seen);
  }
  return crowd;
}

}  // namespace pdm::identify
