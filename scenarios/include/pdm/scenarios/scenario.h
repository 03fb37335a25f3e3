#pragma once
// Scenario files (docs/scenarios.md): the geometry, crowd and highlighted agent of one study
// scenario, loaded from TOML and fully validated. A Scenario keeps both its specification (agent
// groups, defaults, seed) and the agent list expanded from it, so that a seed override re-draws
// the crowd while the highlighted agent's overrides survive.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pdm/common/motion_parameters.h"
#include "pdm/sim/vector2.h"
#include "pdm/sim/world.h"

namespace pdm::scenarios {

/// Version of the scenario file format this library reads (`format_version` key).
inline constexpr int kScenarioFormatVersion = 1;

enum class Role { crowd, standing, highlighted };
enum class PhysicsMode { none, box2d };

std::string_view to_string(Role role);
std::string_view to_string(PhysicsMode mode);

/// Optional values over the scenario's agent defaults (group settings, per-agent overrides,
/// command-line overrides of the highlighted agent). Unset fields keep the value beneath.
struct SettingsPatch {
  std::optional<float> neighbor_dist_m;
  std::optional<int> max_neighbors;
  std::optional<float> time_horizon_s;  ///< the study's "planning horizon"
  std::optional<float> time_horizon_obst_s;
  std::optional<float> radius_m;
  std::optional<float> max_speed_mps;
  std::optional<float> pref_speed_mps;
  std::optional<float> obstacle_radius_m;

  void apply_to(sim::AgentSettings& settings) const;
  /// Fields set in `over` replace ours.
  void merge(const SettingsPatch& over);
};

/// How a generator group gives its agents goals.
enum class GoalRule {
  none,      ///< no goal (required for standing agents)
  point,     ///< every agent walks to the same point
  offset,    ///< goal = start + offset
  antipode,  ///< ring only: goal = centre - (start - centre)
  grid,      ///< grid only: goal of (row, column) = goal_origin + (column, row) * goal_spacing_m
};

enum class GroupKind { list, ring, grid, random_in_rect };

/// An intermediate goal: a point, or a segment such as a doorway (`from != to`). Towards a point
/// the preferred velocity is RVO2's (goal - p, shortened to the preferred speed); the point is
/// passed within Scenario::waypoint_tolerance_m. Towards a segment the agent heads at its
/// preferred speed for the nearest point of the segment shrunk at both ends by its wall radius
/// (obstacle_radius_m, else radius_m), so that it slides along the wall into the doorway instead
/// of pressing against the wall beside it; the segment is passed when the centre crosses it.
struct Waypoint {
  sim::Vec2 from;
  sim::Vec2 to;  ///< equal to `from` for a point

  bool is_segment() const { return !(from == to); }
};

/// One explicitly listed agent.
struct AgentSpec {
  sim::Vec2 start;
  std::optional<sim::Vec2> goal;
  std::vector<Waypoint> waypoints;  ///< visited in order before the goal
  SettingsPatch settings;
};

/// One `[[groups]]` entry as written in the file.
struct GroupSpec {
  std::string name;
  Role role = Role::crowd;
  GroupKind kind = GroupKind::list;
  long line = 0;                  ///< where the group starts in the file (for error messages)
  SettingsPatch settings;         ///< applies to every agent of the group
  std::vector<AgentSpec> agents;  ///< kind == list
  // Generators.
  int count = 0;                  ///< ring, random_in_rect
  sim::Vec2 center;               ///< ring centre, m
  float ring_radius_m = 0.0F;     ///< ring
  double phase_deg = 0.0;         ///< ring: angle of agent 0, degrees counter-clockwise from +x
  sim::Vec2 origin;               ///< grid: position of row 0, column 0, m
  int rows = 0;                   ///< grid
  int columns = 0;                ///< grid
  sim::Vec2 spacing_m;            ///< grid: column step (x) and row step (y), m
  float odd_row_shift_m = 0.0F;   ///< grid: x shift of odd rows (0.5 * spacing gives a hex pattern)
  sim::Vec2 rect_min;             ///< random_in_rect corner, m
  sim::Vec2 rect_max;             ///< random_in_rect corner, m
  float min_separation_m = 0.0F;  ///< random_in_rect: centre distance between group members, m
  float jitter_m = 0.0F;          ///< grid/ring: uniform offset in [-j, j] per axis (crowd seed)
  GoalRule goal_rule = GoalRule::none;
  sim::Vec2 goal;                   ///< GoalRule::point
  sim::Vec2 goal_offset;            ///< GoalRule::offset
  sim::Vec2 goal_origin;            ///< GoalRule::grid
  sim::Vec2 goal_spacing_m;         ///< GoalRule::grid
  std::vector<Waypoint> waypoints;  ///< generators: every member visits these, in order, first
  /// Generators: this member gets role highlighted (the group's role must be crowd).
  std::optional<int> highlighted_index;
  /// Per-agent overrides of a generator group: (index within the group, settings).
  std::vector<std::pair<int, SettingsPatch>> overrides;
};

/// One agent of the expanded scenario.
struct ScenarioAgent {
  sim::Vec2 start;
  std::optional<sim::Vec2> goal;  ///< none for standing agents
  /// Intermediate goals visited in order before `goal` (e.g. a doorway): the agent moves on to
  /// the next one when it has passed the current one (see Waypoint).
  std::vector<Waypoint> waypoints;
  sim::AgentSettings settings;
  Role role = Role::crowd;
  std::string group;
};

struct Obstacle {
  std::string name;
  std::vector<sim::Vec2> vertices;  ///< counter-clockwise polygon, or a 2-point segment
};

struct Segment {
  sim::Vec2 from;
  sim::Vec2 to;
};

/// Rendering camera; z is up, the simulation plane is z = 0.
struct Camera {
  std::array<double, 3> eye_m{0.0, -20.0, 15.0};
  std::array<double, 3> target_m{0.0, 0.0, 0.0};
  double vertical_fov_deg = 45.0;
};

struct Scenario {
  // Metadata.
  std::string name;  ///< scenario id (file stem for the study scenarios)
  std::string code;  ///< two-letter code for video ids ("PT"), may be empty
  std::string description;
  std::string source;  ///< file name (or source name) it was read from
  std::string sha256;  ///< SHA-256 of the file's bytes

