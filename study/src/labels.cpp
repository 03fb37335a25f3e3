#include "pdm/study/labels.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/stats.h"
#include "pdm/common/text.h"
#include "pdm/common/version.h"
#include "pdm/study/responses.h"
#include "study_db.h"

namespace pdm::study {
namespace {

using detail::Db;
using detail::Stmt;

// The paper's label on item values (means or one rater's answers), kRatingItems order.
double dominance(const std::array<double, 4>& v) {
  return ((v[2] + v[3] + 6.0 - v[0] + 6.0 - v[1]) - 4.0) / 16.0;
}

bool complete(const RatingRecord& r) {
  return std::all_of(r.values.begin(), r.values.end(), [](const auto& v) { return v.has_value(); });
}

Reliability reliability_of(
    std::string scope, const std::vector<const VideoLabel*>& videos,
    const std::map<std::string, std::vector<const RatingRecord*>>& by_video) {
  Reliability r;
  r.scope = std::move(scope);
  std::array<std::vector<double>, 4> items;
  std::vector<double> totals;
  std::vector<std::vector<double>> groups;
  std::set<std::string> raters;
  for (const VideoLabel* v : videos) {
    std::vector<double> g;
    auto it = by_video.find(v->video);
    if (it == by_video.end()) continue;
    for (const RatingRecord* rec : it->second) {
      if (!complete(*rec)) continue;
      const std::array<double, 4> x{6.0 - *rec->values[0], 6.0 - *rec->values[1],
                                    static_cast<double>(*rec->values[2]),
                                    static_cast<double>(*rec->values[3])};
      for (size_t k = 0; k < 4; ++k)
        items[k].push_back(x[k]);
      totals.push_back(x[0] + x[1] + x[2] + x[3]);
      g.push_back((x[0] + x[1] + x[2] + x[3] - 4.0) / 16.0);  // = dominance() of the answers
      raters.insert(rec->participant);
    }
    if (!g.empty()) groups.push_back(std::move(g));
  }
  r.videos = static_cast<int>(groups.size());
  r.ratings = static_cast<int>(totals.size());
  r.raters = static_cast<int>(raters.size());
  if (totals.size() >= 2) {
    const double total_var = mean_and_variance(totals).variance;
    double item_var = 0;
    for (const auto& it : items)
      item_var += mean_and_variance(it).variance;
    if (total_var > 0) r.cronbach_alpha = 4.0 / 3.0 * (1.0 - item_var / total_var);
  }
  const double a = static_cast<double>(groups.size());
  const double n = static_cast<double>(totals.size());
  if (groups.size() >= 2 && n > a) {
    double grand = 0, sum_n2 = 0;
    for (const auto& g : groups) {
      for (double x : g)
        grand += x;
      sum_n2 += static_cast<double>(g.size() * g.size());
    }
    grand /= n;
    double ssb = 0, ssw = 0;
    for (const auto& g : groups) {
      const double m = mean_and_variance(g).mean;
      ssb += static_cast<double>(g.size()) * (m - grand) * (m - grand);
      for (double x : g)
        ssw += (x - m) * (x - m);
    }
    const double msb = ssb / (a - 1.0), msw = ssw / (n - a);
    r.k0 = (n - sum_n2 / n) / (a - 1.0);
    if (msb + (r.k0 - 1.0) * msw > 0) r.icc1 = (msb - msw) / (msb + (r.k0 - 1.0) * msw);
    if (msb > 0) r.icc1k = (msb - msw) / msb;
  }
  return r;
}

std::string cell(const std::optional<double>& v) {
  return v ? format_double(*v) : "";
}

}  // namespace

double student_t_quantile(double p, double dof) {
  return pdm::student_t_quantile(p, dof);
}

Labels compute_labels(std::span<const VideoInfo> videos, std::span<const RatingRecord> ratings) {
  std::map<std::string, std::vector<const RatingRecord*>> by_video;
  for (const auto& r : ratings)
    by_video[r.video].push_back(&r);
  Labels out;
  std::vector<std::string> scenarios;
  for (const auto& v : videos) {
    if (std::find(scenarios.begin(), scenarios.end(), v.scenario) == scenarios.end())
      scenarios.push_back(v.scenario);
    auto it = by_video.find(v.id);
    VideoLabel label;
    label.video = v.id;
    label.scenario = v.scenario;
    label.parameters = v.parameters;
    std::array<double, 4> sum{};
    std::array<int, 4> count{};
    std::vector<double> per_rater;
    if (it != by_video.end()) {
      for (const RatingRecord* r : it->second) {
        bool any = false;
        for (size_t k = 0; k < 4; ++k)
          if (r->values[k]) sum[k] += *r->values[k], ++count[k], any = true;
        label.n_raters += any;
        if (complete(*r))
          per_rater.push_back(
              dominance({static_cast<double>(*r->values[0]), static_cast<double>(*r->values[1]),
                         static_cast<double>(*r->values[2]), static_cast<double>(*r->values[3])}));
      }
    }
    if (std::any_of(count.begin(), count.end(), [](int c) { return c == 0; })) {
      out.unrated.push_back(v.id);
      continue;
    }
    for (size_t k = 0; k < 4; ++k)
      label.means[k] = sum[k] / count[k];
    label.d = dominance(label.means);
    label.n_complete = static_cast<int>(per_rater.size());
    if (per_rater.size() >= 2) {
      const double n = static_cast<double>(per_rater.size());
      const double half =
          student_t_quantile(0.975, n - 1.0) * std::sqrt(mean_and_variance(per_rater).variance / n);
      label.ci_low = label.d - half;
      label.ci_high = label.d + half;
    }
    out.videos.push_back(label);
  }
  for (const auto& s : scenarios) {
    std::vector<const VideoLabel*> in;
    for (const auto& l : out.videos)
      if (l.scenario == s) in.push_back(&l);
    out.reliability.push_back(reliability_of(s, in, by_video));
  }
  std::vector<const VideoLabel*> all;
  for (const auto& l : out.videos)
    all.push_back(&l);
  out.reliability.push_back(reliability_of("all", all, by_video));
  return out;
}

std::string labels_csv_text(const Labels& labels, bool include_excluded) {
  std::ostringstream out;
  out << "# pdmkit labels format_version=" << kFormatVersion << " tool=pdm " << version()
      << " ci=t95_over_rater_d include_excluded=" << (include_excluded ? 1 : 0) << "\n";
  out << "video,scenario,n_raters,mean_submissive,mean_withdrawn,mean_dominant,mean_confident,d,"
         "d_ci_low,d_ci_high";
  for (const auto& info : kMotionParameters)
    out << ',' << info.key;
  out << '\n';
  for (const auto& l : labels.videos) {
    out << csv_escape(l.video) << ',' << csv_escape(l.scenario) << ',' << l.n_raters;
    for (double m : l.means)
      out << ',' << format_double(m);
    out << ',' << format_double(l.d) << ',' << cell(l.ci_low) << ',' << cell(l.ci_high);
    for (double p : l.parameters)
      out << ',' << format_double(p);
    out << '\n';
  }
  return out.str();
}

std::string ratings_csv_text(std::span<const RatingRecord> ratings) {
  std::ostringstream out;
  out << "participant,video,item,value\n";
  for (const auto& r : ratings)
    for (size_t k = 0; k < 4; ++k)
      if (r.values[k])
        out << csv_escape(r.participant) << ',' << csv_escape(r.video) << ',' << kRatingItems[k]
            << ',' << *r.values[k] << '\n';
  return out.str();
}

namespace {

// The question videos of the stored stimulus set, in manifest order.
std::vector<VideoInfo> question_videos(Db& db, const std::filesystem::path& path) {
  std::vector<VideoInfo> videos;
  Stmt s(db,
         "SELECT id, scenario, neighbor_dist, max_neighbors, planning_horizon, radius, pref_speed "
         "FROM stimuli WHERE role = 'question' ORDER BY ord");
  while (s.step()) {
    VideoInfo v{s.text(0), s.text(1), {}};
    for (int k = 0; k < 5; ++k)
      v.parameters[static_cast<size_t>(k)] = s.real(2 + k);
    videos.push_back(std::move(v));
  }
  if (videos.empty())
    throw InputError(path.string(), 0, "stimuli",
                     "the database holds no stimulus set (import with --set set/ first)");
  return videos;
}

// One record per (assignment, position), in import order; flagged assignments are left out
// unless asked for.
std::vector<RatingRecord> rating_records(Db& db, bool include_excluded) {
  std::vector<RatingRecord> ratings;
  Stmt s(db, std::string(R"sql(
SELECT a.participant, r.video, r.item, r.value, r.assignment_id, r.position
FROM responses r JOIN assignments a USING (assignment_id)
)sql") +
                 (include_excluded ? ""
                                   : "WHERE NOT EXISTS (SELECT 1 FROM exclusions e WHERE "
                                     "e.assignment_id = r.assignment_id) ") +
                 "ORDER BY a.file_id, a.row, r.position");
  std::string last_key;
  while (s.step()) {
    const std::string key = s.text(4) + "\x1f" + std::to_string(s.int64(5));
    if (key != last_key) {
      ratings.push_back({s.text(0), s.text(1), {}});
      last_key = key;
    }
    const std::string item = s.text(2);
    for (size_t k = 0; k < 4; ++k)
      if (item == kRatingItems[k]) ratings.back().values[k] = static_cast<int>(s.int64(3));
  }
  return ratings;
}

// Replaces the tables labels and reliability with `labels`.
void store_labels(Db& db, const Labels& labels, bool include_excluded) {
  detail::Transaction t(db);
  db.exec("DELETE FROM labels; DELETE FROM reliability;");
  Stmt ins(db,
           "INSERT INTO labels (video, scenario, n_raters, mean_submissive, mean_withdrawn, "
           "mean_dominant, mean_confident, d, d_ci_low, d_ci_high, include_excluded) VALUES "
           "(?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11)");
  for (const auto& l : labels.videos) {
    ins.bind(1, l.video).bind(2, l.scenario).bind(3, l.n_raters);
    for (int k = 0; k < 4; ++k)
      ins.bind(4 + k, l.means[static_cast<size_t>(k)]);
    ins.bind(8, l.d).bind(9, l.ci_low).bind(10, l.ci_high).bind(11, include_excluded ? 1 : 0);
    ins.run();
  }
  Stmt rel(db,
           "INSERT INTO reliability (scope, videos, ratings, raters, cronbach_alpha, icc1, "
           "icc1k, k0) VALUES (?1,?2,?3,?4,?5,?6,?7,?8)");
  for (const auto& r : labels.reliability) {
    rel.bind(1, r.scope).bind(2, r.videos).bind(3, r.ratings).bind(4, r.raters);
    rel.bind(5, r.cronbach_alpha).bind(6, r.icc1).bind(7, r.icc1k).bind(8, r.k0).run();
  }
  t.commit();
}

}  // namespace

Labels make_labels(const LabelOptions& o) {
  if (!std::filesystem::exists(o.db))
    throw InputError(o.db.string(), 0, "", "no such study database (run `pdm study import` first)");
  Db db(o.db);
  detail::ensure_study_schema(db);
  {
    detail::Transaction t(db);
    if (o.rules) detail::store_exclusion_rules(db, *o.rules);
    detail::recompute_exclusions(db);
    t.commit();
  }
  const std::vector<VideoInfo> videos = question_videos(db, o.db);
  const std::vector<RatingRecord> ratings = rating_records(db, o.include_excluded);
  Labels labels = compute_labels(videos, ratings);
  store_labels(db, labels, o.include_excluded);
  if (o.labels_csv) write_file_atomic(*o.labels_csv, labels_csv_text(labels, o.include_excluded));
  if (o.ratings_csv) write_file_atomic(*o.ratings_csv, ratings_csv_text(ratings));
  return labels;
}

}  // namespace pdm::study
