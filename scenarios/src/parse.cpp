// TOML scenario reader (common's TomlReader): every key is checked for type and range, unknown
// keys are rejected, and each error is one line naming the file, line, column and key path.
#include <cmath>
#include <limits>

#include "geometry.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "pdm/common/text.h"
#include "pdm/common/toml.h"
#include "pdm/scenarios/scenario.h"

namespace pdm::scenarios {
namespace {

constexpr std::size_t kMaxVertices = 1000;
constexpr long long kMaxGroupAgents = 10000;
constexpr double kMaxCoordinate_m = 1.0e6;

using Reader = TomlReader;
using Range = NumberRange;

std::string describe(const toml::node& node) {
  return describe_toml(node);
}

sim::Vec2 vec2_of(const Reader& r, const toml::node& node, std::string_view key) {
  const auto v =
      r.numbers_of(node, key, 2, "[x, y] (two numbers)", {-kMaxCoordinate_m, kMaxCoordinate_m});
  return {static_cast<float>(v[0]), static_cast<float>(v[1])};
}
sim::Vec2 vec2(const Reader& r, std::string_view key) {
  return vec2_of(r, r.require(key, "[x, y] in metres"), key);
}
std::array<double, 3> vec3(const Reader& r, std::string_view key) {
  const auto v = r.numbers_of(r.require(key, "[x, y, z] in metres"), key, 3,
                              "[x, y, z] (three numbers)", {-kMaxCoordinate_m, kMaxCoordinate_m});
  return {v[0], v[1], v[2]};
}

// Ranges of the agent settings (wider than the study's parameter box).
constexpr Range kNeighborDist{0.0, 1000.0, true};
constexpr Range kHorizon{0.0, 1000.0, true};
constexpr Range kRadius{0.0, 10.0, true};
constexpr Range kSpeed{0.0, 20.0};

SettingsPatch read_settings(const Reader& r) {
  r.only_keys({"neighbor_dist_m", "max_neighbors", "time_horizon_s", "time_horizon_obst_s",
               "radius_m", "max_speed_mps", "pref_speed_mps", "obstacle_radius_m"});
  SettingsPatch p;
  auto f = [](std::optional<double> v) {
    return v ? std::optional<float>(static_cast<float>(*v)) : std::nullopt;
  };
  p.neighbor_dist_m = f(r.optional_number("neighbor_dist_m", kNeighborDist));
  if (auto n = r.optional_integer("max_neighbors", 0, 10000))
    p.max_neighbors = static_cast<int>(*n);
  p.time_horizon_s = f(r.optional_number("time_horizon_s", kHorizon));
  p.time_horizon_obst_s = f(r.optional_number("time_horizon_obst_s", kHorizon));
  p.radius_m = f(r.optional_number("radius_m", kRadius));
  p.max_speed_mps = f(r.optional_number("max_speed_mps", kSpeed));
  p.pref_speed_mps = f(r.optional_number("pref_speed_mps", kSpeed));
  p.obstacle_radius_m = f(r.optional_number("obstacle_radius_m", kRadius));
  return p;
}

sim::AgentSettings read_defaults(const Reader& r) {
  // Every study-relevant setting is written explicitly: require all but obstacle_radius_m.
  for (auto key : {"neighbor_dist_m", "max_neighbors", "time_horizon_s", "time_horizon_obst_s",
                   "radius_m", "max_speed_mps", "pref_speed_mps"})
    r.require(key, "an explicit default");
  sim::AgentSettings settings;
  read_settings(r).apply_to(settings);
  settings.obstacle_radius_m.reset();
  if (auto v = r.optional_number("obstacle_radius_m", kRadius))
    settings.obstacle_radius_m = static_cast<float>(*v);
  return settings;
}

void check_polygon(const Reader& r, const toml::node& node, const Obstacle& obstacle) {
  const auto& v = obstacle.vertices;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v.size() == 2 && i == 1 && v[0] == v[1])
      r.fail(&node, "vertices", "the two points of a segment coincide");
    if (v.size() > 2 && v[i] == v[(i + 1) % v.size()])
      r.fail(&node, "vertices",
             "vertices " + std::to_string(i) + " and " + std::to_string((i + 1) % v.size()) +
                 " coincide");
  }
  if (v.size() < 3) return;
  const double area2 = detail::signed_area2(v);
  if (area2 == 0.0) r.fail(&node, "vertices", "polygon has zero area");
  if (area2 < 0.0)
    r.fail(&node, "vertices",
           "polygon is clockwise; obstacles must list vertices counter-clockwise (RVO2 "
           "convention; use a 2-point segment for a thin wall)");
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // adjacent edges share a vertex
      if (detail::segments_intersect(detail::to_point(v[i]), detail::to_point(v[(i + 1) % n]),
                                     detail::to_point(v[j]), detail::to_point(v[(j + 1) % n])))
        r.fail(&node, "vertices",
               "polygon is self-intersecting (edges " + std::to_string(i) + " and " +
                   std::to_string(j) + " cross)");
    }
  }
}

