#pragma once
// What the C API's opaque handles hold, and the guard that keeps exceptions on the C++ side.
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>

#include "pdm/common/motion_parameters.h"
#include "pdm/identify/tracker.h"
#include "pdm/regression/model.h"
#include "pdm/sim/world.h"
#include "pdm_c.h"

struct pdm_model {
  pdm::regression::Model model;
};

struct pdm_tracker {
  pdm::identify::Tracker tracker;
};

struct pdm_world {
  pdm::sim::World world;
};

namespace pdm::capi {

/// A failure with its own status (NULL arguments, unknown ids, short buffers).
struct CapiError : std::runtime_error {
  CapiError(pdm_status s, const std::string& message) : std::runtime_error(message), status(s) {}
  pdm_status status;
};

inline void require(bool condition, const char* message) {
  if (!condition) throw CapiError(PDM_ERROR_INVALID_ARGUMENT, message);
}

pdm_status fail(pdm_status status, const std::string& message);
/// The status and last-error message for the exception in `error`.
pdm_status guarded_status(const std::exception_ptr& error);

/// Runs body; PDM_OK, or the status of whatever it threw (never lets an exception out).
template <typename Body>
pdm_status guarded(Body&& body) noexcept {
  try {
    body();
    return PDM_OK;
  } catch (...) {
    return guarded_status(std::current_exception());
  }
}

MotionParameters to_parameters(const double* p);
void copy_parameters(const MotionParameters& p, double* out);

}  // namespace pdm::capi
