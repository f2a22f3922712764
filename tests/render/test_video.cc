// The video is checked with ffprobe: frame count, duration, codec and pixel format.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "shapetrack/render/canvas.h"
#include "shapetrack/render/video.h"
#include "synthetic_run.h"

namespace shapetrack::render {
namespace {

std::string Capture(const std::string& cmd) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  if (!pipe) return "";
  std::string out;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe.get())) > 0) out.append(buf.data(), n);
  return out;
}

TEST(Video, FfprobeSeesH264Yuv420pWithEveryFrameAtRealTime) {
  ASSERT_EQ(std::system("command -v ffprobe >/dev/null && command -v ffmpeg >/dev/null"), 0)
      << "ffmpeg/ffprobe are project dependencies (apt-get install ffmpeg)";
  const std::string dir = testing::TestDir("Video");
  testing::WriteSyntheticRun(dir);
  const LoadedRun rec = LoadRun(dir);
  VideoOptions o;
  o.width = 320;
  o.height = 180;
  o.fps = 10;
  o.progress = false;
  const std::string out = dir + "/video.mp4";
  const VideoStats stats = RenderRunVideo(rec, FrameOptions{}, o, out);
  EXPECT_EQ(stats.frames, 21);  // 0, 0.1, ..., 2.0 s
  ASSERT_TRUE(std::filesystem::exists(out));
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  const std::string probe = Capture("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                                "stream=codec_name,pix_fmt,width,height,nb_read_frames,avg_frame_rate:format=duration "
                                "-of json '" + out + "'");
  const auto j = nlohmann::json::parse(probe);
  const auto& s = j["streams"][0];
  EXPECT_EQ(s["codec_name"], "h264");
  EXPECT_EQ(s["pix_fmt"], "yuv420p");
  EXPECT_EQ(s["width"], 320);
  EXPECT_EQ(s["height"], 180);
  EXPECT_EQ(s["nb_read_frames"], "21");
  EXPECT_EQ(s["avg_frame_rate"], "10/1");
  EXPECT_NEAR(std::stod(j["format"]["duration"].get<std::string>()), 2.1, 0.05);
}

TEST(Video, OddSizeAndMissingFfmpegAreErrorsAndLeaveNoFile) {
  VideoOptions o;
  o.width = 321;
  EXPECT_EQ(o.Validate(), "width: must be even and in [16, 7680]");
  VideoOptions named;
  named.x264_preset = "paper";  // the tracker preset given to the encoder: refused before anything runs
  EXPECT_NE(named.Validate().find("x264_preset: unknown x264 preset 'paper' (known: ultrafast,"), std::string::npos)
      << named.Validate();
  VideoOptions span;
  span.start = 5.0;
  span.end = 3.0;
  EXPECT_EQ(span.Validate(), "end: must be after start (s from the run's start; negative: the run's end)");
  int w = 0, h = 0;
  ParseSize("640x360", w, h);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 360);
  EXPECT_THROW(ParseSize("640by360", w, h), std::invalid_argument);
  EXPECT_THROW(ParseSize("x360", w, h), std::invalid_argument);
  const std::string dir = testing::TestDir("VideoNoFfmpeg");
  VideoOptions bad;
  bad.ffmpeg = "/nonexistent/ffmpeg";
  EXPECT_THROW(VideoEncoder(dir + "/x.mp4", bad), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.mp4"));
}

TEST(Video, FfmpegFailureIsReportedNotSilent) {
  const std::string dir = testing::TestDir("VideoBadPreset");
  VideoOptions o;
  o.width = 64;
  o.height = 64;
  o.ffmpeg = "false";  // a program that starts and fails at once, as ffmpeg does on a bad stream
  Image frame;
  frame.width = 64;
  frame.height = 64;
  frame.rgb.assign(64 * 64 * 3, 0);
  bool threw = false;
  try {
    VideoEncoder enc(dir + "/x.mp4", o);
    for (int i = 0; i < 50; ++i) enc.AddFrame(frame);
    enc.Finish();
  } catch (const std::runtime_error&) {
    threw = true;
  }
  EXPECT_TRUE(threw);
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.mp4"));
}

