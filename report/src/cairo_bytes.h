#pragma once
// Helpers shared by report's cairo drawings (plot.cpp, navigation_figure.cpp,
// identify_figure.cpp): the one PNG sink, SVG id renumbering and anchored text.
#include <cairo.h>

#include <string>

namespace pdm::report::detail {

/// cairo write callback that appends to the std::string passed as `closure`.
cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length);

/// cairo numbers SVG surfaces, glyphs and clips with process-wide counters; renumber them in
/// order of first appearance so the same drawing gives the same bytes in any process state.
std::string normalise_svg_ids(const std::string& svg);

/// The PNG bytes of an image surface (cairo's writer, deterministic for the same pixels).
/// Throws RuntimeError naming cairo's status when writing fails.
std::string png_bytes(cairo_surface_t* surface);

/// Finishes and destroys an SVG stream surface that wrote into `written` (append_to_string) and
/// returns the SVG with normalised ids. Throws RuntimeError naming cairo's status when it failed.
std::string finished_svg(cairo_surface_t* surface, const std::string& written);

/// "Nice" tick step (1, 2 or 5 × 10^k) giving about `target` ticks over a span.
double nice_step(double span, int target);

/// Text anchored at (x, y): align 0 = left/top, 0.5 = centre, 1 = right/bottom.
void draw_text(cairo_t* cr, const std::string& s, double x, double y, double size, double align_x,
               double align_y, double angle = 0);

}  // namespace pdm::report::detail
