// A robot program built outside pdmkit's tree against an installed pdmkit: it reads a trajectory
// file, estimates every pedestrian's parameters and dominance the way `pdm identify` does,
// writes the same per-pedestrian table (pedestrians.csv) and chooses the robot's complementary
// parameters for the crowd with pdm::navigation.
//
//   robot_identify TRAJECTORIES OUT_DIR
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/common/motion_parameters.h"
#include "pdm/identify/estimator.h"
#include "pdm/identify/run.h"
#include "pdm/identify/tracker.h"
#include "pdm/identify/tracks.h"
#include "pdm/navigation/complementary.h"
#include "pdm/navigation/crowd.h"
#include "pdm/regression/model.h"

namespace {

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw pdm::InputError(path.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The tracks fed to a streaming Tracker one frame at a time, as a robot's perception would
// deliver them; the Tracker thins dense input to the annotation step itself.
pdm::identify::IdentifyResult estimate(const pdm::identify::TrackSet& tracks,
                                       const pdm::regression::Model& model,
                                       const pdm::identify::EstimatorSettings& settings) {
  std::vector<std::vector<pdm::identify::Observation>> frames(tracks.frames.size());
  for (const auto& track : tracks.tracks)
    for (const auto& p : track.points)
      frames[p.frame_index].push_back({track.id, p.x_m, p.y_m});
  pdm::identify::Tracker tracker(model, settings);
  for (std::size_t f = 0; f < frames.size(); ++f)
    tracker.observe(tracks.times_s[f], frames[f]);
  pdm::identify::IdentifyResult result;
  result.pedestrians = tracker.estimates();
  return result;
}

void choose_robot(const pdm::identify::IdentifyResult& result,
                  const pdm::regression::Model& model) {
  std::vector<pdm::navigation::ObservedPedestrian> seen;
  for (const auto& p : result.pedestrians)
    seen.push_back({p.dominance, 0.0, 0.0});
  const auto d_des = pdm::navigation::desired_dominance(seen);
  if (!d_des) return;
  const auto robot = pdm::navigation::CrowdSettings::default_robot_profile();
  const auto s = pdm::navigation::solve_complementary(model, robot, *d_des);
  std::printf("d_des %.4f achieved %.4f planning_horizon %.3f s pref_speed %.3f m/s\n", *d_des,
              s.achieved_dominance, s.parameters[pdm::motion::planning_horizon],
              pdm::motion_parameter(s.parameters, "pref_speed"));
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc != 3) throw pdm::InputError("usage: robot_identify TRAJECTORIES OUT_DIR");
    const std::filesystem::path input = argv[1], out_dir = argv[2];
    const std::string text = read_text(input);
    const pdm::identify::ImportOptions import;
    const auto parsed = pdm::identify::parse_tracks(text, input.string(), import);
    const auto model = pdm::regression::paper_model();
    const pdm::identify::EstimatorSettings settings;
    const auto result = estimate(parsed, model, settings);
    const std::string provenance =
        pdm::identify::identify_provenance(input.filename().string(), text, model.name, settings);
    std::filesystem::create_directories(out_dir);
    std::ofstream(out_dir / "pedestrians.csv", std::ios::binary)
        << pdm::identify::pedestrians_csv(result, provenance);
    std::printf("%zu pedestrians\n", result.pedestrians.size());
    choose_robot(result, model);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "robot_identify: error: %s\n", e.what());
    return 1;
  }
}
