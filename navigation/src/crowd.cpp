#include "pdm/navigation/crowd.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "pdm/common/error.h"
#include "pdm/common/random.h"
#include "pdm/common/stats.h"
#include "pdm/common/text.h"
#include "pdm/scenarios/scenario.h"
#include "pdm/sim/world.h"

namespace pdm::navigation {
namespace {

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

// Random streams of one run (common/random.h's keyed streams under the run's seed).
constexpr std::uint64_t kPedestrianStream = 1;  ///< index: agent, draw: parameter
constexpr std::uint64_t kNoiseStream = 2;       ///< the tracking noise of the observations
constexpr std::uint64_t kEstimatorStream = 3;   ///< index: the step of the update

/// What one robot accumulates over a run.
struct RobotTally {
  RobotRunMetrics metrics;
  double path_m = 0.0;
  sim::Vec2 end_position;
  double gap_estimated_sum = 0.0, gap_true_sum = 0.0, bias_sum = 0.0;
  int gap_count = 0;
  double perceived = std::numeric_limits<double>::quiet_NaN();  ///< the estimator's view of it
  double perceived_sum = 0.0;
  int perceived_count = 0;
  double d_des = std::numeric_limits<double>::quiet_NaN();  ///< smoothed d_des from estimates
  int updates_done = 0;
  double lag_sum = 0.0;
  int lag_count = 0;
};

/// One seeded run: the world, the true and robot dominance values and every robot's tally. Each
/// step runs the phases step (move and measure) -> observe -> estimate and re-plan -> record.
class CrowdRunner {
 public:
  CrowdRunner(const scenarios::Scenario& sc, const Layout& layout, const CrowdSettings& s,
              const DominanceEstimator& estimator, std::uint64_t seed, bool keep_frames)
      : sc_(sc),
        layout_(layout),
        s_(s),
        estimator_(estimator),
        seed_(seed),
        keep_frames_(keep_frames),
        n_(sc.agents.size()),
        body_m_(s.body_radius_m > 0.0 ? s.body_radius_m : sc.body_radius_m),
        dt_(sc.time_step_s),
        noise_(stream_seed(seed, kNoiseStream, 0)),
        world_(sim::WorldSettings{sc.time_step_s, 1}),
        tally_(layout.robots.size()) {
    run_.seed = seed;
    draw_agents();
    build_world();
    for (auto& t : tally_)
      t.metrics.min_distance_m = std::numeric_limits<double>::infinity();
  }

  CrowdRun run() {
    const auto every = [&](double period) {
      return std::max<std::int64_t>(1, std::llround(period / dt_));
    };
    const std::int64_t observe_steps = every(s_.observe_every_s);
    const std::int64_t update_steps = every(s_.update_every_s);
    const std::int64_t max_steps = std::llround(sc_.duration_limit_s / dt_);
    window_.positions.assign(n_, {});
    window_.noise_m = s_.noise_m;
    truth_.step_s = dt_;
    truth_.positions.assign(n_, {});
    for (const auto& agent : sc_.agents) {
      const sim::Vec2 g = agent.goal.value_or(agent.start);
      truth_.goals.push_back({g.x, g.y});
    }
    record_truth();
    std::int64_t all_arrived_step = -1;
    for (std::int64_t step = 1; step <= max_steps; ++step) {
      const bool all_done = step_and_measure(step);
      record_truth();
      const double t = step * static_cast<double>(dt_);
      if (step % observe_steps == 0) observe(t);
      if (step % update_steps == 0 && window_.times_s.size() >= 3) estimate_and_replan(step, t);
      if (step % observe_steps == 0) record(t, step % update_steps == 0);
      if (all_done && all_arrived_step < 0) all_arrived_step = step;
      if (all_arrived_step >= 0 &&
          (step - all_arrived_step) * static_cast<double>(dt_) >= sc_.arrival_grace_s)
        break;
    }
    return finish();
  }

