// Pixel tests of scene frames drawn from a synthetic run folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "shapetrack/render/scene.h"
#include "synthetic_run.h"

namespace shapetrack::render {
namespace {

using testing::TestDir;
using testing::WriteSyntheticRun;

struct Fixture : ::testing::Test {
  void SetUp() override {
    dir = TestDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    WriteSyntheticRun(dir);
    rec = LoadRun(dir);
  }
  std::string dir;
  LoadedRun rec;
};

FrameOptions Bare() {
  FrameOptions o;
  o.camera.mode = CameraMode::kFixed;
  o.draw_legend = o.draw_hud = o.label_objects = o.draw_grids = o.draw_fov = o.draw_points = false;
  return o;
}

std::array<int, 3> At(const Image& img, const Vec2& p) {
  const auto* px = img.Pixel(static_cast<int>(p.x()), static_cast<int>(p.y()));
  return {px[0], px[1], px[2]};
}

using SceneTest = Fixture;

TEST_F(SceneTest, TruthPolygonsCoverTheirPixels) {
  Canvas canvas({320, 200});
  FrameRenderer r(rec, Bare());
  const double t = 1.0;
  const Image img = r.Render(canvas, t);
  WritePng(img, dir + "/frame.png");
  const View view = r.ViewAt(t, 320, 200);
  // Inside car1 (translucent blue over the background): blue dominates.
  const auto car = At(img, view.ToPixel({testing::Car1X(t) + 1.5, testing::kCar1Y + 0.5}));
  EXPECT_GT(car[2], car[0] + 15);
  // Inside the ego (dark fill).
  const auto ego = At(img, view.ToPixel({10.0 * t + 1.4, 0.0}));
  EXPECT_LT(ego[0], 80);
  // The static L: its arm is filled, its notch is not.
  const auto wall = At(img, view.ToPixel({26.0, -7.0}));
  EXPECT_LT(wall[0], 160);
  const auto notch = At(img, view.ToPixel({26.0, -5.0}));
  EXPECT_GT(notch[0], 200);
  // Far from everything: background.
  const auto bg = At(img, view.ToPixel({0.0, -9.0}));
  EXPECT_GT(bg[0], 220);
}

TEST_F(SceneTest, GridMapAnchorAndReferenceAreDrawnWhereTheRecordSays) {
  Canvas canvas({640, 400});
  FrameOptions o = Bare();
  o.draw_grids = true;
  o.camera = CameraFromString("car1");
  o.camera.view_width = 16;
  FrameRenderer r(rec, o);
  const double t = 1.2;
  const Image img = r.Render(canvas, t);
  WritePng(img, dir + "/frame.png");
  const View view = r.ViewAt(t, 640, 400);
  const double cx = testing::Car1X(t);
  EXPECT_NEAR(view.center.x(), cx, 1e-6);
  // Anchor: red dot, 1 m behind the car center (x + 1).
  const auto anchor = At(img, view.ToPixel({cx + 1.0, testing::kCar1Y}));
  EXPECT_GT(anchor[0], 180);
  EXPECT_LT(anchor[1], 80);
  // Reference: cyan dot 0.1 m ahead.
  const auto ref = At(img, view.ToPixel({cx - 0.1, testing::kCar1Y}));
  EXPECT_LT(ref[0], 80);
  EXPECT_GT(ref[2], 150);
  // Occupied cells at the car's front (car x > 1.9, i.e. world x < cx - 1.9): dark gray.
  const auto occ = At(img, view.ToPixel({cx - 2.1, testing::kCar1Y - 0.5}));
  EXPECT_LT(occ[0], 110);
  EXPECT_NEAR(occ[0], occ[1], 15);  // gray, tinted only by the translucent truth fill
  // Free cells outside the car but inside the grid: near white.
  const auto free_cell = At(img, view.ToPixel({cx, testing::kCar1Y + 1.3}));
  EXPECT_GT(free_cell[0], 225);
}

TEST_F(SceneTest, ScanPointsUseTheirLayerColor) {
  Canvas canvas({640, 400});
  FrameOptions o = Bare();
  o.draw_points = true;
  o.camera = CameraFromString("car1");
  o.camera.view_width = 12;
  FrameRenderer r(rec, o);
  const double t = 0.8;
  const Image img = r.Render(canvas, t);
  const View view = r.ViewAt(t, 640, 400);
  int matched = 0;
  for (const PointRecord* p : rec.PointsIn(t - rec.scan_period, t)) {
    const auto c = At(img, view.ToPixel(p->p_world));
    const Color want = LayerColor(p->layer);
    if (std::abs(c[0] - want.r * 255) < 30 && std::abs(c[1] - want.g * 255) < 30 && std::abs(c[2] - want.b * 255) < 30)
      ++matched;
  }
  EXPECT_GE(matched, 7);
}

TEST_F(SceneTest, HudAndLegendDrawText) {
  Canvas canvas({640, 360});
  FrameOptions o = Bare();
  FrameRenderer bare(rec, o);
  const Image without = bare.Render(canvas, 1.0);
  o.draw_hud = o.draw_legend = true;
  FrameRenderer full(rec, o);
  const Image with = full.Render(canvas, 1.0);
  auto dark = [](const Image& img, int x0, int y0, int x1, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) n += img.Pixel(x, y)[0] < 90;
    return n;
  };
  EXPECT_EQ(dark(without, 10, 10, 200, 40), 0);
  EXPECT_GT(dark(with, 10, 10, 200, 40), 30);          // title and time
  EXPECT_GT(dark(with, 440, 10, 630, 120), 30);         // legend entries
}

TEST_F(SceneTest, FollowEgoKeepsTheEgoInViewAndLooksAhead) {
  FrameOptions o;
  FrameRenderer r(rec, o);
  const View v0 = r.ViewAt(0.0, 1280, 720), v1 = r.ViewAt(2.0, 1280, 720);
  EXPECT_NEAR(v1.center.x() - v0.center.x(), 20.0, 1e-6);
  EXPECT_GT(v0.center.x(), 0.0);
  const Vec2 ego = v1.ToPixel({20.0, 0.0});
  EXPECT_GT(ego.x(), 0);
  EXPECT_LT(ego.x(), 640);
  o.camera = CameraFromString("nobody");
  EXPECT_THROW(FrameRenderer(rec, o), std::invalid_argument);
}

TEST_F(SceneTest, FixedCameraFitsTheWholeRun) {
  FrameOptions o = Bare();
  FrameRenderer r(rec, o);
  const View v = r.ViewAt(0.0, 400, 300);
  for (const Vec2& w : {Vec2(-1.0, 0.0), Vec2(42.3, 4.4), Vec2(30.0, -8.0), Vec2(23.8, 0.9)}) {
    const Vec2 p = v.ToPixel(w);
    EXPECT_GE(p.x(), 0);
    EXPECT_LE(p.x(), 400);
    EXPECT_GE(p.y(), 0);
    EXPECT_LE(p.y(), 300);
  }
}

TEST_F(SceneTest, GridSnapshotShowsOccupiedCellsAndHull) {
  Canvas canvas({64, 64});
  const auto grids = rec.FinalGrids();
  ASSERT_EQ(grids.size(), 1u);
  const Image img = RenderGridSnapshot(canvas, rec, *grids[0], 240);
  ASSERT_EQ(img.width, 240);
  int dark = 0, green = 0;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 240; ++x) {
      const auto* p = img.Pixel(x, y);
      dark += p[0] < 60 && p[1] < 60 && p[2] < 60;
      green += p[1] > 130 && p[0] < 60 && p[2] < 60;
    }
  EXPECT_GT(dark, 100);
  EXPECT_GT(green, 100);
}

