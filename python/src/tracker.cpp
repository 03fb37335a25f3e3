// The streaming tracker: pdmkit.Tracker (frames of ids and positions in, estimates out).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "arrays.h"

#if __has_include("pdm/identify/tracker.h")
#include "pdm/identify/tracker.h"
#define PDM_PYTHON_HAS_TRACKER 1
#endif

namespace pdm::python {

void bind_tracker(py::module_& m) {
#ifdef PDM_PYTHON_HAS_TRACKER
  (void)m;
#else
  (void)m;
#endif
}

}  // namespace pdm::python
