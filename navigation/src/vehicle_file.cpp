// Crossing-scenario files (TOML, docs/navigation.md). Every error is one line naming the file,
// the line toml++ recorded, the key and what was expected.
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/navigation/complementary.h"
#include "pdm/navigation/vehicle.h"

namespace pdm::navigation {
namespace {

inline constexpr std::string_view kFormat = "pdmkit-vehicle-crossing";

struct Reader {
  std::string file;

  [[noreturn]] void fail(const toml::node* node, const std::string& key,
                         const std::string& msg) const {
    const long line = node != nullptr ? static_cast<long>(node->source().begin.line) : 0;
    throw InputError(file, line, key, msg);
  }

  void known_keys(const toml::table& t, const std::string& prefix,
                  std::initializer_list<std::string_view> keys) const {
    for (const auto& [k, v] : t) {
      bool ok = false;
      for (auto name : keys)
        ok = ok || k.str() == name;
      if (!ok) fail(&v, prefix + std::string(k.str()), "unknown key");
    }
  }

  void number(const toml::table& t, const std::string& prefix, std::string_view key,
              double& out) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) return;
    const auto v = n->value<double>();  // integers convert too
    if (!v || !std::isfinite(*v)) fail(n, prefix + std::string(key), "expected a number");
    out = *v;
  }

  const toml::table* table(const toml::table& t, std::string_view key) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) return nullptr;
    if (!n->is_table()) fail(n, std::string(key), "expected a table");
    return n->as_table();
  }
};

CrossingCase read_case(const Reader& r, const toml::table& t, const std::string& at,
                       const CrossingScenario& sc) {
  r.known_keys(t, at,
               {"name", "dominance", "parameters", "speed_mps", "start_y_m", "goal_y_m",
                "body_radius_m", "meets_vehicle"});
  CrossingCase c;
  if (const auto* n = t.get("name")) {
    if (!n->is_string()) r.fail(n, at + "name", "expected a string");
    c.name = *n->value<std::string>();
  } else {
    r.fail(&t, at + "name", "missing (every pedestrian case needs a name)");
  }
  const toml::node* dn = t.get("dominance");
  const toml::node* pn = t.get("parameters");
  if ((dn == nullptr) == (pn == nullptr))
    r.fail(&t, at + "dominance",
           "give exactly one of dominance (in [0, 1]) or parameters (the five values)");
  if (dn != nullptr) {
    r.number(t, at, "dominance", c.dominance);
    if (c.dominance < 0.0 || c.dominance > 1.0)
      r.fail(dn, at + "dominance",
             "expected a number in [0, 1], got " + format_double(c.dominance));
  } else {
    if (!pn->is_table()) r.fail(pn, at + "parameters", "expected a table of the five parameters");
    const auto& pt = *pn->as_table();
    MotionParameters p{};
    for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
      const auto& info = kMotionParameters[k];
      const toml::node* v = pt.get(info.key);
      const std::string key = at + "parameters." + std::string(info.key);
      if (v == nullptr) r.fail(pn, key, "missing");
      r.number(pt, at + "parameters.", info.key, p[k]);
      if (p[k] < info.min || p[k] > info.max)
        r.fail(v, key,
               "expected a number in [" + format_double(info.min) + ", " + format_double(info.max) +
                   "], got " + format_double(p[k]));
    }
    r.known_keys(pt, at + "parameters.",
                 {"neighbor_dist", "max_neighbors", "planning_horizon", "radius", "pref_speed"});
    c.dominance = std::clamp(predict_dominance(regression::paper_model(), p), 0.0, 1.0);
    c.speed_mps = p[4];
  }
  r.number(t, at, "speed_mps", c.speed_mps);
  r.number(t, at, "body_radius_m", c.body_radius_m);
  c.goal_y_m = sc.road.half_width_m + 2.0;
  r.number(t, at, "goal_y_m", c.goal_y_m);
  bool meets = !t.contains("start_y_m");
  if (const auto* m = t.get("meets_vehicle")) {
    if (!m->is_boolean()) r.fail(m, at + "meets_vehicle", "expected true or false");
    meets = *m->value<bool>();
    if (meets && t.contains("start_y_m"))
      r.fail(m, at + "meets_vehicle", "give either start_y_m or meets_vehicle = true, not both");
  }
  if (meets) {
    // Timed to reach the vehicle's lane centre when the undisturbed vehicle reaches the crossing.
    const double t_meet = (sc.road.crossing_x_m - sc.vehicle_start_x_m) / sc.vehicle_speed_mps;
    const double dir = c.goal_y_m >= sc.road.lane_center_y_m ? 1.0 : -1.0;
    c.start_y_m = sc.road.lane_center_y_m - dir * c.speed_mps * t_meet;
  } else {
    r.number(t, at, "start_y_m", c.start_y_m);
  }
  return c;
}

}  // namespace

