// `pdm study serve` as a real process on 127.0.0.1: a 400-participant load, SIGKILL during
// concurrent submissions, hostile requests over raw sockets, and the CLI verbs around it.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <mutex>
#include <random>
#include <set>

#include "pdm/common/text.h"
#include "server_process.h"

namespace pdm::study {
namespace {

namespace fs = std::filesystem;
using test::answer_body;
using test::complete_body;
using test::count;
using test::Json;
using test::prolific_join;
using Clock = std::chrono::steady_clock;

// The JSON member's copy can throw; a test that fails that way fails loudly, as it should.
struct Reply {  // NOLINT(bugprone-exception-escape)
  int status = -1;
  Json body;
  double ms = 0;
};

Reply post_json(httplib::Client& c, const std::string& path, const Json& body) {
  const auto t0 = Clock::now();
  auto res = c.Post(path.c_str(), body.dump(), "application/json");
  Reply r;
  r.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  if (!res) return r;
  r.status = res->status;
  r.body = Json::parse(res->body, nullptr, false);
  return r;
}

// Acceptance (issue 17): 400 participants' sessions (join, 6 answers, completion) over less
// than 2 minutes: no errors, no lost or duplicated answer, p99 latency <= 200 ms, server peak
// RSS <= 100 MiB. Arrivals are spread over 45 s with 150 ms between a participant's requests.
TEST(StudyServerProcess, FourHundredParticipantsUnderLoad) {
  constexpr int kParticipants = 400, kWorkers = 40;
  test::ServerStudy st(kParticipants, 6);
  test::ServerProcess server(st, {"--rate-limit", "0"});
  ASSERT_GT(server.port(), 0);
  std::atomic<int> next{0}, errors{0};
  std::mutex m;
  std::vector<double> latencies;
  std::map<std::string, std::set<std::string>> sent;  // participant -> "pos:item=value"
  const auto start = Clock::now();
  auto worker = [&] {
    httplib::Client c = server.client();
    c.set_keep_alive(true);
    std::vector<double> mine;
    for (int i; (i = next++) < kParticipants;) {
      std::this_thread::sleep_until(start + std::chrono::milliseconds(i * 45000 / kParticipants));
      const Json join = prolific_join(i + 1);
      const Reply j = post_json(c, "/api/session", join);
      mine.push_back(j.ms);
      if (j.status != 200) {
        if (errors++ < 5)
          std::printf("join %d: status %d %s\n", i, j.status, j.body.dump().c_str());
        continue;
      }
      const std::string token = j.body["token"];
      const int slot = j.body["slot"];
      std::set<std::string> answers;
      for (int pos = 1; pos <= 6; ++pos) {
        std::this_thread::sleep_for(std::chrono::milliseconds(150));
        const Json a = answer_body(token, pos, st.video(slot, pos), i);
        const Reply r = post_json(c, "/api/answer", a);
        mine.push_back(r.ms);
        if (r.status != 200 || r.body["duplicate"] != false) ++errors;
        for (const auto& [item, value] : a["answers"].items())
          answers.insert(std::to_string(pos) + ":" + item + "=" + std::to_string(value.get<int>()));
      }
      const Reply done = post_json(c, "/api/complete", complete_body(token));
      mine.push_back(done.ms);
      if (done.status != 200) ++errors;
      std::lock_guard lock(m);
      sent[join["participant_id"]] = std::move(answers);
    }
    std::lock_guard lock(m);
    latencies.insert(latencies.end(), mine.begin(), mine.end());
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < kWorkers; ++w)
    pool.emplace_back(worker);
  for (auto& t : pool)
    t.join();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const long rss_kib = server.status_kib("VmHWM"), anon_kib = server.status_kib("RssAnon");
  EXPECT_EQ(server.stop(), 0);

  EXPECT_EQ(errors.load(), 0);
  EXPECT_LE(seconds, 120.0);
  std::sort(latencies.begin(), latencies.end());
  ASSERT_EQ(latencies.size(), static_cast<size_t>(kParticipants * 8));
  const double p99 = latencies[latencies.size() * 99 / 100];
  EXPECT_LE(p99, 200.0) << "p99 request latency";
  EXPECT_GT(rss_kib, 0);
  EXPECT_LE(rss_kib, 100 * 1024) << "server peak RSS";
  std::printf(
      "load: %d participants in %.1f s, p50 %.1f ms, p99 %.1f ms, max %.1f ms, peak RSS "
      "%.1f MiB (shared libraries included; the process's own memory at the end %.1f MiB)\n",
      kParticipants, seconds, latencies[latencies.size() / 2], p99, latencies.back(),
      rss_kib / 1024.0, anon_kib / 1024.0);

  // Every answer exactly once, with the values sent.
  std::map<std::string, std::set<std::string>> stored;
  for (const auto& row :
       test::query(st.db, "SELECT participant, position, item, value FROM responses")) {
    const auto f = split(row, '|');
    stored[std::string(f[0])].insert(std::string(f[1]) + ":" + std::string(f[2]) + "=" +
                                     std::string(f[3]));
  }
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM responses"), kParticipants * 24);
  EXPECT_EQ(stored, sent);
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM sessions WHERE completed_utc IS NOT NULL"),
            kParticipants);
  EXPECT_EQ(count(st.db, "SELECT count(DISTINCT slot) FROM sessions"), kParticipants);
}

// Acceptance (issue 17): SIGKILL during 50 concurrent submissions, 10 times. Every submission
// answered with success is in the database exactly once; the server restarts on the same
// database without repair, and the unacknowledged submissions can be sent again.
TEST(StudyServerProcess, SigkillDuringConcurrentSubmissions) {
  constexpr int kRounds = 10, kClients = 50;
  test::ServerStudy st(kRounds * kClients + 10, 6);
  test::ServerProcess server(st, {"--rate-limit", "0"});
  std::mt19937 rng(17);
  for (int round = 0; round < kRounds; ++round) {
    // 50 participants join, then all submit their six answers at once.
    std::vector<Json> sessions;
    {
      httplib::Client c = server.client();
      for (int k = 0; k < kClients; ++k) {
        const Reply j = post_json(c, "/api/session", prolific_join(round * kClients + k + 1));
        ASSERT_EQ(j.status, 200) << "round " << round;
        sessions.push_back(j.body);
      }
    }
    std::mutex m;
    std::vector<std::pair<std::string, int>> acknowledged;  // (token, position)
    std::atomic<bool> go{false};
    std::vector<std::thread> clients;
    for (int k = 0; k < kClients; ++k)
      clients.emplace_back([&, k] {
        httplib::Client c = server.client();
        while (!go)
          std::this_thread::yield();
        const Json& s = sessions[static_cast<size_t>(k)];
        for (int pos = 1; pos <= 6; ++pos) {
          const Reply r =
              post_json(c, "/api/answer", answer_body(s["token"], pos, st.video(s["slot"], pos)));
          if (r.status == 200 && r.body["stored"] == true) {
            std::lock_guard lock(m);
            acknowledged.emplace_back(s["token"], pos);
          } else if (r.status == -1) {
            return;  // the server is gone
          }
        }
      });
    go = true;
    std::this_thread::sleep_for(
        std::chrono::milliseconds(std::uniform_int_distribution(20, 250)(rng)));
    server.kill_now();
    for (auto& t : clients)
      t.join();
    // Restart on the same database: no repair step.
    server.start();
    ASSERT_GT(server.port(), 0) << "round " << round;
    EXPECT_EQ(test::query(st.db, "PRAGMA integrity_check"), std::vector<std::string>{"ok"});
    for (const auto& [token, pos] : acknowledged) {
      const auto rows = test::query(
          st.db,
          "SELECT count(*) FROM responses r JOIN sessions s USING (assignment_id) WHERE "
          "s.token = '" +
              token + "' AND r.position = " + std::to_string(pos));
      EXPECT_EQ(rows, std::vector<std::string>{"4"}) << "round " << round << " position " << pos;
    }
    EXPECT_EQ(count(st.db,
                    "SELECT count(*) FROM (SELECT assignment_id, position, item, count(*) "
                    "n FROM responses GROUP BY 1, 2, 3 HAVING n > 1)"),
              0);
    // The rest is sent again: stored once, the acknowledged ones answer duplicate.
    httplib::Client c = server.client();
    int duplicates = 0;
    for (const auto& s : sessions)
      for (int pos = 1; pos <= 6; ++pos) {
        const Reply r =
            post_json(c, "/api/answer", answer_body(s["token"], pos, st.video(s["slot"], pos)));
        ASSERT_EQ(r.status, 200) << r.body.dump();
        duplicates += r.body["duplicate"] == true;
      }
    EXPECT_GE(duplicates, static_cast<int>(acknowledged.size())) << "round " << round;
    EXPECT_EQ(count(st.db, "SELECT count(*) FROM responses"), (round + 1) * kClients * 24);
    std::printf("round %d: %zu of %d submissions acknowledged before SIGKILL\n", round,
                acknowledged.size(), kClients * 6);
  }
}

// Hostile requests over a real socket: traversal in raw paths, oversized bodies, methods.
TEST(StudyServerProcess, HostileRequestsOverSockets) {
  test::ServerStudy st;
  test::ServerProcess server(st, {"--rate-limit", "0"});
  const int port = server.port();
  ASSERT_GT(port, 0);
  auto req = [&](const std::string& head, const std::string& body = "") {
    return test::raw_request(port, head + "Host: 127.0.0.1\r\nConnection: close\r\n" +
                                       (body.empty() ? ""
                                                     : "Content-Type: application/json\r\n"
                                                       "Content-Length: " +
                                                           std::to_string(body.size()) + "\r\n") +
                                       "\r\n" + body);
  };
  for (const char* path :
       {"/../outside.txt", "/%2e%2e/outside.txt", "/media/..%2f..%2foutside.txt",
        "/media/%2e%2e/%2e%2e/outside.txt", "/.hidden/secret.txt", "/..%5coutside.txt",
        "/index.html%00", "/%2fetc%2fpasswd", "//etc/passwd", "/media/../../../etc/passwd"}) {
    const std::string reply = req(std::string("GET ") + path + " HTTP/1.1\r\n");
    EXPECT_GE(test::status_of(reply), 400) << path << "\n" << reply.substr(0, 200);
    EXPECT_LT(test::status_of(reply), 500) << path;
    EXPECT_EQ(reply.find("outside the site"), std::string::npos) << path;
    EXPECT_EQ(reply.find("not served"), std::string::npos) << path;
    EXPECT_EQ(reply.find("root:"), std::string::npos) << path;
  }
  const std::string big(200000, 'x');
  EXPECT_EQ(test::status_of(req("POST /api/session HTTP/1.1\r\n", big)), 413);
  const std::string huge_claim = test::raw_request(
      port,
      "POST /api/answer HTTP/1.1\r\nHost: x\r\nConnection: close\r\nContent-Type: "
      "application/json\r\nContent-Length: 99999999999\r\n\r\n{}");
  EXPECT_EQ(test::status_of(huge_claim), 413);
  EXPECT_EQ(test::status_of(req("TRACE / HTTP/1.1\r\n")) / 100, 4);
  EXPECT_EQ(test::status_of(req("PUT /index.html HTTP/1.1\r\n", "{}")), 405);
  EXPECT_EQ(test::status_of(req("GET /admin/status HTTP/1.1\r\n")), 401);
  EXPECT_EQ(test::status_of(req("GET /admin/status HTTP/1.1\r\nAuthorization: Bearer nope\r\n")),
            403);
  const std::string admin = req("GET /admin/status.json HTTP/1.1\r\nAuthorization: Bearer " +
                                std::string(test::kAdminToken) + "\r\n");
  EXPECT_EQ(test::status_of(admin), 200);
  EXPECT_EQ(test::status_of(req("GARBAGE\r\n")) / 100, 4);
  // Served files: byte ranges, HEAD, headers.
  const std::string range = req("GET /media/PT-01.mp4 HTTP/1.1\r\nRange: bytes=1000-1009\r\n");
  EXPECT_EQ(test::status_of(range), 206);
  const std::string video = read_file(st.site / "media" / "PT-01.mp4");
  EXPECT_EQ(range.substr(range.size() - 10), video.substr(1000, 10));
  EXPECT_NE(range.find("Content-Range: bytes 1000-1009/100000"), std::string::npos);
  const std::string page = req("GET / HTTP/1.1\r\n");
  EXPECT_EQ(test::status_of(page), 200);
  EXPECT_NE(page.find("X-Content-Type-Options: nosniff"), std::string::npos);
  EXPECT_NE(page.find("Content-Security-Policy: default-src 'self'"), std::string::npos);
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM assignments"), 0);
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM sessions"), 0);
  EXPECT_EQ(server.stop(), 0);
}

// The CLI around the database: a site export whose participant id is a spreadsheet formula
// goes through `pdm study import` and `pdm study labels --ratings` as text; `pdm study
// participants` lists it with its flags; `pdm study exclude` adds a reason without deleting.
TEST(StudyServerProcess, CliImportLabelsParticipantsExclude) {
  test::ServerStudy st(8, 6);
  const std::string formula = "=HYPERLINK(\"http://x\",\"y\")";
  Json ratings = Json::array();
  for (int pos = 1; pos <= 6; ++pos)
    ratings.push_back({{"position", pos},
                       {"video", st.video(4, pos)},
                       {"submissive", 1 + pos % 5},
                       {"withdrawn", 2},
                       {"dominant", 4},
                       {"confident", 5},
                       {"viewing",
                        {{"plays_started", 0},
                         {"plays_ended", 1},
                         {"time_on_screen_ms", 900},
                         {"response_time_ms", 400},
                         {"seeks", 1},
                         {"duration_ms", 13700}}}});
  const Json exported{{"format", "pdmkit-site-export"},
                      {"format_version", 1},
                      {"mode", "local"},
                      {"participant", formula},
                      {"slot", 4},
                      {"ratings", ratings},
                      {"attention", {{"passed", true}, {"response", "Agree"}}}};
  write_file_atomic(st.dir / "export.json", exported.dump());
  const std::string pdm = (pdm::testing::binary_dir() / "bin" / "pdm").string();
  const std::string db = " --db " + st.db.string();
  auto run = [&](const std::string& args) {
    const auto r = pdm::testing::run_shell(pdm + " " + args);
    EXPECT_EQ(r.rc, 0) << args << "\n" << r.out;
    return r.out;
  };
  run("study import " + (st.dir / "export.json").string() + db);
  run("study labels" + db + " --include-excluded -o " + (st.dir / "labels.csv").string() +
      " --ratings " + (st.dir / "ratings.csv").string());
  const std::string csv = read_file(st.dir / "ratings.csv");
  EXPECT_NE(csv.find("\n\"'=HYPERLINK(\"\"http://x\"\",\"\"y\"\")\",NE-"), std::string::npos)
      << csv.substr(0, 200);
  EXPECT_EQ(csv.find("\n=HYPERLINK"), std::string::npos);
  EXPECT_EQ(csv.find("\n\"=HYPERLINK"), std::string::npos);
  const std::string listed =
      run("study participants" + db + " --csv " + (st.dir / "participants.csv").string());
  EXPECT_NE(listed.find("too_fast: 6 of 6 videos answered before they could have been watched"),
            std::string::npos)
      << listed;
  EXPECT_NE(read_file(st.dir / "participants.csv").find("\"'=HYPERLINK("), std::string::npos);
  run("study exclude '" + formula + "'" + db + " --reason 'withdrew consent'");
  EXPECT_NE(run("study participants" + db).find("excluded: withdrew consent"), std::string::npos);
  EXPECT_NE(run("study status" + db).find("1 flagged"), std::string::npos);
  const auto missing = pdm::testing::run_shell(pdm + " study exclude NOBODY" + db + " --reason x");
  EXPECT_EQ(missing.rc, 1);
  EXPECT_NE(missing.out.find("no assignment of participant \"NOBODY\""), std::string::npos)
      << missing.out;
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM responses"), 24);
}

}  // namespace
}  // namespace pdm::study