 private:
  // Pedestrians: parameters drawn per seed, their dominance from the model. Robots start with
  // their nominal parameters until the first estimate.
  void draw_agents() {
    settings_.resize(n_);
    true_d_.assign(n_, 0.0);
    robot_d_.assign(n_, 0.0);
    run_.is_robot.assign(n_, false);
    for (std::size_t r : layout_.robots)
      run_.is_robot[r] = true;
    for (std::size_t i : layout_.pedestrians) {
      MotionParameters p{};
      for (std::size_t k = 0; k < kMotionParameterCount; ++k)
        p[k] = s_.pedestrian_min[k] + (s_.pedestrian_max[k] - s_.pedestrian_min[k]) *
                                          keyed_uniform01(seed_, kPedestrianStream, i, k);
      p[1] = std::round(p[1]);
      settings_[i] = with_parameters(sc_.agents[i].settings, p);
      true_d_[i] = std::clamp(s_.model.predict(p), 0.0, 1.0);
    }
    for (std::size_t r : layout_.robots) {
      settings_[r] = with_parameters(sc_.agents[r].settings, s_.robot.nominal);
      settings_[r].max_speed_mps = static_cast<float>(s_.robot_max_speed_mps);
      settings_[r].pref_speed_mps =
          std::min(settings_[r].pref_speed_mps, settings_[r].max_speed_mps);
      robot_d_[r] = s_.model.predict(s_.robot.nominal);
    }
  }

  void build_world() {
    for (const auto& o : sc_.obstacles)
      world_.add_obstacle(o.vertices);
    ids_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      ids_[i] = world_.add_agent(sc_.agents[i].start, settings_[i]);
      if (sc_.agents[i].goal) world_.set_goal(ids_[i], *sc_.agents[i].goal);
    }
  }

  sim::Vec2 position(std::size_t agent) const { return world_.position(ids_[agent]); }

  // d_des of robot `r` from dominance values `d` of the pedestrians around it.
  double desired_for(std::size_t r, const std::vector<double>& d) const {
    const sim::Vec2 pr = position(r);
    const sim::Vec2 v = world_.velocity(ids_[r]);
    const sim::Vec2 g = sc_.agents[r].goal.value_or(pr);
    const double heading =
        sim::abs_sq(v) > 1e-6F ? std::atan2(v.y, v.x) : std::atan2(g.y - pr.y, g.x - pr.x);
    std::vector<ObservedPedestrian> obs;
    for (std::size_t i : layout_.pedestrians) {
      const sim::Vec2 pi = position(i);
      double bearing = std::atan2(pi.y - pr.y, pi.x - pr.x) - heading;
      bearing = std::remainder(bearing, 2.0 * std::numbers::pi);
      obs.push_back({d[i], distance(pi, pr), bearing});
    }
    return desired_dominance(obs, s_.weighting).value_or(0.5);
  }

  // Steers the robots along their plan, steps the world and measures each robot; true when every
  // robot has reached its goal.
  bool step_and_measure(std::int64_t step) {
    const std::size_t nr = layout_.robots.size();
    std::vector<sim::Vec2> before(nr);
    for (std::size_t j = 0; j < nr; ++j)
      before[j] = position(layout_.robots[j]);
    if (s_.guide_lookahead_m > 0.0)
      for (std::size_t j = 0; j < nr; ++j) {
        const auto& agent = sc_.agents[layout_.robots[j]];
        if (!tally_[j].metrics.reached_goal)
          world_.set_goal(ids_[layout_.robots[j]],
                          guide_point(before[j], agent.start, *agent.goal, s_.guide_lookahead_m));
      }
    world_.step();
    const double t = step * static_cast<double>(dt_);
    bool all_done = true;
    for (std::size_t j = 0; j < nr; ++j) {
      measure(j, before[j], t);
      all_done = all_done && tally_[j].metrics.reached_goal;
    }
    return all_done;
  }

  void measure(std::size_t j, sim::Vec2 before, double t) {
    const std::size_t r = layout_.robots[j];
    const auto& agent = sc_.agents[r];
    RobotTally& y = tally_[j];
    RobotRunMetrics& m = y.metrics;
    const sim::Vec2 pr = position(r);
    if (!m.reached_goal) {
      y.path_m += distance(before, pr);
      y.end_position = pr;
      m.max_path_deviation_m =
          std::max(m.max_path_deviation_m, segment_distance(pr, agent.start, *agent.goal));
    }
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t i : layout_.pedestrians)
      nearest = std::min(nearest, distance(pr, position(i)));
    m.min_distance_m = std::min(m.min_distance_m, nearest);
    if (nearest < 2.0 * body_m_) m.collision = true;
    if (nearest < kIntimateZoneM) m.intimate_time_s += dt_;
    if (nearest < kPersonalZoneM) m.personal_time_s += dt_;
    if (!m.reached_goal && distance(pr, *agent.goal) <= sc_.goal_tolerance_m) {
      m.reached_goal = true;
      m.time_to_goal_s = t;
    }
  }