TEST(Occupancy, GrayLevelsFollowThePaper) {
  EXPECT_GT(OccupancyColor(0).r, OccupancyColor(128).r);
  EXPECT_GT(OccupancyColor(128).r, OccupancyColor(255).r);
  EXPECT_NEAR(OccupancyColor(128).r * 255, 200, 2);  // unknown: light gray
  EXPECT_LT(OccupancyColor(255).r * 255, 30);        // occupied: dark
}

}  // namespace
}  // namespace shapetrack::render

namespace shapetrack::render {
namespace {
TEST_F(SceneTest, FullFrameArtifact) {
  // A full-size frame with every layer on, kept for people to look at.
  Canvas canvas({1280, 720});
  FrameOptions o;
  o.draw_beams = true;
  FrameRenderer r(rec, o);
  const Image img = r.Render(canvas, 1.2);
  WritePng(img, dir + "/frame_1280x720.png");
  int distinct = 0;
  std::set<int> colors;
  for (int y = 0; y < 720; y += 3)
    for (int x = 0; x < 1280; x += 3) {
      const auto* p = img.Pixel(x, y);
      colors.insert(p[0] << 16 | p[1] << 8 | p[2]);
    }
  distinct = static_cast<int>(colors.size());
  EXPECT_GT(distinct, 50);
}
}  // namespace
}  // namespace shapetrack::render

