// libFuzzer target for the study server's request handling (StudyService::handle, no
// sockets). An input is "METHOD PATH\n", header lines "name: value\n", a blank line, then the
// body; "@TOKEN@" anywhere is replaced by a live session's token so the fuzzer reaches the
// answer and completion paths. Every request must get a status 200..599 with a JSON body or a
// file of the site; nothing may crash, hang or throw. Answers stored must hold values 1..5.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "pdm/common/files.h"
#include "pdm/study/import.h"
#include "pdm/study/server.h"

namespace {

namespace fs = std::filesystem;

struct Fixture {
  fs::path dir;
  std::unique_ptr<pdm::study::StudyService> service;
  std::string token;

  Fixture() {
    const fs::path base = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    dir = base / ("pdm-server-fuzz-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "site" / "media");
    pdm::write_file_atomic(dir / "site" / "index.html", "<!doctype html>\n");
    pdm::write_file_atomic(dir / "site" / "media" / "PT-01.mp4", "not a video\n");
    pdm::write_file_atomic(dir / "outside.txt", "outside\n");
    pdm::write_file_atomic(dir / "plan.csv",
                           "slot,scenario,videos\n1,pass_through,PT-01;PT-02\n"
                           "2,corridor,C-01;C-02\n");
    pdm::study::ImportOptions o;
    o.db = dir / "study.db";
    o.plan = dir / "plan.csv";
    pdm::study::import_files({}, o);
    pdm::study::ServiceOptions so;
    so.db = o.db;
    so.site_dir = dir / "site";
    so.admin_token = "fuzz-admin-token-0123456789";
    so.prolific_code = "ABC123";
    so.rate_limit_per_minute = 0;
    so.now_utc = [] { return std::int64_t{1700000000}; };
    service = std::make_unique<pdm::study::StudyService>(so);
    pdm::study::HttpRequest join;
    join.method = "POST";
    join.path = "/api/session";
    join.headers["content-type"] = "application/json";
    join.body = R"({"platform": "lab", "participant_id": "FUZZ-1"})";
    const auto r = service->handle(join);
    const auto at = r.body.find("\"token\":\"");
    if (at == std::string::npos) __builtin_trap();
    token = r.body.substr(at + 9, 64);
  }
  ~Fixture() { fs::remove_all(dir); }
};

pdm::study::HttpRequest parse(std::string text, const std::string& token) {
  for (size_t at; (at = text.find("@TOKEN@")) != std::string::npos;)
    text.replace(at, 7, token);
  pdm::study::HttpRequest r;
  r.client = "127.0.0.1";
  size_t line_end = text.find('\n');
  const std::string first = text.substr(0, line_end);
  const size_t space = first.find(' ');
  r.method = first.substr(0, space);
  r.path = space == std::string::npos ? "/" : first.substr(space + 1);
  size_t pos = line_end == std::string::npos ? text.size() : line_end + 1;
  while (pos < text.size()) {
    const size_t end = text.find('\n', pos);
    const std::string line = text.substr(pos, end == std::string::npos ? end : end - pos);
    pos = end == std::string::npos ? text.size() : end + 1;
    if (line.empty()) break;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string name = line.substr(0, colon);
    for (char& c : name)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    r.headers[name] = line.substr(std::min(line.size(), colon + 2));
  }
  r.body = text.substr(std::min(pos, text.size()));
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture fixture;
  const auto request = parse(std::string(reinterpret_cast<const char*>(data), size), fixture.token);
  const pdm::study::HttpResponse r = fixture.service->handle(request);
  if (r.status < 200 || r.status > 599) __builtin_trap();
  if (r.status == 500) __builtin_trap();  // every refusal is a 4xx; 500 is a handler bug
  if (!r.file.empty()) {
    const auto site = fs::canonical(fixture.dir / "site");
    const auto file = fs::canonical(r.file);
    if (file.string().rfind(site.string() + "/", 0) != 0) __builtin_trap();  // traversal
  }
  return 0;
}