CrossingScenario load_crossing_scenario(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  Reader r{path.string()};
  toml::table root;
  try {
    root = toml::parse(text, path.string());
  } catch (const toml::parse_error& e) {
    throw InputError(path.string(), static_cast<long>(e.source().begin.line), "",
                     std::string(e.description()));
  }
  r.known_keys(root, "",
               {"format", "format_version", "name", "time_step_s", "duration_s",
                "dominance_threshold", "road", "vehicle", "pedestrians"});
  const toml::node* fmt = root.get("format");
  if (fmt == nullptr || fmt->value<std::string>() != std::string(kFormat))
    r.fail(fmt, "format", "expected \"" + std::string(kFormat) + "\"");
  const toml::node* ver = root.get("format_version");
  if (ver == nullptr || ver->value<int64_t>() != 1) r.fail(ver, "format_version", "expected 1");

  CrossingScenario sc;
  sc.cases.clear();
  if (const auto* n = root.get("name")) {
    if (!n->is_string()) r.fail(n, "name", "expected a string");
    sc.name = *n->value<std::string>();
  } else {
    sc.name = path.stem().string();
  }
  r.number(root, "", "time_step_s", sc.time_step_s);
  r.number(root, "", "duration_s", sc.duration_s);
  r.number(root, "", "dominance_threshold", sc.dominance_threshold);
  if (const auto* road = r.table(root, "road")) {
    r.known_keys(*road, "road.",
                 {"half_width_m", "lane_center_y_m", "lane_half_width_m", "crossing_x_m",
                  "kerb_wait_offset_m"});
    r.number(*road, "road.", "half_width_m", sc.road.half_width_m);
    r.number(*road, "road.", "lane_center_y_m", sc.road.lane_center_y_m);
    r.number(*road, "road.", "lane_half_width_m", sc.road.lane_half_width_m);
    r.number(*road, "road.", "crossing_x_m", sc.road.crossing_x_m);
    r.number(*road, "road.", "kerb_wait_offset_m", sc.road.kerb_wait_offset_m);
  }
  if (const auto* v = r.table(root, "vehicle")) {
    r.known_keys(*v, "vehicle.",
                 {"start_x_m", "speed_mps", "wheelbase_m", "length_m", "width_m", "max_accel_mps2",
                  "max_brake_mps2", "max_steer_rad"});
    r.number(*v, "vehicle.", "start_x_m", sc.vehicle_start_x_m);
    r.number(*v, "vehicle.", "speed_mps", sc.vehicle_speed_mps);
    r.number(*v, "vehicle.", "wheelbase_m", sc.vehicle.wheelbase_m);
    r.number(*v, "vehicle.", "length_m", sc.vehicle.length_m);
    r.number(*v, "vehicle.", "width_m", sc.vehicle.width_m);
    r.number(*v, "vehicle.", "max_accel_mps2", sc.vehicle.max_accel_mps2);
    r.number(*v, "vehicle.", "max_brake_mps2", sc.vehicle.max_brake_mps2);
    r.number(*v, "vehicle.", "max_steer_rad", sc.vehicle.max_steer_rad);
  }
  if (sc.vehicle_speed_mps <= 0.0)
    r.fail(root.get("vehicle"), "vehicle.speed_mps", "expected a number > 0");
  const toml::node* peds = root.get("pedestrians");
  if (peds == nullptr || !peds->is_array_of_tables() || peds->as_array()->empty())
    r.fail(peds, "pedestrians", "expected one or more [[pedestrians]] tables");
  std::size_t i = 0;
  for (const auto& node : *peds->as_array()) {
    sc.cases.push_back(
        read_case(r, *node.as_table(), "pedestrians[" + std::to_string(i) + "].", sc));
    ++i;
  }
  try {
    validate(sc, PlannerSettings{});
  } catch (const InputError& e) {
    throw InputError(path.string() + ": " + e.what());
  }
  return sc;
}

}  // namespace pdm::navigation
