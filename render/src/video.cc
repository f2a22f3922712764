#include "shapetrack/render/video.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <limits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "shapetrack/io/files.h"
#include "shapetrack/io/progress.h"
#include "shapetrack/tracker/core/validation.h"

extern char** environ;

namespace shapetrack::render {

std::string VideoOptions::Validate() const {
  tracker::OptionErrors e;
  e.Check(width >= 16 && width <= 7680 && width % 2 == 0, "width", "must be even and in [16, 7680]");
  e.Check(height >= 16 && height <= 4320 && height % 2 == 0, "height", "must be even and in [16, 4320]");
  e.Check(fps >= 1.0 && fps <= 240.0, "fps", "must be in [1, 240]");
  e.Check(crf >= 0 && crf <= 51, "crf", "must be in [0, 51]");
  std::string known;
  for (const std::string& p : X264Presets()) known += (known.empty() ? "" : ", ") + p;
  e.Check(std::find(X264Presets().begin(), X264Presets().end(), x264_preset) != X264Presets().end(), "x264_preset",
          "unknown x264 preset '" + x264_preset + "' (known: " + known + ")");
  e.Check(std::isfinite(start) && start >= 0.0, "start", "must be a finite number >= 0 (s from the run's start)");
  e.Check(std::isfinite(end) && (end < 0.0 || end > start), "end",
          "must be after start (s from the run's start; negative: the run's end)");
  e.Check(!ffmpeg.empty(), "ffmpeg", "must name the ffmpeg program (is empty)");
  e.Check(samples >= 1 && samples <= 16, "samples", "must be in [1, 16]");
  e.Check(render_threads >= 1 && render_threads <= 16, "render_threads", "must be in [1, 16]");
  return e.Join();
}

void ParseSize(const std::string& text, int& width, int& height) {
  const auto x = text.find('x');
  auto parse = [&](const std::string& s) {
    if (s.empty() || s.size() > 5 || s.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument("size '" + text + "': expected WxH, e.g. 1280x720");
    return std::stoi(s);
  };
  if (x == std::string::npos) throw std::invalid_argument("size '" + text + "': expected WxH, e.g. 1280x720");
  width = parse(text.substr(0, x));
  height = parse(text.substr(x + 1));
}

namespace {
// A `video` interrupted by SIGINT or SIGTERM (Ctrl-C, `kill`, a job scheduler's cancel) must not
// leave OUT.mp4.tmp.PID behind: while an encoder runs, these handlers stop its ffmpeg, remove the
// temporary and then let the signal end the process as it would have (default action, raised
// again). Only async-signal-safe calls (kill, waitpid, unlink, sigaction, raise); the state is
// set before the handlers are installed and cleared after they are restored. One encoder at a
// time owns them (a second one, which the program never makes, simply does not).
char g_tmp_path[4096];
volatile sig_atomic_t g_ffmpeg_pid = 0;
volatile sig_atomic_t g_armed = 0;
struct sigaction g_old_int {}, g_old_term {};

void RemoveTemporaryOnSignal(int sig) {
  if (g_armed) {
    if (g_ffmpeg_pid > 0) {
      ::kill(static_cast<pid_t>(g_ffmpeg_pid), SIGKILL);
      int status = 0;
      ::waitpid(static_cast<pid_t>(g_ffmpeg_pid), &status, 0);
    }
    ::unlink(g_tmp_path);
  }
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
}

bool ArmSignalCleanup(const std::string& tmp_path, pid_t ffmpeg) {
  if (g_armed || tmp_path.size() >= sizeof g_tmp_path) return false;
  std::memcpy(g_tmp_path, tmp_path.c_str(), tmp_path.size() + 1);
  g_ffmpeg_pid = ffmpeg;
  g_armed = 1;
  struct sigaction sa {};
  sa.sa_handler = RemoveTemporaryOnSignal;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  ::sigaction(SIGINT, &sa, &g_old_int);
  ::sigaction(SIGTERM, &sa, &g_old_term);
  return true;
}

void DisarmSignalCleanup() {
  ::sigaction(SIGINT, &g_old_int, nullptr);
  ::sigaction(SIGTERM, &g_old_term, nullptr);
  g_armed = 0;
  g_ffmpeg_pid = 0;
}
}  // namespace

VideoEncoder::VideoEncoder(const std::string& path, const VideoOptions& options) : path_(path), options_(options) {
  tracker::ThrowIfInvalid("video options", options_.Validate());
  tmp_path_ = path + ".tmp." + std::to_string(::getpid());
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const std::string size = std::to_string(options_.width) + "x" + std::to_string(options_.height);
  const std::string fps = io::FormatFixed(options_.fps, 3);
  const std::string crf = std::to_string(options_.crf);
  std::vector<std::string> args = {options_.ffmpeg, "-hide_banner", "-loglevel", "error", "-nostdin", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", size, "-r", fps, "-i", "-",
                                   "-an", "-c:v", "libx264", "-preset", options_.x264_preset, "-crf", crf,
                                   "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4", tmp_path_};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[1]);
  const int rc = posix_spawnp(&pid_, options_.ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[0]);
  if (rc != 0) {
    ::close(pipe_fds[1]);
    pid_ = -1;
    throw std::runtime_error("cannot start '" + options_.ffmpeg + "': " + std::strerror(rc) +
                             " (ffmpeg is a dependency: apt-get install ffmpeg)");
  }
  fd_ = pipe_fds[1];
  ::fcntl(fd_, F_SETFD, FD_CLOEXEC);
  armed_ = ArmSignalCleanup(tmp_path_, pid_);
}

VideoEncoder::~VideoEncoder() {
  if (!finished_) Abort();
}

void VideoEncoder::Abort() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  pid_ = -1;
  std::remove(tmp_path_.c_str());
  if (armed_) DisarmSignalCleanup();
  armed_ = false;
}

