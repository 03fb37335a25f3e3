#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/regression/model.h"

namespace pdm::regression {

Prediction predict(const Model& model, const MotionParameters& p, std::string_view scenario) {
  Prediction r;
  r.parameters = p;
  r.x = model.normalise(p);
  r.d = model.predict(p, scenario);
  r.outside_unit = r.d < 0 || r.d > 1;
  for (size_t k = 0; k < kMotionParameterCount; ++k)
    if (p[k] < kMotionParameters[k].min || p[k] > kMotionParameters[k].max)
      r.outside_range.emplace_back(kMotionParameters[k].key);
  return r;
}

namespace {

double parse_value(std::string_view text, std::string_view key) {
  auto v = parse_double(text);
  if (!v || !std::isfinite(*v))
    throw InputError("--set/--params: " + std::string(key) + ": expected a number, got '" +
                     std::string(text) + "'");
  return *v;
}

}  // namespace

MotionParameters parse_parameter_assignments(std::string_view text, const Model& model) {
  MotionParameters p = model.defaults;
  std::array<bool, kMotionParameterCount> seen{};
  for (auto part : split(text, ',')) {
    part = trim(part);
    if (part.empty()) continue;
    const auto eq = part.find('=');
    if (eq == std::string_view::npos)
      throw InputError("--set: expected key=value, got '" + std::string(part) + "'");
    const auto key = trim(part.substr(0, eq));
    const auto it = std::find_if(kMotionParameters.begin(), kMotionParameters.end(),
                                 [&](const auto& info) { return info.key == key; });
    if (it == kMotionParameters.end())
      throw InputError("--set: unknown parameter '" + std::string(key) +
                       "' (expected neighbor_dist, max_neighbors, planning_horizon, radius, "
                       "pref_speed)");
    const auto k = static_cast<size_t>(it - kMotionParameters.begin());
    if (seen[k]) throw InputError("--set: " + std::string(key) + " given twice");
    seen[k] = true;
    p[k] = parse_value(trim(part.substr(eq + 1)), key);
  }
  return p;
}

MotionParameters parse_parameter_list(std::string_view text) {
  const auto parts = split(text, ',');
  if (parts.size() != kMotionParameterCount)
    throw InputError(
        "--params: expected 5 comma-separated values (neighbor_dist, max_neighbors, "
        "planning_horizon, radius, pref_speed), got " +
        std::to_string(parts.size()));
  MotionParameters p{};
  for (size_t k = 0; k < kMotionParameterCount; ++k)
    p[k] = parse_value(trim(parts[k]), kMotionParameters[k].key);
  return p;
}

std::string describe_model(const Model& m) {
  std::string out = "model: " + m.name + " (" + (m.source.empty() ? "in memory" : m.source) + ")\n";
  out.append("form: ").append(model_form_text(m));
  if (m.form == FitForm::ridge) out += ", lambda " + format_double(m.lambda);
  out += "\n";
  if (m.form == FitForm::intercept)
    out += "intercept: " + format_double(m.coefficients.intercept) + "\n";
  if (m.mixed) {
    out.append("variance components (sd): rater ").append(format_double(m.mixed->rater_sd));
    out.append(", video ").append(format_double(m.mixed->video_sd));
    out.append(", residual ").append(format_double(m.mixed->residual_sd)).append("\n");
  }
  if (m.ordinal) {
    out.append("thresholds (logit):");
    for (double a : m.ordinal->thresholds)
      out.append(" ").append(format_double(a));
    out.append("; rater sd ").append(format_double(m.ordinal->rater_sd));
    out.append("; D below is on the latent logit scale, d is the implied dominance\n");
  }
  out += "parameter          D         default   half range  unit\n";
  for (size_t k = 0; k < kMotionParameterCount; ++k) {
    char line[160];
    std::snprintf(line, sizeof line, "%-17s %9s %9s %9s     %s\n",
                  std::string(kMotionParameters[k].key).c_str(),
                  format_double(m.coefficients.d[k]).c_str(), format_double(m.defaults[k]).c_str(),
                  format_double(m.half_ranges[k]).c_str(),
                  std::string(kMotionParameters[k].unit).c_str());
    out += line;
  }
  out += "data: n = " + std::to_string(m.n) +
         (m.data_sha256.empty() ? std::string(", sha256 unknown") : ", sha256 " + m.data_sha256) +
         "\n";
  if (m.statistics)
    out += "fit: R2 uncentred " + format_fixed(m.statistics->r2_uncentred, 4) + ", R2 centred " +
           format_fixed(m.statistics->r2_centred, 4) + ", sigma " +
           format_fixed(m.statistics->sigma, 4) + "\n";
  if (m.loocv_mae)
    out += "LOOCV: MAE " + format_double(*m.loocv_mae) +
           (m.loocv_rmse ? ", RMSE " + format_double(*m.loocv_rmse) : std::string()) +
           ", accuracy (1 - MAE) " + format_fixed(100 * (1 - *m.loocv_mae), 1) + " %\n";
  if (!m.per_scenario.empty()) {
    out += "per-scenario fits:";
    for (const auto& [scenario, c] : m.per_scenario)
      out += " " + scenario;
    out += "\n";
  }
  out += "tool: " + m.tool_version + "\n";
  return out;
}

}  // namespace pdm::regression
