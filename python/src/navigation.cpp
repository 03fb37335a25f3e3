// The complementary robot: desired_dominance and solve_complementary (docs/navigation.md).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <vector>

#include "arrays.h"
#include "pdm/navigation/complementary.h"
#include "pdm/navigation/crowd.h"

namespace pdm::python {
namespace {

using navigation::ComplementarySolution;
using navigation::RobotProfile;

// A 5-vector property of RobotProfile as a NumPy array (read) / any 5-sequence (write).
template <MotionParameters RobotProfile::*Member>
void parameter_property(py::class_<RobotProfile>& c, const char* name, const char* doc) {
  c.def_property(
      name, [](const RobotProfile& r) { return to_array(r.*Member); },
      [name](RobotProfile& r, py::handle v) { r.*Member = parameters(v, name); }, doc);
}

std::optional<double> desired(py::handle dominances, py::handle distances, py::handle bearings,
                              const navigation::DesiredDominanceWeighting& weighting) {
  const auto d = py::array_t<double, py::array::forcecast>::ensure(dominances);
  if (!d || d.ndim() != 1) throw py::value_error("dominances: expected a 1-d array");
  auto column = [&](py::handle h, const char* what) {
    std::vector<double> v(static_cast<std::size_t>(d.shape(0)), 0.0);
    if (h.is_none()) return v;
    const auto a = py::array_t<double, py::array::forcecast>::ensure(h);
    if (!a || a.ndim() != 1 || a.shape(0) != d.shape(0))
      throw py::value_error(std::string(what) + ": expected as many values as dominances");
    for (py::ssize_t i = 0; i < a.shape(0); ++i)
      v[static_cast<std::size_t>(i)] = a.at(i);
    return v;
  };
  const auto dist = column(distances, "distances_m");
  const auto bear = column(bearings, "bearings_rad");
  std::vector<navigation::ObservedPedestrian> seen;
  for (py::ssize_t i = 0; i < d.shape(0); ++i)
    seen.push_back({d.at(i), dist[static_cast<std::size_t>(i)], bear[static_cast<std::size_t>(i)]});
  return navigation::desired_dominance(seen, weighting);
}

}  // namespace

void bind_navigation(py::module_& m) {
  py::class_<RobotProfile> robot(m, "RobotProfile",
                                 "The robot's nominal parameters, cost weights and limits.");
  robot.def(py::init<>());
  parameter_property<&RobotProfile::nominal>(robot, "nominal", "P0, physical units");
  parameter_property<&RobotProfile::weights>(robot, "weights", "w_k > 0 on normalised units");
  parameter_property<&RobotProfile::lower>(robot, "lower", "hard lower limits");
  parameter_property<&RobotProfile::upper>(robot, "upper", "hard upper limits");
  robot.def_readwrite("integer_max_neighbors", &RobotProfile::integer_max_neighbors);
  m.def("default_robot_profile", &navigation::CrowdSettings::default_robot_profile,
        "The robot of `pdm navigate`: nominal (15 m, 10, 12 s, 0.5 m, 1.3 m/s).");

  py::class_<navigation::DesiredDominanceWeighting>(m, "DesiredDominanceWeighting")
      .def(py::init<>())
      .def_readwrite("distance_scale_m", &navigation::DesiredDominanceWeighting::distance_scale_m)
      .def_readwrite("field_of_view_rad", &navigation::DesiredDominanceWeighting::field_of_view_rad)
      .def_readwrite("outside_weight", &navigation::DesiredDominanceWeighting::outside_weight);
  m.def("desired_dominance", &desired, py::arg("dominances"), py::arg("distances_m") = py::none(),
        py::arg("bearings_rad") = py::none(),
        py::arg("weighting") = navigation::DesiredDominanceWeighting{},
        "d_des = weighted mean of 1 - clamp(d_i, 0, 1); None when nobody is seen.");

  py::class_<ComplementarySolution>(m, "ComplementarySolution")
      .def_property_readonly("parameters",
                             [](const ComplementarySolution& s) { return to_array(s.parameters); })
      .def_property_readonly("normalized",
                             [](const ComplementarySolution& s) { return to_array(s.normalized); })
      .def_readonly("requested_dominance", &ComplementarySolution::requested_dominance)
      .def_readonly("achieved_dominance", &ComplementarySolution::achieved_dominance)
      .def_readonly("reachable", &ComplementarySolution::reachable)
      .def_readonly("reachable_min", &ComplementarySolution::reachable_min)
      .def_readonly("reachable_max", &ComplementarySolution::reachable_max)
      .def_readonly("cost", &ComplementarySolution::cost)
      .def_readonly("note", &ComplementarySolution::note);
  m.def(
      "solve_complementary",
      [](const regression::Model& model, const RobotProfile& robot, double d_des) {
        return navigation::solve_complementary(model, robot, d_des);
      },
      py::arg("model"), py::arg("robot"), py::arg("desired_dominance"),
      "The robot parameters closest to its nominal ones (weighted, normalised units) with "
      "dominance "
      "d_des under `model`, inside the robot's limits.");
}

}  // namespace pdm::python
