// cpp-httplib around StudyService: sockets, a thread pool, byte ranges for static files, body
// size limits, and a clean stop on SIGINT/SIGTERM. Why cpp-httplib: docs/study-server.md.
#include <httplib.h>
#include <malloc.h>
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <thread>

#include "pdm/common/error.h"
#include "pdm/study/server.h"

namespace pdm::study {
namespace {

std::string client_of(const httplib::Request& req, bool trust_proxy) {
  if (trust_proxy && req.has_header("X-Forwarded-For")) {
    const std::string chain = req.get_header_value("X-Forwarded-For");
    const auto comma = chain.rfind(',');
    std::string last = comma == std::string::npos ? chain : chain.substr(comma + 1);
    const auto first = last.find_first_not_of(' ');
    return first == std::string::npos ? req.remote_addr : last.substr(first);
  }
  return req.remote_addr;
}

HttpRequest to_request(const httplib::Request& req, bool trust_proxy) {
  HttpRequest r;
  r.method = req.method;
  r.path = req.path;
  for (const auto& [name, value] : req.headers) {
    std::string key = name;
    for (char& c : key)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    r.headers.emplace(key, value);
  }
  r.body = req.body;
  r.client = client_of(req, trust_proxy);
  return r;
}

void send_file(const std::filesystem::path& path, const std::string& type, httplib::Response& res) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  auto in = std::make_shared<std::ifstream>(path, std::ios::binary);
  if (ec || !*in) {
    res.status = 404;
    res.set_content(R"({"error": "not found"})", "application/json");
    return;
  }
  res.set_content_provider(static_cast<size_t>(size), type,
                           [in](size_t offset, size_t length, httplib::DataSink& sink) {
                             char buffer[65536];
                             in->clear();
                             in->seekg(static_cast<std::streamoff>(offset));
                             const size_t want = std::min(length, sizeof buffer);
                             in->read(buffer, static_cast<std::streamsize>(want));
                             const auto got = in->gcount();
                             return got > 0 && sink.write(buffer, static_cast<size_t>(got));
                           });
}

void add_missing_security_headers(httplib::Response& res) {
  static const std::pair<const char*, const char*> headers[] = {
      {"X-Content-Type-Options", "nosniff"},
      {"Content-Security-Policy", "default-src 'none'; frame-ancestors 'none'"},
      {"Referrer-Policy", "no-referrer"}};
  for (const auto& [name, value] : headers)
    if (!res.has_header(name)) res.set_header(name, value);
}

// Pool size, body limit, timeouts and keep-alive.
void configure_limits(httplib::Server& server, const ServerOptions& o) {
  const int threads = std::max(1, o.threads);
  server.new_task_queue = [threads] {
    return new httplib::ThreadPool(static_cast<size_t>(threads));
  };
  server.set_payload_max_length(o.service.max_body_bytes);
  server.set_read_timeout(10);
  server.set_write_timeout(30);
  server.set_keep_alive_timeout(3);
  server.set_keep_alive_max_count(1000);
}

// Every method reaches the service, which answers 405 where a method does not belong.
void route_to_service(httplib::Server& server, StudyService& service, bool trust_proxy) {
  auto handler = [&service, trust_proxy](const httplib::Request& req, httplib::Response& res) {
    const HttpResponse r = service.handle(to_request(req, trust_proxy));
    // A file answer keeps httplib's unset status, so that it answers 206 to a Range request.
    if (r.file.empty() || r.status != 200) res.status = r.status;
    for (const auto& [name, value] : r.headers)
      res.set_header(name, value);
    if (!r.file.empty())
      send_file(r.file, r.content_type, res);
    else
      res.set_content(r.body, r.content_type);
  };
  server.Get(".*", handler);
  server.Post(".*", handler);
  server.Put(".*", handler);
  server.Patch(".*", handler);
  server.Delete(".*", handler);
  server.Options(".*", handler);
}

// A body announced larger than the limit is refused before httplib would read (and discard) it
// up to the read timeout; errors and exceptions answer JSON with the security headers.
void install_guards(httplib::Server& server, std::size_t max_body) {
  server.set_pre_routing_handler([max_body](const httplib::Request& req, httplib::Response& res) {
    if (!req.has_header("Content-Length")) return httplib::Server::HandlerResponse::Unhandled;
    const std::string length = req.get_header_value("Content-Length");
    const bool digits = !length.empty() && length.size() <= 19 &&
                        length.find_first_not_of("0123456789") == std::string::npos;
    if (digits && std::stoull(length) <= max_body)
      return httplib::Server::HandlerResponse::Unhandled;
    res.status = digits ? 413 : 400;
    res.set_header("Connection", "close");
    res.set_content(digits ? R"({"error": "request body too large"})"
                           : R"({"error": "Content-Length: expected a number"})",
                    "application/json");
    add_missing_security_headers(res);
    return httplib::Server::HandlerResponse::Handled;
  });
  server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty())
      res.set_content("{\"error\": \"HTTP " + std::to_string(res.status) + "\"}",
                      "application/json");
    add_missing_security_headers(res);
  });
  server.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, const std::exception_ptr&) {
        res.status = 500;
        res.set_content(R"({"error": "internal error"})", "application/json");
        add_missing_security_headers(res);
      });
}

// The bound port (o.port, or any free one when 0).
int bind_port(httplib::Server& server, const ServerOptions& o) {
  if (o.port == 0) {
    const int port = server.bind_to_any_port(o.bind);
    if (port < 0) throw RuntimeError("cannot bind " + o.bind + " (any port)");
    return port;
  }
  if (!server.bind_to_port(o.bind, o.port))
    throw RuntimeError("cannot bind " + o.bind + ":" + std::to_string(o.port) +
                       " (in use, or not an address of this machine)");
  return o.port;
}

}  // namespace

void serve(const ServerOptions& o) {
  // Signals go to one waiting thread, which stops the server; the pool threads inherit the mask.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  // Request threads share two malloc arenas instead of one each: the requests are small, and
  // per-thread arenas would hold memory for every one of the pool's threads.
  mallopt(M_ARENA_MAX, 2);
  StudyService service(o.service);
  httplib::Server server;
  configure_limits(server, o);
  route_to_service(server, service, o.trust_proxy);
  install_guards(server, o.service.max_body_bytes);
  const int port = bind_port(server, o);
  std::atomic<bool> done{false};
  std::thread waiter([&] {
    const timespec tick{0, 200'000'000L};
    while (!done) {
      if (sigtimedwait(&stop_signals, nullptr, &tick) > 0) {
        server.stop();
        return;
      }
    }
  });
  if (o.on_listening) o.on_listening(port);
  server.listen_after_bind();
  done = true;
  waiter.join();
}

}  // namespace pdm::study
