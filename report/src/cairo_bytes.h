#pragma once
// Helpers shared by report's cairo drawings (plot.cpp, navigation_figure.cpp).
#include <cairo.h>

#include <string>

namespace pdm::report::detail {

/// cairo write callback that appends to the std::string passed as `closure`.
cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length);

/// cairo numbers SVG surfaces, glyphs and clips with process-wide counters; renumber them in
/// order of first appearance so the same drawing gives the same bytes in any process state.
std::string normalise_svg_ids(const std::string& svg);

}  // namespace pdm::report::detail
