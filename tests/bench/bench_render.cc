// Render speed: frames per second at 1280x720 (draw + resolve + read-back; arg 0 default, 1 with
// beams, 2 with 4x MSAA instead of fringe anti-aliasing), and the whole
// video pipeline (render + ffmpeg x264 encode) on a synthetic 4 s run, reported as
// seconds of wall time per second of video (< 1 means faster than real time).
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <unistd.h>

#include "shapetrack/render/video.h"
#include "shapetrack/io/files.h"

namespace shapetrack::render {
namespace {

// A busy scene: the ego, 6 cars with grid tracks (40 x 20 cells), 400 points per scan.
std::string WriteBusyRun(double duration) {
  const std::string dir = (std::filesystem::temp_directory_path() / ("shapetrack-bench-render-" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(dir);
  std::ostringstream truth, scans, tracks, shapes, grids, objects;
  truth << "time,object,x,y,yaw,vx,vy,yaw_rate,cog_x,cog_y\n";
  scans << "time,sensor,layer,azimuth,range,x,y,label,true_x,true_y\n";
  tracks << "time,tracker,track,object,x,y,yaw,v,yaw_rate,vx,vy,anchor_x,anchor_y\n";
  shapes << "time,tracker,track,vertex,x,y\n";
  objects << "{\"ego\": {\"polygon\": [[-1,-0.9],[3.8,-0.9],[3.8,0.9],[-1,0.9]], \"kind\": \"ego\"}";
  for (int c = 0; c < 6; ++c)
    objects << ", \"car" << c << "\": {\"polygon\": [[-2.3,-0.9],[2.3,-0.9],[2.3,0.9],[-2.3,0.9]], \"kind\": \"car\"}";
  objects << "}";
  auto F = [](double v) { return io::FormatFixed(v, 4); };
  std::string hex;
  for (int i = 0; i < 40 * 20; ++i) hex += (i % 7 == 0) ? "f0" : (i % 3 == 0 ? "10" : "80");
  for (int k = 0; k * 0.08 <= duration + 1e-9; ++k) {
    const double t = k * 0.08;
    truth << F(t) << ",ego," << F(10 * t) << ",0,0,10,0,0," << F(10 * t) << ",0\n";
    for (int c = 0; c < 6; ++c) {
      const double x = 15 + 8 * c + 5 * t, y = (c % 2 ? 3.5 : -3.5);
      truth << F(t) << ",car" << c << "," << F(x) << "," << F(y) << ",0,5,0,0," << F(x) << "," << F(y) << "\n";
      tracks << F(t) << ",grid," << c << ",car" << c << "," << F(x) << "," << F(y) << ",0,5,0,5,0," << F(x - 1) << "," << F(y) << "\n";
      tracks << F(t) << ",kf," << 10 + c << ",car" << c << "," << F(x - 2) << "," << F(y) << ",0,5,0,5,0," << F(x - 2) << "," << F(y) << "\n";
      const double hx[4] = {-2.2, 2.2, 2.2, -2.2}, hy[4] = {-0.85, -0.85, 0.85, 0.85};
      for (int v = 0; v < 4; ++v) shapes << F(t) << ",grid," << c << "," << v << "," << F(x + hx[v]) << "," << F(y + hy[v]) << "\n";
      grids << "{\"time\":" << F(t) << ",\"tracker\":\"grid\",\"track\":" << c << ",\"cell_size\":0.15,\"width\":40,\"height\":20,"
            << "\"world_T_grid\":[" << F(x - 3) << "," << F(y - 1.5) << ",0],\"p\":\"" << hex << "\"}\n";
    }
    for (int i = 0; i < 400; ++i) {
      const double a = -0.9 + 1.8 * i / 400.0, r = 10 + 30 * std::abs(std::sin(i * 0.37));
      scans << F(t - 0.08 + 0.08 * i / 400.0) << "," << i % 2 << "," << i % 4 << "," << F(a) << "," << F(r) << ","
            << F(r * std::cos(a)) << "," << F(r * std::sin(a)) << ",,0,0\n";
    }
  }
  io::WriteFileAtomic(dir + "/truth.csv", truth.str());
  io::WriteFileAtomic(dir + "/scans.csv", scans.str());
  io::WriteFileAtomic(dir + "/tracks.csv", tracks.str());
  io::WriteFileAtomic(dir + "/shapes.csv", shapes.str());
  io::WriteFileAtomic(dir + "/grids.jsonl", grids.str());
  io::WriteFileAtomic(dir + "/objects.json", objects.str());
  io::WriteFileAtomic(dir + "/run.json",
                           R"({"scenario": "bench", "trackers": ["grid", "kf"], "scan_period": 0.08, "sensors": [
 {"id": 0, "x": 3.6, "y": 0.8, "yaw": 0.26, "min_azimuth": -0.74, "max_azimuth": 0.74, "max_range": 200},
 {"id": 1, "x": 3.6, "y": -0.8, "yaw": -0.26, "min_azimuth": -0.74, "max_azimuth": 0.74, "max_range": 200}]})");
  return dir;
}

void BM_RenderFrame1280x720(benchmark::State& state) {
  const std::string dir = WriteBusyRun(2.0);
  const LoadedRun rec = LoadRun(dir);
  FrameOptions fo;
  fo.draw_beams = state.range(0) == 1;
  // arg 3: without the sensors' fields of view, the large static-in-the-ego-frame layer a cache
  // would hold: the most caching it could save (issue 28, item 9).
  fo.draw_fov = state.range(0) != 3;
  const FrameRenderer renderer(rec, fo);
  CanvasOptions co;
  co.samples = state.range(0) == 2 ? 4 : 1;  // arg 2: 4x MSAA instead of fringe anti-aliasing
  // arg 4: shapes through the glyph shader, as before issue 28 item 9 (the same pixels): the
  // baseline of /0 in the same run.
  co.glyph_shader_for_shapes = state.range(0) == 4;
  Canvas canvas(co);
  double t = 0;
  for (auto _ : state) {
    Image img = renderer.Render(canvas, t);
    benchmark::DoNotOptimize(img.rgb.data());
    t = std::fmod(t + 0.04, 2.0);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_RenderFrame1280x720)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

void BM_Video1280x720(benchmark::State& state) {
  const double duration = 4.0;
  const std::string dir = WriteBusyRun(duration);
  const LoadedRun rec = LoadRun(dir);
  VideoOptions vo;
  vo.progress = false;
  vo.render_threads = static_cast<int>(state.range(0));  // OSMesa contexts drawing at once
  double wall = 0, video = 0, cpu = 0;
  for (auto _ : state) {
    const VideoStats s = RenderRunVideo(rec, FrameOptions{}, vo, dir + "/bench.mp4");
    wall += s.wall_seconds;
    video += s.video_seconds;
    cpu += s.cpu_seconds + s.encoder_cpu_seconds;
  }
  state.counters["wall_per_video_second"] = wall / video;
  // Load-independent: CPU seconds (render threads + ffmpeg) per second of video; below 2 means
  // real time is reachable on 2 idle cores.
  state.counters["cpu_per_video_second"] = cpu / video;
  state.counters["fps"] = benchmark::Counter(vo.fps * video / wall);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_Video1280x720)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace shapetrack::render
