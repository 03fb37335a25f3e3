#include "server_store.h"

#include <sys/random.h>

#include <algorithm>

#include "pdm/common/error.h"
#include "pdm/common/text.h"
#include "pdm/study/responses.h"
#include "pdm/study/server.h"
#include "study_db.h"

namespace pdm::study {

std::string make_secret_token() {
  unsigned char bytes[32];
  size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
    if (n <= 0) throw RuntimeError("getrandom failed: cannot make a session token");
    got += static_cast<size_t>(n);
  }
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char b : bytes) {
    out += hex[b >> 4];
    out += hex[b & 15];
  }
  return out;
}

}  // namespace pdm::study

namespace pdm::study::detail {
namespace {

// Server sessions are rows of assignments like imported ones; they hang off this one
// import_files row (kind "server").
constexpr const char* kServerFileMarker = "pdm-study-serve";

std::int64_t server_file_id(Db& db) {
  Stmt get(db, "SELECT id FROM import_files WHERE sha256 = ?1");
  get.bind(1, kServerFileMarker);
  if (get.step()) return get.int64(0);
  Stmt put(db,
           "INSERT INTO import_files (path, sha256, kind, encoding, records, assignments_added, "
           "assignments_already_present) VALUES ('pdm study serve', ?1, 'server', 'utf-8', 0, 0, "
           "0)");
  put.bind(1, kServerFileMarker).run();
  return sqlite3_last_insert_rowid(db.handle());
}

}  // namespace

SessionStore::SessionStore(const std::filesystem::path& db, std::int64_t timeout_s)
    : path_(db), db_(db), timeout_s_(timeout_s) {
  db_.exec("PRAGMA journal_mode = WAL");
  db_.exec("PRAGMA synchronous = FULL");
  ensure_study_schema(db_);
  Transaction t(db_);
  file_id_ = server_file_id(db_);
  Stmt put(db_, "INSERT OR REPLACE INTO meta (key, value) VALUES ('serve_timeout_s', ?1)");
  put.bind(1, std::to_string(timeout_s)).run();
  t.commit();
  Stmt p(db_, "SELECT slot, scenario, videos FROM plan_slots ORDER BY slot");
  while (p.step()) {
    Slot s{p.text(1), {}};
    const std::string list = p.text(2);
    for (auto v : split(list, ';'))
      s.videos.emplace_back(v);
    max_positions_ = std::max(max_positions_, static_cast<int>(s.videos.size()));
    plan_[static_cast<int>(p.int64(0))] = std::move(s);
  }
  if (plan_.empty())
    throw InputError(db.string(), 0, "plan_slots",
                     "the database holds no plan (give --plan, or import with --plan first)");
}

std::optional<SessionStore::Session> SessionStore::find_session(const std::string& where,
                                                                const std::string& a,
                                                                const std::string& b) {
  Stmt s(db_,
         "SELECT s.assignment_id, s.platform, s.participant, ifnull(a.session_id, ''), s.slot, "
         "s.started_utc, s.completed_utc IS NOT NULL FROM sessions s JOIN assignments a USING "
         "(assignment_id) WHERE " +
             where);
  s.bind(1, a);
  if (!b.empty()) s.bind(2, b);
  if (!s.step()) return std::nullopt;
  return Session{s.text(0),  s.text(1),      s.text(2), s.text(3), static_cast<int>(s.int64(4)),
                 s.int64(5), s.int64(6) != 0};
}

SessionView SessionStore::view(const Session& s) {
  SessionView v;
  Stmt tok(db_, "SELECT token FROM sessions WHERE assignment_id = ?1");
  tok.bind(1, s.assignment_id).step();
  v.token = tok.text(0);
  v.platform = s.platform;
  v.slot = s.slot;
  const Slot& slot = plan_.at(s.slot);
  v.scenario = slot.scenario;
  v.videos = slot.videos;
  v.completed = s.completed;
  Stmt answered(db_, "SELECT position FROM positions WHERE assignment_id = ?1 ORDER BY position");
  answered.bind(1, s.assignment_id);
  std::vector<int> done;
  while (answered.step())
    done.push_back(static_cast<int>(answered.int64(0)));
  v.next_position = 1;
  while (std::binary_search(done.begin(), done.end(), v.next_position))
    ++v.next_position;
  return v;
}

// The free slot with the fewest unflagged completions, lowest number first. Free: not held by
// a session that is neither completed nor timed out.
int SessionStore::choose_slot(std::int64_t now) {
  Stmt q(db_, R"sql(
SELECT p.slot FROM plan_slots p
WHERE NOT EXISTS (SELECT 1 FROM sessions s WHERE s.slot = p.slot AND s.completed_utc IS NULL
                  AND s.started_utc > ?1)
ORDER BY (SELECT count(*) FROM assignments a WHERE a.slot = p.slot
            AND a.status IN ('Submitted', 'Approved')
            AND NOT EXISTS (SELECT 1 FROM exclusions e WHERE e.assignment_id = a.assignment_id)),
         p.slot
LIMIT 1)sql");
  q.bind(1, now - timeout_s_);
  if (!q.step()) throw ApiError(503, "every slot is held by a running session; try again later");
  return static_cast<int>(q.int64(0));
}

SessionView SessionStore::start_session(const JoinRequest& r, std::int64_t now) {
  const int slot = choose_slot(now);
  const Slot& plan = plan_.at(slot);
  const std::string assignment_id = "serve:" + r.platform + ":" + r.participant;
  Stmt row(db_, "SELECT count(*) + 1 FROM assignments WHERE file_id = ?1");
  row.bind(1, file_id_).step();
  const std::int64_t next_row = row.int64(0);
  Stmt a(db_,
         "INSERT INTO assignments (assignment_id, file_id, row, line, source, participant, hit_id, "
         "status, slot, scenario, expected_videos, accept_time_utc, study_id, session_id) VALUES "
         "(?1, ?2, ?3, 0, ?4, ?5, ?6, 'InProgress', ?7, ?8, ?9, ?10, ?11, ?12)");
  a.bind(1, assignment_id).bind(2, file_id_).bind(3, next_row).bind(4, r.platform);
  a.bind(5, r.participant).bind(6, r.platform == "mturk" ? r.study_id : "");
  a.bind(7, slot).bind(8, plan.scenario).bind(9, static_cast<int>(plan.videos.size()));
  a.bind(10, now);
  if (r.study_id.empty())
    a.bind_null(11);
  else
    a.bind(11, r.study_id);
  if (r.session_id.empty())
    a.bind_null(12);
  else
    a.bind(12, r.session_id);
  a.run();
  Stmt s(db_,
         "INSERT INTO sessions (assignment_id, token, platform, participant, slot, started_utc, "
         "last_seen_utc) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?6)");
  s.bind(1, assignment_id).bind(2, make_secret_token()).bind(3, r.platform).bind(4, r.participant);
  s.bind(5, slot).bind(6, now).run();
  Stmt count(db_,
             "UPDATE import_files SET records = records + 1, assignments_added = "
             "assignments_added + 1 WHERE id = ?1");
  count.bind(1, file_id_).run();
  return view(Session{assignment_id, r.platform, r.participant, r.session_id, slot, now, false});
}

SessionView SessionStore::join(const JoinRequest& r, std::int64_t now) {
  std::lock_guard lock(mutex_);
  Transaction t(db_);
  const auto existing =
      find_session("s.platform = ?1 AND s.participant = ?2", r.platform, r.participant);
  if (!existing) {
    SessionView v = start_session(r, now);
    t.commit();
    return v;
  }
  bool proven = false;
  if (!r.token.empty()) {
    Stmt tok(db_, "SELECT 1 FROM sessions WHERE assignment_id = ?1 AND token = ?2");
    tok.bind(1, existing->assignment_id).bind(2, r.token);
    proven = tok.step();
  }
  if (!proven && r.platform != "lab" && !r.session_id.empty())
    proven = r.session_id == existing->session_id;
  if (!proven) throw ApiError(409, "this participant already started the study in another browser");
  if (!existing->completed && existing->started <= now - timeout_s_)
    throw ApiError(410, "this session timed out; its slot went to another participant");
  Stmt seen(db_, "UPDATE sessions SET last_seen_utc = ?1 WHERE assignment_id = ?2");
  seen.bind(1, now).bind(2, existing->assignment_id).run();
  SessionView v = view(*existing);
  t.commit();
  return v;
}

const SessionStore::Session SessionStore::require_running(const std::string& token,
                                                          std::int64_t now) {
  const auto s = find_session("s.token = ?1", token);
  if (!s) throw ApiError(401, "unknown session token");
  if (s->completed) throw ApiError(409, "this session is already completed");
  if (s->started <= now - timeout_s_)
    throw ApiError(410, "this session timed out; its slot went to another participant");
  return *s;
}

AnswerResult SessionStore::answer(const AnswerRequest& r, std::int64_t now) {
  std::lock_guard lock(mutex_);
  Transaction t(db_);
  const Session s = require_running(r.token, now);
  const Slot& slot = plan_.at(s.slot);
  if (r.position < 1 || r.position > static_cast<int>(slot.videos.size()))
    throw ApiError(400, "position: expected 1.." + std::to_string(slot.videos.size()));
  if (slot.videos[static_cast<size_t>(r.position - 1)] != r.video)
    throw ApiError(400, "video: position " + std::to_string(r.position) + " of this slot shows " +
                            slot.videos[static_cast<size_t>(r.position - 1)]);
  Stmt old(db_,
           "SELECT plays, plays_ended, time_on_screen_ms, response_time_ms, seeks, duration_ms "
           "FROM positions WHERE assignment_id = ?1 AND position = ?2");
  old.bind(1, s.assignment_id).bind(2, r.position);
  AnswerResult result;
  if (old.step()) {
    const Viewing stored{old.int64(0), old.int64(1), old.int64(2),
                         old.int64(3), old.int64(4), old.int64(5)};
    std::array<int, 4> values{};
    Stmt v(db_, "SELECT item, value FROM responses WHERE assignment_id = ?1 AND position = ?2");
    v.bind(1, s.assignment_id).bind(2, r.position);
    while (v.step())
      for (size_t k = 0; k < kRatingItems.size(); ++k)
        if (v.text(0) == kRatingItems[k]) values[k] = static_cast<int>(v.int64(1));
    if (!(stored == r.viewing) || values != r.values)
      throw ApiError(409, "position " + std::to_string(r.position) +
                              " is already answered with different values");
    result.duplicate = true;
  } else {
    Stmt pos(db_,
             "INSERT INTO positions (assignment_id, position, video, plays, plays_ended, "
             "time_on_screen_ms, response_time_ms, seeks, duration_ms) VALUES "
             "(?1,?2,?3,?4,?5,?6,?7,?8,?9)");
    const Viewing& w = r.viewing;
    pos.bind(1, s.assignment_id).bind(2, r.position).bind(3, r.video).bind(4, w.plays_started);
    pos.bind(5, w.plays_ended).bind(6, w.time_on_screen_ms).bind(7, w.response_time_ms);
    pos.bind(8, w.seeks).bind(9, w.duration_ms).run();
    Stmt resp(db_,
              "INSERT INTO responses (file_id, row, assignment_id, participant, slot, video, "
              "position, item, value) SELECT file_id, row, assignment_id, participant, slot, ?2, "
              "?3, ?4, ?5 FROM assignments WHERE assignment_id = ?1");
    for (size_t k = 0; k < kRatingItems.size(); ++k)
      resp.bind(1, s.assignment_id)
          .bind(2, r.video)
          .bind(3, r.position)
          .bind(4, kRatingItems[k])
          .bind(5, r.values[k])
          .run();
  }
  Stmt seen(db_, "UPDATE sessions SET last_seen_utc = ?1 WHERE assignment_id = ?2");
  seen.bind(1, now).bind(2, s.assignment_id).run();
  result.next_position = view(s).next_position;
  t.commit();
  return result;
}

SessionView SessionStore::complete(const CompleteRequest& r, std::int64_t now) {
  std::lock_guard lock(mutex_);
  Transaction t(db_);
  const auto s = find_session("s.token = ?1", r.token);
  if (!s) throw ApiError(401, "unknown session token");
  if (s->completed) {
    SessionView v = view(*s);
    v.replay = true;
    return v;
  }
  SessionView v = view(*s);
  if (v.next_position <= static_cast<int>(v.videos.size()))
    throw ApiError(409, "position " + std::to_string(v.next_position) + " is not answered yet");
  Stmt a(db_,
         "UPDATE assignments SET status = 'Submitted', submit_time_utc = ?2, work_time_s = ?2 - "
         "accept_time_utc, attention_passed = ?3, attention_response = ?4, age = ?5, gender = ?6 "
         "WHERE assignment_id = ?1");
  a.bind(1, s->assignment_id).bind(2, now).bind(3, r.attention_passed ? 1 : 0);
  a.bind(4, r.attention_response);
  if (r.age)
    a.bind(5, std::to_string(*r.age));
  else
    a.bind(5, "");
  a.bind(6, r.gender).run();
  Stmt done(db_,
            "UPDATE sessions SET completed_utc = ?1, last_seen_utc = ?1 WHERE assignment_id = ?2");
  done.bind(1, now).bind(2, s->assignment_id).run();
  recompute_exclusions(db_);
  t.commit();
  v.completed = true;
  return v;
}

}  // namespace pdm::study::detail
