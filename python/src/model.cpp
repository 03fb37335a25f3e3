// PDM models and dominance: pdmkit.load_model / paper_model, Model.predict, dominance.
#include "pdm/regression/model.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "arrays.h"
#include "pdm/identify/estimator.h"

namespace pdm::python {
namespace {

// f(parameters) for one (5,) vector (a float back) or each row of an (n, 5) array (an (n,) array).
template <typename F>
py::object map_rows(py::handle value, const F& f) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (a && a.ndim() == 1) return py::float_(f(parameters(a, "parameters")));
  if (!a || a.ndim() != 2 || a.shape(1) != static_cast<py::ssize_t>(kMotionParameterCount))
    throw py::value_error("parameters: expected shape (5,) or (n, 5)");
  py::array_t<double> out(a.shape(0));
  auto in = a.unchecked<2>();
  auto o = out.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    MotionParameters p{};
    for (std::size_t k = 0; k < kMotionParameterCount; ++k)
      p[k] = in(i, static_cast<py::ssize_t>(k));
    o(i) = f(p);
  }
  return py::object(std::move(out));
}

}  // namespace

void bind_model(py::module_& m) {
  py::class_<regression::Model>(m, "Model", "A PDM model: d = intercept + D . x(P).")
      .def_readonly("name", &regression::Model::name)
      .def_property_readonly(
          "coefficients",
          [](const regression::Model& model) { return to_array(model.coefficients.d); },
          "D in parameter order (PARAMETER_NAMES)")
      .def_property_readonly(
          "intercept", [](const regression::Model& model) { return model.coefficients.intercept; })
      .def_property_readonly(
          "defaults", [](const regression::Model& model) { return to_array(model.defaults); })
      .def_property_readonly(
          "half_ranges", [](const regression::Model& model) { return to_array(model.half_ranges); })
      .def(
          "predict",
          [](const regression::Model& model, py::handle p) {
            return map_rows(p, [&](const MotionParameters& v) { return model.predict(v); });
          },
          py::arg("parameters"), "Raw d (not clamped) for (5,) or (n, 5) physical parameters.")
      .def("describe", &regression::describe_model);
  m.def("paper_model", &regression::paper_model, "The paper's built-in model.");
  m.def("load_model", &regression::load_model, py::arg("name_or_path"),
        "'paper' or a model.json written by `pdm fit`.");
  m.def(
      "dominance",
      [](const regression::Model& model, py::handle p) {
        return map_rows(
            p, [&](const MotionParameters& v) { return identify::dominance_of(model, v); });
      },
      py::arg("model"), py::arg("parameters"),
      "Dominance in [0, 1] as the estimator reports it: parameters clamped to the study box, d "
      "clamped to [0, 1]. (5,) or (n, 5) physical parameters.");
}

}  // namespace pdm::python
