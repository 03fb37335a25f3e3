#pragma once
// The server's side of the study database: sessions (who holds which slot), answers and
// completions, each one transaction. Requests arrive validated (server_service.cpp); refusals
// are ApiError with their HTTP status.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sqlite_db.h"

namespace pdm::study::detail {

struct ApiError : std::runtime_error {
  ApiError(int status, const std::string& message) : std::runtime_error(message), status(status) {}
  int status;
};

struct JoinRequest {
  std::string platform, participant, study_id, session_id, token;
};

struct SessionView {
  std::string token;
  std::string platform;
  int slot = 0;
  std::string scenario;
  std::vector<std::string> videos;  ///< the slot's plan videos, position 1..n
  int next_position = 1;            ///< first unanswered position (n + 1: all answered)
  bool completed = false;
  bool replay = false;  ///< complete(): the session was completed before this request
};

struct Viewing {
  std::int64_t plays_started = 0, plays_ended = 0, time_on_screen_ms = 0, response_time_ms = 0,
               seeks = 0, duration_ms = 0;
  bool operator==(const Viewing&) const = default;
};

struct AnswerRequest {
  std::string token;
  int position = 0;
  std::string video;
  std::array<int, 4> values{};  ///< kRatingItems order
  Viewing viewing;
};

struct AnswerResult {
  bool duplicate = false;
  int next_position = 1;
};

struct CompleteRequest {
  std::string token;
  bool attention_passed = false;
  std::string attention_response;
  std::optional<int> age;
  std::string gender;
};

class SessionStore {
 public:
  SessionStore(const std::filesystem::path& db, std::int64_t timeout_s);

  SessionView join(const JoinRequest& request, std::int64_t now);
  AnswerResult answer(const AnswerRequest& request, std::int64_t now);
  SessionView complete(const CompleteRequest& request, std::int64_t now);
  int slots() const { return static_cast<int>(plan_.size()); }
  int max_positions() const { return max_positions_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Session {
    std::string assignment_id, platform, participant, session_id;
    int slot = 0;
    std::int64_t started = 0;
    bool completed = false;
  };
  struct Slot {
    std::string scenario;
    std::vector<std::string> videos;
  };

  std::optional<Session> find_session(const std::string& where, const std::string& a,
                                      const std::string& b = "");
  SessionView view(const Session& s);
  int choose_slot(std::int64_t now);
  SessionView start_session(const JoinRequest& request, std::int64_t now);
  const Session require_running(const std::string& token, std::int64_t now);

  std::mutex mutex_;
  std::filesystem::path path_;
  Db db_;
  std::int64_t timeout_s_;
  std::int64_t file_id_ = 0;
  std::map<int, Slot> plan_;
  int max_positions_ = 0;
};

}  // namespace pdm::study::detail