  // Noisy positions of every agent join the window; only the last window_s are kept.
  void observe(double t) {
    window_.times_s.push_back(t);
    for (std::size_t i = 0; i < n_; ++i) {
      const sim::Vec2 p = position(i);
      window_.positions[i].push_back(
          {p.x + s_.noise_m * noise_.normal(), p.y + s_.noise_m * noise_.normal()});
    }
    std::size_t drop = 0;
    while (drop < window_.times_s.size() && window_.times_s[drop] < t - s_.window_s - 1e-9)
      ++drop;
    if (drop > 0) {
      window_.times_s.erase(window_.times_s.begin(),
                            window_.times_s.begin() + static_cast<std::ptrdiff_t>(drop));
      for (auto& track : window_.positions)
        track.erase(track.begin(), track.begin() + static_cast<std::ptrdiff_t>(drop));
    }
    if (keep_frames_) {
      run_.frame_times_s.push_back(t);
      std::vector<std::array<double, 2>> frame(n_);
      for (std::size_t i = 0; i < n_; ++i)
        frame[i] = {position(i).x, position(i).y};
      run_.frames.push_back(std::move(frame));
    }
  }

  // The exact positions after every simulator step, for oracle estimators.
  void record_truth() {
    for (std::size_t i = 0; i < n_; ++i)
      truth_.positions[i].push_back({position(i).x, position(i).y});
  }

