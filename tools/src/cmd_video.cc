// `shapetrack video SCENARIO --out FILE.mp4 [--fps F] [--size WxH] [--follow ego|fixed|OBJECT]
// [--seed N] [--trackers ...]` runs the scenario through the trackers (as `run` does) and renders
// the run; `shapetrack video --run DIR --out FILE.mp4` re-renders a recorded run folder.
// `--preset` is the tracker preset (as in run, mc, track); `--x264-preset` the encoder's.
// `--start`/`--end` render a span of the run. Every flag is checked before anything is simulated.
// H.264 in yuv420p through the ffmpeg program; real-time speed by default; progress bars with ETA on a TTY.
#include <cstdio>
#include <memory>
#include <string>

#include "command.h"
#include "render_args.h"
#include "run_args.h"
#include "scan_progress.h"
#include "scenario_args.h"
#include "shapetrack/sim/scenario.h"
#include "shapetrack/eval/runner.h"
#include "shapetrack/render/video.h"

namespace shapetrack::tools {
namespace {

struct VideoArgs {
  std::string scenario;
  std::string run_dir;
  std::string out;
  std::string keep;
  double fps = 25.0;
  ViewArgs view_args;
  double view = 0.0;
  std::string x264_preset = "ultrafast";
  int render_threads = render::VideoOptions{}.render_threads;
  int crf = 23;
  double start = 0.0;
  double end = -1.0;
  TrackerArgs trackers;
};

void AddVideo(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<VideoArgs>();
  CLI::App* cmd = app.add_subcommand("video", "Render a headless H.264 video of a scenario run or a recorded run");
  cmd->add_option("scenario", args->scenario, "scenario YAML file (runs it through the trackers first)");
  cmd->add_option("--run", args->run_dir, "re-render this recorded run folder instead")->check(CLI::ExistingDirectory);
  cmd->add_option("--out", args->out, "output .mp4 file")->required();
  cmd->add_option("--fps", args->fps, "frames per second (the video plays in real time)")->capture_default_str();
  AddViewArgs(*cmd, args->view_args, "ego", "run seed (with SCENARIO)", "draw the laser beams of each sweep");
  cmd->add_option("--view", args->view, "width of the view in m for the follow cameras (default 70 ego, 40 object)");
  cmd->add_option("--keep-run", args->keep, "with SCENARIO: keep the run folder here instead of a temporary one");
  cmd->add_option("--x264-preset", args->x264_preset, "x264 encoder preset (ultrafast ... veryslow)")
      ->capture_default_str();
  cmd->add_option("--crf", args->crf, "x264 quality, 0-51, lower is better")->capture_default_str();
  cmd->add_option("--render-threads", args->render_threads,
                  "frames drawn at once, each on its own OSMesa context (1-16; the video's bytes do not depend on it)")
      ->capture_default_str();
  cmd->add_option("--start", args->start, "first frame at this time, s from the run's start")->capture_default_str();
  cmd->add_option("--end", args->end, "last frame at this time, s from the run's start (default: the run's end)");
  AddTrackerArgs(*cmd, args->trackers, /*with_perturb=*/true);  // --preset is the tracker preset, as everywhere
  cmd->callback([args, &exit_code]() {
    if (args->scenario.empty() == args->run_dir.empty())
      throw BadInput("video: give either SCENARIO or --run DIR (exactly one)");
    render::VideoOptions vo;
    render::FrameOptions fo;
    try {
      render::ParseSize(args->view_args.size, vo.width, vo.height);
      vo.fps = args->fps;
      vo.x264_preset = args->x264_preset;
      vo.render_threads = args->render_threads;
      vo.crf = args->crf;
      vo.start = args->start;
      vo.end = args->end;
      fo.camera = render::CameraFromString(args->view_args.follow);
      if (args->view > 0) fo.camera.view_width = args->view;
      fo.draw_beams = args->view_args.beams;
    } catch (const std::invalid_argument& e) {
      throw BadInput(std::string("video: ") + e.what());
    }
    RequireValid("video", vo.Validate());
    RequireValid("video", fo.Validate());
    std::unique_ptr<TempDir> tmp;
    std::string dir = args->run_dir;
    if (!args->scenario.empty()) {
      eval::RunOptions options;
      options.scenario_path = args->scenario;
      options.seed = args->view_args.seed;
      ApplyTrackerArgs(args->trackers, options);
      if (args->keep.empty()) {
        tmp = std::make_unique<TempDir>("shapetrack-video");
        dir = tmp->path();
      } else {
        dir = args->keep;
      }
      options.out_dir = dir;
      RequireValid("video", options.Validate());
      // Every flag is checked before anything is simulated: the span against the scenario too.
      const sim::LoadResult scenario = sim::LoadScenarioFile(args->scenario);
      if (scenario.scenario && !(args->start < scenario.scenario->duration))
        throw BadInput("video: --start " + std::to_string(args->start) + " s is not before the scenario's end (" +
                       std::to_string(scenario.scenario->duration) + " s)");
      ScanProgress progress("video");  // the run's scans, then the frames: bars with ETA on a terminal
      progress.Attach(options);
      const eval::RunResult result =
          InRunScope(options.seed, options.trackers, [&] { return eval::RunScenario(options); });
      std::fprintf(stderr, "video: ran %s (seed %llu, %d scans) in %.1f s\n", result.scenario.c_str(),
                   static_cast<unsigned long long>(result.seed), result.scans, result.wall_seconds);
    }
    const render::LoadedRun record = render::LoadRun(dir);
    if (fo.camera.mode == render::CameraMode::kFollowObject && !record.truth.count(fo.camera.object))
      throw BadInput("video: --follow: no object '" + fo.camera.object + "' in the run");
    const render::VideoStats stats = render::RenderRunVideo(record, fo, vo, args->out);
    std::fprintf(stderr, "video: %d frames (%.2f s of video) in %.1f s (render %.1f s; CPU %.1f s + ffmpeg %.1f s) -> %s\n",
                 stats.frames, stats.video_seconds, stats.wall_seconds, stats.render_seconds, stats.cpu_seconds,
                 stats.encoder_cpu_seconds, args->out.c_str());
    exit_code = 0;
  });
}

}  // namespace
}  // namespace shapetrack::tools

SHAPETRACK_COMMAND("video", &shapetrack::tools::AddVideo);
