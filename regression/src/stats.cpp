// The Student-t quantile for the fit's confidence intervals: the shared implementation in
// pdm/common/stats.h, with the regression library's contract (bad arguments are an InputError).
#include "pdm/common/stats.h"

#include "pdm/common/error.h"
#include "pdm/regression/fit.h"

namespace pdm::regression {

double student_t_quantile(double p, double df) {
  if (!(p > 0 && p < 1) || !(df > 0))
    throw InputError("student_t_quantile: need 0 < p < 1 and df > 0");
  return pdm::student_t_quantile(p, df);
}

}  // namespace pdm::regression