std::vector<Obstacle> read_obstacles(const Reader& root) {
  std::vector<Obstacle> obstacles;
  const toml::array* array = root.optional_array("obstacles");
  if (array == nullptr) return obstacles;
  for (std::size_t k = 0; k < array->size(); ++k) {
    const std::string path = "obstacles[" + std::to_string(k) + "]";
    const Reader r = root.child(*array->get(k), "obstacles", path);
    r.only_keys({"name", "vertices"});
    Obstacle obstacle;
    obstacle.name = r.optional_string("name").value_or(path);
    const toml::node& node = r.require("vertices", "an array of [x, y] points");
    const auto* points = node.as_array();
    if (points == nullptr || points->size() < 2 || points->size() > kMaxVertices)
      r.fail(&node, "vertices",
             "expected 2 to " + std::to_string(kMaxVertices) + " [x, y] points, got " +
                 describe(node) +
                 (points != nullptr ? " of " + std::to_string(points->size()) : ""));
    for (const auto& p : *points)
      obstacle.vertices.push_back(vec2_of(r, p, "vertices"));
    check_polygon(r, node, obstacle);
    obstacles.push_back(std::move(obstacle));
  }
  return obstacles;
}

/// Each element is a point [x, y] or a segment { from = [x, y], to = [x, y] } (a doorway).
std::vector<Waypoint> read_waypoints(const Reader& r) {
  std::vector<Waypoint> out;
  const toml::array* array = r.optional_array("waypoints");
  if (array == nullptr) return out;
  if (array->size() > kMaxVertices)
    r.fail(r.find("waypoints"), "waypoints",
           "at most " + std::to_string(kMaxVertices) + " waypoints");
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::node& node = *array->get(i);
    if (!node.is_table()) {
      const sim::Vec2 p = vec2_of(r, node, "waypoints");
      out.push_back({p, p});
      continue;
    }
    const Reader w = r.child(node, "waypoints", r.key_path("waypoints[" + std::to_string(i) + "]"));
    w.only_keys({"from", "to"});
    const Waypoint segment{vec2(w, "from"), vec2(w, "to")};
    if (!segment.is_segment())
      w.fail(w.find("to"), "to", "segment end points coincide (write a point as [x, y])");
    out.push_back(segment);
  }
  return out;
}

