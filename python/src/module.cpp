// The Python module `pdmkit` (docs/python.md): pdmkit's runtime with NumPy arrays in and out.
#include <pybind11/pybind11.h>

#include "arrays.h"
#include "pdm/common/error.h"
#include "pdm/common/version.h"

PYBIND11_MODULE(pdmkit, m) {
  namespace py = pybind11;
  m.doc() =
      "pdmkit: pedestrian dominance (PDM) estimation from tracks, the complementary robot and the "
      "ORCA crowd simulator.";
  m.attr("__version__") = std::string(pdm::version());
  // Bad input from pdmkit (a file, a field, a value) is a ValueError subclass; the simulator's
  // std::invalid_argument is a ValueError too (pybind11's own translation).
  py::register_exception<pdm::InputError>(m, "InputError", PyExc_ValueError);
  py::list names;
  for (const auto& info : pdm::kMotionParameters)
    names.append(std::string(info.key));
  m.attr("PARAMETER_NAMES") = names;
  m.def("parameter_index", &pdm::require_motion_parameter_index, py::arg("name"),
        "Index of a motion parameter by key, the paper's label or RVO2's name.");
  pdm::python::bind_model(m);
  pdm::python::bind_navigation(m);
  pdm::python::bind_world(m);
  pdm::python::bind_tracker(m);
}