  // The agents' settings as they are now (robots re-plan theirs), for oracle estimators.
  const SimulationTruth& current_truth() {
    truth_.radius_m.resize(n_), truth_.pref_speed_mps.resize(n_), truth_.max_speed_mps.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      truth_.radius_m[i] = settings_[i].radius_m;
      truth_.pref_speed_mps[i] = settings_[i].pref_speed_mps;
      truth_.max_speed_mps[i] = settings_[i].max_speed_mps;
    }
    return truth_;
  }

  void estimate_and_replan(std::int64_t step, double t) {
    window_.truth = &current_truth();
    const std::vector<double> est =
        estimator_(window_, stream_seed(seed_, kEstimatorStream, static_cast<std::uint64_t>(step)));
    if (est.size() != n_)
      throw RuntimeError("dominance estimator returned the wrong number of values");
    if (t >= s_.settle_s)
      for (std::size_t i : layout_.pedestrians) {
        run_.pedestrian_error_sum += est[i] - true_d_[i];
        run_.pedestrian_abs_error_sum += std::abs(est[i] - true_d_[i]);
        ++run_.pedestrian_error_count;
      }
    for (std::size_t j = 0; j < layout_.robots.size(); ++j)
      replan(j, est, t);
  }

  void replan(std::size_t j, const std::vector<double>& est, double t) {
    const std::size_t r = layout_.robots[j];
    RobotTally& y = tally_[j];
    // The estimator also sees the robots: its estimate of a robot is how an observer running the
    // same identification would perceive it (over the window, with its past parameters).
    y.perceived = est[r];
    if (t >= s_.settle_s) {
      y.perceived_sum += std::abs(est[r] - robot_d_[r]);
      ++y.perceived_count;
    }
    ++y.metrics.updates;
    const double fresh = desired_for(r, est);
    // Smoothing over updates (s.smoothing in (0, 1]; 1 = use the newest estimate only).
    ++y.updates_done;
    const double alpha = s_.smoothing > 0.0 ? s_.smoothing : 1.0 / y.updates_done;
    y.d_des = std::isnan(y.d_des) ? fresh : y.d_des + alpha * (fresh - y.d_des);
    if (t >= s_.settle_s) {  // how far the robot was from the new target before re-planning
      y.lag_sum += std::abs(robot_d_[r] - y.d_des);
      ++y.lag_count;
    }
    const ComplementarySolution sol = solve_complementary(s_.model, s_.robot, y.d_des);
    if (!sol.reachable) ++y.metrics.unreachable_updates;
    sim::AgentSettings next = with_parameters(settings_[r], sol.parameters);
    next.max_speed_mps = static_cast<float>(s_.robot_max_speed_mps);
    settings_[r] = next;
    world_.set_agent_settings(ids_[r], next);
    robot_d_[r] = sol.achieved_dominance;
  }

  // Complementarity samples (at updates and during the first update period) and the gaps.
  void record(double t, bool update_step) {
    for (std::size_t j = 0; j < layout_.robots.size(); ++j) {
      const std::size_t r = layout_.robots[j];
      RobotTally& y = tally_[j];
      const double d_true = desired_for(r, true_d_);
      if (update_step || t <= s_.update_every_s)
        run_.samples.push_back({t, static_cast<int>(j), robot_d_[r], y.d_des, d_true, y.perceived});
      if (t >= s_.settle_s && !std::isnan(y.d_des)) {
        y.gap_estimated_sum += std::abs(robot_d_[r] - y.d_des);
        y.gap_true_sum += std::abs(robot_d_[r] - d_true);
        y.bias_sum += y.d_des - d_true;
        ++y.gap_count;
      }
    }
  }

  CrowdRun finish() {
    for (std::size_t j = 0; j < layout_.robots.size(); ++j) {
      const std::size_t r = layout_.robots[j];
      RobotTally& y = tally_[j];
      RobotRunMetrics& m = y.metrics;
      // SocNavBench's ratio: distance travelled / displacement (start to where the robot ended).
      const double straight = distance(sc_.agents[r].start, y.end_position);
      m.path_length_ratio = straight > 1e-6 ? y.path_m / straight : 1.0;
      if (!m.reached_goal) m.remaining_distance_m = distance(y.end_position, *sc_.agents[r].goal);
      if (y.lag_count > 0) m.gap_before_update = y.lag_sum / y.lag_count;
      if (y.gap_count > 0) {
        m.gap_estimated = y.gap_estimated_sum / y.gap_count;
        m.gap_true = y.gap_true_sum / y.gap_count;
        m.bias_true = y.bias_sum / y.gap_count;
      }
      if (y.perceived_count > 0) m.gap_perceived = y.perceived_sum / y.perceived_count;
      run_.robots.push_back(m);
    }
    run_.agent_dominance = true_d_;
    for (std::size_t r : layout_.robots)
      run_.agent_dominance[r] = std::clamp(robot_d_[r], 0.0, 1.0);
    return std::move(run_);
  }

  const scenarios::Scenario& sc_;
  const Layout& layout_;
  const CrowdSettings& s_;
  const DominanceEstimator& estimator_;
  std::uint64_t seed_;
  bool keep_frames_;
  std::size_t n_;
  double body_m_;
  double dt_;
  Rng noise_;
  sim::World world_;
  std::vector<sim::AgentId> ids_;
  std::vector<sim::AgentSettings> settings_;
  std::vector<double> true_d_;
  std::vector<double> robot_d_;
  std::vector<RobotTally> tally_;
  ObservedWindow window_;
  SimulationTruth truth_;
  CrowdRun run_;
};

}  // namespace

RobotProfile CrowdSettings::default_robot_profile() {
  RobotProfile p;
  p.nominal = {15.0, 10.0, 12.0, 0.5, 1.3};
  p.weights = {0.25, 0.25, 1.0, 2.0, 4.0};
  p.upper[4] = 1.5;
  p.lower[3] = 0.4;
  return p;
}

