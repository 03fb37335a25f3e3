#include "pdm/identify/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "filter.h"
#include "pdm/common/error.h"
#include "pdm/common/parallel.h"
#include "pdm/common/progress.h"
#include "pdm/common/text.h"

namespace pdm::identify {

struct Tracker::State {
  State(regression::Model model, const EstimatorSettings& settings, const TrackerOptions& opts)
      : engine(std::move(model), settings), options(opts) {
    if (settings.threads > 1) pool = std::make_unique<WorkerPool>(settings.threads);
  }

  detail::FilterEngine engine;
  TrackerOptions options;
  std::unique_ptr<WorkerPool>
      pool;  // threads > 1: sleeping workers (docs/runtime-api.md "Threads")
  std::map<std::int64_t, detail::Filter> filters;
  // The pedestrians of the last kept frame: their ids (ascending) and snapshot (same order).
  std::vector<std::int64_t> snapshot_ids;
  detail::Snapshot snapshot;
  detail::SpatialGrid grid;
  std::vector<FrameDominance> pending;
  std::size_t calls = 0, kept = 0;
  double last_time_s = 0, last_kept_time_s = 0;
  double motion_s = 0, dominance_s = 0;

  void check(double time_s, std::span<const Observation> frame) const;
  void step_frame(double time_s, std::span<const Observation> frame);
};

namespace {

std::string at_time(double time_s) {
  return " (frame at t = " + format_double(time_s) + " s)";
}

}  // namespace

void Tracker::State::check(double time_s, std::span<const Observation> frame) const {
  if (!std::isfinite(time_s))
    throw InputError("observe: time " + format_double(time_s) + " s: expected a finite number");
  if (calls > 0 && !(time_s > last_time_s))
    throw InputError("observe: time " + format_double(time_s) +
                     " s: expected a time after the previous frame's " +
                     format_double(last_time_s) + " s");
  std::vector<std::int64_t> ids;
  ids.reserve(frame.size());
  for (const Observation& o : frame) {
    if (!std::isfinite(o.x_m) || !std::isfinite(o.y_m))
      throw InputError("observe: pedestrian " + std::to_string(o.id) + at_time(time_s) +
                       ": expected a finite position, got (" + format_double(o.x_m) + ", " +
                       format_double(o.y_m) + ")");
    ids.push_back(o.id);
  }
  std::sort(ids.begin(), ids.end());
  const auto twice = std::adjacent_find(ids.begin(), ids.end());
  if (twice != ids.end())
    throw InputError("observe: pedestrian " + std::to_string(*twice) + at_time(time_s) +
                     ": expected each id once per frame, got it twice");
}

void Tracker::State::step_frame(double time_s, std::span<const Observation> frame) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  std::vector<Observation> seen(frame.begin(), frame.end());
  std::sort(seen.begin(), seen.end(),
            [](const Observation& a, const Observation& b) { return a.id < b.id; });
  // Known pedestrians step among the previous kept frame's snapshot; new ones start.
  struct Work {
    detail::Filter* filter;
    detail::Sighting sighting;
    std::uint32_t self;
  };
  std::vector<Work> stepping;
  std::vector<const Observation*> starting;
  for (const Observation& o : seen) {
    const auto it = filters.find(o.id);
    if (it == filters.end()) {
      starting.push_back(&o);
      continue;
    }
    const auto entry = std::lower_bound(snapshot_ids.begin(), snapshot_ids.end(), o.id);
    const std::uint32_t self = entry != snapshot_ids.end() && *entry == o.id
                                   ? static_cast<std::uint32_t>(entry - snapshot_ids.begin())
                                   : detail::kNoEntry;
    stepping.push_back({&it->second, {time_s, o.x_m, o.y_m}, self});
  }
  // Small frames run serially: handing out work costs more than it saves there.
  parallel_for(pool.get(), stepping.size(), 4, 32, [&](std::size_t k) {
    const Work& w = stepping[k];
    engine.step(*w.filter, w.sighting, snapshot, grid, w.self);
  });
  for (const Observation* o : starting)
    filters.emplace(o->id, engine.start(o->id, {time_s, o->x_m, o->y_m}));
  // The snapshot of this frame, for the next one.
  snapshot_ids.clear();
  snapshot.clear();
  for (const Observation& o : seen) {
    snapshot_ids.push_back(o.id);
    engine.add_to_snapshot(filters.at(o.id), snapshot);
  }
  grid.build(snapshot.xs, snapshot.ys);
  const auto t1 = Clock::now();
  // Dominance of every pedestrian observed at this frame.
  for (const Observation& o : seen) {
    const auto [d, sd] = engine.dominance_moments(filters.at(o.id));
    pending.push_back({calls, o.id, o.x_m, o.y_m, d, sd});
  }
  const auto t2 = Clock::now();
  motion_s += std::chrono::duration<double>(t1 - t0).count();
  dominance_s += std::chrono::duration<double>(t2 - t1).count();
}