namespace shapetrack::render {
namespace {
// warnings.csv marks the frame: a red frame and the warning track's hull in red while the grid
// tracker warns (t in [1.0, 1.4]), nothing red at the border before; the banner names it.
TEST(SceneWarnings, AWarningMarksTheFrameAndTheTrack) {
  const std::string dir = testing::TestDir("SceneWarnings");
  testing::SyntheticRunOptions so;
  so.with_warnings = true;
  testing::WriteSyntheticRun(dir, so);
  const LoadedRun rec = LoadRun(dir);
  ASSERT_FALSE(rec.warnings.empty());
  const auto at = rec.WarningsAt(1.2, 1.5 * rec.scan_period);
  ASSERT_EQ(at.size(), 2u);  // the latest row of (grid, car1) and (kf, car1)
  Canvas canvas({640, 400});
  FrameOptions o = Bare();
  o.camera = CameraFromString("car1");
  o.camera.view_width = 16;
  FrameRenderer r(rec, o);
  auto red = [](const std::array<int, 3>& c) { return c[0] > 180 && c[1] < 70 && c[2] < 90; };
  const Image warn = r.Render(canvas, 1.2);
  WritePng(warn, dir + "/warning.png");
  EXPECT_TRUE(red(At(warn, {2, 200})));
  EXPECT_TRUE(red(At(warn, {320, 397})));
  // The grid hull's right edge (world x = cx + 2.2) is red, not green.
  const View view = r.ViewAt(1.2, 640, 400);
  EXPECT_TRUE(red(At(warn, view.ToPixel({testing::Car1X(1.2) + 2.2, testing::kCar1Y}))));
  // Banner at the bottom center: dark text pixels in a white box.
  int dark = 0;
  for (int y = 300; y < 390; ++y)
    for (int x = 200; x < 440; ++x) dark += warn.Pixel(x, y)[1] < 90;
  EXPECT_GT(dark, 30);
  // Before the warning: no red frame; without warnings.csv: none either.
  EXPECT_FALSE(red(At(r.Render(canvas, 0.5), {2, 200})));
  const std::string plain_dir = testing::TestDir("SceneNoWarnings");
  testing::WriteSyntheticRun(plain_dir);
  const LoadedRun plain = LoadRun(plain_dir);
  EXPECT_TRUE(plain.warnings.empty());
  FrameRenderer rp(plain, o);
  EXPECT_FALSE(red(At(rp.Render(canvas, 1.2), {2, 200})));
}
TEST(LegendPlacement, AvoidsTheDrawnObjectWhenACornerIsFree) {
  const int W = 960, H = 540;
  const double w = 220, h = 180, margin = 8;
  const PixelBox hud{8, 8, 300, 80}, bar{8, 490, 160, 540};
  // Nothing drawn: today's top-right corner.
  EXPECT_EQ(ChooseLegendCorner(w, h, W, H, margin, hud, bar, {hud, bar}), LegendCorner::kTopRight);
  // A car under the top-right corner: the legend moves to a corner that does not touch it.
  const PixelBox car{800, 40, 900, 90};
  const LegendCorner c = ChooseLegendCorner(w, h, W, H, margin, hud, bar, {hud, bar, car});
  EXPECT_NE(c, LegendCorner::kTopRight);
  EXPECT_EQ(LegendBox(c, w, h, W, H, margin, hud, bar).Overlap(car), 0.0);
  EXPECT_EQ(LegendBox(c, w, h, W, H, margin, hud, bar).Overlap(hud), 0.0);
  // Objects in both right corners: the left side, below the HUD / above the scale bar.
  const PixelBox low{800, 400, 900, 500};
  const LegendCorner l = ChooseLegendCorner(w, h, W, H, margin, hud, bar, {hud, bar, car, low});
  EXPECT_TRUE(l == LegendCorner::kTopLeft || l == LegendCorner::kBottomLeft);
  const PixelBox lb = LegendBox(l, w, h, W, H, margin, hud, bar);
  for (const PixelBox& b : {hud, bar, car, low}) EXPECT_EQ(lb.Overlap(b), 0.0);
  // Everything covered equally: the tie keeps top-right.
  const PixelBox all{0, 0, double(W), double(H)};
  EXPECT_EQ(ChooseLegendCorner(w, h, W, H, margin, hud, bar, {all}), LegendCorner::kTopRight);
}

// In a frame: car1 sits under the top-right legend at t = 0.16 (the first scan with tracks, whose
// entries the legend lists) in the follow-ego view (70 m wide, looking 14 m ahead); with automatic
// placement the legend leaves it.
TEST_F(SceneTest, AutoPlacedLegendLeavesTheCarVisible) {
  const double kT = 0.16;
  Canvas canvas({640, 360});
  FrameOptions o;
  o.draw_grids = false;
  o.camera.look_ahead = 0.2;  // the view's center 14 m ahead of the ego: car1 at x = 40 is far right
  FrameRenderer fixed_place(rec, o);
  o.legend_auto_place = true;
  FrameRenderer auto_place(rec, o);
  const View view = auto_place.ViewAt(kT, 640, 360);
  // A point of car1 1.8 m behind its center (it drives towards -x): the right end of its outline.
  const Vec2 car = view.ToPixel(Vec2(testing::Car1X(kT) + 1.8, testing::kCar1Y));
  ASSERT_GT(car.x(), 320);  // right half: under the default legend's corner if it is high enough
  const Image a = auto_place.Render(canvas, kT);
  const Image f = fixed_place.Render(canvas, kT);
  EXPECT_NE(a.rgb, f.rgb);  // the legend moved
  // Without a legend at the car: the pixel at the car's center is the same with and without one.
  o.draw_legend = false;
  FrameRenderer none(rec, o);
  const Image n = none.Render(canvas, kT);
  EXPECT_NE(At(f, car), At(n, car));  // the top-right legend hides the car's center
  EXPECT_EQ(At(a, car), At(n, car));  // the placed one does not
  // The same in boxes (what the report's data-legend-covers counts): the fixed legend covers a
  // subject (car1's outline, its tracks' hulls and reference points), the placed one none.
  const DrawnFrame drawn_fixed = fixed_place.Draw(canvas, kT);
  const DrawnFrame drawn_auto = auto_place.Draw(canvas, kT);
  ASSERT_FALSE(drawn_auto.subjects.empty());
  for (const PixelBox& b : drawn_auto.subjects) {  // clipped to the frame
    EXPECT_GE(b.x0, 0.0);
    EXPECT_LE(b.x1, 640.0);
  }
  EXPECT_GT(LegendCovers(drawn_fixed), 0);
  EXPECT_EQ(LegendCovers(drawn_auto), 0);
}

// The legend is built from the styles a frame drew (issue 28, item 3): a box track's dashed
// outline and reference dot are listed when one is drawn in the frame, and not otherwise.
// `box_offset` moves the box estimate (hull and reference) by that much in the world.
LoadedRun WithBoxTrackForLegend(LoadedRun rec, const Vec2& box_offset) {
  std::vector<TrackRecord> box;
  for (const TrackRecord& tr : rec.tracks) {
    if (tr.tracker != "kf") continue;
    TrackRecord b = tr;
    b.tracker = "box";
    b.track = 3;
    b.reference += box_offset;
    b.anchor = b.reference;
    const double x = testing::Car1X(tr.time) + box_offset.x(), y = testing::kCar1Y + box_offset.y();
    b.hull = {Vec2(x - 2.3, y - 0.9), Vec2(x + 2.3, y - 0.9), Vec2(x + 2.3, y + 0.9), Vec2(x - 2.3, y + 0.9)};
    box.push_back(b);
  }
  rec.tracks.insert(rec.tracks.end(), box.begin(), box.end());
  std::stable_sort(rec.tracks.begin(), rec.tracks.end(),
                   [](const TrackRecord& a, const TrackRecord& b) { return a.time < b.time; });
  rec.trackers.push_back("box");
  return rec;
}

bool LegendListsEntry(const DrawnFrame& d, const std::string& label) {
  return std::find(d.legend.begin(), d.legend.end(), label) != d.legend.end();
}

TEST_F(SceneTest, LegendListsTheBoxOutlineOnlyWhenOneIsDrawn) {
  Canvas canvas({640, 360});
  FrameOptions o;
  o.camera.mode = CameraMode::kFixed;
  // Without a box track: nothing of the box tracker, but every style the frame has.
  {
    const FrameRenderer r(rec, o);
    const DrawnFrame d = r.Draw(canvas, 1.0);
    for (const char* want : {"truth", "ego", "static obstacle", "sensor FOV", "scan layer 0", "scan layer 3",
                             "grid: free / unknown / occupied", "grid hull", "anchor", "reference point",
                             "grid velocity (1 s)", "kf mean point", "kf velocity (1 s)"})
      EXPECT_TRUE(LegendListsEntry(d, want)) << want;
    for (const std::string& l : d.legend) EXPECT_EQ(l.find("box"), std::string::npos) << l;
    EXPECT_FALSE(LegendListsEntry(d, "collision warning"));  // no warnings.csv
    EXPECT_FALSE(LegendListsEntry(d, "kf outline"));         // the kf has no hull
    EXPECT_GT(d.legend_box.x1, d.legend_box.x0);
  }
  // With one: its dashed outline, its reference dot and its velocity, after the kf's entries.
  const LoadedRun with_box = WithBoxTrackForLegend(rec, Vec2::Zero());
  {
    const FrameRenderer r(with_box, o);
    const DrawnFrame d = r.Draw(canvas, 1.0);
    for (const char* want : {"box outline", "box reference point", "box velocity (1 s)"})
      EXPECT_TRUE(LegendListsEntry(d, want)) << want;
    const auto kf = std::find(d.legend.begin(), d.legend.end(), "kf velocity (1 s)");
    const auto box = std::find(d.legend.begin(), d.legend.end(), "box outline");
    EXPECT_LT(kf - d.legend.begin(), box - d.legend.begin());  // run.json's tracker order
    // The legend's dashed line is drawn: the entry's symbol is in the box tracker's color.
    const Image img = canvas.Read();
    const Color orange = TrackerColor("box", 2);
    const double row = 13 * std::clamp(360 / 720.0, 0.6, 2.0) * 1.5;
    const double cy = d.legend_box.y0 + 6 + row * ((box - d.legend.begin()) + 0.5);
    int hits = 0;
    for (int x = static_cast<int>(d.legend_box.x0) + 6; x < d.legend_box.x0 + 30; ++x) {
      const auto c = At(img, Vec2(x, cy));
      hits += std::abs(c[0] - orange.r * 255) < 40 && std::abs(c[1] - orange.g * 255) < 40 &&
              std::abs(c[2] - orange.b * 255) < 40;
    }
    EXPECT_GT(hits, 2);
  }
  // A box track drawn outside the view (1 km away) draws no pixel: no entry.
  {
    const LoadedRun far = WithBoxTrackForLegend(rec, Vec2(1000.0, 0.0));
    const FrameRenderer r(far, o);
    const DrawnFrame d = r.Draw(canvas, 1.0);
    for (const std::string& l : d.legend) EXPECT_EQ(l.find("box"), std::string::npos) << l;
  }
  // No legend drawn: nothing listed.
  o.draw_legend = false;
  const FrameRenderer none(with_box, o);
  EXPECT_TRUE(none.Draw(canvas, 1.0).legend.empty());
}

// Collision warnings and tracks are listed in the frames that draw them only.
TEST(SceneLegend, CollisionWarningAndTracksOnlyInTheFramesThatDrawThem) {
  const std::string dir = TestDir("SceneLegendWarnings");
  testing::SyntheticRunOptions so;
  so.with_warnings = true;
  WriteSyntheticRun(dir, so);
  const LoadedRun rec = LoadRun(dir);
  Canvas canvas({640, 360});
  FrameOptions o;
  o.camera.mode = CameraMode::kFixed;
  const FrameRenderer r(rec, o);
  EXPECT_TRUE(LegendListsEntry(r.Draw(canvas, 1.2), "collision warning"));   // grid warns in [1.0, 1.4]
  EXPECT_FALSE(LegendListsEntry(r.Draw(canvas, 0.6), "collision warning"));  // nobody warns yet
  // t = 0: no track yet (they start at the third scan), so no tracker entry.
  const DrawnFrame first = r.Draw(canvas, 0.0);
  EXPECT_TRUE(LegendListsEntry(first, "truth"));
  for (const std::string& l : first.legend) {
    EXPECT_EQ(l.find("velocity"), std::string::npos) << l;
    EXPECT_NE(l, "grid hull");
  }
}

// The sweep's styles: a layer is listed when one of its points is drawn, a later echo (ring) and
// the beams only when drawn.
TEST_F(SceneTest, LegendListsTheSweepStylesDrawn) {
  Canvas canvas({640, 360});
  FrameOptions o;
  o.camera.mode = CameraMode::kFixed;
  {
    const DrawnFrame d = FrameRenderer(rec, o).Draw(canvas, 1.0);
    EXPECT_FALSE(LegendListsEntry(d, "later echo of a beam"));
    EXPECT_FALSE(LegendListsEntry(d, "beam"));
  }
  LoadedRun echoes = rec;
  for (PointRecord& p : echoes.points)
    if (p.layer == 2) p.echo = 1;  // every layer-2 return a second echo: rings, no layer-2 dot
  o.draw_beams = true;
  const DrawnFrame d = FrameRenderer(echoes, o).Draw(canvas, 1.0);
  EXPECT_TRUE(LegendListsEntry(d, "later echo of a beam"));
  EXPECT_TRUE(LegendListsEntry(d, "beam"));
  EXPECT_TRUE(LegendListsEntry(d, "scan layer 1"));
  EXPECT_FALSE(LegendListsEntry(d, "scan layer 2"));
  o.draw_points = o.draw_beams = false;
  for (const std::string& l : FrameRenderer(echoes, o).Draw(canvas, 1.0).legend) {
    EXPECT_EQ(l.find("scan layer"), std::string::npos) << l;
    EXPECT_NE(l, "later echo of a beam");
  }
}

// Issue 28, item 2: the HUD goes to the corner that covers no tracked object. Boxes first: a car
// under the top-left corner sends it elsewhere; nothing drawn keeps today's top left; the
// bottom-left HUD sits above the scale bar; a legend in the HUD's corner stacks below it.
TEST(HudPlacement, AvoidsTheTrackedObjectsAndTheLegendStacksBesideIt) {
  const int W = 960, H = 540;
  const double w = 280, h = 90, margin = 8;
  const PixelBox bar{8, 490, 160, 540};
  EXPECT_EQ(ChooseHudCorner(w, h, W, H, margin, bar, {}), LegendCorner::kTopLeft);
  const PixelBox car{60, 30, 160, 70};
  const LegendCorner c = ChooseHudCorner(w, h, W, H, margin, bar, {car});
  EXPECT_NE(c, LegendCorner::kTopLeft);
  EXPECT_EQ(HudBox(c, w, h, W, H, margin, bar).Overlap(car), 0.0);
  const PixelBox low_left = HudBox(LegendCorner::kBottomLeft, w, h, W, H, margin, bar);
  EXPECT_LE(low_left.y1, bar.y0);
  // A HUD top right: the top-right legend goes below it, the top-left one to the top edge.
  const PixelBox hud = HudBox(LegendCorner::kTopRight, w, h, W, H, margin, bar);
  EXPECT_EQ(LegendBox(LegendCorner::kTopRight, 200, 150, W, H, margin, hud, bar).Overlap(hud), 0.0);
  EXPECT_EQ(LegendBox(LegendCorner::kTopLeft, 200, 150, W, H, margin, hud, bar).y0, margin);
  EXPECT_EQ(LegendBox(LegendCorner::kBottomRight, 200, 150, W, H, margin,
                      HudBox(LegendCorner::kBottomRight, w, h, W, H, margin, bar), bar)
                .Overlap(HudBox(LegendCorner::kBottomRight, w, h, W, H, margin, bar)),
            0.0);
}

// In a frame: a view 20 m wide centered 30 m ahead of the ego puts car1 in the top-left corner at
// t = 1 s, under today's HUD; the placed HUD (report snapshots) leaves it, and so does the legend.
TEST_F(SceneTest, AutoPlacedHudLeavesTheCarVisible) {
  const double kT = 1.0;
  Canvas canvas({640, 360});
  FrameOptions o;
  o.draw_grids = false;
  o.camera.view_width = 20;
  o.camera.look_ahead = 1.5;
  const FrameRenderer fixed_hud(rec, o);
  const View view = fixed_hud.ViewAt(kT, 640, 360);
  const Vec2 car = view.ToPixel(Vec2(testing::Car1X(kT), testing::kCar1Y));
  ASSERT_LT(car.x(), 200);  // top left
  ASSERT_LT(car.y(), 120);
  const DrawnFrame top_left = fixed_hud.Draw(canvas, kT);
  EXPECT_LT(top_left.hud.x0, 20.0);
  EXPECT_GT(HudCovers(top_left), 0);  // today's HUD covers car1
  o.hud_auto_place = true;
  o.legend_auto_place = true;
  const FrameRenderer placed(rec, o);
  const DrawnFrame moved = placed.Draw(canvas, kT);
  EXPECT_EQ(HudCovers(moved), 0);
  EXPECT_EQ(LegendCovers(moved), 0);
  EXPECT_EQ(moved.legend_box.Overlap(moved.hud), 0.0);
  // SubjectsAt (the video's pre-pass) finds the same boxes as the drawing.
  const std::vector<PixelBox> subjects = placed.SubjectsAt(kT, 640, 360);
  ASSERT_EQ(subjects.size(), moved.subjects.size());
  double area_a = 0, area_b = 0;
  for (std::size_t i = 0; i < subjects.size(); ++i) area_a += subjects[i].Overlap(subjects[i]), area_b += moved.subjects[i].Overlap(moved.subjects[i]);
  EXPECT_NEAR(area_a, area_b, 1e-6);
}


}  // namespace
}  // namespace shapetrack::render

