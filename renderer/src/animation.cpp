// Animation planning: from trajectory samples to per-frame position, heading and pose.
#include <algorithm>
#include <cmath>

#include "pdm/common/error.h"
#include "pdm/renderer/renderer.h"

namespace pdm::renderer {
namespace {

constexpr double kHeadingTauS = 0.3;  // smoothing of the walking direction
constexpr double kSpeedTauS = 0.2;    // smoothing of the speed that drives walk/idle blending
constexpr double kIdleBelowMps = 0.05, kWalkAboveMps = 0.35;
constexpr double kMinHeadingSpeedMps = 0.1;

double smoothstep(double lo, double hi, double x) {
  const double u = std::clamp((x - lo) / (hi - lo), 0.0, 1.0);
  return u * u * (3 - 2 * u);
}

// Position of `agent` at time t, linear between the samples around t (clamped at the ends).
sim::Vec2 position_at(const sim::Trajectory& traj, std::size_t agent, double t) {
  const auto& times = traj.times_s;
  if (t <= times.front()) return traj.position(0, agent);
  if (t >= times.back()) return traj.position(times.size() - 1, agent);
  const auto hi =
      static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin());
  const std::size_t lo = hi - 1;
  const double span = times[hi] - times[lo];
  const float u = span > 0 ? static_cast<float>((t - times[lo]) / span) : 0.0F;
  const sim::Vec2 a = traj.position(lo, agent), b = traj.position(hi, agent);
  return a + (b - a) * u;
}

// Deterministic per-agent offset in [0, 1) so idle and walk cycles are not synchronised.
double agent_offset(std::size_t agent) {
  std::uint64_t z = agent * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) / 9007199254740992.0;
}

}  // namespace

AnimationPlan plan_animation(const RenderScene& scene, const sim::Trajectory& trajectory,
                             const Character& character, int fps) {
  if (trajectory.agent_count != scene.agents.size())
    throw InputError("", 0, "agents",
                     "trajectory has " + std::to_string(trajectory.agent_count) +
                         " agents but the render scene has " + std::to_string(scene.agents.size()));
  if (trajectory.frame_count() == 0) throw InputError("", 0, "trajectory", "has no frames");
  if (fps <= 0) throw InputError("", 0, "fps", "must be positive");
  AnimationPlan plan;
  plan.fps = fps;
  plan.agent_count = trajectory.agent_count;
  const double start = trajectory.times_s.front();
  const double duration = trajectory.times_s.back() - start;
  const auto frames = static_cast<std::size_t>(std::floor(duration * fps + 1e-6)) + 1;
  plan.frames.resize(frames * plan.agent_count);
  const double dt = 1.0 / fps;
  const double heading_alpha = 1 - std::exp(-dt / kHeadingTauS);
  const double speed_alpha = 1 - std::exp(-dt / kSpeedTauS);
  const double stride = character.stride_m();

  for (std::size_t a = 0; a < plan.agent_count; ++a) {
    const RenderAgent& agent = scene.agents[a];
    std::vector<sim::Vec2> pos(frames);
    for (std::size_t f = 0; f < frames; ++f)
      pos[f] = position_at(trajectory, a, start + f * dt);
    float heading = 0.0F;
    if (agent.initial_heading_rad) {
      heading = *agent.initial_heading_rad;
    } else {
      for (std::size_t f = 1; f < frames; ++f) {
        const sim::Vec2 d = pos[f] - pos[0];
        if (sim::abs(d) > 0.01F) {
          heading = std::atan2(d.y, d.x);
          break;
        }
      }
    }
    const double offset = agent_offset(a);
    double vx = 0, vy = 0, speed_smooth = 0, phase = offset;
    for (std::size_t f = 0; f < frames; ++f) {
      const sim::Vec2 d = f == 0 ? sim::Vec2{} : pos[f] - pos[f - 1];
      const double speed = sim::abs(d) * fps;
      vx += heading_alpha * (d.x * fps - vx);
      vy += heading_alpha * (d.y * fps - vy);
      speed_smooth += speed_alpha * (speed - speed_smooth);
      if (std::hypot(vx, vy) > kMinHeadingSpeedMps)
        heading = static_cast<float>(std::atan2(vy, vx));
      phase += speed * dt / stride;
      AgentFrame& out = plan.frames[f * plan.agent_count + a];
      out.position_m = pos[f];
      out.heading_rad = heading;
      out.pose.walk_phase = phase - std::floor(phase);
      out.pose.walk_weight = smoothstep(kIdleBelowMps, kWalkAboveMps, speed_smooth);
      out.pose.idle_time_s = f * dt + 10.0 * offset;
    }
  }
  return plan;
}

}  // namespace pdm::renderer
