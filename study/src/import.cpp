#include "pdm/study/import.h"

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/sha256.h"
#include "pdm/common/text.h"
#include "pdm/study/manifest.h"
#include "pdm/study/mturk.h"
#include "pdm/study/plan.h"
#include "study_db.h"

namespace pdm::study {
namespace {

using detail::Db;
using detail::Stmt;
using detail::Transaction;

// One parsed record with what an error about it must name.
struct Parsed {
  SlotResponse response;
  long line = 0;  // 0 for JSON
  long row = 0;
  bool json = false;
  size_t record = 0;  // JSON: index in the file's array
  size_t records = 1;

  std::string column(int position, std::string_view field) const {
    if (!json) return "Answer.r" + std::to_string(position) + "_" + std::string(field);
    const auto& r = response.ratings;
    size_t i = 0;
    while (i < r.size() && r[i].position != position)
      ++i;
    return where() + "ratings[" + std::to_string(i) + "]." + std::string(field);
  }
  std::string slot_column() const { return json ? where() + "slot" : "Answer.slot"; }
  std::string where() const { return records > 1 ? "[" + std::to_string(record) + "]." : ""; }
  [[noreturn]] void fail(const std::string& file, const std::string& column,
                         const std::string& message) const {
    throw InputError(file, line, column,
                     message + (json ? " (record " : " (row ") + std::to_string(row) + ")");
  }
};

// What the database knows to check video ids against.
struct Context {
  std::map<std::string, std::string> question_scenario;  // video id -> scenario
  std::map<int, std::vector<std::string>> plan;          // slot -> videos
};

Context load_context(Db& db) {
  Context c;
  Stmt s(db, "SELECT id, scenario FROM stimuli WHERE role = 'question'");
  while (s.step())
    c.question_scenario[s.text(0)] = s.text(1);
  Stmt p(db, "SELECT slot, videos FROM plan_slots");
  while (p.step()) {
    const std::string list = p.text(1);  // split() views into it
    std::vector<std::string> videos;
    for (auto v : split(list, ';'))
      videos.emplace_back(v);
    c.plan[static_cast<int>(p.int64(0))] = std::move(videos);
  }
  return c;
}

void store_manifest(Db& db, const Manifest& m) {
  db.exec("DELETE FROM stimuli");
  Stmt ins(
      db,
      "INSERT INTO stimuli (id, scenario, role, crowd_seed, scenario_sha256, neighbor_dist, "
      "max_neighbors, planning_horizon, radius, pref_speed, x1, x2, x3, x4, x5, video, "
      "video_sha256, ord) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17,?18)");
  int ord = 0;
  for (const auto& e : m.entries) {
    ins.bind(1, e.id).bind(2, e.scenario).bind(3, to_string(e.role));
    ins.bind(4, static_cast<std::int64_t>(e.crowd_seed)).bind(5, e.scenario_sha256);
    for (int k = 0; k < 5; ++k)
      ins.bind(6 + k, e.parameters[static_cast<size_t>(k)]);
    for (int k = 0; k < 5; ++k)
      ins.bind(11 + k, e.x[static_cast<size_t>(k)]);
    ins.bind(16, e.video).bind(17, e.video_sha256).bind(18, ord++);
    ins.run();
  }
}

void store_plan(Db& db, const Plan& plan, const std::string& file) {
  const Context c = load_context(db);
  for (const auto& slot : plan.slots)
    for (const auto& v : slot.videos) {
      if (c.question_scenario.empty()) break;
      auto it = c.question_scenario.find(v);
      if (it == c.question_scenario.end() || it->second != slot.scenario)
        throw InputError(file, 0, "slot " + std::to_string(slot.slot) + " videos",
                         "video " + v + " is not a question video of " + slot.scenario +
                             " in the database's stimulus set");
    }
  db.exec("DELETE FROM plan_slots");
  Stmt ins(db, "INSERT INTO plan_slots (slot, scenario, videos) VALUES (?1, ?2, ?3)");
  for (const auto& slot : plan.slots) {
    std::string videos;
    for (const auto& v : slot.videos)
      videos += (videos.empty() ? "" : ";") + v;
    ins.bind(1, slot.slot).bind(2, slot.scenario).bind(3, videos).run();
  }
}

// A stimulus set or plan stored after the answers: every video already imported is checked
// against it as a new import would be, and each assignment expects its plan slot's videos.
void recheck_imported(Db& db, const Context& c) {
  Stmt q(db, R"sql(
SELECT a.assignment_id, a.slot, a.scenario, p.position, p.video, f.path FROM positions p
JOIN assignments a USING (assignment_id) JOIN import_files f ON f.id = a.file_id
WHERE p.video IS NOT NULL ORDER BY a.file_id, a.row, p.position)sql");
  while (q.step()) {
    const std::string assignment = q.text(0), scenario = q.text(2), video = q.text(4);
    const int slot = q.is_null(1) ? 0 : static_cast<int>(q.int64(1));
    const std::string where = "assignment " + assignment + " position " +
                              std::to_string(q.int64(3)) + " (imported from " + q.text(5) + ")";
    if (!c.question_scenario.empty()) {
      auto it = c.question_scenario.find(video);
      if (it == c.question_scenario.end())
        throw InputError(db.path(), 0, where,
                         "video \"" + video + "\" is not a question video of the stimulus set");
      if (!scenario.empty() && it->second != scenario)
        throw InputError(db.path(), 0, where,
                         "video " + video + " belongs to " + it->second + ", not " + scenario);
    }
    if (c.plan.empty()) continue;
    auto slot_it = c.plan.find(slot);
    if (slot_it == c.plan.end())
      throw InputError(db.path(), 0, where, "slot " + std::to_string(slot) + " is not in the plan");
    const auto& videos = slot_it->second;
    if (std::find(videos.begin(), videos.end(), video) == videos.end())
      throw InputError(db.path(), 0, where,
                       "video \"" + video + "\" is not in plan slot " + std::to_string(slot));
  }
  Stmt expect(db, "UPDATE assignments SET expected_videos = ?1 WHERE slot = ?2");
  for (const auto& [slot, videos] : c.plan)
    expect.bind(1, static_cast<int>(videos.size())).bind(2, slot).run();
}

// Checks video ids and slot against the stimulus set and plan; returns the expected number of
// rated videos for this slot.
int validate(const Context& c, const Parsed& p, const std::string& file) {
  const SlotResponse& r = p.response;
  std::set<std::string> seen;
  const std::vector<std::string>* plan_videos = nullptr;
  if (!c.plan.empty()) {
    auto it = c.plan.find(r.slot);
    if (it == c.plan.end())
      p.fail(file, p.slot_column(),
             r.slot == 0 ? "missing: the plan needs the slot to check the videos"
                         : "slot " + std::to_string(r.slot) + " is not in the plan");
    plan_videos = &it->second;
  }
  for (const auto& a : r.ratings) {
    if (a.video.empty()) continue;
    const std::string col = p.column(a.position, "video");
    if (!seen.insert(a.video).second) p.fail(file, col, "video " + a.video + " rated twice");
    if (!c.question_scenario.empty()) {
      auto it = c.question_scenario.find(a.video);
      if (it == c.question_scenario.end())
        p.fail(file, col,
               "unknown video id \"" + a.video + "\" (not a question video of the stimulus set)");
      if (!r.scenario.empty() && it->second != r.scenario)
        p.fail(file, col, "video " + a.video + " belongs to " + it->second + ", not " + r.scenario);
    }
    if (plan_videos &&
        std::find(plan_videos->begin(), plan_videos->end(), a.video) == plan_videos->end())
      p.fail(file, col, "video \"" + a.video + "\" is not in plan slot " + std::to_string(r.slot));
  }
  if (plan_videos) return static_cast<int>(plan_videos->size());
  if (!r.input_videos.empty()) return static_cast<int>(r.input_videos.size());
  return static_cast<int>(r.ratings.size());
}

std::vector<Parsed> parse_file(std::string_view bytes, const std::string& file, std::string& kind,
                               std::string& encoding) {
  std::string_view head = bytes;
  if (head.starts_with("\xEF\xBB\xBF")) head.remove_prefix(3);
  const auto first = head.find_first_not_of(" \t\r\n");
  std::vector<Parsed> out;
  if (first != std::string_view::npos && (head[first] == '{' || head[first] == '[')) {
    kind = "site-export";
    encoding = "utf-8";
    auto responses = parse_site_export(bytes, file);
    for (size_t i = 0; i < responses.size(); ++i) {
      Parsed p;
      p.response = std::move(responses[i]);
      p.json = true;
      p.record = i;
      p.records = responses.size();
      p.row = static_cast<long>(i) + 1;
      out.push_back(std::move(p));
    }
    return out;
  }
  kind = "mturk-batch-results";
  MturkBatch batch = parse_mturk_batch_results(bytes, file);
  encoding = batch.encoding;
  for (auto& row : batch.rows) {
    Parsed p;
    p.response = std::move(row.response);
    p.line = row.line;
    p.row = row.row;
    out.push_back(std::move(p));
  }
  return out;
}

// The assignments row.
void insert_assignment_row(Db& db, std::int64_t file_id, const Parsed& p, int expected) {
  const SlotResponse& r = p.response;
  Stmt a(db,
         "INSERT INTO assignments (assignment_id, file_id, row, line, source, participant, hit_id, "
         "status, slot, scenario, expected_videos, accept_time_utc, submit_time_utc, work_time_s, "
         "attention_passed, attention_response, age, gender, requester_feedback, study_id, "
         "session_id) VALUES "
         "(?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17,?18,?19,?20,?21)");
  a.bind(1, r.assignment_id).bind(2, file_id).bind(3, static_cast<std::int64_t>(p.row));
  a.bind(4, static_cast<std::int64_t>(p.line)).bind(5, r.source).bind(6, r.participant);
  a.bind(7, r.hit_id).bind(8, r.status);
  if (r.slot > 0)
    a.bind(9, r.slot);
  else
    a.bind_null(9);
  a.bind(10, r.scenario).bind(11, expected).bind(12, r.accept_time_utc_s);
  a.bind(13, r.submit_time_utc_s);
  if (r.work_time_s)
    a.bind(14, static_cast<std::int64_t>(*r.work_time_s));
  else
    a.bind_null(14);
  if (r.attention_passed)
    a.bind(15, *r.attention_passed ? 1 : 0);
  else
    a.bind_null(15);
  a.bind(16, r.attention_response).bind(17, r.age).bind(18, r.gender);
  a.bind(19, r.requester_feedback);
  auto text_or_null = [&](int i, const std::string& v) {
    if (v.empty())
      a.bind_null(i);
    else
      a.bind(i, v);
  };
  text_or_null(20, r.source == "mturk" ? r.hit_id : r.study_id);
  text_or_null(21, r.source == "mturk" ? r.assignment_id : r.session_id);
  a.run();
}

// One positions row per rated position, one responses row per answered item of a shown video.
void insert_ratings(Db& db, std::int64_t file_id, const Parsed& p) {
  const SlotResponse& r = p.response;
  Stmt pos(db,
           "INSERT INTO positions (assignment_id, position, video, plays, plays_ended, "
           "time_on_screen_ms, response_time_ms, seeks, duration_ms) VALUES "
           "(?1,?2,?3,?4,?5,?6,?7,?8,?9)");
  Stmt resp(db,
            "INSERT INTO responses (file_id, row, assignment_id, participant, slot, video, "
            "position, item, value) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9)");
  for (const auto& rating : r.ratings) {
    pos.bind(1, r.assignment_id).bind(2, rating.position);
    if (rating.video.empty())
      pos.bind_null(3);
    else
      pos.bind(3, rating.video);
    const ViewingData& v = rating.viewing;
    pos.bind(4, rating.plays).bind(5, v.plays_ended).bind(6, v.time_on_screen_ms);
    pos.bind(7, v.response_time_ms).bind(8, v.seeks).bind(9, v.duration_ms).run();
    if (rating.video.empty()) continue;
    for (size_t i = 0; i < kRatingItems.size(); ++i) {
      if (!rating.values[i]) continue;
      resp.bind(1, file_id).bind(2, static_cast<std::int64_t>(p.row)).bind(3, r.assignment_id);
      resp.bind(4, r.participant);
      if (r.slot > 0)
        resp.bind(5, r.slot);
      else
        resp.bind_null(5);
      resp.bind(6, rating.video).bind(7, rating.position).bind(8, kRatingItems[i]);
      resp.bind(9, *rating.values[i]).run();
    }
  }
}

void insert_assignment(Db& db, std::int64_t file_id, const Parsed& p, int expected) {
  insert_assignment_row(db, file_id, p, expected);
  insert_ratings(db, file_id, p);
}

// The path recorded in import_files: relative to the database's folder when the file lies under
// it, else the bare file name (the row's sha256 identifies it), so the same run in another
// folder records the same text.
std::string stored_path(const std::filesystem::path& file, const std::filesystem::path& db) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::weakly_canonical(fs::absolute(db)).parent_path();
  const fs::path rel = fs::weakly_canonical(fs::absolute(file)).lexically_relative(folder);
  if (!rel.empty() && *rel.begin() != "..") return rel.generic_string();
  return file.filename().string();
}

void import_one(Db& db, const Context& ctx, const std::filesystem::path& path,
                const std::filesystem::path& db_path, ImportReport& report) {
  const std::string file = path.string();
  const std::string bytes = read_file(path);
  FileImport fi;
  fi.path = file;
  fi.stored_path = stored_path(path, db_path);
  fi.sha256 = sha256_hex(bytes);
  {
    Stmt s(db, "SELECT kind, encoding FROM import_files WHERE sha256 = ?1");
    s.bind(1, fi.sha256);
    if (s.step()) {
      fi.kind = s.text(0);
      fi.encoding = s.text(1);
      fi.already_imported = true;
      report.files.push_back(fi);
      return;
    }
  }
  const std::vector<Parsed> parsed = parse_file(bytes, file, fi.kind, fi.encoding);
  Transaction t(db);
  Stmt f(db,
         "INSERT INTO import_files (path, sha256, kind, encoding, records, assignments_added, "
         "assignments_already_present) VALUES (?1, ?2, ?3, ?4, ?5, 0, 0)");
  f.bind(1, fi.stored_path).bind(2, fi.sha256).bind(3, fi.kind).bind(4, fi.encoding);
  f.bind(5, static_cast<std::int64_t>(parsed.size())).run();
  const std::int64_t file_id = sqlite3_last_insert_rowid(db.handle());
  Stmt exists(db, "SELECT 1 FROM assignments WHERE assignment_id = ?1");
  std::set<std::string> in_file;
  for (const auto& p : parsed) {
    exists.bind(1, p.response.assignment_id);
    const bool present = exists.step();
    exists.reset();
    if (present) {
      ++fi.assignments_already_present;
      continue;
    }
    if (!in_file.insert(p.response.assignment_id).second)
      p.fail(file, p.json ? p.where() + "session_id" : "AssignmentId",
             "assignment " + p.response.assignment_id + " appears twice in this file");
    const int expected = validate(ctx, p, file);
    insert_assignment(db, file_id, p, expected);
    ++fi.assignments_added;
  }
  Stmt u(db,
         "UPDATE import_files SET assignments_added = ?1, assignments_already_present = ?2 WHERE "
         "id = ?3");
  u.bind(1, fi.assignments_added).bind(2, fi.assignments_already_present).bind(3, file_id).run();
  detail::recompute_exclusions(db);
  t.commit();
  report.files.push_back(fi);
}

void fill_summary(Db& db, ImportReport& report) {
  Stmt n(db, "SELECT count(*) FROM assignments");
  n.step();
  report.assignments = static_cast<int>(n.int64(0));
  Stmt inc(db,
           "SELECT count(*) FROM assignments a WHERE NOT EXISTS "
           "(SELECT 1 FROM exclusions e WHERE e.assignment_id = a.assignment_id)");
  inc.step();
  report.included = static_cast<int>(inc.int64(0));
  Stmt ex(db,
          "SELECT e.assignment_id, a.participant, e.reason, e.detail FROM exclusions e JOIN "
          "assignments a USING (assignment_id) ORDER BY a.file_id, a.row, e.reason");
  while (ex.step()) {
    report.exclusions.push_back({ex.text(0), ex.text(1), ex.text(2), ex.text(3)});
    ++report.by_reason[ex.text(2)];
  }
}

}  // namespace

