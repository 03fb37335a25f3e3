#pragma once
// Figures for the navigation demonstrations (docs/navigation.md), drawn with cairo like plot.h:
//  * the robot-in-the-crowd top-down view, like the paper's first figure: pedestrians' paths
//    coloured by their (true) PDM dominance, the robots' by their own dominance at each moment,
//    a colour bar, axes in metres and a caption under the plot;
//  * the vehicle at the crossing (the paper's vehicle-pedestrian figure): one top-down panel per
//    case (road, stop line, the vehicle's footprint once per second, the pedestrian's path).
// navigation/ may not use cairo (docs/architecture.md), so the drawing lives here. PNG and SVG
// bytes are deterministic for the same input (SVG ids are renumbered per document, as in plot.h).
#include <filesystem>
#include <string>

#include "pdm/navigation/crowd.h"
#include "pdm/navigation/vehicle.h"

namespace pdm::report {

enum class ImageFormat { png, svg };

/// One line of text describing the crowd figure (also drawn under the plot).
std::string crowd_figure_caption(const navigation::CrowdSummary& summary);
/// Top-down view of the first run of `summary` (its frames). Throws pdm::InputError when the
/// run has no frames.
std::string render_crowd_figure(const navigation::CrowdSummary& summary, ImageFormat format);
/// Writes `<stem>.png` and `<stem>.svg` atomically.
void write_crowd_figure(const navigation::CrowdSummary& summary, const std::filesystem::path& stem);

/// One line of text describing the crossing figure (also drawn under the panels).
std::string crossing_figure_caption(const navigation::VehicleReport& report);
/// One panel per case of `report.chosen` (which must carry traces, see CrossingResult::trace).
std::string render_crossing_figure(const navigation::VehicleReport& report, ImageFormat format);
/// Writes `<stem>.png` and `<stem>.svg` atomically.
void write_crossing_figure(const navigation::VehicleReport& report,
                           const std::filesystem::path& stem);

}  // namespace pdm::report
