// Crossing-scenario files (TOML, docs/navigation.md), read with common's TomlReader: every error
// is one line naming the file, line, column, key and what was expected.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/toml.h"
#include "pdm/navigation/vehicle.h"
#include "pdm/regression/model.h"

namespace pdm::navigation {
namespace {

inline constexpr std::string_view kFormat = "pdmkit-vehicle-crossing";
/// Lengths, speeds and times: checked for physical sense by validate(); here only finite.
constexpr NumberRange kAnyValue{-1.0e6, 1.0e6};

// An optional number: `out` keeps its default when the key is absent.
void read_number(const TomlReader& r, std::string_view key, double& out,
                 NumberRange range = kAnyValue) {
  if (const auto v = r.optional_number(key, range)) out = *v;
}

MotionParameters read_parameters(const TomlReader& p) {
  MotionParameters values{};
  for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
    const auto& info = kMotionParameters[k];
    if (!p.has(info.key)) p.fail(nullptr, info.key, "missing");
    values[k] = p.number(info.key, {info.min, info.max});
  }
  p.only_keys({"neighbor_dist", "max_neighbors", "planning_horizon", "radius", "pref_speed"});
  return values;
}

// The pedestrian's dominance: given, or the paper's model of its five parameters (which also
// give its walking speed).
void read_dominance(const TomlReader& r, CrossingCase& c) {
  const bool has_dominance = r.has("dominance");
  if (has_dominance == r.has("parameters"))
    r.fail(nullptr, "dominance",
           "give exactly one of dominance (in [0, 1]) or parameters (the five values)");
  if (has_dominance) {
    c.dominance = r.number("dominance", {0.0, 1.0});
    return;
  }
  const MotionParameters p =
      read_parameters(r.child(*r.find("parameters"), "parameters", r.key_path("parameters")));
  c.dominance = std::clamp(regression::paper_model().predict(p), 0.0, 1.0);
  c.speed_mps = p[4];
}

CrossingCase read_case(const TomlReader& r, const CrossingScenario& sc) {
  r.only_keys({"name", "dominance", "parameters", "speed_mps", "start_y_m", "goal_y_m",
               "body_radius_m", "meets_vehicle"});
  CrossingCase c;
  c.name = r.string("name");
  read_dominance(r, c);
  read_number(r, "speed_mps", c.speed_mps);
  read_number(r, "body_radius_m", c.body_radius_m);
  c.goal_y_m = sc.road.half_width_m + 2.0;
  read_number(r, "goal_y_m", c.goal_y_m);
  const std::optional<bool> meets_vehicle = r.optional_boolean("meets_vehicle");
  if (meets_vehicle.value_or(false) && r.has("start_y_m"))
    r.fail(r.find("meets_vehicle"), "meets_vehicle",
           "give either start_y_m or meets_vehicle = true, not both");
  if (meets_vehicle.value_or(!r.has("start_y_m"))) {
    // Timed to reach the vehicle's lane centre when the undisturbed vehicle reaches the crossing.
    const double t_meet = (sc.road.crossing_x_m - sc.vehicle_start_x_m) / sc.vehicle_speed_mps;
    const double dir = c.goal_y_m >= sc.road.lane_center_y_m ? 1.0 : -1.0;
    c.start_y_m = sc.road.lane_center_y_m - dir * c.speed_mps * t_meet;
  } else {
    read_number(r, "start_y_m", c.start_y_m);
  }
  return c;
}

void read_road(const TomlReader& r, Road& road) {
  r.only_keys({"half_width_m", "lane_center_y_m", "lane_half_width_m", "crossing_x_m",
               "kerb_wait_offset_m"});
  read_number(r, "half_width_m", road.half_width_m);
  read_number(r, "lane_center_y_m", road.lane_center_y_m);
  read_number(r, "lane_half_width_m", road.lane_half_width_m);
  read_number(r, "crossing_x_m", road.crossing_x_m);
  read_number(r, "kerb_wait_offset_m", road.kerb_wait_offset_m);
}

void read_vehicle(const TomlReader& r, CrossingScenario& sc) {
  r.only_keys({"start_x_m", "speed_mps", "wheelbase_m", "length_m", "width_m", "max_accel_mps2",
               "max_brake_mps2", "max_steer_rad"});
  read_number(r, "start_x_m", sc.vehicle_start_x_m);
  read_number(r, "speed_mps", sc.vehicle_speed_mps, {0.0, 1.0e3, true});
  read_number(r, "wheelbase_m", sc.vehicle.wheelbase_m);
  read_number(r, "length_m", sc.vehicle.length_m);
  read_number(r, "width_m", sc.vehicle.width_m);
  read_number(r, "max_accel_mps2", sc.vehicle.max_accel_mps2);
  read_number(r, "max_brake_mps2", sc.vehicle.max_brake_mps2);
  read_number(r, "max_steer_rad", sc.vehicle.max_steer_rad);
}

CrossingScenario read_root(const TomlReader& root, const std::filesystem::path& path) {
  root.only_keys({"format", "format_version", "name", "time_step_s", "duration_s",
                  "dominance_threshold", "road", "vehicle", "pedestrians"});
  if (root.string("format") != kFormat)
    root.fail(root.find("format"), "format", "expected \"" + std::string(kFormat) + "\"");
  root.integer("format_version", 1, 1);
  CrossingScenario sc;
  sc.cases.clear();
  sc.name = root.optional_string("name").value_or(path.stem().string());
  read_number(root, "time_step_s", sc.time_step_s);
  read_number(root, "duration_s", sc.duration_s);
  read_number(root, "dominance_threshold", sc.dominance_threshold);
  if (const toml::table* road = root.optional_subtable("road"))
    read_road(root.child(*road, "road", "road"), sc.road);
  if (const toml::table* vehicle = root.optional_subtable("vehicle"))
    read_vehicle(root.child(*vehicle, "vehicle", "vehicle"), sc);
  const toml::node* peds = root.find("pedestrians");
  if (peds == nullptr || !peds->is_array_of_tables() || peds->as_array()->empty())
    root.fail(peds, "pedestrians", "expected one or more [[pedestrians]] tables");
  for (std::size_t i = 0; i < peds->as_array()->size(); ++i)
    sc.cases.push_back(read_case(root.child(*peds->as_array()->get(i), "pedestrians",
                                            "pedestrians[" + std::to_string(i) + "]"),
                                 sc));
  return sc;
}

}  // namespace

CrossingScenario load_crossing_scenario(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string text = read_file(path);
  const toml::table root = parse_toml(text, source);
  CrossingScenario sc = read_root(TomlReader(source, root, ""), path);
  try {
    validate(sc, PlannerSettings{});
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
  return sc;
}

}  // namespace pdm::navigation
