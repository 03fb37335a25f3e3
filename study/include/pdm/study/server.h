#pragma once
// `pdm study serve`: the live study server. It serves the built study site, assigns each
// arriving participant a slot of the plan, stores every answer in the study database as it
// arrives and redirects Prolific participants to their completion URL. HTTP contract, security
// and deployment: docs/study-server.md. The request handler (StudyService) works without
// sockets, so tests and the fuzzer call it directly; serve() puts it behind cpp-httplib.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pdm::study {

struct ServiceOptions {
  std::filesystem::path db;         ///< study database holding the stimulus set and plan
  std::filesystem::path site_dir;   ///< built site folder (empty: no static files)
  std::int64_t timeout_s = 3600;    ///< a slot not completed within this returns to the pool
  std::string admin_token;          ///< required for /admin/ (empty: /admin/ refused)
  std::string prolific_code;        ///< completion code for the Prolific redirect
  std::string lab_id_pattern;       ///< ECMAScript regex for lab ids (empty: the default)
  int rate_limit_per_minute = 600;  ///< per client address, /api/ and /admin/ (0 = off)
  std::size_t max_body_bytes = 16384;
  std::function<std::int64_t()> now_utc;  ///< clock (Unix seconds); empty: the system clock
};

/// One HTTP request as the handler sees it. Header names in lower case.
struct HttpRequest {
  std::string method;  ///< GET, HEAD, POST, ...
  std::string path;    ///< percent-decoded path, no query
  std::map<std::string, std::string> headers;
  std::string body;
  std::string client;  ///< the address rate limits count against
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  std::filesystem::path file;  ///< static file to send instead of body (Range served by HTTP)
};

/// The request handler: routing, validation, slot assignment, storage. Thread-safe (one
/// database connection behind a mutex; each submission one transaction).
class StudyService {
 public:
  /// Opens the database (WAL), which must hold a plan; lists the site's files.
  explicit StudyService(ServiceOptions options);
  ~StudyService();
  StudyService(const StudyService&) = delete;
  StudyService& operator=(const StudyService&) = delete;

  HttpResponse handle(const HttpRequest& request);

  int slots() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct ServerOptions {
  ServiceOptions service;
  std::string bind = "127.0.0.1";
  int port = 8080;           ///< 0: any free port
  int threads = 64;          ///< one per open connection while it is kept alive
  bool trust_proxy = false;  ///< rate-limit by X-Forwarded-For's last hop (behind nginx/Caddy)
  /// Called once listening, with the bound port (tests and --port-file).
  std::function<void(int port)> on_listening;
};

/// Serves until SIGINT or SIGTERM. Throws RuntimeError when the address cannot be bound.
void serve(const ServerOptions& options);

/// 64 hex digits from the kernel's random source (session and admin tokens).
std::string make_secret_token();

/// Participant id checks per platform (docs/study-server.md): Prolific 24 hex digits, MTurk
/// worker ids `A` + 11..20 of A-Z0-9, lab ids 1..32 of A-Za-z0-9_- (or `lab_pattern`).
/// Returns an error message, empty when valid.
std::string check_participant_id(const std::string& platform, const std::string& id,
                                 const std::string& lab_pattern = "");

}  // namespace pdm::study
