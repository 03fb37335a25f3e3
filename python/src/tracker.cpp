// The streaming tracker: pdmkit.Tracker (frames of ids and positions in, estimates out) and its
// settings.
#include "pdm/identify/tracker.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <vector>

#include "arrays.h"
#include "pdm/identify/estimator.h"

namespace pdm::python {
namespace {

using identify::EstimatorSettings;
using identify::PedestrianEstimate;
using identify::Tracker;

std::vector<identify::Observation> observations(py::handle ids, py::handle positions) {
  const auto id = py::array_t<std::int64_t, py::array::forcecast>::ensure(ids);
  if (!id || id.ndim() != 1) throw py::value_error("ids: expected a 1-d integer array");
  const auto p = points(positions, "positions");
  if (p.shape(0) != id.shape(0))
    throw py::value_error("positions: expected one row per id (" + std::to_string(id.shape(0)) +
                          " ids, " + std::to_string(p.shape(0)) + " rows)");
  const auto r = p.unchecked<2>();
  std::vector<identify::Observation> frame;
  for (py::ssize_t i = 0; i < id.shape(0); ++i)
    frame.push_back({id.at(i), r(i, 0), r(i, 1)});
  return frame;
}

// Column arrays of a list of estimates: one entry per pedestrian, sorted by id.
py::dict columns(const std::vector<PedestrianEstimate>& estimates) {
  const auto n = static_cast<py::ssize_t>(estimates.size());
  py::array_t<std::int64_t> ids(n), frames(n);
  py::array_t<double> mean({n, py::ssize_t{5}}), sd({n, py::ssize_t{5}});
  py::array_t<double> d(n), d_sd(n), d_lo(n), d_hi(n);
  py::array_t<std::int8_t> evidence({n, py::ssize_t{5}});
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& e = estimates[static_cast<std::size_t>(i)];
    ids.mutable_at(i) = e.id;
    frames.mutable_at(i) = static_cast<std::int64_t>(e.frames_seen);
    for (py::ssize_t k = 0; k < 5; ++k) {
      const auto& p = e.parameters[static_cast<std::size_t>(k)];
      mean.mutable_at(i, k) = p.mean;
      sd.mutable_at(i, k) = p.sd;
      evidence.mutable_at(i, k) = static_cast<std::int8_t>(p.identifiability);
    }
    d.mutable_at(i) = e.dominance, d_sd.mutable_at(i) = e.dominance_sd;
    d_lo.mutable_at(i) = e.dominance_low, d_hi.mutable_at(i) = e.dominance_high;
  }
  py::dict out;
  out["id"] = ids, out["frames_seen"] = frames, out["parameters"] = mean;
  out["parameters_sd"] = sd, out["identifiability"] = evidence, out["dominance"] = d;
  out["dominance_sd"] = d_sd, out["dominance_p05"] = d_lo, out["dominance_p95"] = d_hi;
  return out;
}

void bind_settings(py::module_& m) {
  py::class_<EstimatorSettings>(m, "EstimatorSettings", "Estimator settings (docs/identify.md).")
      .def(py::init<>())
      .def_readwrite("seed", &EstimatorSettings::seed)
      .def_readwrite("threads", &EstimatorSettings::threads)
      .def_readwrite("kinematic_members", &EstimatorSettings::kinematic_members)
      .def_readwrite("measurement_noise_m", &EstimatorSettings::measurement_noise_m)
      .def_readwrite("window_s", &EstimatorSettings::window_s);
  py::class_<PedestrianEstimate>(m, "PedestrianEstimate")
      .def_readonly("id", &PedestrianEstimate::id)
      .def_readonly("frames_seen", &PedestrianEstimate::frames_seen)
      .def_readonly("first_time_s", &PedestrianEstimate::first_time_s)
      .def_readonly("last_time_s", &PedestrianEstimate::last_time_s)
      .def_property_readonly("parameters",
                             [](const PedestrianEstimate& e) {
                               MotionParameters p{};
                               for (std::size_t k = 0; k < 5; ++k)
                                 p[k] = e.parameters[k].mean;
                               return to_array(p);
                             })
      .def_property_readonly(
          "identifiability",
          [](const PedestrianEstimate& e) {
            std::vector<std::string> out;
            for (const auto& p : e.parameters)
              out.emplace_back(identify::identifiability_name(p.identifiability));
            return out;
          })
      .def_readonly("dominance", &PedestrianEstimate::dominance)
      .def_readonly("dominance_sd", &PedestrianEstimate::dominance_sd)
      .def_readonly("dominance_p05", &PedestrianEstimate::dominance_low)
      .def_readonly("dominance_p95", &PedestrianEstimate::dominance_high)
      .def_readonly("mean_speed_mps", &PedestrianEstimate::mean_speed_mps);
}

}  // namespace

void bind_tracker(py::module_& m) {
  bind_settings(m);
  m.attr("ANNOTATION_STEP_S") = identify::kAnnotationStepS;
  py::class_<Tracker>(m, "Tracker",
                      "Streaming estimation of every pedestrian's parameters and dominance.")
      .def(py::init([](const regression::Model& model, const EstimatorSettings& settings,
                       double annotation_step_s) {
             return Tracker(model, settings, identify::TrackerOptions{annotation_step_s});
           }),
           py::arg("model"), py::arg("settings") = EstimatorSettings{},
           py::arg("annotation_step_s") = identify::kAnnotationStepS)
      .def(
          "observe",
          [](Tracker& t, double time_s, py::handle ids, py::handle positions) {
            const auto frame = observations(ids, positions);
            py::gil_scoped_release release;
            t.observe(time_s, frame);
          },
          py::arg("time_s"), py::arg("ids"), py::arg("positions"),
          "One frame: ids (n,) and positions (n, 2) in metres at time_s (increasing).")
      .def("knows", &Tracker::knows, py::arg("id"))
      .def("estimate", &Tracker::estimate, py::arg("id"))
      .def("estimates", &Tracker::estimates, "Every pedestrian seen so far, sorted by id.")
      .def(
          "table", [](const Tracker& t) { return columns(t.estimates()); },
          "The estimates as NumPy columns: id, frames_seen, parameters (n, 5), parameters_sd, "
          "identifiability (0 none, 1 weak, 2 identified), dominance, dominance_sd, "
          "dominance_p05, dominance_p95.")
      .def_property_readonly("frames_used", &Tracker::frames_used)
      .def_property_readonly("frames_observed", &Tracker::frames_observed);
}

}  // namespace pdm::python
