// Command-line overrides ("highlighted.pref_speed=2.0", "seed=5") and the study's five parameters.
#include <cmath>
#include <functional>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/scenarios/scenario.h"

namespace pdm::scenarios {
namespace {

struct FloatKey {
  std::string_view study_key;  ///< docs/study-design.md key (or a short name for scenario settings)
  std::string_view file_key;   ///< the key used in scenario files
  std::optional<float> SettingsPatch::*field;
  double min;  ///< exclusive when min_open
  double max;
  bool min_open;
};

constexpr FloatKey kFloatKeys[] = {
    {"neighbor_dist", "neighbor_dist_m", &SettingsPatch::neighbor_dist_m, 0.0, 1000.0, true},
    {"planning_horizon", "time_horizon_s", &SettingsPatch::time_horizon_s, 0.0, 1000.0, true},
    {"radius", "radius_m", &SettingsPatch::radius_m, 0.0, 10.0, true},
    {"pref_speed", "pref_speed_mps", &SettingsPatch::pref_speed_mps, 0.0, 20.0, false},
    {"max_speed", "max_speed_mps", &SettingsPatch::max_speed_mps, 0.0, 20.0, false},
    {"obstacle_time_horizon", "time_horizon_obst_s", &SettingsPatch::time_horizon_obst_s, 0.0,
     1000.0, true},
    {"obstacle_radius", "obstacle_radius_m", &SettingsPatch::obstacle_radius_m, 0.0, 10.0, true},
};

[[noreturn]] void fail(std::string_view assignment, const std::string& message) {
  throw InputError("override \"" + std::string(assignment) + "\": " + message);
}

double number(std::string_view assignment, std::string_view value, double min, double max,
              bool min_open) {
  const auto v = parse_double(value);
  // Appended piece by piece: string&& + string&& trips gcc 12's -Wrestrict false positive
  // (GCC bug 105651).
  std::string range = min_open ? "(" : "[";
  range += format_double(min);
  range += ", ";
  range += format_double(max);
  range += ']';
  if (!v || !std::isfinite(*v) || (min_open ? *v <= min : *v < min) || *v > max)
    fail(assignment, "expected a number in " + range + ", got \"" + std::string(value) + "\"");
  return *v;
}

void apply_highlighted(Scenario& s, std::string_view assignment, std::string_view key,
                       std::string_view value) {
  if (key == "max_neighbors") {
    const auto n = parse_int(value);
    if (!n || *n < 0 || *n > 10000)
      fail(assignment, "expected an integer in [0, 10000], got \"" + std::string(value) + "\"");
    s.highlighted_overrides.max_neighbors = static_cast<int>(*n);
    return;
  }
  for (const auto& k : kFloatKeys) {
    if (key != k.study_key && key != k.file_key) continue;
    s.highlighted_overrides.*(k.field) =
        static_cast<float>(number(assignment, value, k.min, k.max, k.min_open));
    return;
  }
  std::string list = "max_neighbors";
  for (const auto& k : kFloatKeys)
    list += ", " + std::string(k.study_key);
  fail(assignment,
       "unknown key highlighted." + std::string(key) + " (expected highlighted.<" + list + ">)");
}

}  // namespace

void apply_override(Scenario& scenario, std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos) fail(assignment, "expected key=value");
  const std::string_view key = trim(assignment.substr(0, eq));
  const std::string_view value = trim(assignment.substr(eq + 1));
  Scenario s = scenario;  // applied to a copy, so a failure leaves the scenario unchanged
  if (key.starts_with("highlighted.")) {
    apply_highlighted(s, assignment, key.substr(12), value);
  } else if (key == "seed" || key == "crowd_seed") {
    const auto n = parse_int(value);
    if (!n || *n < 0)
      fail(assignment, "expected a non-negative integer seed, got \"" + std::string(value) + "\"");
    s.crowd_seed = static_cast<std::uint64_t>(*n);
  } else if (key == "duration" || key == "duration_limit_s") {
    s.duration_limit_s = number(assignment, value, 0.0, 1.0e5, true);
  } else if (key == "physics") {
    if (value == "none")
      s.physics = PhysicsMode::none;
    else if (value == "box2d")
      s.physics = PhysicsMode::box2d;
    else
      fail(assignment, "expected \"none\" or \"box2d\", got \"" + std::string(value) + "\"");
  } else if (key == "body_radius" || key == "body_radius_m") {
    s.body_radius_m = static_cast<float>(number(assignment, value, 0.0, 5.0, true));
  } else {
    fail(assignment, "unknown key \"" + std::string(key) +
                         "\" (expected highlighted.<parameter>, seed, duration, physics or "
                         "body_radius)");
  }
  try {
    expand_agents(s);
  } catch (const InputError& e) {
    fail(assignment, e.what());
  }
  scenario = std::move(s);
}

void set_highlighted_parameters(Scenario& scenario, const MotionParameters& p) {
  for (std::size_t k = 0; k < kMotionParameterCount; ++k)
    if (!std::isfinite(p[k]) || p[k] <= 0.0)
      throw InputError("", 0, std::string(kMotionParameters[k].key),
                       "expected a positive finite value, got " + format_double(p[k]));
  Scenario s = scenario;
  s.highlighted_overrides.neighbor_dist_m = static_cast<float>(p[0]);
  s.highlighted_overrides.max_neighbors = static_cast<int>(std::lround(p[1]));
  s.highlighted_overrides.time_horizon_s = static_cast<float>(p[2]);
  s.highlighted_overrides.radius_m = static_cast<float>(p[3]);
  s.highlighted_overrides.pref_speed_mps = static_cast<float>(p[4]);
  expand_agents(s);
  scenario = std::move(s);
}

MotionParameters highlighted_parameters(const Scenario& scenario) {
  const sim::AgentSettings& a = scenario.highlighted_agent().settings;
  return {a.neighbor_dist_m, static_cast<double>(a.max_neighbors), a.time_horizon_s, a.radius_m,
          a.pref_speed_mps};
}

}  // namespace pdm::scenarios
