#include "pdm/regression/model.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "pdm/common/enum_names.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"
#include "pdm/regression/ordinal.h"

namespace pdm::regression {
namespace detail {
extern const std::string_view kPaperModelJson;
}

using Json = nlohmann::ordered_json;

Model::Model() {
  for (size_t k = 0; k < kMotionParameterCount; ++k)
    half_ranges[k] = kMotionParameters[k].half_range();
}

MotionParameters Model::normalise(const MotionParameters& p) const {
  MotionParameters x{};
  for (size_t k = 0; k < kMotionParameterCount; ++k)
    x[k] = (p[k] - defaults[k]) / half_ranges[k];
  return x;
}

double Model::predict(const MotionParameters& p, std::string_view scenario) const {
  const ModelCoefficients* c = &coefficients;
  if (!scenario.empty()) {
    auto it = per_scenario.find(std::string(scenario));
    if (it != per_scenario.end()) c = &it->second;
  }
  const auto x = normalise(p);
  double d = c->intercept;
  for (size_t k = 0; k < kMotionParameterCount; ++k)
    d += c->d[k] * x[k];
  if (ordinal) return implied_dominance(ordinal->thresholds, d, ordinal->rater_sd);
  return d;
}

namespace {

constexpr EnumNames<ModelKind, 3> kModelKindNames{
    {{{ModelKind::ols, "ols"}, {ModelKind::mixed, "mixed"}, {ModelKind::ordinal, "ordinal"}}}};

}  // namespace

std::string_view model_kind_name(ModelKind kind) {
  return kModelKindNames.name(kind);
}

ModelKind parse_model_kind(std::string_view text) {
  return kModelKindNames.parse_or_throw(text, "--model");
}

std::string model_form_text(const Model& m) {
  switch (m.kind) {
    case ModelKind::mixed:
      return "mixed_" + std::string(form_name(m.form));
    case ModelKind::ordinal:
      return "ordinal_logit";
    case ModelKind::ols:
      break;
  }
  return std::string(form_name(m.form));
}

double clamp_dominance(double d) {
  return std::clamp(d, 0.0, 1.0);
}

namespace {

ModelCoefficients coefficients_of(const FitResult& f) {
  return {f.motion_coefficients(), f.intercept()};
}

Json by_key(const std::array<double, 5>& values) {
  Json j = Json::object();
  for (size_t k = 0; k < kMotionParameterCount; ++k)
    j[std::string(kMotionParameters[k].key)] = values[k];
  return j;
}

Json optional_number(const std::optional<double>& v) {
  return v ? Json(*v) : Json(nullptr);
}

/// Parsing context: every error names the file and the JSON path.
struct Reader {
  std::string source;
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw InputError(source, 0, path, message);
  }
  const Json& member(const Json& obj, const std::string& path, const char* key) const {
    if (!obj.is_object()) fail(path, "expected an object");
    auto it = obj.find(key);
    if (it == obj.end()) fail(path.empty() ? key : path + "." + key, "missing");
    return *it;
  }
  double number(const Json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, "expected a number, got " + std::string(v.type_name()));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(path, "expected a finite number");
    return d;
  }
  std::optional<double> optional(const Json& v, const std::string& path) const {
    if (v.is_null()) return std::nullopt;
    return number(v, path);
  }
  std::string text(const Json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, "expected a string, got " + std::string(v.type_name()));
    return v.get<std::string>();
  }
  std::array<double, 5> parameters(const Json& obj, const std::string& path) const {
    if (!obj.is_object()) fail(path, "expected an object keyed by parameter");
    for (const auto& item : obj.items()) {
      // A named reference, not a structured binding: clang 14 cannot capture bindings in lambdas.
      const std::string& key = item.key();
      const bool known = std::any_of(kMotionParameters.begin(), kMotionParameters.end(),
                                     [&name = key](const auto& info) { return info.key == name; });
      if (!known) fail(path + "." + key, "unknown parameter key");
    }
    std::array<double, 5> out{};
    for (size_t k = 0; k < kMotionParameterCount; ++k) {
      const std::string key(kMotionParameters[k].key);
      out[k] = number(member(obj, path, key.c_str()), path + "." + key);
    }
    return out;
  }
};

