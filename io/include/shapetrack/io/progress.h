#pragma once
// Progress on stderr for long commands (`mc`, `run`, `video`; docs/montecarlo.md "Threads,
// progress, throughput"): on a terminal a redrawn bar with elapsed time and ETA,
//   [###########...................] 37/100 runs, 0 failed, 01:12 elapsed, ETA 02:03
// otherwise (a file, a pipe, a batch job's log) either nothing or, for `mc`, a plain line every
// ~5 % of the units:
//   mc: 35/100 runs done, 0 failed, elapsed 01:08, ETA 02:06
#include <chrono>
#include <mutex>
#include <string>

namespace shapetrack::io {

/// "MM:SS", or "H:MM:SS" from one hour; "--:--" for a negative or non-finite time.
std::string ProgressClock(double seconds);

class ProgressMeter {
 public:
  enum class Mode {
    kOff,               ///< print nothing
    kTerminal,          ///< the bar when stderr is a terminal, nothing otherwise
    kTerminalOrLines,   ///< the bar on a terminal, plain lines every ~5 % otherwise (`mc`)
  };
  /// `command` prefixes the plain lines ("mc"); `unit` names what is counted ("runs", "scans");
  /// `width` is the bar's width in characters. With `min_redraw_seconds` > 0 the bar is redrawn
  /// at most that often (the first and the last update are always drawn).
  ProgressMeter(Mode mode, std::string command, std::string unit, int total, int width = 30,
                double min_redraw_seconds = 0.0);
  /// True when Update prints anything.
  bool active() const { return mode_ != Mode::kOff; }
  /// `done` of the total units are finished; `detail` follows the count (", 0 failed").
  /// Thread-safe. The bar ends with a newline when done == total.
  void Update(int done, const std::string& detail = "");
  /// Ends a bar left unfinished (an error or an early stop) with a newline; idempotent.
  void Finish();
  ~ProgressMeter() { Finish(); }
  ProgressMeter(const ProgressMeter&) = delete;
  ProgressMeter& operator=(const ProgressMeter&) = delete;

 private:
  Mode mode_;
  bool tty_;
  std::string command_, unit_;
  int total_, width_;
  double min_redraw_;
  double last_draw_ = -1.0;
  bool open_bar_ = false;
  std::chrono::steady_clock::time_point start_;
  std::mutex mu_;
};

}  // namespace shapetrack::io
