#include "pdm/common/progress.h"

#include <unistd.h>

#include <atomic>
#include <cmath>

namespace pdm {
namespace {
std::atomic<bool> g_quiet{false};

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buffer[32];
  if (s >= 3600)
    std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60)
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", s / 60, s % 60);
  else
    std::snprintf(buffer, sizeof buffer, "%lds", s);
  return buffer;
}
}  // namespace

void Progress::set_quiet(bool quiet) {
  g_quiet = quiet;
}

Progress::Progress(std::string label, long total, std::FILE* out)
    : label_(std::move(label)),
      total_(total),
      out_(out),
      tty_(::isatty(::fileno(out)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() {
  finish();
}

void Progress::set_unit_name(std::string unit_name) {
  std::lock_guard lock(mutex_);
  unit_name_ = std::move(unit_name);
}

void Progress::advance(long items, double units) {
  std::lock_guard lock(mutex_);
  done_ += items;
  units_ += units;
  const auto now = std::chrono::steady_clock::now();
  const auto interval = tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(5000);
  if (now - last_draw_ >= interval) {
    last_draw_ = now;
    draw(false);
  }
}

void Progress::finish() {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  draw(true);
}

void Progress::draw(bool final_line) {
  if (g_quiet) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string line = label_ + " " + std::to_string(done_);
  if (total_ > 0) {
    // Two appends, not "/" + std::to_string(...): gcc 12 -Wrestrict false positive (bug 105651).
    line += '/';
    line += std::to_string(total_);
  }
  if (units_ > 0 && elapsed > 0) {
    char rate[64];
    std::snprintf(rate, sizeof rate, "  %.1f %s/s", units_ / elapsed, unit_name_.c_str());
    line += rate;
  }
  if (final_line) {
    line += "  done in " + format_duration(elapsed);
  } else if (total_ > 0 && done_ > 0) {
    line += "  ETA " + format_duration(elapsed / done_ * (total_ - done_));
  }
  if (tty_)
    std::fprintf(out_, "\r\033[K%s%s", line.c_str(), final_line ? "\n" : "");
  else
    std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
}

}  // namespace pdm