namespace {

CrowdSummary describe_scene(const scenarios::Scenario& sc, const CrowdSettings& settings) {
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
  return out;
}

// Each seed is independent and writes its own slot: results do not depend on the thread count.
std::vector<CrowdRun> run_seeds(const scenarios::Scenario& sc, const Layout& layout,
                                const CrowdSettings& settings,
                                const DominanceEstimator& estimator) {
  std::vector<CrowdRun> runs(static_cast<std::size_t>(settings.seeds));
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic, 1) num_threads(settings.threads)
  for (int k = 0; k < settings.seeds; ++k) {
    try {
      runs[static_cast<std::size_t>(k)] =
          CrowdRunner(sc, layout, settings, estimator,
                      settings.first_seed + static_cast<std::uint64_t>(k), k == 0)
              .run();
    } catch (...) {
#pragma omp critical
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  return runs;
}

/// The summary's means over robot-runs: each summary field and the per-run metric it averages.
struct RunMean {
  double CrowdSummary::*mean;
  double RobotRunMetrics::*metric;
};
constexpr std::array<RunMean, 7> kRunMeans{{
    {&CrowdSummary::intimate_time_mean_s, &RobotRunMetrics::intimate_time_s},
    {&CrowdSummary::personal_time_mean_s, &RobotRunMetrics::personal_time_s},
    {&CrowdSummary::gap_estimated_mean, &RobotRunMetrics::gap_estimated},
    {&CrowdSummary::gap_true_mean, &RobotRunMetrics::gap_true},
    {&CrowdSummary::gap_before_update_mean, &RobotRunMetrics::gap_before_update},
    {&CrowdSummary::bias_true_mean, &RobotRunMetrics::bias_true},
    {&CrowdSummary::gap_perceived_mean, &RobotRunMetrics::gap_perceived},
}};

/// Sums over every robot-run, for the summary's rates, medians and means.
struct RobotRunTotals {
  std::vector<double> times, ratios, mins;
  std::array<double, kRunMeans.size()> sums{};  ///< in kRunMeans order
  int robot_runs = 0, successes = 0, collisions = 0;

  void add(const RobotRunMetrics& r, CrowdSummary& out) {
    ++robot_runs;
    successes += r.reached_goal ? 1 : 0;
    collisions += r.collision ? 1 : 0;
    if (r.reached_goal) {
      times.push_back(r.time_to_goal_s);
      ratios.push_back(r.path_length_ratio);
    }
    mins.push_back(r.min_distance_m);
    out.min_distance_min_m = std::min(out.min_distance_min_m, r.min_distance_m);
    for (std::size_t k = 0; k < kRunMeans.size(); ++k)
      sums[k] += r.*kRunMeans[k].metric;
    out.updates += r.updates;
    out.gap_true_max = std::max(out.gap_true_max, r.gap_true);
    out.unreachable_updates += r.unreachable_updates;
  }

  void write_to(CrowdSummary& out) const {
    out.success_rate = double(successes) / robot_runs;
    out.collision_rate = double(collisions) / robot_runs;
    out.time_to_goal_median_s = median(times);
    out.path_length_ratio_median = median(ratios);
    out.min_distance_median_m = median(mins);
    for (std::size_t k = 0; k < kRunMeans.size(); ++k)
      out.*kRunMeans[k].mean = sums[k] / robot_runs;
  }
};

void summarise(CrowdSummary& out) {
  RobotRunTotals totals;
  double ped_err = 0, ped_abs = 0;
  int ped_count = 0;
  out.min_distance_min_m = std::numeric_limits<double>::infinity();
  for (const auto& run : out.runs_detail) {
    ped_err += run.pedestrian_error_sum;
    ped_abs += run.pedestrian_abs_error_sum;
    ped_count += run.pedestrian_error_count;
    for (const auto& r : run.robots)
      totals.add(r, out);
  }
  totals.write_to(out);
  if (ped_count > 0) {
    out.pedestrian_error_mean = ped_err / ped_count;
    out.pedestrian_abs_error_mean = ped_abs / ped_count;
  }
}

}  // namespace

CrowdSummary run_crowd(const std::filesystem::path& scenario_path, const CrowdSettings& settings,
                       const DominanceEstimator& estimator) {
  validate(settings);
  scenarios::Scenario sc = scenarios::load_scenario(scenario_path);
  drop_unused_robots(sc, settings.robots);
  const Layout layout = layout_of(sc, settings.robots);
  CrowdSummary out = describe_scene(sc, settings);
  out.runs_detail = run_seeds(sc, layout, settings, estimator);
  summarise(out);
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

namespace {
/// The value, or an empty cell for NaN (no estimate yet).
std::string estimate_cell(double value) {
  return std::isnan(value) ? std::string() : format_double(value);
}
}  // namespace

std::string crowd_complementarity_csv(const CrowdSummary& summary) {
  std::string out = "seed,time_s,robot,d_robot,d_des_estimated,d_des_true,d_robot_perceived\n";
  for (const auto& run : summary.runs_detail)
    for (const auto& c : run.samples)
      out += std::to_string(run.seed) + "," + format_double(c.time_s) + "," +
             std::to_string(c.robot) + "," + format_double(c.d_robot) + "," +
             estimate_cell(c.d_des_estimated) + "," + format_double(c.d_des_true) + "," +
             estimate_cell(c.d_robot_perceived) + "\n";
  return out;
}

}  // namespace pdm::navigation