void VideoEncoder::AddFrame(const Image& frame) {
  if (fd_ < 0) throw std::runtime_error("VideoEncoder: already finished");
  if (frame.width != options_.width || frame.height != options_.height)
    throw std::runtime_error("VideoEncoder: frame is " + std::to_string(frame.width) + "x" +
                             std::to_string(frame.height) + ", video is " + std::to_string(options_.width) + "x" +
                             std::to_string(options_.height));
  // A dead ffmpeg must surface as an error, not kill us with SIGPIPE.
  struct sigaction ignore {}, old {};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGPIPE, &ignore, &old);
  const auto* data = reinterpret_cast<const char*>(frame.rgb.data());
  std::size_t left = frame.rgb.size();
  int err = 0;
  while (left > 0) {
    const ssize_t n = ::write(fd_, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  ::sigaction(SIGPIPE, &old, nullptr);
  if (err != 0) {
    Abort();
    finished_ = true;
    throw std::runtime_error("ffmpeg stopped accepting frames (" + std::string(std::strerror(err)) + ")");
  }
  ++frames_;
}

void VideoEncoder::Finish() {
  if (finished_) return;
  finished_ = true;
  ::close(fd_);
  fd_ = -1;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::remove(tmp_path_.c_str());
    if (armed_) DisarmSignalCleanup();
    armed_ = false;
    throw std::runtime_error("ffmpeg failed (exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                             ") writing " + path_);
  }
  const bool renamed = std::rename(tmp_path_.c_str(), path_.c_str()) == 0;
  const int e = errno;
  if (!renamed) std::remove(tmp_path_.c_str());
  if (armed_) DisarmSignalCleanup();
  armed_ = false;
  if (!renamed) throw std::runtime_error(path_ + ": rename failed: " + std::strerror(e));
}

const std::vector<std::string>& X264Presets() {
  static const std::vector<std::string> presets = {"ultrafast", "superfast", "veryfast", "faster", "fast",
                                                   "medium",    "slow",      "slower",   "veryslow", "placebo"};
  return presets;
}

std::vector<double> VideoFrameTimes(const LoadedRun& record, double fps, double start, double end) {
  const double run0 = record.StartTime(), run1 = record.EndTime();
  const double t0 = run0 + start, t1 = end < 0.0 ? run1 : std::min(run1, run0 + end);
  if (t0 > run1)
    throw io::InputError(record.dir, 0,
                         "--start " + io::FormatFixed(start, 3) + " s is after the run's end (it lasts " +
                             io::FormatFixed(run1 - run0, 3) + " s)");
  // The readers keep times finite, bounded and in order; a span that is still absurd for a video
  // (a hand-edited last row) is refused here with the file, not sent to vector::reserve or ffmpeg.
  constexpr double kMaxVideoSeconds = 24 * 3600.0;
  if (!(t1 - t0 <= kMaxVideoSeconds)) {
    const std::string file = record.dir + (record.run && record.run->recorded ? "/ego.csv" : "/truth.csv");
    throw io::InputError(file, 0,
                         "the times span " + io::FormatFixed(t1 - t0, 3) + " s (" + io::FormatFixed(t0, 3) + " to " +
                             io::FormatFixed(t1, 3) + " s): more than the 24 h a video is made for");
  }
  const long n = static_cast<long>(std::floor((t1 - t0) * fps + 1e-6)) + 1;
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) times.push_back(t0 + static_cast<double>(k) / fps);
  return times;
}