Tracker::Tracker(regression::Model model, EstimatorSettings settings, TrackerOptions options) {
  if (!(options.annotation_step_s >= 0) || !std::isfinite(options.annotation_step_s))
    throw InputError("annotation step: expected a finite time >= 0 s");
  state_ = std::make_unique<State>(std::move(model), settings, options);
}

Tracker::~Tracker() = default;
Tracker::Tracker(Tracker&&) noexcept = default;
Tracker& Tracker::operator=(Tracker&&) noexcept = default;

void Tracker::observe(double time_s, std::span<const Observation> frame) {
  State& s = *state_;
  s.check(time_s, frame);
  // A small tolerance so that 12 frames of 1/30 s written as floats count as 0.4 s (the rule of
  // subsample_tracks).
  const double threshold = s.options.annotation_step_s * (1.0 - 1e-3);
  const bool skip = s.kept > 0 && time_s - s.last_kept_time_s < threshold;
  if (!skip) {
    s.step_frame(time_s, frame);
    ++s.kept;
    s.last_kept_time_s = time_s;
  }
  s.last_time_s = time_s;
  ++s.calls;
}

bool Tracker::knows(std::int64_t id) const {
  return state_->filters.contains(id);
}

PedestrianEstimate Tracker::estimate(std::int64_t id) const {
  const auto it = state_->filters.find(id);
  if (it == state_->filters.end())
    throw InputError("estimate: unknown pedestrian " + std::to_string(id) +
                     " (not observed in any kept frame)");
  return state_->engine.summarise(it->second);
}

std::vector<PedestrianEstimate> Tracker::estimates() const {
  std::vector<PedestrianEstimate> out;
  out.reserve(state_->filters.size());
  for (const auto& [id, filter] : state_->filters)
    out.push_back(state_->engine.summarise(filter));
  return out;
}

std::vector<FrameDominance> Tracker::take_frame_dominance() {
  std::vector<FrameDominance> out;
  out.swap(state_->pending);
  return out;
}

std::size_t Tracker::frames_used() const {
  return state_->kept;
}

std::size_t Tracker::frames_observed() const {
  return state_->calls;
}

IdentifyTiming Tracker::timing() const {
  const State& s = *state_;
  IdentifyTiming t;
  t.pedestrians = s.filters.size();
  t.frames = s.kept;
  t.threads = std::max(1, s.engine.settings().threads);
  for (const auto& [id, filter] : s.filters)
    t.orca_evaluations += filter.orca_evaluations;
  if (s.kept > 0) {
    t.motion_model_s_per_frame = s.motion_s / static_cast<double>(s.kept);
    t.dominance_s_per_frame = s.dominance_s / static_cast<double>(s.kept);
  }
  return t;
}

IdentifyResult identify_tracks(const TrackSet& tracks, const regression::Model& model,
                               const EstimatorSettings& settings, Progress* progress) {
  Tracker tracker(model, settings);
  validate_tracks(tracks);  // a hand-built TrackSet is checked before anything runs
  const std::size_t frames = tracks.frames.size();
  std::vector<std::vector<Observation>> per_frame(frames);
  for (const Track& track : tracks.tracks)
    for (const TrackPoint& p : track.points)
      per_frame[p.frame_index].push_back({track.id, p.x_m, p.y_m});
  IdentifyResult result;
  for (std::size_t k = 0; k < frames; ++k) {
    tracker.observe(tracks.times_s[k], per_frame[k]);
    for (const FrameDominance& row : tracker.take_frame_dominance())
      result.frames.push_back(row);
    if (progress) progress->advance(1, 1);
  }
  result.pedestrians = tracker.estimates();
  result.timing = tracker.timing();
  return result;
}

}  // namespace pdm::identify