// Issue 28, item 2 in the video: one HUD corner for the whole shot (it moves only at a scene cut,
// and a video has none), chosen where it covers the tracked objects least over all its frames:
// with the view of SceneTest.AutoPlacedHudLeavesTheCarVisible car1 crosses the top left, so the
// HUD leaves that corner, and every frame draws it in the same place.
TEST(Video, HudKeepsOneCornerChosenForTheWholeShot) {
  const std::string dir = testing::TestDir("VideoHud");
  testing::WriteSyntheticRun(dir);
  const LoadedRun rec = LoadRun(dir);
  FrameOptions fo;
  fo.camera.view_width = 20;
  fo.camera.look_ahead = 1.5;
  Canvas canvas({640, 360});
  const std::vector<double> times = VideoFrameTimes(rec, 10);
  const LegendCorner corner = VideoHudCorner(rec, fo, times, canvas);
  EXPECT_NE(corner, LegendCorner::kTopLeft);
  // The chosen corner covers less, summed over the frames, than today's top left.
  auto covered = [&](LegendCorner c) {
    FrameOptions o = fo;
    o.hud_corner = c;
    const FrameRenderer r(rec, o);
    int n = 0;
    PixelBox first{};
    for (double t : times) {
      const DrawnFrame d = r.Draw(canvas, t);
      n += HudCovers(d);
      if (t == times.front()) first = d.hud;
      EXPECT_DOUBLE_EQ(d.hud.x0 + (c == LegendCorner::kTopRight || c == LegendCorner::kBottomRight ? d.hud.x1 - d.hud.x0 : 0),
                       first.x0 + (c == LegendCorner::kTopRight || c == LegendCorner::kBottomRight ? first.x1 - first.x0 : 0))
          << "the HUD's anchor corner moved at t = " << t;
    }
    return n;
  };
  EXPECT_LT(covered(corner), covered(LegendCorner::kTopLeft));
  // Without a HUD there is nothing to place.
  fo.draw_hud = false;
  EXPECT_EQ(VideoHudCorner(rec, fo, times, canvas), LegendCorner::kTopLeft);
}

}  // namespace
}  // namespace shapetrack::render

namespace shapetrack::render {
namespace {
std::uint64_t Fnv1aOfFrame(const Image& image) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::uint8_t b : image.rgb) h = (h ^ b) * 1099511628211ull;
  return h;
}

// Issue 28, item 9: frames drawn on several OSMesa contexts at once reach the sink in order and
// are the bytes one context draws, whatever the number of contexts; and so is the video.
TEST(Video, FramesOnSeveralContextsAreTheSameBytesInTheSameOrder) {
  const std::string dir = testing::TestDir("VideoThreads");
  testing::WriteSyntheticRun(dir);
  const LoadedRun rec = LoadRun(dir);
  FrameOptions fo;
  fo.draw_beams = true;
  const FrameRenderer renderer(rec, fo);
  CanvasOptions co{320, 180};
  const std::vector<double> times = VideoFrameTimes(rec, 10);
  ASSERT_EQ(times.size(), 21u);
  auto hashes = [&](int threads) {
    Canvas canvas(co);
    std::vector<std::uint64_t> out;
    RenderFramesInOrder(renderer, canvas, co, times, threads, [&](std::size_t k, const Image& frame) {
      EXPECT_EQ(k, out.size()) << "frame out of order with " << threads << " contexts";
      out.push_back(Fnv1aOfFrame(frame));
    });
    return out;
  };
  const std::vector<std::uint64_t> one = hashes(1);
  ASSERT_EQ(one.size(), times.size());
  EXPECT_NE(one.front(), one.back());  // the frames differ: a shuffled order would show
  for (int threads : {2, 3, 5}) EXPECT_EQ(hashes(threads), one) << threads << " contexts";

  // A sink that throws stops the workers and its exception comes out.
  Canvas canvas(co);
  EXPECT_THROW(RenderFramesInOrder(renderer, canvas, co, times, 3,
                                   [&](std::size_t k, const Image&) {
                                     if (k == 4) throw std::runtime_error("encoder gone");
                                   }),
               std::runtime_error);

  // The encoded file: the same bytes with 1 and 2 contexts.
  VideoOptions o;
  o.width = 320;
  o.height = 180;
  o.fps = 10;
  o.progress = false;
  auto bytes = [&](int threads, const std::string& name) {
    o.render_threads = threads;
    RenderRunVideo(rec, fo, o, dir + "/" + name);
    std::ifstream in(dir + "/" + name, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string v1 = bytes(1, "one.mp4"), v2 = bytes(2, "two.mp4");
  EXPECT_FALSE(v1.empty());
  EXPECT_TRUE(v1 == v2) << "the video's bytes depend on the number of render contexts";
  o.render_threads = 0;
  EXPECT_NE(o.Validate().find("render_threads"), std::string::npos);
}
}  // namespace
}  // namespace shapetrack::render