namespace {
double CpuSeconds(int who) {
  rusage u{};
  ::getrusage(who, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

LegendCorner VideoHudCorner(const LoadedRun& record, const FrameOptions& frame_options, const std::vector<double>& times,
                            Canvas& canvas) {
  if (times.empty() || !frame_options.draw_hud) return LegendCorner::kTopLeft;
  FrameOptions probe = frame_options;
  probe.hud_auto_place = false;
  probe.hud_corner = LegendCorner::kTopLeft;
  const FrameRenderer renderer(record, probe);
  double w = 0, h = 0;
  PixelBox scale_bar;
  for (std::size_t k : {std::size_t{0}, times.size() / 2, times.size() - 1}) {
    const DrawnFrame drawn = renderer.Draw(canvas, times[k]);
    w = std::max(w, drawn.hud.x1 - drawn.hud.x0);
    h = std::max(h, drawn.hud.y1 - drawn.hud.y0);
    scale_bar = drawn.scale_bar;
  }
  const int W = canvas.width(), H = canvas.height();
  std::vector<PixelBox> subjects;  // of every frame: no drawing, a few boxes a frame
  for (double t : times) {
    const std::vector<PixelBox> at = renderer.SubjectsAt(t, W, H);
    subjects.insert(subjects.end(), at.begin(), at.end());
  }
  LegendCorner best = LegendCorner::kTopLeft;
  double best_overlap = std::numeric_limits<double>::infinity();
  for (LegendCorner c : {LegendCorner::kTopLeft, LegendCorner::kTopRight, LegendCorner::kBottomLeft,
                         LegendCorner::kBottomRight}) {
    const PixelBox b = HudBox(c, w, h, W, H, 8, scale_bar);
    if (c != LegendCorner::kTopLeft && (b.x0 < 0 || b.y0 < 0 || b.x1 > W || b.y1 > H)) continue;
    double overlap = 0;
    for (const PixelBox& s : subjects) overlap += b.Overlap(s);
    if (overlap < best_overlap) best = c, best_overlap = overlap;
  }
  return best;
}

namespace {
// The frames of one worker context, drawn ahead of the encoder: at most kVideoLaneDepth waiting.
constexpr std::size_t kVideoLaneDepth = 2;

struct VideoRenderLane {
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<Image> ready;  ///< drawn, in this lane's frame order
  std::vector<Image> spare; ///< buffers handed back by the consumer (no allocation per frame)
};
}  // namespace

void RenderFramesInOrder(const FrameRenderer& renderer, Canvas& canvas, const CanvasOptions& canvas_options,
                         const std::vector<double>& times, int threads,
                         const std::function<void(std::size_t, const Image&)>& sink) {
  const std::size_t n = static_cast<std::size_t>(std::max(1, threads));
  Image own;
  if (n == 1) {
    for (std::size_t k = 0; k < times.size(); ++k) {
      renderer.RenderInto(canvas, times[k], own);
      sink(k, own);
    }
    return;
  }
  std::vector<VideoRenderLane> lanes(n);  // lane 0: the calling thread, drawn in place
  std::mutex error_mutex;
  std::exception_ptr error;
  std::atomic<bool> stop{false};
  auto stop_all = [&] {
    stop = true;
    for (VideoRenderLane& lane : lanes) {
      std::lock_guard<std::mutex> lock(lane.mutex);  // no waiter misses the flag between test and sleep
      lane.changed.notify_all();
    }
  };
  std::vector<std::thread> workers;
  for (std::size_t w = 1; w < n; ++w)
    workers.emplace_back([&, w] {
      VideoRenderLane& lane = lanes[w];
      try {
        Canvas mine(canvas_options);  // an OSMesa context of this thread's own
        for (std::size_t k = w; k < times.size(); k += n) {
          Image image;
          {
            std::unique_lock<std::mutex> lock(lane.mutex);
            lane.changed.wait(lock, [&] { return stop || lane.ready.size() < kVideoLaneDepth; });
            if (stop) return;
            if (!lane.spare.empty()) image = std::move(lane.spare.back()), lane.spare.pop_back();
          }
          renderer.RenderInto(mine, times[k], image);
          std::lock_guard<std::mutex> lock(lane.mutex);
          lane.ready.push_back(std::move(image));
          lane.changed.notify_all();
        }
      } catch (...) {
        {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
        }
        stop_all();
      }
    });
  try {
    for (std::size_t k = 0; k < times.size(); ++k) {
      const std::size_t w = k % n;
      if (w == 0) {
        renderer.RenderInto(canvas, times[k], own);
        sink(k, own);
        continue;
      }
      VideoRenderLane& lane = lanes[w];
      Image image;
      {
        std::unique_lock<std::mutex> lock(lane.mutex);
        lane.changed.wait(lock, [&] { return stop || !lane.ready.empty(); });
        if (lane.ready.empty()) break;  // stopped by a worker's error
        image = std::move(lane.ready.front());
        lane.ready.pop_front();
        lane.changed.notify_all();
      }
      sink(k, image);
      std::lock_guard<std::mutex> lock(lane.mutex);
      lane.spare.push_back(std::move(image));
    }
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
    stop_all();
  }
  for (std::thread& t : workers) t.join();
  if (error) std::rethrow_exception(error);
}

VideoStats RenderRunVideo(const LoadedRun& record, const FrameOptions& frame_options_in, const VideoOptions& options,
                          const std::string& path) {
  tracker::ThrowIfInvalid("video options", options.Validate());
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const double cpu0 = CpuSeconds(RUSAGE_SELF), child0 = CpuSeconds(RUSAGE_CHILDREN);
  CanvasOptions canvas_options;
  canvas_options.width = options.width;
  canvas_options.height = options.height;
  canvas_options.samples = options.samples;
  Canvas canvas(canvas_options);
  const std::vector<double> times = VideoFrameTimes(record, options.fps, options.start, options.end);
  // One HUD corner for the whole shot: it moves only at a scene cut, and a video has none.
  FrameOptions frame_options = frame_options_in;
  frame_options.hud_auto_place = false;
  frame_options.hud_corner = VideoHudCorner(record, frame_options, times, canvas);
  const FrameRenderer renderer(record, frame_options);
  // On a terminal only: a bar with ETA, as `mc` draws it (io/progress.h).
  io::ProgressMeter bar(options.progress ? io::ProgressMeter::Mode::kTerminal : io::ProgressMeter::Mode::kOff,
                        "video", "frames", static_cast<int>(times.size()), 40);
  VideoEncoder encoder(path, options);
  VideoStats stats;
  // Render time: the wall time frames took to arrive, less the time spent handing them to ffmpeg.
  double encode_seconds = 0;
  const auto r0 = Clock::now();
  RenderFramesInOrder(renderer, canvas, canvas_options, times, options.render_threads,
                      [&](std::size_t k, const Image& frame) {
                        const auto e0 = Clock::now();
                        encoder.AddFrame(frame);
                        encode_seconds += std::chrono::duration<double>(Clock::now() - e0).count();
                        if (bar.active() && (k % 5 == 0 || k + 1 == times.size())) {
                          const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
                          char fps[48];
                          std::snprintf(fps, sizeof(fps), ", %.1f fps", seconds > 0 ? (k + 1) / seconds : 0.0);
                          bar.Update(static_cast<int>(k + 1), fps);
                        }
                      });
  const double render_seconds = std::chrono::duration<double>(Clock::now() - r0).count() - encode_seconds;
  encoder.Finish();
  stats.frames = encoder.frames();
  stats.video_seconds = stats.frames / options.fps;
  stats.render_seconds = render_seconds;
  stats.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  stats.cpu_seconds = CpuSeconds(RUSAGE_SELF) - cpu0;
  stats.encoder_cpu_seconds = CpuSeconds(RUSAGE_CHILDREN) - child0;
  return stats;
}

}  // namespace shapetrack::render
