#pragma once
// NumPy conversions shared by the binding files: (n, 2) position arrays and 5-vectors of motion
// parameters, with errors that name the argument and the shape that was expected.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "pdm/common/motion_parameters.h"

namespace pdm::python {

namespace py = pybind11;

/// A C-contiguous float64 array of shape (n, 2); throws ValueError naming `what`.
inline py::array_t<double, py::array::c_style | py::array::forcecast> points(py::handle value,
                                                                             const char* what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!a || a.ndim() != 2 || a.shape(1) != 2)
    throw py::value_error(std::string(what) + ": expected an array of shape (n, 2)");
  return a;
}

/// The five values of a motion-parameter vector (shape (5,)), table order.
inline MotionParameters parameters(py::handle value, const char* what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!a || a.ndim() != 1 || a.shape(0) != static_cast<py::ssize_t>(kMotionParameterCount))
    throw py::value_error(std::string(what) + ": expected 5 values (" +
                          "neighbor_dist, max_neighbors, planning_horizon, radius, pref_speed)");
  MotionParameters p{};
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    p[k] = a.at(static_cast<py::ssize_t>(k));
  return p;
}

inline py::array_t<double> to_array(const MotionParameters& p) {
  py::array_t<double> a(static_cast<py::ssize_t>(p.size()));
  for (std::size_t k = 0; k < p.size(); ++k)
    a.mutable_at(static_cast<py::ssize_t>(k)) = p[k];
  return a;
}

void bind_model(py::module_& m);
void bind_navigation(py::module_& m);
void bind_world(py::module_& m);
void bind_tracker(py::module_& m);

}  // namespace pdm::python