ImportReport import_files(std::span<const std::filesystem::path> files,
                          const ImportOptions& options) {
  Db db(options.db);
  detail::ensure_study_schema(db);
  if (options.set || options.plan) {
    std::optional<Manifest> manifest;
    std::optional<Plan> plan;
    if (options.set) manifest = read_manifest(*options.set);
    if (options.plan) plan = read_plan(*options.plan);
    Transaction t(db);
    if (manifest) store_manifest(db, *manifest);
    if (plan) store_plan(db, *plan, options.plan->string());
    recheck_imported(db, load_context(db));
    detail::recompute_exclusions(db);
    t.commit();
  }
  const Context ctx = load_context(db);
  ImportReport report;
  report.videos_checked = !ctx.question_scenario.empty() || !ctx.plan.empty();
  for (const auto& path : files)
    import_one(db, ctx, path, options.db, report);
  fill_summary(db, report);
  return report;
}

std::string format_import_report(const ImportReport& r, size_t max_flag_rows) {
  std::ostringstream out;
  out << "file                                     kind                 added  present  note\n";
  for (const auto& f : r.files) {
    std::string name = f.path.size() > 40 ? "..." + f.path.substr(f.path.size() - 37) : f.path;
    name.resize(std::max<size_t>(name.size(), 40), ' ');
    std::string kind = f.kind;
    kind.resize(std::max<size_t>(kind.size(), 20), ' ');
    out << name << ' ' << kind << ' '
        << std::string(5 - std::min<size_t>(5, std::to_string(f.assignments_added).size()), ' ')
        << f.assignments_added << "  "
        << std::string(
               7 - std::min<size_t>(7, std::to_string(f.assignments_already_present).size()), ' ')
        << f.assignments_already_present << "  "
        << (f.already_imported ? "already imported (same SHA-256), unchanged" : f.encoding) << '\n';
  }
  out << "assignments in database: " << r.assignments << ", included: " << r.included
      << ", flagged: " << (r.assignments - r.included) << '\n';
  if (!r.videos_checked)
    out << "note: no stimulus set or plan in the database; video ids were not checked (use "
           "--set/--plan)\n";
  if (!r.by_reason.empty()) {
    out << "flags (kept in the database, excluded from labels by default):\n";
    for (const auto& [reason, n] : r.by_reason)
      out << "  " << reason << ": " << n << '\n';
    out << "assignment                 participant        reason             detail\n";
    size_t shown = 0;
    for (const auto& e : r.exclusions) {
      if (shown++ == max_flag_rows) {
        out << "  ... and " << (r.exclusions.size() - max_flag_rows)
            << " more (table exclusions)\n";
        break;
      }
      auto pad = [](std::string s, size_t w) {
        s.resize(std::max(s.size(), w), ' ');
        return s;
      };
      out << pad(e.assignment_id, 26) << ' ' << pad(e.participant, 18) << ' ' << pad(e.reason, 18)
          << ' ' << e.detail << '\n';
    }
  }
  return out.str();
}

}  // namespace pdm::study