namespace shapetrack::render {
namespace {
// Issue 28, item 9: shapes are drawn by a shader without the glyph atlas lookup. A full frame
// (every layer, beams, a concave wall through the stencil path, text in the HUD and the legend,
// which interleave glyph and shape batches) must be the same bytes through either shader, at
// several times, and the cheap one must be what a canvas uses by default.
TEST_F(SceneTest, PlainShapeShaderDrawsTheSamePixelsAsTheGlyphShader) {
  CanvasOptions cheap_options{640, 360};
  CanvasOptions glyph_options = cheap_options;
  glyph_options.glyph_shader_for_shapes = true;
  EXPECT_FALSE(CanvasOptions{}.glyph_shader_for_shapes);
  Canvas cheap(cheap_options), glyph(glyph_options);
  FrameOptions o;
  o.draw_beams = true;
  for (CameraMode mode : {CameraMode::kFollowEgo, CameraMode::kFixed}) {
    o.camera.mode = mode;
    const FrameRenderer r(rec, o);
    for (double t : {0.0, 0.64, 1.2, 2.0}) {
      const Image a = r.Render(cheap, t), b = r.Render(glyph, t);
      ASSERT_EQ(a.rgb.size(), b.rgb.size());
      std::size_t differ = 0;
      for (std::size_t i = 0; i < a.rgb.size(); ++i) differ += a.rgb[i] != b.rgb[i];
      EXPECT_EQ(differ, 0u) << "t = " << t << ", camera " << static_cast<int>(mode);
    }
  }
}
}  // namespace
}  // namespace shapetrack::render
