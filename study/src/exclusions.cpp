// The exclusion flags (table `exclusions`): the import flags, manual exclusions and the viewing
// rules of pdm/study/progress.h, recomputed from the whole database.
#include <toml++/toml.h>

#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/study/progress.h"
#include "study_db.h"

namespace pdm::study {
namespace detail {
namespace {

using Json = nlohmann::json;

Json rules_to_json(const ExclusionRules& r) {
  return Json{{"too_fast_fraction", r.too_fast_fraction},
              {"min_time_on_screen_s", r.min_time_on_screen_s},
              {"max_too_fast_videos", r.max_too_fast_videos},
              {"max_unwatched_videos", r.max_unwatched_videos},
              {"straight_lining", r.straight_lining},
              {"straight_lining_min_videos", r.straight_lining_min_videos}};
}

ExclusionRules rules_from_json(const Json& j) {
  ExclusionRules r;
  r.too_fast_fraction = j.value("too_fast_fraction", r.too_fast_fraction);
  r.min_time_on_screen_s = j.value("min_time_on_screen_s", r.min_time_on_screen_s);
  r.max_too_fast_videos = j.value("max_too_fast_videos", r.max_too_fast_videos);
  r.max_unwatched_videos = j.value("max_unwatched_videos", r.max_unwatched_videos);
  r.straight_lining = j.value("straight_lining", r.straight_lining);
  r.straight_lining_min_videos =
      j.value("straight_lining_min_videos", r.straight_lining_min_videos);
  return r;
}

// What the viewing rules need of one assignment.
struct Viewing {
  int videos = 0, too_fast = 0, unwatched = 0, judged = 0;
  std::map<std::string, int> answer_patterns;  // "v1,v2,v3,v4" -> videos
};

std::map<std::string, Viewing> read_viewing(Db& db, const ExclusionRules& rules) {
  std::map<std::string, Viewing> out;
  Stmt q(db, R"sql(
SELECT p.assignment_id, p.plays_ended, p.time_on_screen_ms, p.duration_ms,
       (SELECT group_concat(value, ',') FROM (SELECT r.value FROM responses r
          WHERE r.assignment_id = p.assignment_id AND r.position = p.position ORDER BY r.item))
FROM positions p WHERE p.video IS NOT NULL ORDER BY p.assignment_id, p.position)sql");
  while (q.step()) {
    Viewing& v = out[q.text(0)];
    ++v.videos;
    if (!q.is_null(4)) ++v.answer_patterns[q.text(4)];
    if (!q.is_null(1) && q.int64(1) == 0) ++v.unwatched;
    if (q.is_null(2)) continue;
    ++v.judged;
    const double shown_s = static_cast<double>(q.int64(2)) / 1000.0;
    const bool known = !q.is_null(3) && q.int64(3) > 0;
    const double needed_s = known
                                ? rules.too_fast_fraction * static_cast<double>(q.int64(3)) / 1000.0
                                : rules.min_time_on_screen_s;
    if (shown_s < needed_s) ++v.too_fast;
  }
  return out;
}

void flag_viewing(const Viewing& v, const ExclusionRules& rules,
                  const std::function<void(const char*, const std::string&)>& flag) {
  if (v.too_fast > rules.max_too_fast_videos)
    flag("too_fast", std::to_string(v.too_fast) + " of " + std::to_string(v.judged) +
                         " videos answered before they could have been watched");
  if (v.unwatched > rules.max_unwatched_videos)
    flag("not_watched", std::to_string(v.unwatched) + " of " + std::to_string(v.videos) +
                            " videos never played to their end");
  if (rules.straight_lining && v.answer_patterns.size() == 1 &&
      v.videos >= rules.straight_lining_min_videos) {
    const std::string& pattern = v.answer_patterns.begin()->first;
    const auto values = split(pattern, ',');
    bool one_value = true;
    for (auto x : values)
      one_value = one_value && x == values.front();
    if (one_value)
      flag("straight_lining",
           "the same answer (" + std::string(values.front()) + ") to every item of every video");
  }
}

}  // namespace

ExclusionRules load_exclusion_rules(Db& db) {
  Stmt s(db, "SELECT value FROM meta WHERE key = 'exclusion_rules'");
  if (!s.step()) return {};
  const Json j = Json::parse(s.text(0), nullptr, false);
  if (!j.is_object())
    throw InputError(db.path(), 0, "meta.exclusion_rules", "expected a JSON object");
  return rules_from_json(j);
}

void store_exclusion_rules(Db& db, const ExclusionRules& rules) {
  Stmt put(db, "INSERT OR REPLACE INTO meta (key, value) VALUES ('exclusion_rules', ?1)");
  put.bind(1, rules_to_json(rules).dump()).run();
}

// Flags: rejected; duplicate_worker (every assignment of a participant after their first, by
// import order); attention_failed; incomplete (fewer fully rated videos than the slot has, or no
// attention answer); excluded (manual); too_fast, not_watched, straight_lining (viewing rules).
void recompute_exclusions(Db& db) {
  const ExclusionRules rules = load_exclusion_rules(db);
  const std::map<std::string, Viewing> viewing = read_viewing(db, rules);
  std::map<std::string, std::string> manual;
  {
    Stmt m(db, "SELECT participant, reason FROM manual_exclusions");
    while (m.step())
      manual[m.text(0)] = m.text(1);
  }
  db.exec("DELETE FROM exclusions");
  Stmt q(db, R"sql(
SELECT a.assignment_id, a.participant, a.status, a.attention_passed, a.expected_videos,
       (SELECT count(*) FROM positions p WHERE p.assignment_id = a.assignment_id
          AND p.video IS NOT NULL AND
          (SELECT count(*) FROM responses r WHERE r.assignment_id = p.assignment_id
             AND r.position = p.position) = 4)
FROM assignments a ORDER BY a.file_id, a.row, a.assignment_id)sql");
  Stmt ins(db, "INSERT INTO exclusions (assignment_id, reason, detail) VALUES (?1, ?2, ?3)");
  std::map<std::string, std::string> first_of;
  while (q.step()) {
    const std::string id = q.text(0), participant = q.text(1), status = q.text(2);
    auto flag = [&](const char* reason, const std::string& detail) {
      ins.bind(1, id).bind(2, reason).bind(3, detail).run();
    };
    if (status == "Rejected") flag("rejected", "AssignmentStatus Rejected");
    auto [it, fresh] = first_of.emplace(participant, id);
    if (!fresh) flag("duplicate_worker", participant + " first seen in " + it->second);
    if (!q.is_null(3) && q.int64(3) == 0) flag("attention_failed", "attention check failed");
    const std::int64_t expected = q.int64(4), complete = q.int64(5);
    if (complete < expected || q.is_null(3))
      flag("incomplete", std::to_string(complete) + " of " + std::to_string(expected) +
                             " videos fully rated" +
                             (q.is_null(3) ? ", attention check not answered" : ""));
    if (auto m = manual.find(participant); m != manual.end()) flag("excluded", m->second);
    if (auto v = viewing.find(id); v != viewing.end()) flag_viewing(v->second, rules, flag);
  }
}

}  // namespace detail

ExclusionRules read_exclusion_rules(const std::filesystem::path& path) {
  const std::string file = path.string();
  toml::table root;
  try {
    root = toml::parse(read_file(path), file);
  } catch (const toml::parse_error& e) {
    throw InputError(file, static_cast<long>(e.source().begin.line), "",
                     std::string(e.description()));
  }
  ExclusionRules r;
  for (const auto& entry : root) {
    // Named references, not a structured binding: the lambdas below capture them.
    const std::string k(entry.first.str());
    const toml::node& node = entry.second;
    const long line = static_cast<long>(node.source().begin.line);
    auto number = [&](double lo, double hi) {
      const auto v = node.value<double>();
      if (!v || !node.is_number() || *v < lo || *v > hi)
        throw InputError(
            file, line, k,
            "expected a number in [" + format_double(lo) + ", " + format_double(hi) + "]");
      return *v;
    };
    auto count = [&] {
      const auto v = node.value<std::int64_t>();
      if (!node.is_integer() || !v || *v < 0 || *v > 1000)
        throw InputError(file, line, k, "expected an integer 0..1000");
      return static_cast<int>(*v);
    };
    if (k == "too_fast_fraction")
      r.too_fast_fraction = number(0, 10);
    else if (k == "min_time_on_screen_s")
      r.min_time_on_screen_s = number(0, 3600);
    else if (k == "max_too_fast_videos")
      r.max_too_fast_videos = count();
    else if (k == "max_unwatched_videos")
      r.max_unwatched_videos = count();
    else if (k == "straight_lining_min_videos")
      r.straight_lining_min_videos = count();
    else if (k == "straight_lining") {
      if (!node.is_boolean()) throw InputError(file, line, k, "expected true or false");
      r.straight_lining = *node.value<bool>();
    } else {
      throw InputError(file, line, k,
                       "unknown key (expected too_fast_fraction, min_time_on_screen_s, "
                       "max_too_fast_videos, max_unwatched_videos, straight_lining, "
                       "straight_lining_min_videos)");
    }
  }
  return r;
}

void set_exclusion_rules(const std::filesystem::path& db_path, const ExclusionRules& rules) {
  detail::Db db(db_path);
  detail::ensure_study_schema(db);
  detail::Transaction t(db);
  detail::store_exclusion_rules(db, rules);
  detail::recompute_exclusions(db);
  t.commit();
}

ExclusionRules stored_exclusion_rules(const std::filesystem::path& db_path) {
  detail::Db db(db_path);
  detail::ensure_study_schema(db);
  return detail::load_exclusion_rules(db);
}

int exclude_participant(const std::filesystem::path& db_path, const std::string& participant,
                        const std::string& reason) {
  if (!std::filesystem::exists(db_path))
    throw InputError(db_path.string(), 0, "", "no such study database");
  detail::Db db(db_path);
  detail::ensure_study_schema(db);
  detail::Transaction t(db);
  detail::Stmt n(db, "SELECT count(*) FROM assignments WHERE participant = ?1");
  n.bind(1, participant);
  n.step();
  const int affected = static_cast<int>(n.int64(0));
  if (affected == 0)
    throw InputError(db_path.string(), 0, "participant",
                     "no assignment of participant \"" + participant + "\" in the database");
  if (reason.empty()) {
    detail::Stmt del(db, "DELETE FROM manual_exclusions WHERE participant = ?1");
    del.bind(1, participant).run();
  } else {
    detail::Stmt put(
        db, "INSERT OR REPLACE INTO manual_exclusions (participant, reason) VALUES (?1, ?2)");
    put.bind(1, participant).bind(2, reason).run();
  }
  detail::recompute_exclusions(db);
  t.commit();
  return affected;
}

}  // namespace pdm::study
