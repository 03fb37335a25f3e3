#pragma once
// Streaming identification: a Tracker takes the observed pedestrians one frame at a time and keeps
// every pedestrian's filter state between frames (docs/identify.md, "Streaming"). The batch
// identify_tracks() is a loop over a Tracker, so both give the same numbers.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "pdm/identify/estimator.h"
#include "pdm/regression/model.h"

namespace pdm::identify {

/// The annotation step the filter works at (ETH/BIWI annotate every 0.4 s); denser input is
/// thinned to it.
inline constexpr double kAnnotationStepS = 0.4;

/// One observed pedestrian in one frame (ground plane, metres).
struct Observation {
  std::int64_t id = 0;
  double x_m = 0;
  double y_m = 0;
};

struct TrackerOptions {
  /// Frames closer than this to the last kept frame are skipped (the rule of subsample_tracks,
  /// with its 0.1 % tolerance). 0 keeps every frame.
  double annotation_step_s = kAnnotationStepS;
};

class Tracker {
 public:
  /// Throws InputError for invalid settings or options.
  explicit Tracker(regression::Model model, EstimatorSettings settings = {},
                   TrackerOptions options = {});
  ~Tracker();
  Tracker(Tracker&&) noexcept;
  Tracker& operator=(Tracker&&) noexcept;

  /// One frame: time must increase from call to call; ids unique within the frame; positions
  /// finite. Pedestrians appear and disappear freely (one absent from a frame is held where it
  /// was and moved on when it is seen again). Frames closer than annotation_step_s to the last
  /// kept frame are skipped (thinning). Throws pdm::InputError with a one-line message and then
  /// leaves the state as it was.
  void observe(double time_s, std::span<const Observation> frame);

  bool knows(std::int64_t id) const;
  /// The posterior summary of one pedestrian; throws InputError for an unknown id.
  PedestrianEstimate estimate(std::int64_t id) const;
  /// Every pedestrian seen so far, sorted by id.
  std::vector<PedestrianEstimate> estimates() const;
  /// The per-frame dominance rows of the kept frames since the last call (sorted by frame, then
  /// id). FrameDominance::frame_index counts observe() calls from 0, skipped frames included.
  std::vector<FrameDominance> take_frame_dominance();
  /// Frames kept (not thinned away) so far.
  std::size_t frames_used() const;
  /// observe() calls so far.
  std::size_t frames_observed() const;
  /// Wall-clock cost so far (frames = frames_used()).
  IdentifyTiming timing() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace pdm::identify