void read_goal(const Reader& r, GroupSpec& g) {
  const bool has_goal = r.has("goal");
  const bool has_offset = r.has("goal_offset");
  if (g.kind == GroupKind::grid && r.has("goal_origin")) {
    if (has_goal || has_offset)
      r.fail(r.find("goal_origin"), "goal_origin", "give one of goal, goal_offset, goal_origin");
    if (g.role == Role::standing)
      r.fail(r.find("goal_origin"), "goal_origin", "standing agents have no goal");
    g.goal_rule = GoalRule::grid;
    g.goal_origin = vec2(r, "goal_origin");
    g.goal_spacing_m = vec2(r, "goal_spacing_m");
    g.waypoints = read_waypoints(r);
    return;
  }
  if (has_goal && has_offset)
    r.fail(r.find("goal_offset"), "goal_offset", "give either goal or goal_offset, not both");
  if (g.role == Role::standing) {
    if (has_goal || has_offset || r.has("waypoints")) {
      const char* key = has_goal ? "goal" : has_offset ? "goal_offset" : "waypoints";
      r.fail(r.find(key), key, "standing agents have no goal (their preferred velocity is zero)");
    }
    g.goal_rule = GoalRule::none;
    return;
  }
  g.waypoints = read_waypoints(r);
  if (has_offset) {
    g.goal_rule = GoalRule::offset;
    g.goal_offset = vec2(r, "goal_offset");
    return;
  }
  const toml::node& node =
      r.require("goal", "[x, y], \"antipode\" (ring), or a goal_offset = [dx, dy]");
  if (node.is_string()) {
    if (g.kind != GroupKind::ring || r.string_of(node, "goal") != "antipode")
      r.fail(&node, "goal", "expected [x, y] or, for a ring, \"antipode\"; got " + describe(node));
    g.goal_rule = GoalRule::antipode;
    return;
  }
  g.goal_rule = GoalRule::point;
  g.goal = vec2_of(r, node, "goal");
}

void read_list_agents(const Reader& r, GroupSpec& g) {
  const toml::node& node = r.require("agents", "an array of agent tables");
  const auto* array = node.as_array();
  if (array == nullptr || array->empty() || array->size() > kMaxGroupAgents)
    r.fail(&node, "agents",
           "expected an array of 1 to " + std::to_string(kMaxGroupAgents) + " agent tables, got " +
               describe(node));
  for (std::size_t i = 0; i < array->size(); ++i) {
    const Reader a =
        r.child(*array->get(i), "agents", r.key_path("agents[" + std::to_string(i) + "]"));
    a.only_keys({"start", "goal", "waypoints", "settings"});
    AgentSpec spec;
    spec.start = vec2(a, "start");
    if (g.role == Role::standing) {
      if (a.has("goal") || a.has("waypoints")) {
        const char* key = a.has("goal") ? "goal" : "waypoints";
        a.fail(a.find(key), key, "standing agents have no goal (their preferred velocity is zero)");
      }
    } else {
      spec.goal = vec2(a, "goal");
      spec.waypoints = read_waypoints(a);
    }
    if (const toml::node* s = a.find("settings"))
      spec.settings = read_settings(a.child(*s, "settings", a.key_path("settings")));
    g.agents.push_back(spec);
  }
}

constexpr Range kJitter{0.0, 100.0};

void read_ring(const Reader& r, GroupSpec& g) {
  r.only_keys({"name", "role", "kind", "settings", "overrides", "count", "center", "ring_radius_m",
               "phase_deg", "jitter_m", "goal", "goal_offset", "waypoints", "highlighted_index"});
  g.count = static_cast<int>(r.integer("count", 1, kMaxGroupAgents));
  g.center = vec2(r, "center");
  g.ring_radius_m = static_cast<float>(r.number("ring_radius_m", {0.0, 1.0e5, true}));
  g.phase_deg = r.optional_number("phase_deg", {-360.0, 360.0}).value_or(0.0);
  g.jitter_m = static_cast<float>(r.optional_number("jitter_m", kJitter).value_or(0.0));
}

void read_grid(const Reader& r, GroupSpec& g) {
  r.only_keys({"name", "role", "kind", "settings", "overrides", "origin", "rows", "columns",
               "spacing_m", "odd_row_shift_m", "jitter_m", "goal", "goal_offset", "waypoints",
               "goal_origin", "goal_spacing_m", "highlighted_index"});
  g.origin = vec2(r, "origin");
  g.rows = static_cast<int>(r.integer("rows", 1, kMaxGroupAgents));
  g.columns = static_cast<int>(r.integer("columns", 1, kMaxGroupAgents));
  if (static_cast<long long>(g.rows) * g.columns > kMaxGroupAgents)
    r.fail(r.find("columns"), "columns",
           "rows * columns must be at most " + std::to_string(kMaxGroupAgents));
  g.count = g.rows * g.columns;
  g.spacing_m = vec2(r, "spacing_m");
  g.odd_row_shift_m =
      static_cast<float>(r.optional_number("odd_row_shift_m", {-1000.0, 1000.0}).value_or(0.0));
  g.jitter_m = static_cast<float>(r.optional_number("jitter_m", kJitter).value_or(0.0));
}

