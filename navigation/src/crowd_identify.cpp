// The robots' perception: the identification runtime (identify/) run on the noisy observation
// window, fed frame by frame to a streaming Tracker, with the paper's PDM model.
#include <algorithm>

#include "pdm/identify/estimator.h"
#include "pdm/identify/tracker.h"
#include "pdm/navigation/crowd.h"
#include "pdm/regression/model.h"

namespace pdm::navigation {

DominanceEstimator identify_estimator(double measurement_noise_m) {
  const regression::Model model = regression::paper_model();
  return [model, measurement_noise_m](const ObservedWindow& window, std::uint64_t seed) {
    identify::EstimatorSettings settings;
    // The filter needs some measurement noise even for exact tracks.
    settings.measurement_noise_m = std::max(measurement_noise_m, 0.02);
    settings.seed = seed;
    // Every observation of the window is used (the robots track at observe_every_s, 0.2 s by
    // default, and the crowd experiments were measured that way): no thinning to the 0.4 s
    // annotation step.
    identify::Tracker tracker(model, settings, identify::TrackerOptions{0.0});
    std::vector<identify::Observation> frame;
    for (std::size_t f = 0; f < window.times_s.size(); ++f) {
      frame.clear();
      for (std::size_t i = 0; i < window.positions.size(); ++i)
        if (f < window.positions[i].size())
          frame.push_back(
              {static_cast<std::int64_t>(i), window.positions[i][f][0], window.positions[i][f][1]});
      tracker.observe(window.times_s[f], frame);
    }
    std::vector<double> d(window.positions.size(), 0.5);
    for (const auto& p : tracker.estimates())
      if (p.id >= 0 && static_cast<std::size_t>(p.id) < d.size())
        d[static_cast<std::size_t>(p.id)] = p.dominance;
    return d;
  };
}

}  // namespace pdm::navigation
