// Progress and the participant list from the study database (pdm/study/progress.h).
#include "pdm/study/progress.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "study_db.h"

namespace pdm::study {
namespace {

using detail::Db;
using detail::Stmt;
using Json = nlohmann::json;

std::int64_t stored_timeout(Db& db) {
  Stmt s(db, "SELECT value FROM meta WHERE key = 'serve_timeout_s'");
  if (!s.step()) return 3600;
  return parse_int(s.text(0)).value_or(3600);
}

std::vector<ParticipantStatus> read_participants(Db& db, std::int64_t now, std::int64_t timeout) {
  std::map<std::string, std::vector<std::string>> reasons;
  {
    Stmt e(db,
           "SELECT assignment_id, reason, detail FROM exclusions ORDER BY assignment_id, reason");
    while (e.step())
      reasons[e.text(0)].push_back(e.text(1) + ": " + e.text(2));
  }
  std::vector<ParticipantStatus> out;
  Stmt q(db, R"sql(
SELECT a.assignment_id, a.participant, a.source, ifnull(a.study_id, ifnull(a.hit_id, '')),
       ifnull(a.slot, 0), ifnull(a.scenario, ''), a.status, ifnull(a.expected_videos, 0),
       (SELECT count(*) FROM positions p WHERE p.assignment_id = a.assignment_id
          AND p.video IS NOT NULL AND (SELECT count(*) FROM responses r
            WHERE r.assignment_id = p.assignment_id AND r.position = p.position) = 4),
       a.accept_time_utc, a.submit_time_utc, s.started_utc, s.completed_utc,
       s.assignment_id IS NOT NULL
FROM assignments a LEFT JOIN sessions s USING (assignment_id) ORDER BY a.file_id, a.row)sql");
  while (q.step()) {
    ParticipantStatus p;
    p.assignment_id = q.text(0);
    p.participant = q.text(1);
    p.platform = q.text(2);
    p.study_id = q.text(3);
    p.slot = static_cast<int>(q.int64(4));
    p.scenario = q.text(5);
    p.expected = static_cast<int>(q.int64(7));
    p.answered = static_cast<int>(q.int64(8));
    if (!q.is_null(9)) p.started_utc = q.int64(9);
    if (!q.is_null(10)) p.finished_utc = q.int64(10);
    if (p.started_utc && p.finished_utc) p.seconds = *p.finished_utc - *p.started_utc;
    const bool server = q.int64(13) != 0;
    std::vector<std::string> flags = reasons[p.assignment_id];
    if (server && q.is_null(12)) {
      p.status = q.int64(11) > now - timeout ? "running" : "abandoned";
    } else {
      // "incomplete" describes an abandoned session already; for a finished one it is a flag.
      const bool short_of_answers = std::any_of(
          flags.begin(), flags.end(), [](const auto& f) { return f.starts_with("incomplete:"); });
      p.status = flags.empty()                                 ? "completed"
                 : short_of_answers && p.answered < p.expected ? "incomplete"
                                                               : "flagged";
    }
    p.reasons = std::move(flags);
    out.push_back(std::move(p));
  }
  return out;
}

void count_progress(Db& db, StudyProgress& s) {
  std::map<int, SlotProgress*> slot_of;
  {
    Stmt p(db, "SELECT slot, scenario, videos FROM plan_slots ORDER BY slot");
    std::map<std::string, VideoProgress> videos;
    std::vector<std::string> video_order;
    while (p.step()) {
      s.per_slot.push_back({static_cast<int>(p.int64(0)), p.text(1), 0, 0});
      const std::string list = p.text(2);
      for (auto v : split(list, ';')) {
        auto [it, fresh] =
            videos.try_emplace(std::string(v), VideoProgress{std::string(v), p.text(1), 0, 0});
        if (fresh) video_order.push_back(std::string(v));
        ++it->second.planned;
      }
    }
    for (const auto& v : video_order)
      s.per_video.push_back(videos[v]);
  }
  for (auto& sp : s.per_slot)
    slot_of[sp.slot] = &sp;
  std::map<std::string, VideoProgress*> video_of;
  for (auto& v : s.per_video)
    video_of[v.video] = &v;
  std::map<std::string, const ParticipantStatus*> by_assignment;
  for (const auto& p : s.participants) {
    by_assignment[p.assignment_id] = &p;
    auto it = slot_of.find(p.slot);
    if (it == slot_of.end()) continue;
    if (p.status == "completed") ++it->second->completed;
    if (p.status == "running") ++it->second->running;
  }
  Stmt rated(db, R"sql(
SELECT p.assignment_id, p.video FROM positions p WHERE p.video IS NOT NULL AND
  (SELECT count(*) FROM responses r WHERE r.assignment_id = p.assignment_id
     AND r.position = p.position) = 4)sql");
  while (rated.step()) {
    auto who = by_assignment.find(rated.text(0));
    auto v = video_of.find(rated.text(1));
    if (who != by_assignment.end() && v != video_of.end() && who->second->status == "completed")
      ++v->second->rated;
  }
}

}  // namespace

StudyProgress read_progress(const std::filesystem::path& db_path, std::int64_t now_utc) {
  if (!std::filesystem::exists(db_path))
    throw InputError(db_path.string(), 0, "", "no such study database");
  Db db(db_path);
  detail::ensure_study_schema(db);
  {
    detail::Transaction t(db);
    detail::recompute_exclusions(db);
    t.commit();
  }
  StudyProgress s;
  s.participants = read_participants(db, now_utc, stored_timeout(db));
  count_progress(db, s);
  std::vector<double> seconds;
  for (const auto& p : s.participants) {
    if (p.status == "completed") ++s.completed;
    if (p.status == "running") ++s.running;
    if (p.status == "abandoned") ++s.abandoned;
    if (p.status == "flagged") ++s.flagged;
    if (p.status == "incomplete") ++s.incomplete;
    if (p.status == "completed" && p.seconds) seconds.push_back(static_cast<double>(*p.seconds));
  }
  if (!seconds.empty()) {
    std::sort(seconds.begin(), seconds.end());
    const size_t n = seconds.size();
    s.median_seconds = n % 2 ? seconds[n / 2] : (seconds[n / 2 - 1] + seconds[n / 2]) / 2;
  }
  std::map<std::string, ScenarioProgress> scen;
  std::vector<std::string> order;
  for (const auto& sp : s.per_slot) {
    auto [it, fresh] = scen.try_emplace(sp.scenario, ScenarioProgress{sp.scenario, 0, 0, 0});
    if (fresh) order.push_back(sp.scenario);
    ++it->second.slots;
    it->second.completions += sp.completed;
    if (sp.completed > 0) ++it->second.slots_completed;
  }
  for (const auto& o : order)
    s.per_scenario.push_back(scen[o]);
  s.slots = static_cast<int>(s.per_slot.size());
  s.slots_completed = static_cast<int>(std::count_if(
      s.per_slot.begin(), s.per_slot.end(), [](const auto& x) { return x.completed > 0; }));
  return s;
}

std::string format_progress(const StudyProgress& s, bool per_slot) {
  std::ostringstream out;
  out << "slots: " << s.slots_completed << " of " << s.slots << " completed\n";
  out << "participants: " << s.completed << " completed, " << s.running << " running, "
      << s.abandoned << " abandoned, " << s.flagged << " flagged, " << s.incomplete
      << " incomplete\n";
  out << "median time per completed participant: "
      << (s.median_seconds ? format_fixed(*s.median_seconds / 60.0, 1) + " min" : "-") << '\n';
  out << "scenario         slots  completed  completions\n";
  for (const auto& c : s.per_scenario) {
    std::string name = c.scenario;
    name.resize(std::max<size_t>(name.size(), 16), ' ');
    char line[128];
    std::snprintf(line, sizeof line, "%s %6d %10d %12d\n", name.c_str(), c.slots, c.slots_completed,
                  c.completions);
    out << line;
  }
  int below = 0;
  for (const auto& v : s.per_video)
    below += v.rated < v.planned;
  out << "videos: " << s.per_video.size() << ", " << below << " below their planned ratings\n";
  out << "video        scenario         planned  rated\n";
  for (const auto& v : s.per_video) {
    char line[160];
    std::snprintf(line, sizeof line, "%-12s %-16s %7d %6d\n", v.video.c_str(), v.scenario.c_str(),
                  v.planned, v.rated);
    out << line;
  }
  if (per_slot) {
    out << "slot  scenario         completed  running\n";
    for (const auto& sp : s.per_slot) {
      char line[128];
      std::snprintf(line, sizeof line, "%4d  %-16s %9d %8d\n", sp.slot, sp.scenario.c_str(),
                    sp.completed, sp.running);
      out << line;
    }
  }
  return out.str();
}

std::string progress_json(const StudyProgress& s) {
  Json j{{"slots", s.slots},          {"slots_completed", s.slots_completed},
         {"completed", s.completed},  {"running", s.running},
         {"abandoned", s.abandoned},  {"flagged", s.flagged},
         {"incomplete", s.incomplete}};
  j["median_seconds"] = s.median_seconds ? Json(*s.median_seconds) : Json(nullptr);
  for (const auto& c : s.per_scenario)
    j["per_scenario"].push_back({{"scenario", c.scenario},
                                 {"slots", c.slots},
                                 {"slots_completed", c.slots_completed},
                                 {"completions", c.completions}});
  for (const auto& sp : s.per_slot)
    j["per_slot"].push_back({{"slot", sp.slot},
                             {"scenario", sp.scenario},
                             {"completed", sp.completed},
                             {"running", sp.running}});
  for (const auto& v : s.per_video)
    j["per_video"].push_back(
        {{"video", v.video}, {"scenario", v.scenario}, {"planned", v.planned}, {"rated", v.rated}});
  j["participants"] = Json::array();
  for (const auto& p : s.participants) {
    Json x{{"participant", p.participant}, {"platform", p.platform},
           {"study_id", p.study_id},       {"slot", p.slot},
           {"status", p.status},           {"answered", p.answered},
           {"expected", p.expected},       {"reasons", p.reasons}};
    x["seconds"] = p.seconds ? Json(*p.seconds) : Json(nullptr);
    j["participants"].push_back(x);
  }
  return j.dump();
}

std::string progress_html(const StudyProgress& s) {
  std::ostringstream out;
  out << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Study "
         "progress</title></head><body>\n<h1>Study progress</h1>\n<pre>"
      << escape_html(format_progress(s, false)) << "</pre>\n<h2>Participants</h2>\n<table>\n"
      << "<tr><th>participant</th><th>platform</th><th>slot</th><th>status</th><th>answered</th>"
         "<th>minutes</th><th>reasons</th></tr>\n";
  for (const auto& p : s.participants) {
    std::string reasons;
    for (const auto& r : p.reasons)
      reasons += (reasons.empty() ? "" : "; ") + r;
    out << "<tr><td>" << escape_html(p.participant) << "</td><td>" << escape_html(p.platform)
        << "</td><td>" << p.slot << "</td><td>" << escape_html(p.status) << "</td><td>"
        << p.answered << "/" << p.expected << "</td><td>"
        << (p.seconds ? format_fixed(static_cast<double>(*p.seconds) / 60.0, 1) : "-")
        << "</td><td>" << escape_html(reasons) << "</td></tr>\n";
  }
  out << "</table>\n</body></html>\n";
  return out.str();
}

std::string participants_csv(const StudyProgress& s) {
  std::string out =
      "participant,platform,study_id,assignment_id,slot,status,answered,expected,seconds,"
      "reasons\n";
  for (const auto& p : s.participants) {
    std::string reasons;
    for (const auto& r : p.reasons)
      reasons += (reasons.empty() ? "" : "; ") + r;
    out += csv_escape(p.participant) + ',' + csv_escape(p.platform) + ',' + csv_escape(p.study_id) +
           ',' + csv_escape(p.assignment_id) + ',' + std::to_string(p.slot) + ',' + p.status + ',' +
           std::to_string(p.answered) + ',' + std::to_string(p.expected) + ',' +
           (p.seconds ? std::to_string(*p.seconds) : "") + ',' + csv_escape(reasons) + '\n';
  }
  return out;
}

std::string format_participants(const StudyProgress& s) {
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof line, "%-26s %-9s %5s %-10s %8s %7s  %s\n", "participant", "platform",
                "slot", "status", "answered", "minutes", "reasons");
  out << line;
  for (const auto& p : s.participants) {
    std::string reasons;
    for (const auto& r : p.reasons)
      reasons += (reasons.empty() ? "" : "; ") + r;
    const std::string answered = std::to_string(p.answered) + "/" + std::to_string(p.expected);
    const std::string minutes =
        p.seconds ? format_fixed(static_cast<double>(*p.seconds) / 60.0, 1) : "-";
    std::snprintf(line, sizeof line, "%-26s %-9s %5d %-10s %8s %7s  ", p.participant.c_str(),
                  p.platform.c_str(), p.slot, p.status.c_str(), answered.c_str(), minutes.c_str());
    out << line << reasons << '\n';
  }
  return out.str();
}

}  // namespace pdm::study