void read_random_in_rect(const Reader& r, GroupSpec& g) {
  r.only_keys({"name", "role", "kind", "settings", "overrides", "count", "min", "max",
               "min_separation_m", "goal", "goal_offset", "waypoints", "highlighted_index"});
  g.count = static_cast<int>(r.integer("count", 1, kMaxGroupAgents));
  g.rect_min = vec2(r, "min");
  g.rect_max = vec2(r, "max");
  if (!(g.rect_min.x < g.rect_max.x && g.rect_min.y < g.rect_max.y))
    r.fail(r.find("max"), "max", "expected max > min in both x and y");
  g.min_separation_m =
      static_cast<float>(r.optional_number("min_separation_m", {0.0, 100.0}).value_or(0.0));
}

GroupSpec read_group(const Reader& r) {
  GroupSpec g;
  g.line = r.line();
  g.name = r.optional_string("name").value_or(r.path());
  g.role = static_cast<Role>(r.choice("role", {"crowd", "standing", "highlighted"}));
  g.kind = static_cast<GroupKind>(r.choice("kind", {"list", "ring", "grid", "random_in_rect"}));
  switch (g.kind) {
    case GroupKind::list:
      r.only_keys({"name", "role", "kind", "settings", "agents"});
      read_list_agents(r, g);
      break;
    case GroupKind::ring:
      read_ring(r, g);
      break;
    case GroupKind::grid:
      read_grid(r, g);
      break;
    case GroupKind::random_in_rect:
      read_random_in_rect(r, g);
      break;
  }
  if (g.kind != GroupKind::list) read_goal(r, g);
  if (auto h = r.optional_integer("highlighted_index", 0, g.count - 1)) {
    if (g.role != Role::crowd)
      r.fail(r.find("highlighted_index"), "highlighted_index",
             "only a group with role \"crowd\" can name a highlighted member");
    g.highlighted_index = static_cast<int>(*h);
  }
  if (const toml::node* s = r.find("settings"))
    g.settings = read_settings(r.child(*s, "settings", r.key_path("settings")));
  if (const toml::array* overrides = r.optional_array("overrides")) {
    for (std::size_t i = 0; i < overrides->size(); ++i) {
      const Reader o = r.child(*overrides->get(i), "overrides",
                               r.key_path("overrides[" + std::to_string(i) + "]"));
      o.only_keys({"index", "settings"});
      const int index = static_cast<int>(o.integer("index", 0, g.count - 1));
      const SettingsPatch patch = read_settings(
          o.child(o.require("settings", "a table"), "settings", o.key_path("settings")));
      g.overrides.emplace_back(index, patch);
    }
  }
  return g;
}

void read_simulation(const Reader& r, Scenario& s) {
  r.only_keys({"time_step_s", "duration_limit_s", "arrival_grace_s", "goal_tolerance_m",
               "waypoint_tolerance_m", "pref_velocity_noise_mps", "crowd_seed", "physics",
               "body_radius_m"});
  s.time_step_s = static_cast<float>(r.number("time_step_s", {0.0, 10.0, true}));
  s.duration_limit_s = r.number("duration_limit_s", {0.0, 1.0e5, true});
  s.arrival_grace_s = r.optional_number("arrival_grace_s", {0.0, 1000.0}).value_or(1.0);
  s.goal_tolerance_m =
      static_cast<float>(r.optional_number("goal_tolerance_m", {0.0, 100.0, true}).value_or(0.3));
  s.waypoint_tolerance_m = static_cast<float>(
      r.optional_number("waypoint_tolerance_m", {0.0, 100.0, true}).value_or(1.0));
  s.pref_velocity_noise_mps =
      static_cast<float>(r.optional_number("pref_velocity_noise_mps", {0.0, 1.0}).value_or(0.0));
  s.crowd_seed =
      static_cast<std::uint64_t>(r.integer("crowd_seed", 0, std::numeric_limits<long long>::max()));
  s.physics = static_cast<PhysicsMode>(r.choice("physics", {"none", "box2d"}));
  s.body_radius_m = static_cast<float>(r.number("body_radius_m", {0.0, 5.0, true}));
  if (s.time_step_s <= 0.0F)
    r.fail(r.find("time_step_s"), "time_step_s", "rounds to zero as a float");
}

