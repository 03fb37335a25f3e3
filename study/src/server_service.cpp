// The study server's request handler: routes, field validation, security headers, rate limits
// and static files. The HTTP contract is docs/study-server.md; storage is server_store.cpp.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "pdm/common/error.h"
#include "pdm/study/progress.h"
#include "pdm/study/responses.h"
#include "pdm/study/server.h"
#include "server_store.h"

// Framing is limited by CSP frame-ancestors (MTurk shows the page in an iframe), not by
// X-Frame-Options, which cannot name several origins.

namespace pdm::study {
namespace {

using detail::ApiError;
using Json = nlohmann::json;

constexpr const char* kCsp =
    "default-src 'self'; media-src 'self' blob:; img-src 'self' data:; font-src 'self' data:; "
    "style-src 'self' "
    "'unsafe-inline'; script-src 'self'; connect-src 'self'; object-src 'none'; base-uri 'none'; "
    "frame-ancestors 'self' https://worker.mturk.com https://workersandbox.mturk.com "
    "https://www.mturk.com; form-action 'self' https://www.mturk.com "
    "https://workersandbox.mturk.com";

bool matches(const std::string& s, const char* pattern) {
  return std::regex_match(s, std::regex(pattern));
}

// A request body: a JSON object with only the listed keys; each getter checks its field.
class Body {
 public:
  Body(const std::string& text, const std::set<std::string>& allowed) {
    json_ = Json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (json_.is_discarded() || !json_.is_object())
      throw ApiError(400, "body: expected a JSON object");
    for (const auto& [key, value] : json_.items())
      if (!allowed.contains(key)) throw ApiError(400, key + ": unknown field");
  }
  const Json* find(const Json& in, const std::string& key) const {
    auto it = in.find(key);
    return it == in.end() || it->is_null() ? nullptr : &*it;
  }
  std::string text(const std::string& key, size_t max, const char* pattern = nullptr) const {
    return text_in(json_, key, key, max, pattern);
  }
  std::string text_in(const Json& in, const std::string& key, const std::string& field, size_t max,
                      const char* pattern = nullptr) const {
    const Json* v = find(in, key);
    if (!v) return "";
    if (!v->is_string()) throw ApiError(400, field + ": expected a string");
    std::string s = v->get<std::string>();
    if (s.size() > max) throw ApiError(400, field + ": longer than " + std::to_string(max));
    for (unsigned char c : s)
      if (c < 0x20 || c == 0x7f) throw ApiError(400, field + ": control character");
    if (pattern && !s.empty() && !matches(s, pattern))
      throw ApiError(400, field + ": unexpected characters");
    return s;
  }
  std::int64_t integer_in(const Json& in, const std::string& key, const std::string& field,
                          std::int64_t lo, std::int64_t hi) const {
    const Json* v = find(in, key);
    if (!v || !v->is_number_integer()) throw ApiError(400, field + ": expected an integer");
    const std::int64_t n = v->is_number_unsigned() && v->get<std::uint64_t>() > INT64_MAX
                               ? hi + 1
                               : v->get<std::int64_t>();
    if (n < lo || n > hi)
      throw ApiError(400, field + ": expected " + std::to_string(lo) + ".." + std::to_string(hi));
    return n;
  }
  const Json& object(const std::string& key, const std::set<std::string>& allowed) const {
    const Json* v = find(json_, key);
    if (!v || !v->is_object()) throw ApiError(400, key + ": expected an object");
    for (const auto& [k, value] : v->items())
      if (!allowed.contains(k)) throw ApiError(400, key + "." + k + ": unknown field");
    return *v;
  }
  const Json& json() const { return json_; }

