// The ORCA crowd simulator: pdmkit.World (RVO2 semantics, float32 state, bit-identical to the C++
// pdm::sim::World driven with the same calls).
#include "pdm/sim/world.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "arrays.h"

namespace pdm::python {
namespace {

using sim::AgentId;
using sim::AgentSettings;
using sim::Vec2;
using sim::World;

Vec2 vec(double x, double y) {
  return {static_cast<float>(x), static_cast<float>(y)};
}

AgentId agent(const World& world, std::int64_t id) {
  if (id < 0 || static_cast<std::size_t>(id) >= world.agent_count())
    throw py::index_error("agent " + std::to_string(id) + " does not exist (" +
                          std::to_string(world.agent_count()) + " agents)");
  return AgentId{static_cast<std::uint32_t>(id)};
}

// The ids of a call on several agents: None = every agent in order, otherwise a 1-d int array.
std::vector<AgentId> agents(const World& world, py::handle ids, py::ssize_t rows) {
  std::vector<AgentId> out;
  if (ids.is_none()) {
    for (std::size_t i = 0; i < world.agent_count(); ++i)
      out.push_back({static_cast<std::uint32_t>(i)});
  } else {
    const auto a = py::array_t<std::int64_t, py::array::forcecast>::ensure(ids);
    if (!a || a.ndim() != 1) throw py::value_error("ids: expected a 1-d integer array");
    for (py::ssize_t i = 0; i < a.shape(0); ++i)
      out.push_back(agent(world, a.at(i)));
  }
  if (static_cast<py::ssize_t>(out.size()) != rows)
    throw py::value_error("expected one row per agent: " + std::to_string(out.size()) +
                          " agents, " + std::to_string(rows) + " rows");
  return out;
}

// Sets one Vec2 per agent from an (n, 2) array.
template <typename Setter>
void set_rows(World& world, py::handle ids, py::handle values, const char* what, Setter set) {
  const auto v = points(values, what);
  const auto list = agents(world, ids, v.shape(0));
  const auto r = v.unchecked<2>();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto row = static_cast<py::ssize_t>(i);
    set(list[i], vec(r(row, 0), r(row, 1)));
  }
}

// An (n, 2) float32 array of one Vec2 per agent.
template <typename Getter>
py::array_t<float> rows(const World& world, Getter get) {
  py::array_t<float> out({static_cast<py::ssize_t>(world.agent_count()), py::ssize_t{2}});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < world.agent_count(); ++i) {
    const Vec2 v = get(AgentId{static_cast<std::uint32_t>(i)});
    o(static_cast<py::ssize_t>(i), 0) = v.x;
    o(static_cast<py::ssize_t>(i), 1) = v.y;
  }
  return out;
}

py::array_t<std::int64_t> add_agents(World& world, py::handle positions,
                                     const AgentSettings& settings, py::handle velocities) {
  const auto p = points(positions, "positions");
  const auto pr = p.unchecked<2>();
  std::vector<Vec2> v(static_cast<std::size_t>(p.shape(0)));
  if (!velocities.is_none()) {
    const auto va = points(velocities, "velocities");
    if (va.shape(0) != p.shape(0))
      throw py::value_error("velocities: expected one row per position");
    const auto vr = va.unchecked<2>();
    for (py::ssize_t i = 0; i < va.shape(0); ++i)
      v[static_cast<std::size_t>(i)] = vec(vr(i, 0), vr(i, 1));
  }
  sim::validate_agent_settings(settings);
  py::array_t<std::int64_t> ids(p.shape(0));
  auto o = ids.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < p.shape(0); ++i)
    o(i) = world.add_agent(vec(pr(i, 0), pr(i, 1)), settings, v[static_cast<std::size_t>(i)]).index;
  return ids;
}

