// identify_dominance: a trajectory file in, one line per pedestrian out — the five motion
// parameters estimated from the tracks and the pedestrian's dominance under the paper's PDM.
//
//   identify_dominance FILE [--fps F] [--seed N] [--threads N]
//
// FILE is any format pdm::identify reads (ETH obsmat.txt, frame-id-x-y text, or CSV such as
// `pdm simulate -o traj.csv`). See docs/runtime-api.md.
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/common/error.h"
#include "pdm/common/motion_parameters.h"
#include "pdm/common/text.h"
#include "pdm/identify/estimator.h"
#include "pdm/identify/tracker.h"
#include "pdm/identify/tracks.h"
#include "pdm/regression/model.h"

namespace {

struct Arguments {
  std::string file;
  pdm::identify::ImportOptions import;
  pdm::identify::EstimatorSettings settings;
};

double number(std::string_view option, const char* text) {
  const auto v = pdm::parse_double(text ? text : "");
  if (!v) throw pdm::InputError(std::string(option) + ": expected a number");
  return *v;
}

Arguments parse_arguments(int argc, char** argv) {
  Arguments a;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : nullptr;
    if (arg == "--fps") {
      a.import.fps = number(arg, value), ++i;
    } else if (arg == "--seed") {
      a.settings.seed = static_cast<std::uint64_t>(number(arg, value)), ++i;
    } else if (arg == "--threads") {
      a.settings.threads = static_cast<int>(number(arg, value)), ++i;
    } else if (arg.starts_with("-") || !a.file.empty()) {
      throw pdm::InputError(std::string(arg) +
                            ": unexpected argument (usage: identify_dominance "
                            "FILE [--fps F] [--seed N] [--threads N])");
    } else {
      a.file = arg;
    }
  }
  if (a.file.empty())
    throw pdm::InputError("usage: identify_dominance FILE [--fps F] [--seed N] [--threads N]");
  return a;
}

// Feeds the tracks to a streaming Tracker frame by frame, as a robot's perception would; the
// Tracker thins input denser than the 0.4 s annotation step (30 fps CSV, say) itself, so the
// numbers are `pdm identify`'s.
std::vector<pdm::identify::PedestrianEstimate> track(const pdm::identify::TrackSet& tracks,
                                                     pdm::identify::Tracker& tracker) {
  std::vector<std::vector<pdm::identify::Observation>> frames(tracks.frames.size());
  for (const auto& t : tracks.tracks)
    for (const auto& p : t.points)
      frames[p.frame_index].push_back({t.id, p.x_m, p.y_m});
  for (std::size_t f = 0; f < frames.size(); ++f)
    tracker.observe(tracks.times_s[f], frames[f]);
  return tracker.estimates();
}

void print_table(const std::vector<pdm::identify::PedestrianEstimate>& pedestrians) {
  std::printf("%6s %6s %7s", "id", "frames", "speed");
  for (const auto& info : pdm::kMotionParameters)
    std::printf(" %16s", std::string(info.key).c_str());
  std::printf(" %9s %7s %7s %8s\n", "dominance", "d_p05", "d_p95", "horizon?");
  for (const auto& p : pedestrians) {
    std::printf("%6lld %6zu %7s", static_cast<long long>(p.id), p.frames_seen,
                pdm::format_fixed(p.mean_speed_mps, 3).c_str());
    for (const auto& estimate : p.parameters)
      std::printf(" %16s", pdm::format_fixed(estimate.mean, 3).c_str());
    // The planning horizon carries the model's largest coefficient, so say how well the data
    // pinned it down: the dominance of a pedestrian whose horizon was never tested is mostly prior.
    const auto horizon = p.parameters[pdm::motion::planning_horizon].identifiability;
    std::printf(" %9s %7s %7s %8s\n", pdm::format_fixed(p.dominance, 3).c_str(),
                pdm::format_fixed(p.dominance_low, 3).c_str(),
                pdm::format_fixed(p.dominance_high, 3).c_str(),
                std::string(pdm::identify::identifiability_name(horizon)).c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  return pdm::report_errors("identify_dominance", [&] {
    const Arguments a = parse_arguments(argc, argv);
    const pdm::identify::TrackSet tracks = pdm::identify::read_tracks(a.file, a.import);
    const pdm::regression::Model model = pdm::regression::paper_model();
    pdm::identify::Tracker tracker(model, a.settings);
    const auto pedestrians = track(tracks, tracker);
    std::printf("# %s: %zu pedestrians, %zu of %zu frames used, model %s, seed %llu\n",
                tracks.source.c_str(), pedestrians.size(), tracker.frames_used(),
                tracks.frames.size(), model.name.c_str(),
                static_cast<unsigned long long>(a.settings.seed));
    print_table(pedestrians);
    return 0;
  });
}
