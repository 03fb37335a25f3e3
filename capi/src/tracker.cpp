// The streaming-tracker part of the C API (pdm_c.h, "the streaming tracker").
#include <cmath>
#include <string>
#include <vector>

#include "handles.h"
#include "pdm/common/error.h"

using pdm::capi::guarded;
using pdm::capi::require;

namespace {

// A covariance block must be finite and positive semi-definite (variances >= 0, det >= 0).
void check_covariance(const pdm_observation& o, size_t i) {
  if (!o.has_covariance) return;
  const double xx = o.covariance_xx_m2, xy = o.covariance_xy_m2, yy = o.covariance_yy_m2;
  const bool finite = std::isfinite(xx) && std::isfinite(xy) && std::isfinite(yy);
  if (!finite || xx < 0.0 || yy < 0.0 || xx * yy - xy * xy < 0.0)
    throw pdm::InputError("observation " + std::to_string(i) + " (id " + std::to_string(o.id) +
                          "): covariance: expected a finite positive semi-definite 2x2 block");
}

void fill(const pdm::identify::PedestrianEstimate& e, pdm_estimate* out) {
  out->id = e.id;
  out->frames_seen = e.frames_seen;
  out->first_stamp_s = e.first_time_s;
  out->last_stamp_s = e.last_time_s;
  for (std::size_t k = 0; k < pdm::kMotionParameterCount; ++k) {
    out->parameters[k] = e.parameters[k].mean;
    out->parameters_sd[k] = e.parameters[k].sd;
    out->identifiability[k] = static_cast<int>(e.parameters[k].identifiability);
  }
  out->dominance = e.dominance;
  out->dominance_sd = e.dominance_sd;
  out->dominance_p05 = e.dominance_low;
  out->dominance_p95 = e.dominance_high;
}

}  // namespace

extern "C" {

void pdm_tracker_settings_default(pdm_tracker_settings* settings) {
  if (settings == nullptr) return;
  const pdm::identify::EstimatorSettings s;
  settings->seed = s.seed;
  settings->threads = s.threads;
  settings->measurement_noise_m = s.measurement_noise_m;
  settings->annotation_step_s = pdm::identify::kAnnotationStepS;
}

pdm_status pdm_tracker_create(const pdm_model* model, const pdm_tracker_settings* settings,
                              pdm_tracker** tracker) {
  return guarded([&] {
    require(model != nullptr && tracker != nullptr, "pdm_tracker_create: NULL argument");
    *tracker = nullptr;
    pdm_tracker_settings c;
    pdm_tracker_settings_default(&c);
    if (settings != nullptr) c = *settings;
    pdm::identify::EstimatorSettings s;
    s.seed = c.seed;
    s.threads = c.threads;
    s.measurement_noise_m = c.measurement_noise_m;
    *tracker = new pdm_tracker{pdm::identify::Tracker(model->model, s, {c.annotation_step_s})};
  });
}

void pdm_tracker_free(pdm_tracker* tracker) {
  delete tracker;
}

pdm_status pdm_tracker_observe(pdm_tracker* tracker, double stamp_s,
                               const pdm_observation* observations, size_t count) {
  return guarded([&] {
    require(tracker != nullptr, "pdm_tracker_observe: NULL tracker");
    require(observations != nullptr || count == 0, "pdm_tracker_observe: NULL observations");
    std::vector<pdm::identify::Observation> frame;
    frame.reserve(count);
    for (size_t i = 0; i < count; ++i) {
      check_covariance(observations[i], i);
      frame.push_back({observations[i].id, observations[i].x_m, observations[i].y_m});
    }
    tracker->tracker.observe(stamp_s, frame);
  });
}

pdm_status pdm_tracker_estimate(const pdm_tracker* tracker, int64_t id, pdm_estimate* estimate) {
  return guarded([&] {
    require(tracker != nullptr && estimate != nullptr, "pdm_tracker_estimate: NULL argument");
    if (!tracker->tracker.knows(id))
      throw pdm::capi::CapiError(PDM_ERROR_NOT_FOUND, "pdm_tracker_estimate: id " +
                                                          std::to_string(id) + " never observed");
    fill(tracker->tracker.estimate(id), estimate);
  });
}

pdm_status pdm_tracker_estimates(const pdm_tracker* tracker, pdm_estimate* estimates,
                                 size_t capacity, size_t* count) {
  return guarded([&] {
    require(tracker != nullptr && count != nullptr, "pdm_tracker_estimates: NULL argument");
    const auto all = tracker->tracker.estimates();
    *count = all.size();
    if (all.size() > capacity)
      throw pdm::capi::CapiError(PDM_ERROR_BUFFER_TOO_SMALL,
                                 "pdm_tracker_estimates: " + std::to_string(all.size()) +
                                     " estimates, capacity " + std::to_string(capacity));
    require(estimates != nullptr || all.empty(), "pdm_tracker_estimates: NULL estimates");
    for (std::size_t i = 0; i < all.size(); ++i)
      fill(all[i], &estimates[i]);
  });
}

pdm_status pdm_tracker_frames_used(const pdm_tracker* tracker, size_t* frames) {
  return guarded([&] {
    require(tracker != nullptr && frames != nullptr, "pdm_tracker_frames_used: NULL argument");
    *frames = tracker->tracker.frames_used();
  });
}

}  // extern "C"
