// The robots' perception: the identification runtime (identify/) run on the noisy observation
// window, fed frame by frame to a streaming Tracker, with the paper's PDM model.
#include <algorithm>
#include <string>

#include "pdm/common/error.h"
#include "pdm/identify/estimator.h"
#include "pdm/identify/oracle.h"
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

namespace {

identify::ExactCrowd exact_crowd(const SimulationTruth& truth) {
  identify::ExactCrowd crowd;
  crowd.step_s = truth.step_s;
  crowd.positions = truth.positions;
  crowd.radius_m = truth.radius_m;
  return crowd;
}

identify::OracleObservations observations_of(const ObservedWindow& window, std::size_t agent) {
  identify::OracleObservations seen;
  seen.sigma_m = std::max(window.noise_m, 0.02);  // as identify_estimator's filter
  const std::size_t n = std::min(window.times_s.size(), window.positions[agent].size());
  seen.times_s.assign(window.times_s.begin(),
                      window.times_s.begin() + static_cast<std::ptrdiff_t>(n));
  seen.positions.assign(window.positions[agent].begin(),
                        window.positions[agent].begin() + static_cast<std::ptrdiff_t>(n));
  return seen;
}

}  // namespace

DominanceEstimator oracle_estimator(const regression::Model& model) {
  return [model](const ObservedWindow& window, std::uint64_t) {
    if (!window.truth)
      throw InputError(
          "oracle estimator: the window carries no simulation truth (only "
          "run_crowd's simulated runs have the exact states it needs)");
    const SimulationTruth& truth = *window.truth;
    identify::ExactCrowd crowd = exact_crowd(truth);
    std::vector<double> d(window.positions.size(), 0.5);
    for (std::size_t i = 0; i < d.size(); ++i) {
      crowd.max_speed_mps = truth.max_speed_mps[i];
      const identify::OracleObservations seen[] = {observations_of(window, i)};
      d[i] = std::clamp(
          identify::oracle_dominance(model, crowd, i, truth.goals[i], truth.pref_speed_mps[i], seen)
              .front(),
          0.0, 1.0);
    }
    return d;
  };
}

DominanceEstimator prior_estimator(const regression::Model& model) {
  // The prior's mean dominance by the midpoint rule on 8 points per parameter over the box.
  const identify::ParameterPrior prior = identify::EstimatorSettings{}.prior;
  constexpr std::size_t kPoints = 8, kCount = kPoints * kPoints * kPoints * kPoints * kPoints;
  double sum = 0;
  MotionParameters p{};
  for (std::size_t point = 0; point < kCount; ++point) {
    // Its index along each parameter: the base-kPoints digits of `point`, the last fastest.
    std::size_t digits = point;
    for (std::size_t k = p.size(); k-- > 0; digits /= kPoints)
      p[k] = prior.min[k] + (prior.max[k] - prior.min[k]) *
                                (static_cast<double>(digits % kPoints) + 0.5) / kPoints;
    sum += identify::dominance_of(model, p);
  }
  const double mean = sum / static_cast<double>(kCount);
  return [mean](const ObservedWindow& window, std::uint64_t) {
    return std::vector<double>(window.positions.size(), mean);
  };
}

DominanceEstimator named_estimator(const std::string& name, double measurement_noise_m) {
  if (name == "identify") return identify_estimator(measurement_noise_m);
  if (name == "prior") return prior_estimator();
  if (name == "oracle") return oracle_estimator();
  throw InputError("estimator: expected identify, prior or oracle, got \"" + name + "\"");
}

}  // namespace pdm::navigation