void read_camera(const Reader& r, Scenario& s) {
  r.only_keys({"eye_m", "target_m", "vertical_fov_deg"});
  s.camera.eye_m = vec3(r, "eye_m");
  s.camera.target_m = vec3(r, "target_m");
  s.camera.vertical_fov_deg = r.number("vertical_fov_deg", {0.0, 179.0, true});
  if (s.camera.eye_m == s.camera.target_m)
    r.fail(r.find("target_m"), "target_m", "camera target must differ from its eye");
}

void read_exit_line(const Reader& r, Scenario& s) {
  r.only_keys({"from", "to"});
  Segment line{vec2(r, "from"), vec2(r, "to")};
  if (line.from == line.to) r.fail(r.find("to"), "to", "exit line end points coincide");
  s.exit_line = line;
}

Scenario read_root(const Reader& root) {
  root.only_keys({"format", "format_version", "name", "code", "description", "simulation",
                  "agent_defaults", "obstacles", "exit_line", "camera", "groups"});
  const toml::node& format = root.require("format", "\"pdmkit-scenario\"");
  if (root.string_of(format, "format") != "pdmkit-scenario")
    root.fail(&format, "format", "expected \"pdmkit-scenario\", got " + describe(format));
  root.integer("format_version", kScenarioFormatVersion, kScenarioFormatVersion);
  Scenario s;
  s.name = root.string("name");
  if (s.name.empty() || s.name.size() > 64 ||
      s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos)
    root.fail(root.find("name"), "name",
              "expected 1-64 characters of [a-z0-9_-], got " + describe(*root.find("name")));
  s.code = root.optional_string("code").value_or("");
  if (s.code.size() > 8 ||
      s.code.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789") != std::string::npos)
    root.fail(root.find("code"), "code", "expected up to 8 characters of [A-Z0-9]");
  s.description = root.optional_string("description").value_or("");
  read_simulation(root.child(root.subtable("simulation"), "simulation", "simulation"), s);
  s.agent_defaults = read_defaults(
      root.child(root.subtable("agent_defaults"), "agent_defaults", "agent_defaults"));
  s.obstacles = read_obstacles(root);
  if (const toml::node* e = root.find("exit_line"))
    read_exit_line(root.child(*e, "exit_line", "exit_line"), s);
  read_camera(root.child(root.subtable("camera"), "camera", "camera"), s);
  const toml::node& groups_node = root.require("groups", "an array of [[groups]] tables");
  const auto* groups = groups_node.as_array();
  if (groups == nullptr || groups->empty())
    root.fail(&groups_node, "groups",
              "expected at least one [[groups]] table, got " + describe(groups_node));
  for (std::size_t k = 0; k < groups->size(); ++k)
    s.groups.push_back(
        read_group(root.child(*groups->get(k), "groups", "groups[" + std::to_string(k) + "]")));
  return s;
}

}  // namespace

Scenario parse_scenario(std::string_view text, std::string_view source_name) {
  const std::string source(source_name);
  const toml::table table = parse_toml(text, source);
  Scenario s = read_root(Reader(source, table, ""));
  s.source = source;
  s.sha256 = sha256_hex(text);
  expand_agents(s);
  return s;
}

Scenario load_scenario(const std::filesystem::path& path) {
  return parse_scenario(read_file(path), path.string());
}

}  // namespace pdm::scenarios
