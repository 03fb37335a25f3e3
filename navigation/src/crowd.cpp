#include "pdm/navigation/crowd.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/scenarios/scenario.h"
#include "pdm/sim/world.h"

namespace pdm::navigation {
namespace {

// Draws from raw 64-bit integers so that values do not depend on the standard library.
struct Rng {
  std::mt19937_64 engine;
  explicit Rng(std::uint64_t seed) : engine(seed) {}
  double uniform() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
};

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void check(bool ok, const std::string& field, const std::string& expected) {
  if (!ok) throw InputError("", 0, field, "expected " + expected);
}

void validate(const CrowdSettings& s) {
  check(s.robots >= 1 && s.robots <= 64, "robots", "an integer in [1, 64]");
  check(s.seeds >= 1 && s.seeds <= 100000, "seeds", "an integer in [1, 100000]");
  check(std::isfinite(s.update_every_s) && s.update_every_s > 0.0 && s.update_every_s <= 600.0,
        "update_every", "a time in (0, 600] s");
  check(std::isfinite(s.observe_every_s) && s.observe_every_s > 0.0 &&
            s.observe_every_s <= s.update_every_s,
        "observe_every", "a time in (0, update_every] s");
  check(std::isfinite(s.window_s) && s.window_s >= s.observe_every_s, "window",
        "a time >= observe_every");
  check(std::isfinite(s.noise_m) && s.noise_m >= 0.0 && s.noise_m <= 2.0, "noise",
        "a sigma in [0, 2] m");
  check(std::isfinite(s.body_radius_m) && s.body_radius_m >= 0.0 && s.body_radius_m <= 2.0,
        "body_radius", "a radius in [0, 2] m (0 = the scenario's)");
  check(s.threads >= 1 && s.threads <= 256, "threads", "an integer in [1, 256]");
  check(std::isfinite(s.guide_lookahead_m) && s.guide_lookahead_m >= 0.0 &&
            s.guide_lookahead_m <= 100.0,
        "guide_lookahead", "a distance in [0, 100] m (0 = head straight for the goal)");
  check(std::isfinite(s.robot_max_speed_mps) && s.robot_max_speed_mps > 0.0, "robot_max_speed",
        "a speed > 0");
  for (std::size_t k = 0; k < kMotionParameterCount; ++k) {
    const auto& info = kMotionParameters[k];
    check(s.pedestrian_min[k] >= info.min && s.pedestrian_max[k] <= info.max &&
              s.pedestrian_min[k] <= s.pedestrian_max[k],
          "pedestrian_range." + std::string(info.key),
          "a range inside [" + format_double(info.min) + ", " + format_double(info.max) + "]");
  }
  navigation::validate(s.robot);
}

sim::AgentSettings with_parameters(sim::AgentSettings base, const MotionParameters& p) {
  base.neighbor_dist_m = static_cast<float>(p[0]);
  base.max_neighbors = static_cast<int>(std::lround(p[1]));
  base.time_horizon_s = static_cast<float>(p[2]);
  base.radius_m = static_cast<float>(p[3]);
  base.pref_speed_mps = static_cast<float>(p[4]);
  base.max_speed_mps = std::max(base.max_speed_mps, base.pref_speed_mps);
  return base;
}

struct Layout {
  std::vector<std::size_t> robots;       ///< agent indices of the robots
  std::vector<std::size_t> pedestrians;  ///< every other agent
};

Layout layout_of(const scenarios::Scenario& sc, int robots) {
  Layout l;
  l.robots.push_back(sc.highlighted);
  for (std::size_t i = 0; i < sc.agents.size() && static_cast<int>(l.robots.size()) < robots; ++i)
    if (i != sc.highlighted && sc.agents[i].group == "robots") l.robots.push_back(i);
  if (static_cast<int>(l.robots.size()) < robots)
    throw InputError(sc.source, 0, "robots",
                     "asked for " + std::to_string(robots) + " robots but the scenario has " +
                         std::to_string(l.robots.size()) +
                         " (the highlighted agent plus the agents of the group \"robots\")");
  for (std::size_t i = 0; i < sc.agents.size(); ++i)
    if (std::find(l.robots.begin(), l.robots.end(), i) == l.robots.end())
      l.pedestrians.push_back(i);
  for (std::size_t r : l.robots)
    if (!sc.agents[r].goal)
      throw InputError(sc.source, 0, "robots",
                       "every robot (agent " + std::to_string(r) + ") needs a goal");
  if (l.pedestrians.empty())
    throw InputError(sc.source, 0, "groups", "expected at least one pedestrian");
  return l;
}

// Robots of the group "robots" beyond the requested count are not in the scene at all.
void drop_unused_robots(scenarios::Scenario& sc, int robots) {
  std::vector<scenarios::ScenarioAgent> kept;
  std::size_t highlighted = 0;
  int extra = 0;
  for (std::size_t i = 0; i < sc.agents.size(); ++i) {
    if (i != sc.highlighted && sc.agents[i].group == "robots" && ++extra > robots - 1) continue;
    if (i == sc.highlighted) highlighted = kept.size();
    kept.push_back(sc.agents[i]);
  }
  if (extra < robots - 1)
    throw InputError(sc.source, 0, "robots",
                     "asked for " + std::to_string(robots) + " robots but the scenario has " +
                         std::to_string(extra + 1) +
                         " (the highlighted agent plus the agents of the group \"robots\")");
  sc.agents = std::move(kept);
  sc.highlighted = highlighted;
}

double distance(sim::Vec2 a, sim::Vec2 b) {
  return std::hypot(double(a.x) - b.x, double(a.y) - b.y);
}

double segment_distance(sim::Vec2 p, sim::Vec2 a, sim::Vec2 b) {
  const double dx = double(b.x) - a.x, dy = double(b.y) - a.y;
  const double len2 = dx * dx + dy * dy;
  const double t =
      len2 > 0.0
          ? std::clamp(((double(p.x) - a.x) * dx + (double(p.y) - a.y) * dy) / len2, 0.0, 1.0)
          : 0.0;
  return std::hypot(double(p.x) - (a.x + t * dx), double(p.y) - (a.y + t * dy));
}

// Pure pursuit on the straight start-goal segment (the robot's global plan): the point
// `lookahead_m` further along the segment than the robot's projection onto it, the goal at the end.
sim::Vec2 guide_point(sim::Vec2 p, sim::Vec2 a, sim::Vec2 b, double lookahead_m) {
  const double dx = double(b.x) - a.x, dy = double(b.y) - a.y;
  const double len = std::hypot(dx, dy);
  if (len < 1e-9) return b;
  const double along = ((double(p.x) - a.x) * dx + (double(p.y) - a.y) * dy) / len;
  const double t = std::clamp(along + lookahead_m, 0.0, len) / len;
  return {static_cast<float>(a.x + t * dx), static_cast<float>(a.y + t * dy)};
}

CrowdRun run_one(const scenarios::Scenario& sc, const Layout& layout, const CrowdSettings& s,
                 const DominanceEstimator& estimator, std::uint64_t seed, bool keep_frames) {
  CrowdRun run;
  run.seed = seed;
  const std::size_t n = sc.agents.size();
  const double body = s.body_radius_m > 0.0 ? s.body_radius_m : sc.body_radius_m;
  Rng noise(mix(seed, 0xF00D));

  // Pedestrians: parameters drawn per seed, their dominance from the model.
  std::vector<sim::AgentSettings> settings(n);
  std::vector<double> true_d(n, 0.0);
  run.is_robot.assign(n, false);
  for (std::size_t r : layout.robots)
    run.is_robot[r] = true;
  for (std::size_t i : layout.pedestrians) {
    Rng draw(mix(seed, i + 1));
    MotionParameters p{};
    for (std::size_t k = 0; k < kMotionParameterCount; ++k)
      p[k] = s.pedestrian_min[k] + (s.pedestrian_max[k] - s.pedestrian_min[k]) * draw.uniform();
    p[1] = std::round(p[1]);
    settings[i] = with_parameters(sc.agents[i].settings, p);
    true_d[i] = std::clamp(predict_dominance(s.model, p), 0.0, 1.0);
  }
  // Robots start with their nominal parameters until the first estimate.
  std::vector<double> robot_d(n, 0.0);
  for (std::size_t r : layout.robots) {
    settings[r] = with_parameters(sc.agents[r].settings, s.robot.nominal);
    settings[r].max_speed_mps = static_cast<float>(s.robot_max_speed_mps);
    settings[r].pref_speed_mps = std::min(settings[r].pref_speed_mps, settings[r].max_speed_mps);
    robot_d[r] = predict_dominance(s.model, s.robot.nominal);
  }

  sim::World world(sim::WorldSettings{sc.time_step_s, 1});
  for (const auto& o : sc.obstacles)
    world.add_obstacle(o.vertices);
  std::vector<sim::AgentId> ids(n);
  for (std::size_t i = 0; i < n; ++i) {
    ids[i] = world.add_agent(sc.agents[i].start, settings[i]);
    if (sc.agents[i].goal) world.set_goal(ids[i], *sc.agents[i].goal);
  }

  const auto desired_for = [&](std::size_t r, const std::vector<double>& d) {
    const sim::Vec2 pr = world.position(ids[r]);
    const sim::Vec2 v = world.velocity(ids[r]);
    const sim::Vec2 g = sc.agents[r].goal.value_or(pr);
    const double heading =
        sim::abs_sq(v) > 1e-6F ? std::atan2(v.y, v.x) : std::atan2(g.y - pr.y, g.x - pr.x);
    std::vector<ObservedPedestrian> obs;
    for (std::size_t i : layout.pedestrians) {
      const sim::Vec2 pi = world.position(ids[i]);
      double bearing = std::atan2(pi.y - pr.y, pi.x - pr.x) - heading;
      bearing = std::remainder(bearing, 2.0 * std::numbers::pi);
      obs.push_back({d[i], distance(pi, pr), bearing});
    }
    return desired_dominance(obs, s.weighting).value_or(0.5);
  };

  const std::size_t nr = layout.robots.size();
  std::vector<RobotRunMetrics> m(nr);
  std::vector<double> path(nr, 0.0);
  std::vector<sim::Vec2> end_position(nr);
  std::vector<double> gap_est_sum(nr, 0.0), gap_true_sum(nr, 0.0), bias_sum(nr, 0.0);
  std::vector<int> gap_count(nr, 0);
  std::vector<double> perceived(nr, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> perceived_sum(nr, 0.0);
  std::vector<int> perceived_count(nr, 0);
  for (std::size_t j = 0; j < nr; ++j)
    m[j].min_distance_m = std::numeric_limits<double>::infinity();
  std::vector<double> d_des_est(nr, std::numeric_limits<double>::quiet_NaN());
  std::vector<int> updates_done(nr, 0);
  std::vector<double> lag_sum(nr, 0.0);
  std::vector<int> lag_count(nr, 0);

  ObservedWindow window;
  const double dt = sc.time_step_s;
  const auto every = [&](double period) {
    return std::max<std::int64_t>(1, std::llround(period / dt));
  };
  const std::int64_t observe_steps = every(s.observe_every_s);
  const std::int64_t update_steps = every(s.update_every_s);
  const std::int64_t max_steps = std::llround(sc.duration_limit_s / dt);
  window.positions.assign(n, {});
  std::int64_t all_arrived_step = -1;

  for (std::int64_t step = 1; step <= max_steps; ++step) {
    std::vector<sim::Vec2> before(nr);
    for (std::size_t j = 0; j < nr; ++j)
      before[j] = world.position(ids[layout.robots[j]]);
    if (s.guide_lookahead_m > 0.0)
      for (std::size_t j = 0; j < nr; ++j)
        if (!m[j].reached_goal)
          world.set_goal(ids[layout.robots[j]],
                         guide_point(before[j], sc.agents[layout.robots[j]].start,
                                     *sc.agents[layout.robots[j]].goal, s.guide_lookahead_m));
    world.step();
    const double t = step * static_cast<double>(dt);
    bool all_done = true;
    for (std::size_t j = 0; j < nr; ++j) {
      const std::size_t r = layout.robots[j];
      const sim::Vec2 pr = world.position(ids[r]);
      if (!m[j].reached_goal) {
        path[j] += distance(before[j], pr);
        end_position[j] = pr;
        m[j].max_path_deviation_m =
            std::max(m[j].max_path_deviation_m,
                     segment_distance(pr, sc.agents[r].start, *sc.agents[r].goal));
      }
      double nearest = std::numeric_limits<double>::infinity();
      for (std::size_t i : layout.pedestrians)
        nearest = std::min(nearest, distance(pr, world.position(ids[i])));
      m[j].min_distance_m = std::min(m[j].min_distance_m, nearest);
      if (nearest < 2.0 * body) m[j].collision = true;
      if (nearest < kIntimateZoneM) m[j].intimate_time_s += dt;
      if (nearest < kPersonalZoneM) m[j].personal_time_s += dt;
      if (!m[j].reached_goal && distance(pr, *sc.agents[r].goal) <= sc.goal_tolerance_m) {
        m[j].reached_goal = true;
        m[j].time_to_goal_s = t;
      }
      all_done = all_done && m[j].reached_goal;
    }

    if (step % observe_steps == 0) {
      window.times_s.push_back(t);
      for (std::size_t i = 0; i < n; ++i) {
        const sim::Vec2 p = world.position(ids[i]);
        window.positions[i].push_back(
            {p.x + s.noise_m * noise.normal(), p.y + s.noise_m * noise.normal()});
      }
      // Keep only the last window_s of observations.
      std::size_t drop = 0;
      while (drop < window.times_s.size() && window.times_s[drop] < t - s.window_s - 1e-9)
        ++drop;
      if (drop > 0) {
        window.times_s.erase(window.times_s.begin(),
                             window.times_s.begin() + static_cast<std::ptrdiff_t>(drop));
        for (auto& track : window.positions)
          track.erase(track.begin(), track.begin() + static_cast<std::ptrdiff_t>(drop));
      }
      if (keep_frames) {
        run.frame_times_s.push_back(t);
        std::vector<std::array<double, 2>> frame(n);
        for (std::size_t i = 0; i < n; ++i)
          frame[i] = {world.position(ids[i]).x, world.position(ids[i]).y};
        run.frames.push_back(std::move(frame));
      }
    }

    if (step % update_steps == 0 && window.times_s.size() >= 3) {
      const std::vector<double> est =
          estimator(window, mix(seed, static_cast<std::uint64_t>(step)));
      if (est.size() != n)
        throw RuntimeError("dominance estimator returned the wrong number of values");
      if (t >= s.settle_s)
        for (std::size_t i : layout.pedestrians) {
          run.pedestrian_error_sum += est[i] - true_d[i];
          run.pedestrian_abs_error_sum += std::abs(est[i] - true_d[i]);
          ++run.pedestrian_error_count;
        }
      for (std::size_t j = 0; j < nr; ++j) {
        const std::size_t r = layout.robots[j];
        // The estimator also sees the robots: its estimate of a robot is how an observer running
        // the same identification would perceive it (over the window, with its past parameters).
        perceived[j] = est[r];
        if (t >= s.settle_s) {
          perceived_sum[j] += std::abs(est[r] - robot_d[r]);
          ++perceived_count[j];
        }
        ++m[j].updates;
        const double fresh = desired_for(r, est);
        // Smoothing over updates (s.smoothing in (0, 1]; 1 = use the newest estimate only).
        ++updates_done[j];
        const double alpha = s.smoothing > 0.0 ? s.smoothing : 1.0 / updates_done[j];
        d_des_est[j] =
            std::isnan(d_des_est[j]) ? fresh : d_des_est[j] + alpha * (fresh - d_des_est[j]);
        if (t >= s.settle_s) {  // how far the robot was from the new target before re-planning
          lag_sum[j] += std::abs(robot_d[r] - d_des_est[j]);
          ++lag_count[j];
        }
        const ComplementarySolution sol = solve_complementary(s.model, s.robot, d_des_est[j]);
        if (!sol.reachable) ++m[j].unreachable_updates;
        sim::AgentSettings next = with_parameters(settings[r], sol.parameters);
        next.max_speed_mps = static_cast<float>(s.robot_max_speed_mps);
        settings[r] = next;
        world.set_agent_settings(ids[r], next);
        robot_d[r] = sol.achieved_dominance;
      }
    }
    if (step % observe_steps == 0) {
      for (std::size_t j = 0; j < nr; ++j) {
        const std::size_t r = layout.robots[j];
        const double d_true = desired_for(r, true_d);
        const double d_est = std::isnan(d_des_est[j]) ? d_true : d_des_est[j];
        if (step % update_steps == 0 || t <= s.update_every_s)
          run.samples.push_back({t, static_cast<int>(j), robot_d[r], d_est, d_true, perceived[j]});
        if (t >= s.settle_s && !std::isnan(d_des_est[j])) {
          gap_est_sum[j] += std::abs(robot_d[r] - d_des_est[j]);
          gap_true_sum[j] += std::abs(robot_d[r] - d_true);
          bias_sum[j] += d_des_est[j] - d_true;
          ++gap_count[j];
        }
      }
    }
    if (all_done && all_arrived_step < 0) all_arrived_step = step;
    if (all_arrived_step >= 0 &&
        (step - all_arrived_step) * static_cast<double>(dt) >= sc.arrival_grace_s)
      break;
  }

  for (std::size_t j = 0; j < nr; ++j) {
    const std::size_t r = layout.robots[j];
    // SocNavBench's ratio: distance travelled / displacement (start to where the robot ended).
    const double straight = distance(sc.agents[r].start, end_position[j]);
    m[j].path_length_ratio = straight > 1e-6 ? path[j] / straight : 1.0;
    if (!m[j].reached_goal)
      m[j].remaining_distance_m = distance(end_position[j], *sc.agents[r].goal);
    if (lag_count[j] > 0) m[j].gap_before_update = lag_sum[j] / lag_count[j];
    if (gap_count[j] > 0) {
      m[j].gap_estimated = gap_est_sum[j] / gap_count[j];
      m[j].gap_true = gap_true_sum[j] / gap_count[j];
      m[j].bias_true = bias_sum[j] / gap_count[j];
    }
    if (perceived_count[j] > 0) m[j].gap_perceived = perceived_sum[j] / perceived_count[j];
  }
  run.robots = std::move(m);
  run.agent_dominance = true_d;
  for (std::size_t r : layout.robots)
    run.agent_dominance[r] = std::clamp(robot_d[r], 0.0, 1.0);
  return run;
}

}  // namespace

RobotProfile CrowdSettings::default_robot_profile() {
  RobotProfile p;
  p.nominal = {15.0, 10.0, 12.0, 0.5, 1.3};
  p.weights = {0.25, 0.25, 1.0, 2.0, 4.0};
  p.upper[4] = 1.5;
  p.lower[3] = 0.4;
  return p;
}

CrowdSummary run_crowd(const std::filesystem::path& scenario_path, const CrowdSettings& settings,
                       const DominanceEstimator& estimator) {
  validate(settings);
  scenarios::Scenario sc = scenarios::load_scenario(scenario_path);
  drop_unused_robots(sc, settings.robots);
  const Layout layout = layout_of(sc, settings.robots);
  CrowdSummary out;
  out.scenario = sc.name;
  out.runs = settings.seeds;
  out.robots_per_run = settings.robots;
  out.body_radius_m = settings.body_radius_m > 0.0 ? settings.body_radius_m : sc.body_radius_m;
  for (const auto& o : sc.obstacles) {
    std::vector<std::array<double, 2>> polygon;
    for (const auto& v : o.vertices)
      polygon.push_back({v.x, v.y});
    out.obstacles.push_back(std::move(polygon));
  }
  out.runs_detail.resize(static_cast<std::size_t>(settings.seeds));
  // Each seed is independent and writes its own slot: results do not depend on the thread count.
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic, 1) num_threads(settings.threads)
  for (int k = 0; k < settings.seeds; ++k) {
    try {
      out.runs_detail[static_cast<std::size_t>(k)] =
          run_one(sc, layout, settings, estimator,
                  settings.first_seed + static_cast<std::uint64_t>(k), k == 0);
    } catch (...) {
#pragma omp critical
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);

  std::vector<double> times, ratios, mins;
  double intimate = 0, personal = 0, gap_e = 0, gap_t = 0, gap_l = 0, bias = 0, gap_p = 0;
  double ped_err = 0, ped_abs = 0;
  int robot_runs = 0, successes = 0, collisions = 0, ped_count = 0;
  out.min_distance_min_m = std::numeric_limits<double>::infinity();
  for (const auto& run : out.runs_detail) {
    ped_err += run.pedestrian_error_sum;
    ped_abs += run.pedestrian_abs_error_sum;
    ped_count += run.pedestrian_error_count;
    for (const auto& r : run.robots) {
      ++robot_runs;
      successes += r.reached_goal ? 1 : 0;
      collisions += r.collision ? 1 : 0;
      if (r.reached_goal) {
        times.push_back(r.time_to_goal_s);
        ratios.push_back(r.path_length_ratio);
      }
      mins.push_back(r.min_distance_m);
      out.min_distance_min_m = std::min(out.min_distance_min_m, r.min_distance_m);
      intimate += r.intimate_time_s;
      personal += r.personal_time_s;
      gap_e += r.gap_estimated;
      gap_t += r.gap_true;
      gap_l += r.gap_before_update;
      bias += r.bias_true;
      gap_p += r.gap_perceived;
      out.updates += r.updates;
      out.gap_true_max = std::max(out.gap_true_max, r.gap_true);
      out.unreachable_updates += r.unreachable_updates;
    }
  }
  out.success_rate = double(successes) / robot_runs;
  out.collision_rate = double(collisions) / robot_runs;
  out.time_to_goal_median_s = median(times);
  out.path_length_ratio_median = median(ratios);
  out.min_distance_median_m = median(mins);
  out.intimate_time_mean_s = intimate / robot_runs;
  out.personal_time_mean_s = personal / robot_runs;
  out.gap_estimated_mean = gap_e / robot_runs;
  out.gap_true_mean = gap_t / robot_runs;
  out.gap_before_update_mean = gap_l / robot_runs;
  out.bias_true_mean = bias / robot_runs;
  out.gap_perceived_mean = gap_p / robot_runs;
  if (ped_count > 0) {
    out.pedestrian_error_mean = ped_err / ped_count;
    out.pedestrian_abs_error_mean = ped_abs / ped_count;
  }
  return out;
}

std::string crowd_runs_csv(const CrowdSummary& summary) {
  std::string out =
      "seed,robot,reached_goal,collision,time_to_goal_s,path_length_ratio,min_distance_m,"
      "intimate_time_s,personal_time_s,gap_estimated,gap_before_update,gap_true,bias_true,"
      "gap_perceived,updates,unreachable_updates,remaining_distance_m,max_path_deviation_m\n";
  for (const auto& run : summary.runs_detail)
    for (std::size_t j = 0; j < run.robots.size(); ++j) {
      const auto& r = run.robots[j];
      out += std::to_string(run.seed) + "," + std::to_string(j) + "," +
             (r.reached_goal ? "1" : "0") + "," + (r.collision ? "1" : "0") + "," +
             format_double(r.time_to_goal_s) + "," + format_double(r.path_length_ratio) + "," +
             format_double(r.min_distance_m) + "," + format_double(r.intimate_time_s) + "," +
             format_double(r.personal_time_s) + "," + format_double(r.gap_estimated) + "," +
             format_double(r.gap_before_update) + "," + format_double(r.gap_true) + "," +
             format_double(r.bias_true) + "," + format_double(r.gap_perceived) + "," +
             std::to_string(r.updates) + "," + std::to_string(r.unreachable_updates) + "," +
             format_double(r.remaining_distance_m) + "," + format_double(r.max_path_deviation_m) +
             "\n";
    }
  return out;
}

std::string crowd_complementarity_csv(const CrowdSummary& summary) {
  std::string out = "seed,time_s,robot,d_robot,d_des_estimated,d_des_true,d_robot_perceived\n";
  for (const auto& run : summary.runs_detail)
    for (const auto& c : run.samples)
      out +=
          std::to_string(run.seed) + "," + format_double(c.time_s) + "," + std::to_string(c.robot) +
          "," + format_double(c.d_robot) + "," + format_double(c.d_des_estimated) + "," +
          format_double(c.d_des_true) + "," +
          (std::isnan(c.d_robot_perceived) ? std::string() : format_double(c.d_robot_perceived)) +
          "\n";
  return out;
}

}  // namespace pdm::navigation
