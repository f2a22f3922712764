// The video is checked with ffprobe: frame count, duration, codec and pixel format.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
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