void read_form(const Reader& r, const std::string& text, Model& m) {
  if (text == "ordinal_logit") {
    m.kind = ModelKind::ordinal;
    m.form = FitForm::no_intercept;
    return;
  }
  std::string_view ols = text;
  if (ols.starts_with("mixed_")) {
    m.kind = ModelKind::mixed;
    ols.remove_prefix(6);
  }
  try {
    m.form = parse_form(ols);
  } catch (const InputError&) {
    m.form = FitForm::ridge;
  }
  if (m.form == FitForm::ridge && !(m.kind == ModelKind::ols && ols == "ridge"))
    r.fail("form",
           "expected no_intercept|intercept|ridge|mixed_no_intercept|mixed_intercept|"
           "ordinal_logit, got \"" +
               text + "\"");
}

/// The kind-specific members: variance_components (mixed), ordinal (ordinal); refused elsewhere.
void read_rater_model_parameters(const Reader& r, const Json& j, Model& m) {
  const bool has_components = j.contains("variance_components"),
             has_ordinal = j.contains("ordinal");
  if (has_components != (m.kind == ModelKind::mixed))
    r.fail("variance_components",
           m.kind == ModelKind::mixed ? "missing" : "only mixed forms have it");
  if (has_ordinal != (m.kind == ModelKind::ordinal))
    r.fail("ordinal", m.kind == ModelKind::ordinal ? "missing" : "only ordinal_logit has it");
  auto positive = [&](const Json& obj, const std::string& path, const char* key) {
    const double v = r.number(r.member(obj, path, key), path + "." + key);
    if (v < 0) r.fail(path + "." + key, "expected a standard deviation >= 0");
    return v;
  };
  if (has_components) {
    const Json& c = j["variance_components"];
    m.mixed = MixedComponents{positive(c, "variance_components", "rater_sd"),
                              positive(c, "variance_components", "video_sd"),
                              positive(c, "variance_components", "residual_sd")};
  }
  if (has_ordinal) {
    const Json& o = j["ordinal"];
    const Json& t = r.member(o, "ordinal", "thresholds");
    if (!t.is_array() || t.size() != 4) r.fail("ordinal.thresholds", "expected 4 numbers");
    OrdinalParameters p;
    for (size_t k = 0; k < 4; ++k) {
      p.thresholds[k] = r.number(t[k], "ordinal.thresholds[" + std::to_string(k) + "]");
      if (k > 0 && !(p.thresholds[k] > p.thresholds[k - 1]))
        r.fail("ordinal.thresholds", "expected increasing thresholds");
    }
    p.rater_sd = positive(o, "ordinal", "rater_sd");
    m.ordinal = p;
  }
}

}  // namespace

Model model_from_fit(const FitResult& f, const Dataset& data, const LoocvResult* loocv,
                     std::span<const ScenarioFit> per_scenario) {
  Model m;
  m.name = "fit of " + std::filesystem::path(data.source).filename().string();
  m.form = f.form;
  m.lambda = f.lambda;
  m.coefficients = coefficients_of(f);
  m.data_sha256 = data.sha256;
  m.n = f.n;
  m.statistics = FitStatistics{f.rss, f.sigma, f.r2_uncentred, f.r2_centred, f.df_residual};
  if (loocv) {
    m.loocv_mae = loocv->mae;
    m.loocv_rmse = loocv->rmse;
  }
  for (const auto& s : per_scenario)
    m.per_scenario[s.scenario] = coefficients_of(s.fit);
  m.tool_version = std::string(version());
  return m;
}

namespace {

Model rater_model_base(const RaterData& data, const RaterLoocv* loocv, int n) {
  Model m;
  m.name = "fit of " + std::filesystem::path(data.videos.source).filename().string();
  m.data_sha256 = data.videos.sha256;
  m.n = n;
  if (loocv) {
    m.loocv_mae = loocv->mae;
    m.loocv_rmse = loocv->rmse;
  }
  m.tool_version = std::string(version());
  return m;
}

}  // namespace

