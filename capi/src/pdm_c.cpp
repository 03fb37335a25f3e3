// The C API (pdm_c.h): each entry point runs its C++ body inside guarded(), which turns every
// exception into a pdm_status and the thread's last-error message.
#include "pdm_c.h"

#include <cmath>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "handles.h"
#include "pdm/common/error.h"
#include "pdm/common/motion_parameters.h"
#include "pdm/common/version.h"
#include "pdm/identify/estimator.h"
#include "pdm/navigation/complementary.h"
#include "pdm/navigation/crowd.h"

namespace pdm::capi {
namespace {

thread_local std::string g_last_error;

}  // namespace

pdm_status fail(pdm_status status, const std::string& message) {
  g_last_error = message;
  return status;
}

pdm_status guarded_status(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const CapiError& e) {
    return fail(e.status, e.what());
  } catch (const InputError& e) {
    return fail(PDM_ERROR_INPUT, e.what());
  } catch (const std::invalid_argument& e) {
    return fail(PDM_ERROR_INPUT, e.what());
  } catch (const std::bad_alloc&) {
    return fail(PDM_ERROR_OUT_OF_MEMORY, "out of memory");
  } catch (const std::exception& e) {
    return fail(PDM_ERROR_INTERNAL, e.what());
  } catch (...) {
    return fail(PDM_ERROR_INTERNAL, "unknown error");
  }
}

MotionParameters to_parameters(const double* p) {
  MotionParameters out{};
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    out[k] = p[k];
  return out;
}

void copy_parameters(const MotionParameters& p, double* out) {
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    out[k] = p[k];
}

}  // namespace pdm::capi

using pdm::capi::guarded;
using pdm::capi::require;

extern "C" {

const char* pdm_last_error(void) {
  return pdm::capi::g_last_error.c_str();
}

const char* pdm_version(void) {
  static const std::string v(pdm::version());
  return v.c_str();
}

const char* pdm_parameter_name(size_t k) {
  return k < pdm::kMotionParameterCount ? pdm::kMotionParameters[k].key.data() : nullptr;
}

pdm_status pdm_parameter_index(const char* name, size_t* index) {
  return guarded([&] {
    require(name != nullptr && index != nullptr, "pdm_parameter_index: NULL argument");
    *index = pdm::require_motion_parameter_index(name);
  });
}

pdm_status pdm_model_load(const char* name_or_path, pdm_model** model) {
  return guarded([&] {
    require(name_or_path != nullptr && model != nullptr, "pdm_model_load: NULL argument");
    *model = nullptr;
    *model = new pdm_model{pdm::regression::load_model(name_or_path)};
  });
}

void pdm_model_free(pdm_model* model) {
  delete model;
}

pdm_status pdm_model_dominance(const pdm_model* model, const double parameters[5],
                               double* dominance) {
  return guarded([&] {
    require(model != nullptr && parameters != nullptr && dominance != nullptr,
            "pdm_model_dominance: NULL argument");
    *dominance = pdm::identify::dominance_of(model->model, pdm::capi::to_parameters(parameters));
  });
}

void pdm_robot_profile_default(pdm_robot_profile* robot) {
  if (robot == nullptr) return;
  const auto r = pdm::navigation::CrowdSettings::default_robot_profile();
  pdm::capi::copy_parameters(r.nominal, robot->nominal);
  pdm::capi::copy_parameters(r.weights, robot->weights);
  pdm::capi::copy_parameters(r.lower, robot->lower);
  pdm::capi::copy_parameters(r.upper, robot->upper);
  robot->integer_max_neighbors = r.integer_max_neighbors ? 1 : 0;
}

pdm_status pdm_desired_dominance(const double* dominances, size_t count, double* desired) {
  return guarded([&] {
    require(dominances != nullptr && desired != nullptr, "pdm_desired_dominance: NULL argument");
    require(count > 0, "pdm_desired_dominance: no pedestrians (count 0)");
    std::vector<pdm::navigation::ObservedPedestrian> seen;
    for (size_t i = 0; i < count; ++i) {
      if (!std::isfinite(dominances[i]))
        throw pdm::InputError("dominances[" + std::to_string(i) + "]: expected a finite number");
      seen.push_back({dominances[i], 0.0, 0.0});
    }
    *desired = *pdm::navigation::desired_dominance(seen);
  });
}

pdm_status pdm_solve_complementary(const pdm_model* model, const pdm_robot_profile* robot,
                                   double desired_dominance, pdm_complementary* solution) {
  return guarded([&] {
    require(model != nullptr && robot != nullptr && solution != nullptr,
            "pdm_solve_complementary: NULL argument");
    pdm::navigation::RobotProfile r;
    r.nominal = pdm::capi::to_parameters(robot->nominal);
    r.weights = pdm::capi::to_parameters(robot->weights);
    r.lower = pdm::capi::to_parameters(robot->lower);
    r.upper = pdm::capi::to_parameters(robot->upper);
    r.integer_max_neighbors = robot->integer_max_neighbors != 0;
    const auto s = pdm::navigation::solve_complementary(model->model, r, desired_dominance);
    pdm::capi::copy_parameters(s.parameters, solution->parameters);
    solution->achieved_dominance = s.achieved_dominance;
    solution->reachable = s.reachable ? 1 : 0;
    solution->reachable_min = s.reachable_min;
    solution->reachable_max = s.reachable_max;
    solution->cost = s.cost;
  });
}

}  // extern "C"
