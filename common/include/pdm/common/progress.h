#pragma once
// Progress for long work. On a terminal it redraws one line ("stimuli 12/52  3.1 fps  ETA 4m10s");
// when stderr is not a terminal (CI, logs) it prints a plain line at most every few seconds and
// at the end, so logs stay readable. Thread-safe: workers call advance() from any thread.
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace pdm {

class Progress {
 public:
  /// `label` names the work; `total` is the item count (0 when unknown).
  Progress(std::string label, long total, std::FILE* out = stderr);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Marks `items` more done; `units` (e.g. frames) feeds the rate shown, with `unit_name`.
  void advance(long items = 1, double units = 0);
  void set_unit_name(std::string unit_name);
  /// Prints the final line (called by the destructor if not before).
  void finish();
  /// Silences all output (for tests and --quiet).
  static void set_quiet(bool quiet);

 private:
  void draw(bool final_line);

  std::string label_;
  std::string unit_name_ = "items";
  long total_;
  long done_ = 0;
  double units_ = 0;
  std::FILE* out_;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  std::mutex mutex_;
};

}  // namespace pdm