Model model_from_mixed(const MixedFit& f, const RaterData& data, const RaterLoocv* loocv) {
  Model m = rater_model_base(data, loocv, f.videos);
  m.kind = ModelKind::mixed;
  m.form = f.intercept ? FitForm::intercept : FitForm::no_intercept;
  m.coefficients = {f.motion_coefficients(), f.intercept_value()};
  m.mixed = MixedComponents{f.variances[0].sd, f.variances[1].sd, f.variances[2].sd};
  return m;
}

Model model_from_ordinal(const OrdinalFit& f, const RaterData& data, const RaterLoocv* loocv) {
  Model m = rater_model_base(data, loocv, f.videos);
  m.kind = ModelKind::ordinal;
  m.coefficients = {f.motion_coefficients(), 0.0};
  m.ordinal = OrdinalParameters{f.threshold_values(), f.rater.sd};
  return m;
}

std::string model_to_json(const Model& m) {
  Json j;
  j["format"] = std::string(kModelFormat);
  j["format_version"] = kModelFormatVersion;
  j["name"] = m.name;
  j["form"] = model_form_text(m);
  j["coefficients"] = by_key(m.coefficients.d);
  j["intercept"] = m.coefficients.intercept;
  j["lambda"] = m.lambda;
  if (m.mixed)
    j["variance_components"] = {{"rater_sd", m.mixed->rater_sd},
                                {"video_sd", m.mixed->video_sd},
                                {"residual_sd", m.mixed->residual_sd}};
  if (m.ordinal) {
    Json thresholds = Json::array();
    for (double a : m.ordinal->thresholds)
      thresholds.push_back(a);
    j["ordinal"] = {{"thresholds", thresholds}, {"rater_sd", m.ordinal->rater_sd}};
  }
  j["normalisation"] = {{"defaults", by_key(m.defaults)}, {"half_ranges", by_key(m.half_ranges)}};
  j["data"] = {{"sha256", m.data_sha256.empty() ? Json(nullptr) : Json(m.data_sha256)}, {"n", m.n}};
  if (m.statistics) {
    const auto& s = *m.statistics;
    j["fit_statistics"] = {{"rss", s.rss},
                           {"sigma", s.sigma},
                           {"r2_uncentred", s.r2_uncentred},
                           {"r2_centred", s.r2_centred},
                           {"df_residual", s.df_residual}};
  } else {
    j["fit_statistics"] = nullptr;
  }
  j["loocv"] = {{"mae", optional_number(m.loocv_mae)}, {"rmse", optional_number(m.loocv_rmse)}};
  Json per = Json::object();
  for (const auto& [scenario, c] : m.per_scenario)
    per[scenario] = {{"coefficients", by_key(c.d)}, {"intercept", c.intercept}};
  j["per_scenario"] = per;
  j["tool_version"] = m.tool_version;
  return j.dump(2) + "\n";
}

