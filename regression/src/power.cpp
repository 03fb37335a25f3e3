#include "pdm/regression/power.h"

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <thread>

#include "pdm/common/error.h"
#include "pdm/common/random.h"
#include "pdm/common/stats.h"
#include "pdm/regression/fit.h"
#include "pdm/regression/mixed.h"
#include "solver.h"

namespace pdm::regression {

double WidthCurve::predict(double participants) const {
  return std::sqrt(std::max(0.0, a + b / participants));
}

std::optional<int> WidthCurve::participants_for(double width) const {
  const double room = width * width - a;
  if (!(room > 0)) return std::nullopt;
  if (b <= 0) return 1;
  const double exact = b / room;
  if (exact > 1e9) return std::nullopt;  // a billion participants: not a study
  auto n = std::max(1, static_cast<int>(std::ceil(exact)));
  // ceil() of the rounded quotient may be one off in either direction.
  if (n > 1 && predict(n - 1) <= width) --n;
  if (predict(n) > width) ++n;
  return n;
}

const WidthCurve& PowerResult::curve(const std::string& key, int videos_per_scenario) const {
  for (const auto& c : curves)
    if (c.key == key && c.videos_per_scenario == videos_per_scenario) return c;
  throw InputError("power: no curve for coefficient '" + key + "' with " +
                   std::to_string(videos_per_scenario) + " videos per scenario");
}

namespace {

constexpr std::uint64_t kStreamPower = 0x706f776572ULL;  // "power"

struct StudyOutcome {
  std::vector<double> widths;
  double loocv_mae = 0;
};

StudyOutcome simulate_study(const PowerOptions& o, int participants, int per_scenario,
                            std::uint64_t seed) {
  const auto videos = uniform_design(per_scenario, seed);
  const auto plan = balanced_plan(videos, participants, o.per_participant, seed);
  const auto panel = simulate_panel(videos, plan, o.truth, o.raters, seed);
  const auto ratings = panel_ratings(panel);
  const Dataset data = panel_dataset(videos, ratings);
  StudyOutcome out;
  if (o.model == PowerModel::ols) {
    FitOptions f;
    f.form = o.intercept ? FitForm::intercept : FitForm::no_intercept;
    f.confidence = o.confidence;
    for (const auto& c : fit(data, f).coefficients)
      out.widths.push_back(c.ci_high - c.ci_low);
    out.loocv_mae = leave_one_out(data, f).mae;
  } else {
    const RaterData rd = join_ratings(data, ratings);
    const MixedOptions m{o.intercept, o.confidence};
    for (const auto& c : fit_mixed(rd, m).coefficients)
      out.widths.push_back(c.ci_high - c.ci_low);
    out.loocv_mae = leave_one_video_out_mixed(rd, m).mae;
  }
  return out;
}

void validate(const PowerOptions& o) {
  if (o.participants.empty() || o.videos_per_scenario.empty())
    throw InputError(
        "power: the grid needs at least one participant count and one "
        "videos-per-scenario value");
  for (int n : o.participants)
    if (n < 1) throw InputError("power: participant counts must be >= 1, got " + std::to_string(n));
  for (int v : o.videos_per_scenario)
    if (v < o.per_participant)
      throw InputError("power: " + std::to_string(v) +
                       " videos per scenario cannot fill a participant's " +
                       std::to_string(o.per_participant) + " videos");
  if (o.studies < 2) throw InputError("power: need at least 2 studies per grid cell");
  if (o.threads < 1) throw InputError("power: threads must be >= 1");
}

void mean_sd(const std::vector<double>& v, double& mean, double& sd) {
  const auto [m, variance] = mean_and_variance(v);
  mean = m;
  sd = std::sqrt(variance);
}

/// Least squares of the squared mean widths on (1, 1 / participants).
WidthCurve fit_curve(const std::vector<const PowerCell*>& cells, size_t k, std::string key) {
  WidthCurve c;
  c.key = std::move(key);
  c.videos_per_scenario = cells.front()->videos_per_scenario;
  const auto m = static_cast<Eigen::Index>(cells.size());
  if (m == 1) {  // one count: no intercept can be told apart, all of it is taken as 1/n
    c.b = cells.front()->mean_width[k] * cells.front()->mean_width[k] * cells.front()->participants;
    return c;
  }
  Eigen::MatrixXd x(m, 2);
  Eigen::VectorXd y(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    const auto* cell = cells[static_cast<size_t>(i)];
    x(i, 0) = 1.0;
    x(i, 1) = 1.0 / cell->participants;
    y(i) = cell->mean_width[k] * cell->mean_width[k];
  }
  const auto s = detail::solve_least_squares(x, y, 0, false);
  if (!s) throw InputError("power: the participant counts must differ to fit a width curve");
  c.a = s->beta(0);
  c.b = s->beta(1);
  return c;
}

struct Job {
  int participants, per_scenario;
  std::uint64_t seed;
};

// One job per (videos per scenario, participants, study), each with its own seed stream.
std::vector<Job> plan_jobs(const PowerOptions& o) {
  std::vector<Job> jobs;
  for (int v : o.videos_per_scenario)
    for (int n : o.participants)
      for (int s = 0; s < o.studies; ++s)
        jobs.push_back({n, v,
                        stream_seed(stream_seed(o.seed, kStreamPower + static_cast<uint64_t>(v),
                                                static_cast<uint64_t>(n)),
                                    0, static_cast<uint64_t>(s))});
  return jobs;
}

// Every study writes only its own slot, so the outcomes do not depend on the thread count.
std::vector<StudyOutcome> run_jobs(const PowerOptions& o, const std::vector<Job>& jobs,
                                   const std::function<void()>& on_study) {
  std::vector<StudyOutcome> outcomes(jobs.size());
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::atomic<bool> failed{false};
  auto worker = [&] {
    for (size_t i = next++; i < jobs.size() && !failed; i = next++) {
      try {
        outcomes[i] = simulate_study(o, jobs[i].participants, jobs[i].per_scenario, jobs[i].seed);
      } catch (...) {
        if (!failed.exchange(true)) failure = std::current_exception();
      }
      if (on_study) on_study();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < o.threads; ++t)
    pool.emplace_back(worker);
  worker();
  for (auto& t : pool)
    t.join();
  if (failure) std::rethrow_exception(failure);
  return outcomes;
}

// The mean and sd over the `studies` outcomes from `first` on, in slot order.
PowerCell summarise_cell(const std::vector<StudyOutcome>& outcomes, size_t first, int studies,
                         size_t keys) {
  PowerCell cell;
  cell.studies = studies;
  for (size_t k = 0; k < keys; ++k) {
    std::vector<double> w;
    for (int s = 0; s < studies; ++s)
      w.push_back(outcomes[first + static_cast<size_t>(s)].widths[k]);
    double mean, sd;
    mean_sd(w, mean, sd);
    cell.mean_width.push_back(mean);
    cell.sd_width.push_back(sd);
  }
  std::vector<double> mae;
  for (int s = 0; s < studies; ++s)
    mae.push_back(outcomes[first + static_cast<size_t>(s)].loocv_mae);
  mean_sd(mae, cell.mean_loocv_mae, cell.sd_loocv_mae);
  return cell;
}

}  // namespace

PowerResult study_power(const PowerOptions& o, const std::function<void()>& on_study) {
  validate(o);
  const std::vector<Job> jobs = plan_jobs(o);
  const std::vector<StudyOutcome> outcomes = run_jobs(o, jobs, on_study);
  PowerResult r;
  r.keys = coefficient_keys(o.intercept);
  for (size_t first = 0; first < jobs.size(); first += static_cast<size_t>(o.studies)) {
    PowerCell cell = summarise_cell(outcomes, first, o.studies, r.keys.size());
    cell.participants = jobs[first].participants;
    cell.videos_per_scenario = jobs[first].per_scenario;
    r.cells.push_back(std::move(cell));
  }
  for (int v : o.videos_per_scenario) {
    std::vector<const PowerCell*> group;
    for (const auto& c : r.cells)
      if (c.videos_per_scenario == v) group.push_back(&c);
    for (size_t k = 0; k < r.keys.size(); ++k)
      r.curves.push_back(fit_curve(group, k, r.keys[k]));
  }
  return r;
}

}  // namespace pdm::regression
