// The study server's request handler, called without sockets: sessions, slots, storage,
// idempotency, timeouts, hostile requests, security headers and the admin page.
#include <gtest/gtest.h>

#include <atomic>
#include <set>

#include "pdm/common/csv.h"
#include "pdm/common/error.h"
#include "pdm/study/labels.h"
#include "pdm/study/progress.h"
#include "server_fixtures.h"

namespace pdm::study {
namespace {

namespace fs = std::filesystem;
using test::answer_body;
using test::complete_body;
using test::count;
using test::get;
using test::Json;
using test::post;
using test::prolific_join;

struct Clock {
  std::shared_ptr<std::atomic<std::int64_t>> t = std::make_shared<std::atomic<std::int64_t>>(1000);
  std::function<std::int64_t()> fn() const {
    auto p = t;
    return [p] { return p->load(); };
  }
};

Json body_of(const HttpResponse& r) {
  return Json::parse(r.body);
}

std::string header(const HttpResponse& r, const std::string& name) {
  for (const auto& [k, v] : r.headers)
    if (k == name) return v;
  return "";
}

// Goes through a whole session: join, every answer, completion. Returns the join reply.
Json run_session(StudyService& s, const test::ServerStudy& st, const Json& join) {
  const HttpResponse j = s.handle(post("/api/session", join));
  EXPECT_EQ(j.status, 200) << j.body;
  const Json session = body_of(j);
  const std::string token = session["token"];
  const int slot = session["slot"];
  for (int pos = 1; pos <= 6; ++pos) {
    const HttpResponse a =
        s.handle(post("/api/answer", answer_body(token, pos, st.video(slot, pos))));
    EXPECT_EQ(a.status, 200) << a.body;
  }
  const HttpResponse c = s.handle(post("/api/complete", complete_body(token)));
  EXPECT_EQ(c.status, 200) << c.body;
  return session;
}

TEST(StudyService, ProlificParticipantGoesThroughASession) {
  test::ServerStudy st;
  StudyService s(st.options());
  const HttpResponse cfg = s.handle(get("/api/config"));
  ASSERT_EQ(cfg.status, 200);
  EXPECT_EQ(body_of(cfg)["server"], true);
  EXPECT_EQ(cfg.body.find("C0DE42"), std::string::npos);  // the code is never public

  const HttpResponse j = s.handle(post("/api/session", prolific_join(1)));
  ASSERT_EQ(j.status, 200) << j.body;
  const Json session = body_of(j);
  EXPECT_EQ(session["slot"], 1);
  EXPECT_EQ(session["next_position"], 1);
  ASSERT_EQ(session["trials"].size(), 6u);
  for (int pos = 1; pos <= 6; ++pos)
    EXPECT_EQ(session["trials"][static_cast<size_t>(pos - 1)]["video"], st.video(1, pos));
  EXPECT_EQ(session["token"].get<std::string>().size(), 64u);

  const std::string token = session["token"];
  for (int pos = 1; pos <= 6; ++pos) {
    const HttpResponse a = s.handle(post("/api/answer", answer_body(token, pos, st.video(1, pos))));
    ASSERT_EQ(a.status, 200) << a.body;
    EXPECT_EQ(body_of(a)["duplicate"], false);
    EXPECT_EQ(body_of(a)["next_position"], pos + 1);
    // Stored as it arrives: one transaction per submission.
    EXPECT_EQ(count(st.db, "SELECT count(*) FROM responses"), 4 * pos);
  }
  const HttpResponse c = s.handle(post("/api/complete", complete_body(token)));
  ASSERT_EQ(c.status, 200) << c.body;
  EXPECT_EQ(body_of(c)["redirect"], "https://app.prolific.com/submissions/complete?cc=C0DE42");

  EXPECT_EQ(test::query(st.db,
                        "SELECT source, participant, study_id, session_id, slot, status, "
                        "attention_passed, gender FROM assignments"),
            std::vector<std::string>{"prolific|" + test::hex24(1, 'a') + "|" + test::hex24(1, 'b') +
                                     "|" + test::hex24(1, 'c') + "|1|Submitted|1|female"});
  EXPECT_EQ(test::query(st.db,
                        "SELECT plays, plays_ended, time_on_screen_ms, response_time_ms, seeks, "
                        "duration_ms FROM positions WHERE position = 2"),
            std::vector<std::string>{"0|1|21000|5200|0|13700"});
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM exclusions"), 0);
}

TEST(StudyService, ReloadResumesTheSameSlotAndPosition) {
  test::ServerStudy st;
  StudyService s(st.options());
  const Json first = body_of(s.handle(post("/api/session", prolific_join(1))));
  const std::string token = first["token"];
  for (int pos = 1; pos <= 2; ++pos)
    ASSERT_EQ(s.handle(post("/api/answer", answer_body(token, pos, st.video(1, pos)))).status, 200);
  s.handle(post("/api/session", prolific_join(2)));  // someone else in between

  Json with_token = prolific_join(1);
  with_token["token"] = token;
  const Json again = body_of(s.handle(post("/api/session", with_token)));
  EXPECT_EQ(again["token"], token);
  EXPECT_EQ(again["slot"], 1);
  EXPECT_EQ(again["next_position"], 3);
  // Prolific's SESSION_ID in the address proves the participant without the browser's token.
  const Json by_session = body_of(s.handle(post("/api/session", prolific_join(1))));
  EXPECT_EQ(by_session["token"], token);
  EXPECT_EQ(by_session["next_position"], 3);
  // Another SESSION_ID and no token: someone else using this participant's id.
  Json other = prolific_join(1);
  other["session_id"] = test::hex24(99, 'c');
  EXPECT_EQ(s.handle(post("/api/session", other)).status, 409);
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM sessions"), 2);
}

TEST(StudyService, TimedOutSlotReturnsToThePoolAndFewestCompletionsGoFirst) {
  test::ServerStudy st(3, 6);
  Clock clock;
  ServiceOptions o = st.options();
  o.now_utc = clock.fn();
  o.timeout_s = 60;
  StudyService s(o);
  const Json a = run_session(s, st, prolific_join(1));  // completes slot 1
  EXPECT_EQ(a["slot"], 1);
  const Json b = body_of(s.handle(post("/api/session", prolific_join(2))));
  EXPECT_EQ(b["slot"], 2);
  ASSERT_EQ(s.handle(post("/api/answer", answer_body(b["token"], 1, st.video(2, 1)))).status, 200);
  const Json c = body_of(s.handle(post("/api/session", prolific_join(3))));
  EXPECT_EQ(c["slot"], 3);
  // Every slot held or done: slot 1 (completed once) is the least-complete free one.
  const Json d = body_of(s.handle(post("/api/session", prolific_join(4))));
  EXPECT_EQ(d["slot"], 1);
  // Participant 2 abandons: after the timeout their slot goes to the next arrival.
  *clock.t += 61;
  const Json e = body_of(s.handle(post("/api/session", prolific_join(5))));
  EXPECT_EQ(e["slot"], 2);
  Json back = prolific_join(2);
  back["token"] = b["token"];
  EXPECT_EQ(s.handle(post("/api/session", back)).status, 410);
  EXPECT_EQ(s.handle(post("/api/answer", answer_body(b["token"], 2, st.video(2, 2)))).status, 410);
  const StudyProgress p = read_progress(st.db, clock.t->load());
  EXPECT_EQ(p.completed, 1);
  EXPECT_EQ(p.abandoned, 3);  // 2, 3 and 4 started more than 60 s ago, 5 is running
  EXPECT_EQ(p.running, 1);
}

TEST(StudyService, RetriesAreIdempotentAndChangesRefused) {
  test::ServerStudy st;
  StudyService s(st.options());
  const std::string token = body_of(s.handle(post("/api/session", prolific_join(1))))["token"];
  const Json answer = answer_body(token, 1, st.video(1, 1));
  ASSERT_EQ(s.handle(post("/api/answer", answer)).status, 200);
  const HttpResponse retry = s.handle(post("/api/answer", answer));
  ASSERT_EQ(retry.status, 200);
  EXPECT_EQ(body_of(retry)["duplicate"], true);
  Json changed = answer;
  changed["answers"]["dominant"] = 1 + changed["answers"]["dominant"].get<int>() % 5;
  EXPECT_EQ(s.handle(post("/api/answer", changed)).status, 409);
  changed = answer;
  changed["viewing"]["seeks"] = 3;
  EXPECT_EQ(s.handle(post("/api/answer", changed)).status, 409);
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM responses"), 4);
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM positions"), 1);
  // Completion before every position is answered.
  EXPECT_EQ(s.handle(post("/api/complete", complete_body(token))).status, 409);
}

// Each hostile request gets a 4xx and leaves every table as it was.
TEST(StudyService, HostileRequestsAreRefusedAndStoreNothing) {
  test::ServerStudy st;
  StudyService s(st.options());
  const Json done = run_session(s, st, prolific_join(1));
  const std::string token_a = done["token"];
  const Json b = body_of(s.handle(post("/api/session", prolific_join(2))));
  const std::string token_b = b["token"];
  const int slot_b = b["slot"];
  auto snapshot = [&] {
    std::vector<std::string> all;
    for (const char* t : {"assignments", "positions", "responses", "sessions", "exclusions",
                          "manual_exclusions", "import_files", "plan_slots", "stimuli"})
      for (const auto& row : test::query(st.db, std::string("SELECT * FROM ") + t))
        all.push_back(std::string(t) + ":" + row);
    return all;
  };
  const auto before = snapshot();

  const std::string sql = "x'); DROP TABLE responses; --";
  std::vector<std::pair<std::string, HttpRequest>> hostile;
  for (const char* path : {"/../outside.txt", "/media/../../outside.txt", "/./index.html/..",
                           "/.hidden/secret.txt", "//etc/passwd", "/media/%2e%2e/outside.txt",
                           "/index.html%00.mp4", "/etc/passwd", "/media/", "/media"})
    hostile.push_back({std::string("GET ") + path, get(path)});
  auto with = [](HttpRequest r, const std::string& method) {
    r.method = method;
    return r;
  };
  hostile.push_back({"POST to a static file", with(get("/index.html"), "POST")});
  hostile.push_back(
      {"DELETE /api/session", with(post("/api/session", prolific_join(3)), "DELETE")});
  hostile.push_back({"GET /api/answer", get("/api/answer")});
  hostile.push_back({"unknown api", post("/api/export", Json{{"token", token_a}})});
  hostile.push_back({"unknown admin page", get("/admin/../api/config")});
  HttpRequest big = post("/api/session", prolific_join(3));
  big.body = std::string(20000, ' ') + big.body;
  hostile.push_back({"oversized body", big});
  HttpRequest text = post("/api/session", prolific_join(3));
  text.headers["content-type"] = "text/plain";
  hostile.push_back({"not JSON content type", text});
  for (const char* malformed :
       {"", "{", "[]", "null", "\"x\"", "{\"platform\": \"prolific\",}", "{\"a\":1}{\"b\":2}",
        "\xff\xfe{}",
        "{\"platform\": [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]}"}) {
    HttpRequest r = post("/api/session", Json::object());
    r.body = malformed;
    hostile.push_back({std::string("malformed ") + malformed, r});
  }
  // SQL metacharacters (and wrong formats) in every field of every endpoint.
  for (const char* key : {"platform", "participant_id", "study_id", "session_id", "token"}) {
    Json j = prolific_join(3);
    j[key] = sql;
    hostile.push_back({std::string("session.") + key, post("/api/session", j)});
  }
  Json lab{{"platform", "lab"}, {"participant_id", "LAB' OR '1'='1"}};
  hostile.push_back({"lab id with SQL", post("/api/session", lab)});
  Json mturk{{"platform", "mturk"}, {"participant_id", "A1B2"}, {"session_id", "3ABCDEFGHIJ"}};
  hostile.push_back({"short MTurk worker id", post("/api/session", mturk)});
  Json unknown = prolific_join(3);
  unknown["admin"] = true;
  hostile.push_back({"unknown session field", post("/api/session", unknown)});
  const Json good = answer_body(token_b, 1, st.video(slot_b, 1));
  auto answer_with = [&](const std::string& what, const std::function<void(Json&)>& edit) {
    Json j = good;
    edit(j);
    hostile.push_back({"answer " + what, post("/api/answer", j)});
  };
  answer_with("token SQL", [&](Json& j) { j["token"] = sql; });
  answer_with("token unknown", [&](Json& j) { j["token"] = std::string(64, 'f'); });
  answer_with("token missing", [&](Json& j) { j.erase("token"); });
  answer_with("video SQL", [&](Json& j) { j["video"] = sql; });
  answer_with("video of another position", [&](Json& j) { j["video"] = st.video(slot_b, 2); });
  answer_with("position SQL", [&](Json& j) { j["position"] = sql; });
  answer_with("position 0", [&](Json& j) { j["position"] = 0; });
  answer_with("position 7", [&](Json& j) { j["position"] = 7; });
  answer_with("position huge", [&](Json& j) { j["position"] = 1e300; });
  answer_with("position 2^64", [&](Json& j) { j["position"] = 18446744073709551615ull; });
  answer_with("answer 6", [&](Json& j) { j["answers"]["dominant"] = 6; });
  answer_with("answer 0", [&](Json& j) { j["answers"]["dominant"] = 0; });
  answer_with("answer 2.5", [&](Json& j) { j["answers"]["dominant"] = 2.5; });
  answer_with("answer SQL", [&](Json& j) { j["answers"]["dominant"] = sql; });
  answer_with("answer missing", [&](Json& j) { j["answers"].erase("confident"); });
  answer_with("answer extra item", [&](Json& j) { j["answers"]["friendly"] = 3; });
  answer_with("viewing negative", [&](Json& j) { j["viewing"]["seeks"] = -1; });
  answer_with("viewing too long", [&](Json& j) { j["viewing"]["time_on_screen_ms"] = 1e12; });
  answer_with("viewing SQL", [&](Json& j) { j["viewing"]["plays_ended"] = sql; });
  answer_with("viewing missing", [&](Json& j) { j.erase("viewing"); });
  answer_with("another participant's token, done", [&](Json& j) { j["token"] = token_a; });
  // Someone else claiming participant 2 (no token; or a wrong token).
  Json claim = prolific_join(2);
  claim["session_id"] = test::hex24(77, 'c');
  hostile.push_back({"another participant's id", post("/api/session", claim)});
  claim["token"] = std::string(64, '0');
  hostile.push_back({"another participant's id, wrong token", post("/api/session", claim)});
  // Completion: replayed, early, hostile fields.
  hostile.push_back({"replayed completion", post("/api/complete", complete_body(token_a))});
  hostile.push_back(
      {"completion before the answers", post("/api/complete", complete_body(token_b))});
  Json bad_complete = complete_body(token_b);
  bad_complete["attention"]["passed"] = sql;
  hostile.push_back({"completion attention SQL type", post("/api/complete", bad_complete)});
  bad_complete = complete_body(token_b);
  bad_complete["demographics"]["age"] = 7;
  hostile.push_back({"completion age 7", post("/api/complete", bad_complete)});
  bad_complete = complete_body(token_b);
  bad_complete["demographics"]["gender"] = std::string(500, 'x');
  hostile.push_back({"completion gender too long", post("/api/complete", bad_complete)});
  // Admin: missing, wrong, not Bearer.
  hostile.push_back({"admin without token", get("/admin/status")});
  HttpRequest wrong = get("/admin/status.json");
  wrong.headers["authorization"] = "Bearer wrong-token";
  hostile.push_back({"admin wrong token", wrong});
  wrong.headers["authorization"] = "Bearer admin-token-for-tests-012345678";  // one char short
  hostile.push_back({"admin token prefix", wrong});
  wrong.headers["authorization"] = "Basic admin-token-for-tests-0123456789";
  hostile.push_back({"admin basic auth", wrong});

  for (const auto& [what, request] : hostile) {
    const HttpResponse r = s.handle(request);
    EXPECT_GE(r.status, 400) << what << ": " << r.body;
    EXPECT_LT(r.status, 500) << what << ": " << r.body;
    EXPECT_TRUE(r.file.empty()) << what << " served " << r.file;
    if (r.file.empty()) {
      EXPECT_TRUE(body_of(r).contains("error")) << what;
    }
  }
  EXPECT_EQ(snapshot(), before);
  EXPECT_GE(hostile.size(), 60u);
}

TEST(StudyService, ReplayedCompletionKeepsTheFirstAndStillRedirects) {
  test::ServerStudy st;
  StudyService s(st.options());
  const std::string token = run_session(s, st, prolific_join(1))["token"];
  const auto before = test::query(st.db, "SELECT * FROM assignments");
  Json other = complete_body(token);
  other["demographics"]["gender"] = "male";
  const HttpResponse r = s.handle(post("/api/complete", other));
  EXPECT_EQ(r.status, 409);
  EXPECT_EQ(body_of(r)["redirect"], "https://app.prolific.com/submissions/complete?cc=C0DE42");
  EXPECT_EQ(test::query(st.db, "SELECT * FROM assignments"), before);
  // A reload after finishing gets the redirect too, and no trials.
  const Json again = body_of(s.handle(post("/api/session", prolific_join(1))));
  EXPECT_EQ(again["completed"], true);
  EXPECT_EQ(again["trials"].size(), 0u);
  EXPECT_EQ(again["redirect"], "https://app.prolific.com/submissions/complete?cc=C0DE42");
}

TEST(StudyService, FreeTextIsStoredVerbatimThroughBoundParameters) {
  test::ServerStudy st;
  StudyService s(st.options());
  const std::string sql = "'); DELETE FROM responses; --";
  const Json j =
      body_of(s.handle(post("/api/session", {{"platform", "lab"}, {"participant_id", "LAB-07"}})));
  const std::string token = j["token"];
  for (int pos = 1; pos <= 6; ++pos)
    ASSERT_EQ(
        s.handle(post("/api/answer", answer_body(token, pos, st.video(j["slot"], pos)))).status,
        200);
  Json c = complete_body(token);
  c["attention"]["response"] = sql;
  c["demographics"]["gender"] = "=HYPERLINK(\"http://x\",\"y\")";
  const HttpResponse r = s.handle(post("/api/complete", c));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body_of(r)["redirect"], nullptr);  // lab: a thank-you page, never raw data
  EXPECT_EQ(test::query(st.db, "SELECT attention_response FROM assignments"),
            std::vector<std::string>{sql});
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM responses"), 24);
}

TEST(StudyService, SecurityHeadersAndStaticFilesOnlyFromTheSite) {
  test::ServerStudy st;
  StudyService s(st.options());
  for (const char* path :
       {"/", "/index.html", "/study.js", "/media/PT-01.mp4", "/nope", "/api/config"}) {
    const HttpResponse r = s.handle(get(path));
    EXPECT_EQ(header(r, "X-Content-Type-Options"), "nosniff") << path;
    EXPECT_NE(header(r, "Content-Security-Policy").find("default-src 'self'"), std::string::npos);
    EXPECT_NE(header(r, "Content-Security-Policy")
                  .find("frame-ancestors 'self' https://worker.mturk.com"),
              std::string::npos);
    EXPECT_EQ(header(r, "Referrer-Policy"), "no-referrer");
  }
  EXPECT_EQ(s.handle(get("/")).file, fs::canonical(st.site / "index.html"));
  EXPECT_EQ(s.handle(get("/media/PT-01.mp4")).content_type, "video/mp4");
  EXPECT_EQ(s.handle(get("/study.js")).content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(header(s.handle(get("/api/config")), "Cache-Control"), "no-store");
  // A file added after start is not served (the list is made once).
  write_file_atomic(st.site / "late.txt", "late\n");
  EXPECT_EQ(s.handle(get("/late.txt")).status, 404);
}

TEST(StudyService, ParticipantIdFormats) {
  EXPECT_EQ(check_participant_id("prolific", "5f1a2b3c4d5e6f7a8b9c0d1e"), "");
  EXPECT_NE(check_participant_id("prolific", "5f1a2b3c4d5e6f7a8b9c0d1"), "");   // 23
  EXPECT_NE(check_participant_id("prolific", "5f1a2b3c4d5e6f7a8b9c0d1g"), "");  // not hex
  EXPECT_EQ(check_participant_id("mturk", "A1B2C3D4E5F6G7"), "");
  EXPECT_EQ(check_participant_id("mturk", "A2ABCDEFGHIJ"), "");  // 12 characters
  EXPECT_NE(check_participant_id("mturk", "B1B2C3D4E5F6G7"), "");
  EXPECT_NE(check_participant_id("mturk", "A1b2c3d4e5f6g7"), "");
  EXPECT_NE(check_participant_id("mturk", "A12345"), "");
  EXPECT_EQ(check_participant_id("lab", "LAB-07"), "");
  EXPECT_NE(check_participant_id("lab", "=HYPERLINK(\"http://x\",\"y\")"), "");
  EXPECT_NE(check_participant_id("lab", "-lab"), "");
  EXPECT_NE(check_participant_id("lab", "a b"), "");
  EXPECT_NE(check_participant_id("lab", ""), "");
  EXPECT_EQ(check_participant_id("lab", "p.07@site", "[a-z0-9.@]+"), "");
  EXPECT_NE(check_participant_id("lab", "P07", "[a-z0-9.@]+"), "");
  EXPECT_NE(check_participant_id("panel", "x"), "");
}

TEST(StudyService, RateLimitAnswers429) {
  test::ServerStudy st;
  ServiceOptions o = st.options();
  o.rate_limit_per_minute = 60;  // bursts of 10
  StudyService s(o);
  int limited = 0;
  for (int i = 0; i < 30; ++i) {
    const HttpResponse r = s.handle(get("/api/config"));
    if (r.status == 429) {
      ++limited;
      EXPECT_FALSE(header(r, "Retry-After").empty());
    }
  }
  EXPECT_EQ(limited, 20);
  HttpRequest other = get("/api/config");
  other.client = "10.0.0.2";  // another address has its own budget
  EXPECT_EQ(s.handle(other).status, 200);
  EXPECT_EQ(s.handle(get("/index.html")).status, 200);  // static files are not limited
}

TEST(StudyService, AdminPageNeedsItsTokenAndCounts) {
  test::ServerStudy st;
  StudyService s(st.options());
  run_session(s, st, prolific_join(1));
  s.handle(post("/api/session", prolific_join(2)));
  HttpRequest r = get("/admin/status.json");
  r.headers["authorization"] = "Bearer admin-token-for-tests-0123456789";
  const HttpResponse a = s.handle(r);
  ASSERT_EQ(a.status, 200) << a.body;
  const Json j = body_of(a);
  EXPECT_EQ(j["slots"], 8);
  EXPECT_EQ(j["completed"], 1);
  EXPECT_EQ(j["running"], 1);
  EXPECT_EQ(j["slots_completed"], 1);
  EXPECT_EQ(j["participants"].size(), 2u);
  int rated = 0;
  for (const auto& v : j["per_video"])
    rated += v["rated"].get<int>();
  EXPECT_EQ(rated, 6);
  r.path = "/admin/status";
  const HttpResponse html = s.handle(r);
  EXPECT_EQ(html.status, 200);
  EXPECT_NE(html.body.find(test::hex24(1, 'a')), std::string::npos);
}

TEST(StudyService, RefusesADatabaseWithoutAPlan) {
  const fs::path dir = pdm::testing::temp_dir();
  ServiceOptions o;
  o.db = dir / "empty.db";
  EXPECT_THROW(StudyService{o}, InputError);
}

}  // namespace
}  // namespace pdm::study
