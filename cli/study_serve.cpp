// `pdm study serve|status|participants|exclude`: the live study server and what a researcher
// needs to watch and clean a study (docs/study-server.md).
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "options.h"
#include "pdm/common/error.h"
#include "pdm/common/files.h"
#include "pdm/common/text.h"
#include "pdm/study/import.h"
#include "pdm/study/progress.h"
#include "pdm/study/server.h"
#include "pdm/study/site.h"
#include "verbs.h"

namespace pdm::cli {
namespace {

namespace fs = std::filesystem;

std::int64_t now_utc() {
  return std::chrono::duration_cast<std::chrono::seconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// "90" (minutes), "90m", "5s", "2h" -> seconds.
std::int64_t parse_timeout(const std::string& text) {
  std::string digits = text;
  std::int64_t unit = 60;
  if (!text.empty() && (text.back() == 's' || text.back() == 'm' || text.back() == 'h')) {
    unit = text.back() == 's' ? 1 : text.back() == 'm' ? 60 : 3600;
    digits.pop_back();
  }
  const auto n = parse_int(digits);
  if (!n || *n < 1 || *n > 10000000)
    throw InputError(
        "", 0, "--timeout",
        "expected minutes, or a number with s, m or h (e.g. 60, 90m, 5s), got \"" + text + "\"");
  return *n * unit;
}

struct ServeArgs {
  std::string set, plan, db = "study.db", bind = "127.0.0.1", timeout = "60", admin_token_file,
                         site, prolific_code, lab_id_pattern, port_file;
  int port = 8080, threads = 64, rate_limit = 600;
  bool trust_proxy = false;
};

std::string admin_token(const ServeArgs& a) {
  if (!a.admin_token_file.empty()) {
    const std::string token(trim(read_file(a.admin_token_file)));
    if (token.size() < 16 || token.find_first_of(" \t\r\n") != std::string::npos)
      throw InputError(a.admin_token_file, 1, "",
                       "expected one admin token of at least 16 characters, no spaces");
    return token;
  }
  const std::string token = study::make_secret_token();
  const fs::path file = a.db + ".admin-token";
  write_file_atomic(file, token + "\n");
  ::chmod(file.c_str(), 0600);
  std::printf("admin token written to %s (the progress page is /admin/status)\n", file.c_str());
  return token;
}

fs::path site_folder(const ServeArgs& a) {
  if (!a.site.empty() && fs::exists(fs::path(a.site) / "index.html")) return a.site;
  study::SiteOptions o;
  o.set_dir = a.set;
  o.plan_path = a.plan;
  o.out_dir = a.site.empty() ? fs::absolute(a.db).parent_path() / "site" : fs::path(a.site);
  const study::SiteSummary s = study::build_site(o);
  std::printf("site built in %s (%d slots, %d videos)\n", s.out_dir.c_str(), s.slots, s.videos);
  return s.out_dir;
}

void run_serve(const ServeArgs& a) {
  study::ImportOptions store;
  store.db = a.db;
  store.set = a.set;
  store.plan = a.plan;
  study::import_files({}, store);  // stores (and re-checks against) the set and the plan
  study::ServerOptions o;
  o.service.db = a.db;
  o.service.site_dir = site_folder(a);
  o.service.timeout_s = parse_timeout(a.timeout);
  o.service.admin_token = admin_token(a);
  o.service.prolific_code = a.prolific_code;
  o.service.lab_id_pattern = a.lab_id_pattern;
  o.service.rate_limit_per_minute = a.rate_limit;
  o.bind = a.bind;
  o.port = a.port;
  o.threads = a.threads;
  o.trust_proxy = a.trust_proxy;
  const std::string port_file = a.port_file;
  const std::string bind = a.bind;
  o.on_listening = [port_file, bind](int port) {
    if (!port_file.empty()) write_file_atomic(port_file, std::to_string(port) + "\n");
    std::printf("serving http://%s:%d/ (Ctrl-C stops)\n", bind.c_str(), port);
    std::fflush(stdout);
  };
  study::serve(o);
  std::printf("stopped\n");
}

void register_serve(CLI::App& study) {
  auto [cmd, a] = add_verb<ServeArgs>(study, "serve", run_serve);
  add_set_argument(cmd, a.set);
  add_plan_option(cmd, a.plan);
  add_database_option(cmd, a.db);
  cmd->add_option("--port", a.port, "TCP port (0: any free port)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--bind", a.bind, "address to listen on (keep 127.0.0.1 behind a TLS proxy)")
      ->capture_default_str();
  cmd->add_option("--timeout", a.timeout,
                  "a slot not completed within this returns to the pool (minutes, or 90m, 5s, 2h)")
      ->capture_default_str();
  cmd->add_option("--admin-token-file", a.admin_token_file,
                  "file holding the admin token (default: a new one in DB.admin-token)");
  cmd->add_option("--site", a.site, "built site folder (built there from SET and PLAN if absent)");
  cmd->add_option("--prolific-code", a.prolific_code,
                  "Prolific completion code (kept on the server, used in the redirect)")
      ->check([](const std::string& s) {
        for (char c : s)
          if (!std::isalnum(static_cast<unsigned char>(c)))
            return std::string("letters and digits only");
        return s.size() > 32 ? std::string("at most 32 characters") : std::string();
      });
  cmd->add_option("--lab-id-pattern", a.lab_id_pattern,
                  "regex lab participant ids must match (default [A-Za-z0-9][A-Za-z0-9_-]{0,31})");
  cmd->add_option("--rate-limit", a.rate_limit, "API requests per minute per client (0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000000));
  cmd->add_option("--threads", a.threads,
                  "request threads (each open connection holds one while it is kept alive)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--trust-proxy", a.trust_proxy,
                "rate-limit by X-Forwarded-For (only behind your own reverse proxy)");
  cmd->add_option("--port-file", a.port_file, "write the bound port here once listening");
}

struct StatusArgs {
  std::string db = "study.db";
  bool slots = false;
};

void run_status(const StatusArgs& a) {
  std::fputs(study::format_progress(study::read_progress(a.db, now_utc()), a.slots).c_str(),
             stdout);
}

void register_status(CLI::App& study) {
  auto [cmd, a] = add_verb<StatusArgs>(study, "status", run_status);
  add_database_option(cmd, a.db);
  cmd->add_flag("--slots", a.slots, "also list every slot");
}

struct ParticipantsArgs {
  std::string db = "study.db", csv;
};

void run_participants(const ParticipantsArgs& a) {
  const study::StudyProgress p = study::read_progress(a.db, now_utc());
  std::fputs(study::format_participants(p).c_str(), stdout);
  if (!a.csv.empty()) write_file_atomic(a.csv, study::participants_csv(p));
}

void register_participants(CLI::App& study) {
  auto [cmd, a] = add_verb<ParticipantsArgs>(study, "participants", run_participants);
  add_database_option(cmd, a.db);
  cmd->add_option("--csv", a.csv, "also write the list as CSV (for approving and paying)");
}

struct ExcludeArgs {
  std::string db = "study.db", participant, reason;
  bool undo = false;
};

void run_exclude(const ExcludeArgs& a) {
  if (!a.undo && trim(a.reason).empty())
    throw InputError("", 0, "--reason", "required (or --undo)");
  const int n =
      study::exclude_participant(a.db, a.participant, a.undo ? "" : std::string(trim(a.reason)));
  std::printf("%s %s (%d assignment%s)\n",
              a.undo ? "included again:" : "excluded:", a.participant.c_str(), n,
              n == 1 ? "" : "s");
}

void register_exclude(CLI::App& study) {
  auto [cmd, a] = add_verb<ExcludeArgs>(study, "exclude", run_exclude);
  cmd->add_option("participant", a.participant, "participant id")->required();
  add_database_option(cmd, a.db);
  cmd->add_option("--reason", a.reason, "why (shown by pdm study participants)");
  cmd->add_flag("--undo", a.undo, "remove the manual exclusion");
}

}  // namespace

void register_study_serve(CLI::App& study) {
  register_serve(study);
  register_status(study);
  register_participants(study);
  register_exclude(study);
}

}  // namespace pdm::cli