 private:
  Json json_;
};

HttpResponse json_response(int status, const Json& body) {
  HttpResponse r;
  r.status = status;
  r.body = body.dump();
  return r;
}

HttpResponse error_response(int status, const std::string& message) {
  return json_response(status, Json{{"error", message}});
}

std::string content_type_of(const std::filesystem::path& p) {
  static const std::map<std::string, std::string> types{{".html", "text/html; charset=utf-8"},
                                                        {".js", "text/javascript; charset=utf-8"},
                                                        {".css", "text/css; charset=utf-8"},
                                                        {".json", "application/json"},
                                                        {".mp4", "video/mp4"},
                                                        {".webm", "video/webm"},
                                                        {".png", "image/png"},
                                                        {".jpg", "image/jpeg"},
                                                        {".svg", "image/svg+xml"},
                                                        {".txt", "text/plain; charset=utf-8"},
                                                        {".xml", "application/xml"},
                                                        {".ico", "image/x-icon"}};
  auto it = types.find(p.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

// Every regular file under the site folder by its URL path; nothing else is ever served.
std::map<std::string, std::filesystem::path> list_site(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::map<std::string, fs::path> files;
  if (dir.empty()) return files;
  if (!fs::is_directory(dir))
    throw InputError(dir.string(), 0, "", "no such site folder (build it with pdm study site)");
  const fs::path root = fs::canonical(dir);
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string name = it->path().filename().string();
    if (name.starts_with(".")) {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (it->is_symlink() || !it->is_regular_file()) continue;
    std::string url = "/";
    url += it->path().lexically_relative(root).generic_string();
    files[url] = it->path();
  }
  return files;
}

// A token bucket per client address: `per_minute` requests a minute, bursts of a sixth of it.
class RateLimiter {
 public:
  explicit RateLimiter(int per_minute) : per_minute_(per_minute) {}
  /// Seconds to wait, 0 when the request may go ahead.
  int admit(const std::string& client, double now_s) {
    if (per_minute_ <= 0) return 0;
    std::lock_guard lock(mutex_);
    if (buckets_.size() > 100000) buckets_.clear();
    const double capacity = std::max(10.0, per_minute_ / 6.0), rate = per_minute_ / 60.0;
    auto [it, fresh] = buckets_.try_emplace(client, Bucket{capacity, now_s});
    Bucket& b = it->second;
    b.tokens = std::min(capacity, b.tokens + (now_s - b.last) * rate);
    b.last = now_s;
    if (b.tokens < 1.0) return static_cast<int>((1.0 - b.tokens) / rate) + 1;
    b.tokens -= 1.0;
    return 0;
  }

 private:
  struct Bucket {
    double tokens, last;
  };
  int per_minute_;
  std::mutex mutex_;
  std::map<std::string, Bucket> buckets_;
};

bool same_secret(const std::string& a, const std::string& b) {
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned>(a[i] ^ (i < b.size() ? b[i] : 0));
  return diff == 0 && !a.empty();
}

}  // namespace

std::string check_participant_id(const std::string& platform, const std::string& id,
                                 const std::string& lab_pattern) {
  if (id.empty()) return "participant_id: missing";
  if (id.size() > 64) return "participant_id: longer than 64";
  if (platform == "prolific")
    return matches(id, "[0-9a-fA-F]{24}")
               ? ""
               : "participant_id: expected a Prolific id (24 hex digits)";
  if (platform == "mturk")
    return matches(id, "A[A-Z0-9]{11,20}")
               ? ""
               : "participant_id: expected an MTurk worker id (A and 11..20 of A-Z 0-9)";
  if (platform != "lab") return "platform: expected prolific, mturk or lab";
  for (unsigned char c : id)
    if (c < 0x21 || c == 0x7f) return "participant_id: control character or space";
  const bool ok = lab_pattern.empty() ? matches(id, "[A-Za-z0-9][A-Za-z0-9_-]{0,31}")
                                      : std::regex_match(id, std::regex(lab_pattern));
  return ok ? "" : "participant_id: not a valid lab id (see --lab-id-pattern)";
}

struct StudyService::Impl {
  ServiceOptions options;
  detail::SessionStore store;
  std::map<std::string, std::filesystem::path> site;
  RateLimiter limiter;

  explicit Impl(ServiceOptions o)
      : options(std::move(o)),
        store(options.db, options.timeout_s),
        site(list_site(options.site_dir)),
        limiter(options.rate_limit_per_minute) {
    if (!options.lab_id_pattern.empty()) {
      try {
        std::regex check(options.lab_id_pattern);
      } catch (const std::regex_error& e) {
        throw InputError("--lab-id-pattern", 0, "", std::string("not a valid regex: ") + e.what());
      }
    }
  }

  std::int64_t now() const {
    if (options.now_utc) return options.now_utc();
    return std::chrono::duration_cast<std::chrono::seconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  }

  std::string redirect_for(const std::string& platform) const {
    if (platform != "prolific" || options.prolific_code.empty()) return "";
    return "https://app.prolific.com/submissions/complete?cc=" + options.prolific_code;
  }

  Json session_json(const detail::SessionView& v) const {
    Json trials = Json::array();
    if (!v.completed)
      for (size_t i = 0; i < v.videos.size(); ++i)
        trials.push_back({{"position", i + 1}, {"video", v.videos[i]}});
    Json j{{"token", v.token},
           {"slot", v.slot},
           {"scenario", v.scenario},
           {"next_position", v.next_position},
           {"positions", v.videos.size()},
           {"trials", trials},
           {"completed", v.completed}};
    if (v.completed) add_completion(j, v.platform);
    return j;
  }

  void add_completion(Json& j, const std::string& platform) const {
    const std::string url = redirect_for(platform);
    j["redirect"] = url.empty() ? Json(nullptr) : Json(url);
    if (platform == "mturk") j["mturk_submit"] = true;
  }

  HttpResponse session(const HttpRequest& req) {
    const Body b(req.body, {"platform", "participant_id", "study_id", "session_id", "token"});
    detail::JoinRequest j;
    j.platform = b.text("platform", 16);
    j.participant = b.text("participant_id", 64);
    if (const std::string e =
            check_participant_id(j.platform, j.participant, options.lab_id_pattern);
        !e.empty())
      throw ApiError(400, e);
    const char* id_pattern = j.platform == "prolific" ? "[0-9a-fA-F]{24}"
                             : j.platform == "mturk"  ? "[A-Z0-9]{10,64}"
                                                      : "[A-Za-z0-9_-]{1,64}";
    j.study_id = b.text("study_id", 64, id_pattern);
    j.session_id = b.text("session_id", 64, id_pattern);
    j.token = b.text("token", 64, "[0-9a-f]{64}");
    if (j.platform == "prolific" && (j.study_id.empty() || j.session_id.empty()))
      throw ApiError(400, "study_id, session_id: Prolific's STUDY_ID and SESSION_ID are required");
    if (j.platform == "mturk" && j.session_id.empty())
      throw ApiError(400, "session_id: MTurk's assignmentId is required");
    return json_response(200, session_json(store.join(j, now())));
  }

  HttpResponse answer(const HttpRequest& req) {
    const Body b(req.body, {"token", "position", "video", "answers", "viewing"});
    detail::AnswerRequest a;
    a.token = b.text("token", 64, "[0-9a-f]{64}");
    if (a.token.empty()) throw ApiError(401, "token: missing");
    a.position = static_cast<int>(b.integer_in(b.json(), "position", "position", 1, 1000));
    a.video = b.text("video", 64, "[A-Za-z0-9_.-]+");
    if (a.video.empty()) throw ApiError(400, "video: missing");
    std::set<std::string> items(kRatingItems.begin(), kRatingItems.end());
    const Json& answers = b.object("answers", items);
    for (size_t k = 0; k < kRatingItems.size(); ++k) {
      const std::string item(kRatingItems[k]);
      a.values[k] = static_cast<int>(b.integer_in(answers, item, "answers." + item, 1, 5));
    }
    const Json& v = b.object("viewing", {"plays_started", "plays_ended", "time_on_screen_ms",
                                         "response_time_ms", "seeks", "duration_ms"});
    constexpr std::int64_t kDayMs = 86400000, kMany = 1000000;
    auto field = [&](const char* key, std::int64_t hi) {
      return b.integer_in(v, key, std::string("viewing.") + key, 0, hi);
    };
    a.viewing = {field("plays_started", kMany),
                 field("plays_ended", kMany),
                 field("time_on_screen_ms", kDayMs),
                 field("response_time_ms", kDayMs),
                 field("seeks", kMany),
                 field("duration_ms", kDayMs)};
    const detail::AnswerResult r = store.answer(a, now());
    return json_response(
        200, {{"stored", true}, {"duplicate", r.duplicate}, {"next_position", r.next_position}});
  }

  HttpResponse complete(const HttpRequest& req) {
    const Body b(req.body, {"token", "attention", "demographics"});
    detail::CompleteRequest c;
    c.token = b.text("token", 64, "[0-9a-f]{64}");
    if (c.token.empty()) throw ApiError(401, "token: missing");
    const Json& att = b.object("attention", {"passed", "response"});
    const Json* passed = b.find(att, "passed");
    if (!passed || !passed->is_boolean())
      throw ApiError(400, "attention.passed: expected true or false");
    c.attention_passed = passed->get<bool>();
    c.attention_response = b.text_in(att, "response", "attention.response", 200);
    const Json& demo = b.object("demographics", {"age", "gender"});
    if (b.find(demo, "age"))
      c.age = static_cast<int>(b.integer_in(demo, "age", "demographics.age", 18, 120));
    c.gender = b.text_in(demo, "gender", "demographics.gender", 200);
    const detail::SessionView v = store.complete(c, now());
    Json j{{"completed", true}};
    if (v.replay) j["error"] = "already completed (the first completion is kept)";
    add_completion(j, v.platform);
    return json_response(v.replay ? 409 : 200, j);
  }

  HttpResponse admin(const HttpRequest& req) {
    auto it = req.headers.find("authorization");
    if (it == req.headers.end() || !it->second.starts_with("Bearer "))
      throw ApiError(401, "admin token required (Authorization: Bearer <token>)");
    if (!same_secret(options.admin_token, it->second.substr(7)))
      throw ApiError(403, "wrong admin token");
    const StudyProgress p = read_progress(store.path(), now());
    if (req.path == "/admin/status.json")
      return {200, "application/json", progress_json(p), {}, {}};
    return {200, "text/html; charset=utf-8", progress_html(p), {}, {}};
  }

  HttpResponse static_file(const HttpRequest& req) {
    if (req.method != "GET" && req.method != "HEAD") throw ApiError(405, "method not allowed");
    const std::string path = req.path == "/" ? "/index.html" : req.path;
    auto it = site.find(path);
    if (it == site.end()) throw ApiError(404, "not found");
    HttpResponse r;
    r.content_type = content_type_of(it->second);
    r.file = it->second;
    return r;
  }

  HttpResponse route(const HttpRequest& req) {
    if (req.body.size() > options.max_body_bytes) throw ApiError(413, "request body too large");
    const bool api = req.path.starts_with("/api/"), admin_path = req.path.starts_with("/admin/");
    if (api || admin_path) {
      const double t =
          std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
              .count();
      if (const int wait = limiter.admit(req.client, t); wait > 0) {
        HttpResponse r = error_response(429, "too many requests");
        r.headers.emplace_back("Retry-After", std::to_string(wait));
        return r;
      }
    }
    if (admin_path) {
      if (req.path != "/admin/status" && req.path != "/admin/status.json")
        throw ApiError(404, "not found");
      if (req.method != "GET") throw ApiError(405, "method not allowed");
      return admin(req);
    }
    if (!api) return static_file(req);
    if (req.path == "/api/config") {
      if (req.method != "GET") throw ApiError(405, "method not allowed");
      return json_response(200, {{"server", true},
                                 {"platforms", {"prolific", "mturk", "lab"}},
                                 {"positions", store.max_positions()}});
    }
    static const std::set<std::string> posts{"/api/session", "/api/answer", "/api/complete"};
    if (!posts.contains(req.path)) throw ApiError(404, "not found");
    if (req.method != "POST") throw ApiError(405, "method not allowed");
    auto ct = req.headers.find("content-type");
    if (ct == req.headers.end() || !ct->second.starts_with("application/json"))
      throw ApiError(415, "Content-Type: expected application/json");
    if (req.path == "/api/session") return session(req);
    if (req.path == "/api/answer") return answer(req);
    return complete(req);
  }
};

StudyService::StudyService(ServiceOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}
StudyService::~StudyService() = default;

int StudyService::slots() const {
  return impl_->store.slots();
}

HttpResponse StudyService::handle(const HttpRequest& req) {
  HttpResponse r;
  try {
    r = impl_->route(req);
  } catch (const ApiError& e) {
    r = error_response(e.status, e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pdm study serve: %s %s: %s\n", req.method.c_str(), req.path.c_str(),
                 e.what());
    r = error_response(500, "internal error");
  }
  r.headers.emplace_back("Content-Security-Policy", kCsp);
  r.headers.emplace_back("X-Content-Type-Options", "nosniff");
  r.headers.emplace_back("Referrer-Policy", "no-referrer");
  r.headers.emplace_back("Cross-Origin-Resource-Policy", "same-origin");
  if (req.path.starts_with("/api/") || req.path.starts_with("/admin/"))
    r.headers.emplace_back("Cache-Control", "no-store");
  return r;
}

}  // namespace pdm::study
