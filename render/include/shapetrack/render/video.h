// Headless videos of recorded runs: frames from FrameRenderer piped as raw RGB into the ffmpeg
// program (H.264, yuv420p so every player accepts it), written to a temporary name and renamed.
#pragma once

#include <functional>
#include <string>
#include <sys/types.h>

#include "shapetrack/render/image.h"
#include "shapetrack/render/run_record.h"
#include "shapetrack/render/scene.h"

namespace shapetrack::render {

struct VideoOptions {
  int width = 1280;   ///< even (yuv420p)
  int height = 720;   ///< even
  double fps = 25.0;  ///< frames per second of video; frames sample the run at 1/fps, so the video plays in real time
  int crf = 23;                        ///< x264 quality (lower = better, bigger)
  /// x264 preset. ultrafast: ~3x less encoder CPU than veryfast for ~2.5x the file size
  /// (top views compress well: ~6 MB for 20 s at 1280x720).
  std::string x264_preset = "ultrafast";
  std::string ffmpeg = "ffmpeg";       ///< program name or path
  /// Progress bar on stderr: shown only when stderr is a terminal.
  bool progress = true;
  int samples = 1;                     ///< MSAA samples; 1 = fringe anti-aliasing (faster)
  /// The span of the run to render, s from its start: frames from `start` to `end` (negative:
  /// the run's end). `video --start/--end`.
  double start = 0.0;
  double end = -1.0;
  /// Frames drawn at once, each on an OSMesa context of its own (the calling thread's and
  /// render_threads - 1 worker threads'; issue 28, item 9), so one frame's front end overlaps
  /// another's rasterization. The frames are the same bytes and reach ffmpeg in the same order
  /// whatever the number (RenderFramesInOrder). 1 by default: on the shared 2-core machine two
  /// contexts measured 1.06-1.16x the wall time of one (+44 MB), llvmpipe already rasterizing on every
  /// core (docs/performance.md); more may pay on an idle or larger machine.
  int render_threads = 1;

  /// Problems as "key.path: message; ..." (empty if valid), collected with tracker::OptionErrors
  /// (tracker/core/validation.h), like every options struct.
  [[nodiscard]] std::string Validate() const;
};

/// Parses "WxH" (e.g. "1280x720"); throws std::invalid_argument.
void ParseSize(const std::string& text, int& width, int& height);

/// One ffmpeg process fed raw RGB frames through a pipe.
class VideoEncoder {
 public:
  /// Starts ffmpeg writing to a temporary file next to `path`. Throws std::runtime_error.
  VideoEncoder(const std::string& path, const VideoOptions& options);
  /// Without Finish(): ffmpeg is stopped and the temporary file removed.
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  /// Throws std::runtime_error if the image has the wrong size or ffmpeg died.
  void AddFrame(const Image& frame);
  /// Closes the pipe, waits for ffmpeg, checks its status and renames the file into place.
  void Finish();
  int frames() const { return frames_; }

 private:
  void Abort();
  std::string path_, tmp_path_;
  bool armed_ = false;  ///< owns the SIGINT/SIGTERM handlers that remove tmp_path_
  VideoOptions options_;
  int fd_ = -1;
  pid_t pid_ = -1;
  int frames_ = 0;
  bool finished_ = false;
};

struct VideoStats {
  int frames = 0;
  double video_seconds = 0.0;   ///< frames / fps
  double wall_seconds = 0.0;    ///< render + encode
  double render_seconds = 0.0;  ///< drawing + read-back only
  double cpu_seconds = 0.0;     ///< CPU of this process (all threads, llvmpipe's included)
  double encoder_cpu_seconds = 0.0;  ///< CPU of the ffmpeg child
};

/// Frame times of a video of the run: t0 + k / fps for every k with t <= end.
/// `start`, `end`: VideoOptions' span (s from the run's start; end < 0: to its end). A span that
/// lies beyond the run is an io::InputError naming the run's times.
std::vector<double> VideoFrameTimes(const LoadedRun& record, double fps, double start = 0.0, double end = -1.0);

/// The x264 presets ffmpeg knows (VideoOptions::x264_preset), fastest first.
const std::vector<std::string>& X264Presets();

/// The HUD's corner for one scene of a video, kept in all its frames (issue 28, item 2): the corner
/// whose HUD box overlaps the frames' subjects (FrameRenderer::SubjectsAt: true outlines, track
/// hulls, reference points) least, summed over `times`; top left wins ties. The HUD's size is its
/// largest in the first, middle and last frame (drawn into `canvas`). A video is one scene: one
/// continuous camera from its start to its end (no cut), so its HUD never moves.
LegendCorner VideoHudCorner(const LoadedRun& record, const FrameOptions& frame_options, const std::vector<double>& times,
                            Canvas& canvas);

/// Draws the frame at each of `times` with `renderer` and hands it to `sink(k, image)` in the
/// order of `times`, on `threads` OSMesa contexts at once: `canvas` (the caller's, used in the
/// calling thread) and threads - 1 canvases with `canvas_options` in worker threads, frame k on
/// context k % threads, at most 2 frames a worker ahead. Each frame is drawn from scratch (Clear)
/// from the const renderer, so the images are byte-identical whatever `threads`. An exception of
/// `sink` or of a worker stops the others and is rethrown here.
void RenderFramesInOrder(const FrameRenderer& renderer, Canvas& canvas, const CanvasOptions& canvas_options,
                         const std::vector<double>& times, int threads,
                         const std::function<void(std::size_t, const Image&)>& sink);

/// Renders every frame of the run and encodes it to `path` (.mp4); the HUD in the corner
/// VideoHudCorner chooses for the video (frame_options.hud_corner is not read).
VideoStats RenderRunVideo(const LoadedRun& record, const FrameOptions& frame_options, const VideoOptions& options,
                          const std::string& path);

}  // namespace shapetrack::render
