#pragma once
// A real `pdm study serve` process on 127.0.0.1 (port chosen by the kernel, read back from
// --port-file), plus raw-socket and HTTP client helpers for the process tests.
#include <arpa/inet.h>
#include <fcntl.h>
#include <httplib.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "pdm/common/files.h"
#include "server_fixtures.h"
#include "testing.h"

namespace pdm::study::test {

inline constexpr const char* kAdminToken = "admin-token-for-process-tests-42";

class ServerProcess {
 public:
  ServerProcess(const ServerStudy& st, std::vector<std::string> extra = {}) : st_(st) {
    write_file_atomic(st.dir / "admin.token", std::string(kAdminToken) + "\n");
    extra_ = std::move(extra);
    start();
  }
  ~ServerProcess() { kill_now(); }

  void start() {
    port_file_ = st_.dir / ("port-" + std::to_string(++starts_));
    std::vector<std::string> args{(pdm::testing::binary_dir() / "bin" / "pdm").string(),
                                  "study",
                                  "serve",
                                  st_.set.string(),
                                  "--plan",
                                  st_.plan_csv.string(),
                                  "--db",
                                  st_.db.string(),
                                  "--port",
                                  "0",
                                  "--port-file",
                                  port_file_.string(),
                                  "--site",
                                  st_.site.string(),
                                  "--admin-token-file",
                                  (st_.dir / "admin.token").string(),
                                  "--prolific-code",
                                  "C0DE42"};
    args.insert(args.end(), extra_.begin(), extra_.end());
    const std::string log = (st_.dir / "server.log").string();
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> argv;
      for (auto& a : args)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (std::chrono::steady_clock::now() < deadline) {
      if (std::filesystem::exists(port_file_)) {
        port_ = std::stoi(read_file(port_file_));
        return;
      }
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ADD_FAILURE() << "pdm study serve did not start; log:\n" << read_file(log);
  }

  void kill_now() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  /// SIGTERM and wait: the exit status (0 = clean stop).
  int stop() {
    if (pid_ <= 0) return -1;
    ::kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  /// A /proc/<pid>/status field in KiB (VmHWM: peak resident memory, shared library pages
  /// included; RssAnon: the process's own memory now), -1 when unreadable.
  long status_kib(const std::string& field) const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    std::string line;
    while (std::getline(in, line))
      if (line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
    return -1;
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_connection_timeout(5);
    c.set_read_timeout(10);
    c.set_write_timeout(10);
    return c;
  }

 private:
  const ServerStudy& st_;
  std::vector<std::string> extra_;
  std::filesystem::path port_file_;
  pid_t pid_ = -1;
  int port_ = 0;
  int starts_ = 0;
};

/// Sends `request` bytes as they are and returns the whole reply (the server closes or the
/// read times out).
inline std::string raw_request(int port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return "";
  }
  size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<size_t>(n);
  }
  std::string reply;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    reply.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  return reply;
}

inline int status_of(const std::string& reply) {
  if (reply.rfind("HTTP/1.1 ", 0) != 0) return -1;
  return std::stoi(reply.substr(9, 3));
}

}  // namespace pdm::study::test
