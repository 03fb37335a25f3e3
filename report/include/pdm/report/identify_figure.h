#pragma once
// The top-view figure of `pdm identify` (tracks.png, docs/identify.md).
#include <string>

#include "pdm/identify/estimator.h"
#include "pdm/identify/tracks.h"

namespace pdm::report {

/// Top-down PNG of the tracks, each segment coloured by the pedestrian's dominance at that frame
/// (blue = submissive, yellow = dominant), with a colour bar and a 5 m scale bar. Pass it as
/// identify::IdentifyRunOptions::draw_tracks.
std::string identify_tracks_png(const identify::IdentifyResult& result,
                                const identify::TrackSet& tracks);

}  // namespace pdm::report
