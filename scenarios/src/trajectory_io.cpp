#include "pdm/scenarios/trajectory_io.h"

#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"

namespace pdm::scenarios {

std::string trajectory_csv(const Scenario& s, const RunResult& result) {
  const sim::Trajectory& t = result.trajectory;
  const sim::AgentSettings& h = s.highlighted_agent().settings;
  std::string out;
  out.reserve(64 * t.positions.size() + 512);
  out += "# pdmkit trajectories format_version=" + std::to_string(kFormatVersion) + " tool=pdm " +
         std::string(version()) + "\n";
  out += "# scenario=" + s.name + " scenario_sha256=" + s.sha256 +
         " seed=" + std::to_string(s.crowd_seed) + " dt=" + format_float(s.time_step_s) +
         " physics=" + std::string(to_string(s.physics)) +
         " highlighted=" + std::to_string(s.highlighted) +
         " record_every=" + std::to_string(result.record_every_n_steps) + "\n";
  out += "# highlighted_settings neighbor_dist_m=" + format_float(h.neighbor_dist_m) +
         " max_neighbors=" + std::to_string(h.max_neighbors) +
         " time_horizon_s=" + format_float(h.time_horizon_s) +
         " radius_m=" + format_float(h.radius_m) +
         " pref_speed_mps=" + format_float(h.pref_speed_mps) +
         " max_speed_mps=" + format_float(h.max_speed_mps) +
         " time_horizon_obst_s=" + format_float(h.time_horizon_obst_s) + "\n";
  out += "frame,time,agent,x,y,vx,vy\n";
  for (std::size_t f = 0; f < t.frame_count(); ++f) {
    const std::string prefix = std::to_string(f) + "," + format_double(t.times_s[f]) + ",";
    for (std::size_t a = 0; a < t.agent_count; ++a) {
      const sim::Vec2 p = t.position(f, a);
      const sim::Vec2 v = t.velocity(f, a);
      out += prefix;
      out += std::to_string(a);
      for (const float value : {p.x, p.y, v.x, v.y}) {
        out += ',';
        out += format_float(value);
      }
      out += '\n';
    }
  }
  return out;
}

void write_trajectory_csv(const std::filesystem::path& path, const Scenario& scenario,
                          const RunResult& result) {
  write_file_atomic(path, trajectory_csv(scenario, result));
}

}  // namespace pdm::scenarios
