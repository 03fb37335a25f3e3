// The robots' perception: the identification runtime (identify/) run on the noisy observation
// window, with the paper's PDM model.
#include <algorithm>

#include "pdm/identify/estimator.h"
#include "pdm/navigation/crowd.h"
#include "pdm/regression/model.h"

namespace pdm::navigation {

DominanceEstimator identify_estimator(double measurement_noise_m) {
  const regression::Model model = regression::paper_model();
  return [model, measurement_noise_m](const ObservedWindow& window, std::uint64_t seed) {
    identify::TrackSet tracks;
    tracks.source = "robot observations";
    tracks.times_s = window.times_s;
    for (std::size_t f = 0; f < window.times_s.size(); ++f)
      tracks.frames.push_back(static_cast<std::int64_t>(f));
    tracks.nominal_dt_s = window.times_s.size() > 1 ? window.times_s[1] - window.times_s[0] : 0.1;
    for (std::size_t i = 0; i < window.positions.size(); ++i) {
      identify::Track track;
      track.id = static_cast<std::int64_t>(i);
      for (std::size_t f = 0; f < window.positions[i].size(); ++f)
        track.points.push_back({f, window.positions[i][f][0], window.positions[i][f][1]});
      tracks.tracks.push_back(std::move(track));
    }
    identify::EstimatorSettings settings;
    // The filter needs some measurement noise even for exact tracks.
    settings.measurement_noise_m = std::max(measurement_noise_m, 0.02);
    settings.seed = seed;
    const identify::IdentifyResult result = identify::identify_tracks(tracks, model, settings);
    std::vector<double> d(window.positions.size(), 0.5);
    for (const auto& p : result.pedestrians)
      if (p.id >= 0 && static_cast<std::size_t>(p.id) < d.size())
        d[static_cast<std::size_t>(p.id)] = p.dominance;
    return d;
  };
}

}  // namespace pdm::navigation