  // Simulation.
  float time_step_s = 1.0F / 30.0F;
  double duration_limit_s = 30.0;
  double arrival_grace_s = 1.0;   ///< a run goes on this long after the highlighted agent arrives
  float goal_tolerance_m = 0.3F;  ///< an agent has arrived when this close to its goal
  float waypoint_tolerance_m = 1.0F;  ///< a point waypoint is passed when this close to it
  /// Deterministic symmetry breaker (RVO2's Blocks example): each step every walking agent's
  /// preferred velocity gets an offset of uniform length in [0, this] and uniform direction,
  /// drawn from a counter-based hash of (crowd_seed, agent, step). 0 = off (RVO2 semantics).
  float pref_velocity_noise_mps = 0.0F;
  std::uint64_t crowd_seed = 0;
  PhysicsMode physics = PhysicsMode::none;
  float body_radius_m = 0.25F;  ///< physical/drawn body radius (Box2D), m

  // Geometry.
  std::vector<Obstacle> obstacles;
  std::optional<Segment> exit_line;
  Camera camera;

  // Specification (what the file says) and the expanded agents.
  sim::AgentSettings agent_defaults;
  std::vector<GroupSpec> groups;
  SettingsPatch highlighted_overrides;  ///< from apply_override / set_highlighted_parameters
  std::vector<ScenarioAgent> agents;
  std::size_t highlighted = 0;  ///< index into agents

  const ScenarioAgent& highlighted_agent() const { return agents[highlighted]; }
};

/// Reads and validates a scenario file. Throws pdm::InputError ("file:line: key: expected ...").
Scenario load_scenario(const std::filesystem::path& path);
/// Parses scenario text; `source_name` names it in error messages and in Scenario::source.
Scenario parse_scenario(std::string_view text, std::string_view source_name);

/// Applies "key=value": highlighted.<neighbor_dist|max_neighbors|planning_horizon|radius|
/// pref_speed|max_speed|obstacle_time_horizon|obstacle_radius> (or the file's key names, e.g.
/// highlighted.radius_m), seed, duration, physics, body_radius. Re-expands and re-validates;
/// throws pdm::InputError naming the override on a bad key or value.
void apply_override(Scenario& scenario, std::string_view assignment);

/// Sets the highlighted agent's five study parameters (Max Neighbors rounded to an integer).
void set_highlighted_parameters(Scenario& scenario, const MotionParameters& parameters);
/// The highlighted agent's five study parameters as they are now.
MotionParameters highlighted_parameters(const Scenario& scenario);

/// Re-expands `scenario.agents` from its groups, seed and overrides, then validates the result.
void expand_agents(Scenario& scenario);

}  // namespace pdm::scenarios