namespace {

// The text as a JSON object of this format and version.
Json parse_model_json(const Reader& r, std::string_view text) {
  Json j;
  try {
    j = Json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    r.fail("", std::string("not valid JSON (byte ") + std::to_string(e.byte) + ")");
  } catch (const nlohmann::json::out_of_range&) {
    r.fail("", "not valid JSON: a number is out of the range of a double");
  }
  if (!j.is_object()) r.fail("", "expected a JSON object");
  const std::string format = r.text(r.member(j, "", "format"), "format");
  if (format != kModelFormat)
    r.fail("format", "expected \"" + std::string(kModelFormat) + "\", got \"" + format + "\"");
  const Json& version_json = r.member(j, "", "format_version");
  if (!version_json.is_number_integer()) r.fail("format_version", "expected an integer");
  const int file_version = version_json.get<int>();
  if (file_version != kModelFormatVersion)
    r.fail("format_version", "model format version " + std::to_string(file_version) +
                                 " is not supported (this pdm reads version " +
                                 std::to_string(kModelFormatVersion) + ")");
  return j;
}

// form, coefficients, intercept, lambda and the normalisation, checked against each other.
void read_fit(const Reader& r, const Json& j, Model& m) {
  read_form(r, r.text(r.member(j, "", "form"), "form"), m);
  m.coefficients.d = r.parameters(r.member(j, "", "coefficients"), "coefficients");
  m.coefficients.intercept = r.number(r.member(j, "", "intercept"), "intercept");
  if (m.form != FitForm::intercept && m.coefficients.intercept != 0)
    r.fail("intercept", "must be 0 for form " + std::string(form_name(m.form)));
  m.lambda = r.number(r.member(j, "", "lambda"), "lambda");
  if (m.lambda < 0 || (m.form == FitForm::ridge) != (m.lambda > 0))
    r.fail("lambda", "must be > 0 for form ridge and 0 otherwise");
  const Json& norm = r.member(j, "", "normalisation");
  m.defaults = r.parameters(r.member(norm, "normalisation", "defaults"), "normalisation.defaults");
  m.half_ranges =
      r.parameters(r.member(norm, "normalisation", "half_ranges"), "normalisation.half_ranges");
  for (size_t k = 0; k < kMotionParameterCount; ++k)
    if (!(m.half_ranges[k] > 0))
      r.fail("normalisation.half_ranges." + std::string(kMotionParameters[k].key), "must be > 0");
}

// data (sha256, n), fit_statistics and loocv.
void read_fit_quality(const Reader& r, const Json& j, Model& m) {
  const Json& data = r.member(j, "", "data");
  const Json& sha = r.member(data, "data", "sha256");
  if (!sha.is_null()) m.data_sha256 = r.text(sha, "data.sha256");
  const Json& n = r.member(data, "data", "n");
  if (!n.is_number_integer() || n.get<int>() < 0) r.fail("data.n", "expected a count");
  m.n = n.get<int>();
  const Json& stats = r.member(j, "", "fit_statistics");
  if (!stats.is_null()) {
    const auto number = [&](const char* key) {
      return r.number(r.member(stats, "fit_statistics", key), "fit_statistics." + std::string(key));
    };
    FitStatistics s;
    s.rss = number("rss");
    s.sigma = number("sigma");
    s.r2_uncentred = number("r2_uncentred");
    s.r2_centred = number("r2_centred");
    s.df_residual = number("df_residual");
    m.statistics = s;
  }
  const Json& loocv = r.member(j, "", "loocv");
  m.loocv_mae = r.optional(r.member(loocv, "loocv", "mae"), "loocv.mae");
  m.loocv_rmse = r.optional(r.member(loocv, "loocv", "rmse"), "loocv.rmse");
}

void read_per_scenario(const Reader& r, const Json& j, Model& m) {
  const Json& per = r.member(j, "", "per_scenario");
  if (!per.is_object()) r.fail("per_scenario", "expected an object");
  for (const auto& [scenario, value] : per.items()) {
    const std::string path = "per_scenario." + scenario;
    ModelCoefficients c;
    c.d = r.parameters(r.member(value, path, "coefficients"), path + ".coefficients");
    c.intercept = r.number(r.member(value, path, "intercept"), path + ".intercept");
    m.per_scenario[scenario] = c;
  }
}

}  // namespace

Model model_from_json(std::string_view text, std::string_view source) {
  const Reader r{std::string(source)};
  const Json j = parse_model_json(r, text);
  Model m;
  m.source = std::string(source);
  m.name = r.text(r.member(j, "", "name"), "name");
  read_fit(r, j, m);
  read_fit_quality(r, j, m);
  read_per_scenario(r, j, m);
  read_rater_model_parameters(r, j, m);
  m.tool_version = r.text(r.member(j, "", "tool_version"), "tool_version");
  return m;
}

Model paper_model() {
  return model_from_json(detail::kPaperModelJson, "builtin:paper");
}

Model load_model(const std::string& name_or_path) {
  if (name_or_path == "paper") return paper_model();
  return model_from_json(read_file(name_or_path), name_or_path);
}

}  // namespace pdm::regression
