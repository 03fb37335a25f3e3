#pragma once
// Shared helpers for the study server tests: a study database with the fixture stimulus set and
// a generated plan, a small site folder, and request builders in the documented API's shape.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "../study/db_probe.h"
#include "../study/study_fixtures.h"
#include "pdm/common/files.h"
#include "pdm/study/import.h"
#include "pdm/study/manifest.h"
#include "pdm/study/plan.h"
#include "pdm/study/server.h"

namespace pdm::study::test {

using Json = nlohmann::json;

struct ServerStudy {
  std::filesystem::path dir = pdm::testing::temp_dir();
  std::filesystem::path db = dir / "study.db";
  std::filesystem::path site = dir / "site";
  std::filesystem::path set = dir / "set";
  std::filesystem::path plan_csv = dir / "plan.csv";
  Plan plan;

  explicit ServerStudy(int slots = 8, int per_slot = 6) {
    const Manifest m = fixture_manifest(7);
    write_manifest(set, m);
    PlanOptions po;
    po.participants = slots;
    po.per_participant = per_slot;
    po.improve_iterations = 2000;
    plan = make_plan(m, po);
    write_plan(plan_csv, plan);
    ImportOptions o;
    o.db = db;
    o.set = set;
    o.plan = plan_csv;
    import_files({}, o);
    std::filesystem::create_directories(site / "media");
    std::filesystem::create_directories(site / ".hidden");
    write_file_atomic(site / "index.html", "<!doctype html><title>study</title>\n");
    write_file_atomic(site / "study.js", "console.log('study');\n");
    write_file_atomic(site / ".hidden" / "secret.txt", "not served\n");
    std::string video(100000, '\0');
    for (size_t i = 0; i < video.size(); ++i)
      video[i] = static_cast<char>(i * 7 % 251);
    write_file_atomic(site / "media" / "PT-01.mp4", video);
    write_file_atomic(dir / "outside.txt", "outside the site\n");
  }

  ServiceOptions options() const {
    ServiceOptions o;
    o.db = db;
    o.site_dir = site;
    o.admin_token = "admin-token-for-tests-0123456789";
    o.prolific_code = "C0DE42";
    o.rate_limit_per_minute = 0;
    return o;
  }
  std::string video(int slot, int position) const {
    return plan.find(slot)->videos[static_cast<size_t>(position - 1)];
  }
};

inline HttpRequest post(const std::string& path, const Json& body) {
  HttpRequest r;
  r.method = "POST";
  r.path = path;
  r.headers["content-type"] = "application/json";
  r.body = body.dump();
  r.client = "127.0.0.1";
  return r;
}

inline HttpRequest get(const std::string& path) {
  HttpRequest r;
  r.method = "GET";
  r.path = path;
  r.client = "127.0.0.1";
  return r;
}

/// A Prolific-looking id (24 hex digits) made from a number.
inline std::string hex24(int n, char tag = 'a') {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%c%023x", tag, n);
  return buf;
}

inline Json prolific_join(int n) {
  return {{"platform", "prolific"},
          {"participant_id", hex24(n, 'a')},
          {"study_id", hex24(1, 'b')},
          {"session_id", hex24(n, 'c')}};
}

/// A careful answer: the video watched to its end, time on screen above its length.
inline Json answer_body(const std::string& token, int position, const std::string& video,
                        int value_seed = 0) {
  return {{"token", token},
          {"position", position},
          {"video", video},
          {"answers",
           {{"submissive", 1 + (position + value_seed) % 5},
            {"withdrawn", 1 + (position + value_seed + 1) % 5},
            {"dominant", 1 + (position + value_seed + 2) % 5},
            {"confident", 1 + (position + value_seed + 3) % 5}}},
          {"viewing",
           {{"plays_started", 0},
            {"plays_ended", 1},
            {"time_on_screen_ms", 21000},
            {"response_time_ms", 5200},
            {"seeks", 0},
            {"duration_ms", 13700}}}};
}

inline Json complete_body(const std::string& token) {
  return {{"token", token},
          {"attention", {{"passed", true}, {"response", "Strongly Agree"}}},
          {"demographics", {{"age", 31}, {"gender", "female"}}}};
}

inline int count(const std::filesystem::path& db, const std::string& sql) {
  const auto rows = query(db, sql);
  return rows.empty() ? -1 : std::stoi(rows[0]);
}

}  // namespace pdm::study::test