void bind_agent_settings(py::module_& m) {
  const AgentSettings defaults;  // the constructor's keyword defaults
  py::class_<AgentSettings>(m, "AgentSettings", "Per-agent ORCA settings (RVO2's names in docs).")
      .def(py::init([](float neighbor_dist_m, int max_neighbors, float time_horizon_s,
                       float time_horizon_obst_s, float radius_m, float max_speed_mps,
                       float pref_speed_mps) {
             AgentSettings s;
             s.neighbor_dist_m = neighbor_dist_m;
             s.max_neighbors = max_neighbors;
             s.time_horizon_s = time_horizon_s;
             s.time_horizon_obst_s = time_horizon_obst_s;
             s.radius_m = radius_m;
             s.max_speed_mps = max_speed_mps;
             s.pref_speed_mps = pref_speed_mps;
             return s;
           }),
           py::arg("neighbor_dist_m") = defaults.neighbor_dist_m,
           py::arg("max_neighbors") = defaults.max_neighbors,
           py::arg("time_horizon_s") = defaults.time_horizon_s,
           py::arg("time_horizon_obst_s") = defaults.time_horizon_obst_s,
           py::arg("radius_m") = defaults.radius_m,
           py::arg("max_speed_mps") = defaults.max_speed_mps,
           py::arg("pref_speed_mps") = defaults.pref_speed_mps)
      .def_readwrite("neighbor_dist_m", &AgentSettings::neighbor_dist_m,
                     "RVO2's neighborDist: max centre distance of considered agents (m)")
      .def_readwrite("max_neighbors", &AgentSettings::max_neighbors,
                     "RVO2's maxNeighbors: at most this many nearest agents")
      .def_readwrite("time_horizon_s", &AgentSettings::time_horizon_s,
                     "RVO2's timeHorizon (the planning horizon) with respect to agents (s)")
      .def_readwrite("time_horizon_obst_s", &AgentSettings::time_horizon_obst_s,
                     "RVO2's timeHorizonObst: the horizon with respect to obstacles (s)")
      .def_readwrite("radius_m", &AgentSettings::radius_m, "ORCA radius (personal space, m)")
      .def_readwrite("max_speed_mps", &AgentSettings::max_speed_mps, "hard speed cap (m/s)")
      .def_readwrite("pref_speed_mps", &AgentSettings::pref_speed_mps,
                     "preferred speed towards the goal (m/s)")
      .def_readwrite("obstacle_radius_m", &AgentSettings::obstacle_radius_m,
                     "radius used against obstacles; None: radius_m (RVO2's semantics)");
}

}  // namespace

void bind_world(py::module_& m) {
  bind_agent_settings(m);
  py::class_<World>(m, "World", "ORCA crowd simulator with RVO2's semantics (float32 state).")
      .def(py::init([](float time_step_s, int threads) {
             return World(sim::WorldSettings{time_step_s, threads});
           }),
           py::arg("time_step_s") = 0.25F, py::arg("threads") = 1)
      .def("add_agents", &add_agents, py::arg("positions"), py::arg("settings") = AgentSettings{},
           py::arg("velocities") = py::none(),
           "Adds one agent per row of an (n, 2) array; returns the ids.")
      .def(
          "add_obstacle",
          [](World& w, py::handle vertices) {
            const auto v = points(vertices, "vertices");
            const auto r = v.unchecked<2>();
            std::vector<Vec2> list;
            for (py::ssize_t i = 0; i < v.shape(0); ++i)
              list.push_back(vec(r(i, 0), r(i, 1)));
            return w.add_obstacle(list).index;
          },
          py::arg("vertices"), "Polygon, counter-clockwise (n, 2); 2 vertices: a segment.")
      .def(
          "set_goals",
          [](World& w, py::handle goals, py::handle ids) {
            set_rows(w, ids, goals, "goals", [&](AgentId a, Vec2 g) { w.set_goal(a, g); });
          },
          py::arg("goals"), py::arg("ids") = py::none(),
          "Goals (n, 2) for `ids` (default: every agent); step() then steers toward them.")
      .def(
          "set_pref_velocities",
          [](World& w, py::handle velocities, py::handle ids) {
            set_rows(w, ids, velocities, "velocities", [&](AgentId a, Vec2 v) {
              w.clear_goal(a);
              w.set_pref_velocity(a, v);
            });
          },
          py::arg("velocities"), py::arg("ids") = py::none(),
          "Preferred velocities (n, 2); clears those agents' goals.")
      .def(
          "step",
          [](World& w, int steps) {
            py::gil_scoped_release release;
            for (int i = 0; i < steps; ++i)
              w.step();
          },
          py::arg("steps") = 1)
      .def("positions",
           [](const World& w) { return rows(w, [&](AgentId a) { return w.position(a); }); })
      .def("velocities",
           [](const World& w) { return rows(w, [&](AgentId a) { return w.velocity(a); }); })
      .def("pref_velocities",
           [](const World& w) { return rows(w, [&](AgentId a) { return w.pref_velocity(a); }); })
      .def_property_readonly("agent_count", &World::agent_count)
      .def_property_readonly("time_s", &World::time_s)
      .def_property_readonly("step_count", &World::step_count)
      .def_property_readonly("time_step_s", &World::time_step_s);
}

}  // namespace pdm::python
