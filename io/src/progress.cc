#include "shapetrack/io/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace shapetrack::io {

std::string ProgressClock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof(buf), "%02ld:%02ld", s / 60, s % 60);
  return buf;
}

ProgressMeter::ProgressMeter(Mode mode, std::string command, std::string unit, int total, int width,
                             double min_redraw_seconds)
    : mode_(total > 0 ? mode : Mode::kOff), tty_(::isatty(STDERR_FILENO) == 1), command_(std::move(command)),
      unit_(std::move(unit)), total_(total), width_(std::max(1, width)), min_redraw_(min_redraw_seconds),
      start_(std::chrono::steady_clock::now()) {
  if (mode_ == Mode::kTerminal && !tty_) mode_ = Mode::kOff;
}

void ProgressMeter::Update(int done, const std::string& detail) {
  if (mode_ == Mode::kOff) return;
  std::lock_guard<std::mutex> lock(mu_);
  done = std::clamp(done, 0, total_);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = done > 0 ? elapsed / done * (total_ - done) : -1.0;
  if (tty_) {
    const bool last = done == total_;
    if (!last && last_draw_ >= 0 && elapsed - last_draw_ < min_redraw_) return;
    last_draw_ = elapsed;
    const int filled = done * width_ / total_;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar += std::string(static_cast<std::size_t>(width_ - filled), '.');
    std::fprintf(stderr, "\r[%s] %d/%d %s%s, %s elapsed, ETA %s ", bar.c_str(), done, total_, unit_.c_str(),
                 detail.c_str(), ProgressClock(elapsed).c_str(), ProgressClock(eta).c_str());
    open_bar_ = !last;
    if (last) std::fprintf(stderr, "\n");
  } else {
    const int step = std::max(1, total_ / 20);
    if (done % step == 0 || done == total_)
      std::fprintf(stderr, "%s: %d/%d %s done%s, elapsed %s, ETA %s\n", command_.c_str(), done, total_,
                   unit_.c_str(), detail.c_str(), ProgressClock(elapsed).c_str(), ProgressClock(eta).c_str());
  }
  std::fflush(stderr);
}

void ProgressMeter::Finish() {
  std::lock_guard<std::mutex> lock(mu_);
  if (open_bar_) {
    std::fprintf(stderr, "\n");
    std::fflush(stderr);
    open_bar_ = false;
  }
}

}  // namespace shapetrack::io
