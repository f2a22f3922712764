#include "shapetrack/render/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "shapetrack/io/files.h"
#include "shapetrack/tracker/assembly/factory.h"
#include "shapetrack/tracker/core/validation.h"

namespace shapetrack::render {

namespace {
using tracker::kPi;

const Color kBackground = Color::Rgb(250, 250, 247);
const Color kSceneGridLine = Color::Rgb(228, 228, 222);
const Color kLane = Color::Rgb(214, 214, 210);
const Color kLaneMark = Color::Rgb(255, 255, 255);
const Color kStatic = Color::Rgb(120, 110, 100);
const Color kTruthFill = Color::Rgb(70, 120, 200, 0.18f);
const Color kTruthEdge = Color::Rgb(40, 80, 170);
const Color kEgoFill = Color::Rgb(40, 40, 40, 0.85f);
const Color kFov = Color::Rgb(255, 200, 0, 0.08f);
const Color kFovEdge = Color::Rgb(200, 150, 0, 0.6f);
const Color kHull = Color::Rgb(0, 170, 0);
const Color kAnchor = Color::Rgb(230, 0, 0);
const Color kReference = Color::Rgb(0, 200, 230);
const Color kText = Color::Rgb(25, 25, 25);
const Color kWarning = Color::Rgb(220, 0, 30);

bool IsGrid(const std::string& name) { return tracker::ShapeModelOf(name) == tracker::ShapeModel::kFreeForm; }
bool IsMeanPoint(const std::string& name) { return tracker::ShapeModelOf(name) == tracker::ShapeModel::kPoint; }

std::vector<Vec2> ToPixels(const View& view, const std::vector<Vec2>& world) {
  std::vector<Vec2> out;
  out.reserve(world.size());
  for (const Vec2& p : world) out.push_back(view.ToPixel(p));
  return out;
}

std::string Fixed(double v, int decimals) { return io::FormatFixed(v, decimals); }

// 1, 2, 5 x 10^k closest to `target` from below.
double NiceLength(double target) {
  const double e = std::pow(10.0, std::floor(std::log10(std::max(target, 1e-9))));
  for (double m : {5.0, 2.0, 1.0})
    if (m * e <= target) return m * e;
  return e;
}

void DrawDiamond(Canvas& c, const Vec2& p, double r, const Color& fill, const Color& edge) {
  const std::vector<Vec2> pts = {p + Vec2(0, -r), p + Vec2(r, 0), p + Vec2(0, r), p + Vec2(-r, 0)};
  c.FillPolygon(pts, fill);
  c.StrokePolyline(pts, 1.2, edge, true);
}

void DrawGrid(Canvas& canvas, const View& view, const GridRecord& g, float alpha) {
  std::vector<Vec2> corners;
  std::vector<Color> colors;
  corners.reserve(static_cast<std::size_t>(g.width) * g.height * 4);
  colors.reserve(static_cast<std::size_t>(g.width) * g.height);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const double x0 = ix * g.cell_size, x1 = (ix + 1) * g.cell_size;
      const double y0 = iy * g.cell_size, y1 = (iy + 1) * g.cell_size;
      corners.push_back(view.ToPixel(g.world_T_grid * Vec2(x0, y0)));
      corners.push_back(view.ToPixel(g.world_T_grid * Vec2(x1, y0)));
      corners.push_back(view.ToPixel(g.world_T_grid * Vec2(x1, y1)));
      corners.push_back(view.ToPixel(g.world_T_grid * Vec2(x0, y1)));
      colors.push_back(OccupancyColor(g.p[static_cast<std::size_t>(iy) * g.width + ix]).WithAlpha(alpha));
    }
  canvas.FillQuads(corners, colors);
}

void DrawScaleBar(Canvas& canvas, const View& view, double x, double y) {
  const double meters = NiceLength(120.0 / view.pixels_per_meter);
  const double px = meters * view.pixels_per_meter;
  canvas.FillRect(x, y - 3, x + px, y, kText);
  canvas.FillRect(x, y - 9, x + 1.5, y, kText);
  canvas.FillRect(x + px - 1.5, y - 9, x + px, y, kText);
  TextStyle ts;
  ts.size = 13;
  ts.color = kText;
  ts.halign = HAlign::kCenter;
  ts.valign = VAlign::kBottom;
  canvas.Text(x + px / 2, y - 6, Fixed(meters, meters < 1 ? 1 : 0) + " m", ts);
}

struct LegendEntry {
  enum Kind { kFill, kLine, kDashed, kDot, kRing, kDiamond, kArrow, kGray } kind;
  Color color;
  std::string label;
};

// The legend's outer size (w, h) in px.
Vec2 LegendSize(Canvas& canvas, const std::vector<LegendEntry>& entries, double size) {
  double w = 0;
  for (const auto& e : entries) w = std::max(w, canvas.TextWidth(e.label, size));
  const double row = size * 1.5, sym = size * 1.6;
  return Vec2(w + sym + 22, row * entries.size() + 12);
}

void DrawLegend(Canvas& canvas, const std::vector<LegendEntry>& entries, const PixelBox& box, double size) {
  if (entries.empty()) return;
  const double row = size * 1.5, sym = size * 1.6;
  const double x0 = box.x0, y0 = box.y0, right = box.x1, box_h = box.y1 - box.y0;
  canvas.FillRect(x0, y0, right, y0 + box_h, Color::Rgb(255, 255, 255, 0.88f));
  canvas.StrokePolyline({{x0, y0}, {right, y0}, {right, y0 + box_h}, {x0, y0 + box_h}}, 1.0,
                        Color::Rgb(160, 160, 160), true);
  TextStyle ts;
  ts.size = size;
  ts.color = kText;
  ts.valign = VAlign::kMiddle;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const auto& e = entries[i];
    const double cy = y0 + 6 + row * (i + 0.5);
    const double sx = x0 + 8, ex = sx + sym;
    switch (e.kind) {
      case LegendEntry::kFill:
        canvas.FillRect(sx, cy - size * 0.4, ex, cy + size * 0.4, e.color);
        canvas.StrokePolyline({{sx, cy - size * 0.4}, {ex, cy - size * 0.4}, {ex, cy + size * 0.4}, {sx, cy + size * 0.4}},
                              1.2, e.color.WithAlpha(1.0f), true);
        break;
      case LegendEntry::kGray: {
        const double cw = (ex - sx) / 3;
        canvas.FillRect(sx, cy - size * 0.4, sx + cw, cy + size * 0.4, OccupancyColor(0));
        canvas.FillRect(sx + cw, cy - size * 0.4, sx + 2 * cw, cy + size * 0.4, OccupancyColor(128));
        canvas.FillRect(sx + 2 * cw, cy - size * 0.4, ex, cy + size * 0.4, OccupancyColor(255));
        canvas.StrokePolyline({{sx, cy - size * 0.4}, {ex, cy - size * 0.4}, {ex, cy + size * 0.4}, {sx, cy + size * 0.4}},
                              1.0, Color::Rgb(120, 120, 120), true);
        break;
      }
      case LegendEntry::kLine: canvas.StrokeLine({sx, cy}, {ex, cy}, 2.5, e.color); break;
      case LegendEntry::kDashed: canvas.StrokePolyline({{sx, cy}, {ex, cy}}, 1.8, e.color, false, size * 0.45); break;
      case LegendEntry::kRing: canvas.StrokeCircle({(sx + ex) / 2, cy}, size * 0.33, size * 0.12, e.color); break;
      case LegendEntry::kDot: canvas.FillCircle({(sx + ex) / 2, cy}, size * 0.3, e.color); break;
      case LegendEntry::kDiamond: DrawDiamond(canvas, {(sx + ex) / 2, cy}, size * 0.4, e.color, kText); break;
      case LegendEntry::kArrow: canvas.Arrow({sx, cy}, {ex, cy}, 2.0, size * 0.6, e.color); break;
    }
    canvas.Text(ex + 8, cy, e.label, ts);
  }
}

// Pixel bounding box of `pts` (empty input: an empty box).
PixelBox BoundsOf(const std::vector<Vec2>& pts) {
  PixelBox b{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
             -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const Vec2& p : pts) {
    b.x0 = std::min(b.x0, p.x()); b.y0 = std::min(b.y0, p.y());
    b.x1 = std::max(b.x1, p.x()); b.y1 = std::max(b.y1, p.y());
  }
  return b;
}

PixelBox Grown(PixelBox b, double by) { return {b.x0 - by, b.y0 - by, b.x1 + by, b.y1 + by}; }

}  // namespace

double PixelBox::Overlap(const PixelBox& o) const {
  const double w = std::min(x1, o.x1) - std::max(x0, o.x0), h = std::min(y1, o.y1) - std::max(y0, o.y0);
  return w > 0 && h > 0 ? w * h : 0.0;
}

namespace {
int BoxCoversSubjects(const PixelBox& box, const std::vector<PixelBox>& subjects) {
  if (box.x1 <= box.x0) return 0;
  return static_cast<int>(
      std::count_if(subjects.begin(), subjects.end(), [&](const PixelBox& b) { return box.Overlap(b) > 0; }));
}
}  // namespace

int LegendCovers(const DrawnFrame& frame) { return BoxCoversSubjects(frame.legend_box, frame.subjects); }
int HudCovers(const DrawnFrame& frame) { return BoxCoversSubjects(frame.hud, frame.subjects); }

PixelBox LegendBox(LegendCorner corner, double w, double h, int width, int height, double margin,
                   const PixelBox& hud, const PixelBox& scale_bar) {
  const bool has_hud = hud.x1 > hud.x0, has_bar = scale_bar.x1 > scale_bar.x0;
  // The HUD's corner (by its center's quadrant): the legend stacks beyond it.
  const bool hud_left = (hud.x0 + hud.x1) < width, hud_top = (hud.y0 + hud.y1) < height;
  auto below_hud = [&](bool left) { return has_hud && hud_top && hud_left == left ? hud.y1 + margin : margin; };
  auto above_hud = [&](bool left, double bottom) {
    return has_hud && !hud_top && hud_left == left ? std::min(bottom, hud.y0 - margin) : bottom;
  };
  switch (corner) {
    case LegendCorner::kTopRight: {
      const double top = below_hud(false);
      return {width - margin - w, top, width - margin, top + h};
    }
    case LegendCorner::kBottomRight: {
      const double bottom = above_hud(false, height - margin);
      return {width - margin - w, bottom - h, width - margin, bottom};
    }
    case LegendCorner::kTopLeft: {
      const double top = below_hud(true);
      return {margin, top, margin + w, top + h};
    }
    case LegendCorner::kBottomLeft: {
      const double bottom = above_hud(true, has_bar ? scale_bar.y0 - margin : height - margin);
      return {margin, bottom - h, margin + w, bottom};
    }
  }
  return {};
}

PixelBox HudBox(LegendCorner corner, double w, double h, int width, int height, double margin, const PixelBox& scale_bar) {
  const bool has_bar = scale_bar.x1 > scale_bar.x0;
  switch (corner) {
    case LegendCorner::kTopLeft: return {margin, margin, margin + w, margin + h};
    case LegendCorner::kTopRight: return {width - margin - w, margin, width - margin, margin + h};
    case LegendCorner::kBottomRight: return {width - margin - w, height - margin - h, width - margin, height - margin};
    case LegendCorner::kBottomLeft: {
      const double bottom = has_bar ? scale_bar.y0 - margin : height - margin;
      return {margin, bottom - h, margin + w, bottom};
    }
  }
  return {};
}

LegendCorner ChooseHudCorner(double w, double h, int width, int height, double margin, const PixelBox& scale_bar,
                             const std::vector<PixelBox>& subjects) {
  LegendCorner best = LegendCorner::kTopLeft;
  double best_overlap = std::numeric_limits<double>::infinity();
  for (LegendCorner c : {LegendCorner::kTopLeft, LegendCorner::kTopRight, LegendCorner::kBottomLeft,
                         LegendCorner::kBottomRight}) {
    const PixelBox b = HudBox(c, w, h, width, height, margin, scale_bar);
    if (c != LegendCorner::kTopLeft && (b.x0 < 0 || b.y0 < 0 || b.x1 > width || b.y1 > height)) continue;
    double overlap = 0;
    for (const PixelBox& s : subjects) overlap += b.Overlap(s);
    if (overlap < best_overlap) best = c, best_overlap = overlap;  // strict: earlier corners win ties
  }
  return best;
}

LegendCorner ChooseLegendCorner(double w, double h, int width, int height, double margin, const PixelBox& hud,
                                const PixelBox& scale_bar, const std::vector<PixelBox>& drawn) {
  LegendCorner best = LegendCorner::kTopRight;
  double best_overlap = std::numeric_limits<double>::infinity();
  for (LegendCorner c : {LegendCorner::kTopRight, LegendCorner::kBottomRight, LegendCorner::kTopLeft,
                         LegendCorner::kBottomLeft}) {
    const PixelBox b = LegendBox(c, w, h, width, height, margin, hud, scale_bar);
    const bool fits = b.x0 >= 0 && b.y0 >= 0 && b.x1 <= width && b.y1 <= height;
    if (!fits && c != LegendCorner::kTopRight) continue;
    double overlap = 0;
    for (const PixelBox& d : drawn) overlap += b.Overlap(d);
    if (overlap < best_overlap) best = c, best_overlap = overlap;  // strict: earlier corners win ties
  }
  return best;
}

std::string CameraOptions::Validate() const {
  tracker::OptionErrors e;
  e.Check(view_width > 0.5 && view_width < 1e5, "view_width", "must be in (0.5, 1e5) m");
  e.Check(mode != CameraMode::kFollowObject || !object.empty(), "object", "must name the object to follow");
  e.Check(margin >= 0, "margin", "must be >= 0");
  return e.Join();
}

CameraOptions CameraFromString(const std::string& follow) {
  CameraOptions c;
  if (follow == "ego" || follow.empty()) c.mode = CameraMode::kFollowEgo;
  else if (follow == "fixed") c.mode = CameraMode::kFixed;
  else {
    c.mode = CameraMode::kFollowObject;
    c.object = follow;
    c.view_width = 40.0;
  }
  return c;
}

std::string FrameOptions::Validate() const {
  tracker::OptionErrors e;
  e.Nest("camera", camera.Validate());
  e.Check(track_max_age < 1e6, "track_max_age", "must be finite");
  return e.Join();
}

Color OccupancyColor(std::uint8_t p255) {
  // Piecewise linear: free (0) -> 250, unknown (128) -> 200, occupied (255) -> 25.
  const double p = p255 / 255.0;
  const double v = p < 0.5 ? 250.0 - (250.0 - 200.0) * (p / 0.5) : 200.0 - (200.0 - 25.0) * ((p - 0.5) / 0.5);
  const int g = static_cast<int>(std::lround(v));
  return Color::Rgb(g, g, g);
}

Color TrackerColor(const std::string& tracker, int index) {
  // The one rule for tracker colours (report plots, scene frames, video): the colour its registry
  // entry suggests (the paper's Fig. 8 colours for the shipped trackers), else a palette by
  // position. An instance ("grid@fine") takes the palette's, so that it is told apart from its kind.
  const auto name = tracker::SplitTrackerName(tracker);
  if (const tracker::TrackerEntry* e = tracker::FindTracker(tracker); e && e->color && name && name->instance.empty())
    return Color::Rgb((*e->color)[0], (*e->color)[1], (*e->color)[2]);
  static const Color kPalette[] = {Color::Rgb(23, 160, 160), Color::Rgb(140, 86, 75), Color::Rgb(227, 119, 194),
                                   Color::Rgb(127, 127, 127), Color::Rgb(188, 189, 34)};
  return kPalette[static_cast<std::size_t>(std::max(index, 0)) % 5];
}

Color LayerColor(int layer) {
  static const Color kLayers[] = {Color::Rgb(194, 24, 91), Color::Rgb(239, 108, 0), Color::Rgb(2, 119, 189),
                                  Color::Rgb(124, 140, 0)};
  return kLayers[static_cast<std::size_t>(((layer % 4) + 4) % 4)];
}

FrameRenderer::FrameRenderer(const LoadedRun& record, const FrameOptions& options)
    : record_(record), options_(options) {
  tracker::ThrowIfInvalid("frame options", options_.Validate());
  if (options_.camera.mode == CameraMode::kFollowObject && !record_.truth.count(options_.camera.object))
    throw std::invalid_argument("camera: no object '" + options_.camera.object + "' in " + record_.dir +
                                "/truth.csv");
  // Fixed camera: the bounding box of every truth outline over the whole run.
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& [id, rows] : record_.truth) {
    const auto obj = record_.objects.find(id);
    for (std::size_t i = 0; i < rows.size(); i += std::max<std::size_t>(1, rows.size() / 200)) {
      std::vector<Vec2> pts = {rows[i].world_T_object.Translation()};
      if (obj != record_.objects.end()) pts = tracker::TransformPolygon(rows[i].world_T_object, obj->second.polygon);
      for (const Vec2& p : pts) {
        x0 = std::min(x0, p.x()); x1 = std::max(x1, p.x());
        y0 = std::min(y0, p.y()); y1 = std::max(y1, p.y());
      }
    }
  }
  if (!std::isfinite(x0)) x0 = y0 = -10, x1 = y1 = 10;
  fixed_center_ = Vec2((x0 + x1) / 2, (y0 + y1) / 2);
  fixed_width_ = x1 - x0 + 2 * options_.camera.margin;
  fixed_height_ = y1 - y0 + 2 * options_.camera.margin;
}

View FrameRenderer::ViewAt(double t, int width, int height) const {
  View v;
  v.width = width;
  v.height = height;
  const CameraOptions& cam = options_.camera;
  if (cam.mode == CameraMode::kFixed) {
    v.center = fixed_center_;
    v.pixels_per_meter = std::min(width / std::max(fixed_width_, 1.0), height / std::max(fixed_height_, 1.0));
    return v;
  }
  v.pixels_per_meter = width / cam.view_width;
  const std::string& id = cam.mode == CameraMode::kFollowEgo ? std::string("ego") : cam.object;
  // Outside an object's recorded interval, hold the nearest recorded pose.
  auto it = record_.truth.find(id);
  if (it == record_.truth.end() || it->second.empty()) {
    v.center = fixed_center_;
    return v;
  }
  const auto& rows = it->second;
  const double tc = std::clamp(t, rows.front().time, rows.back().time);
  const auto truth = record_.TruthAt(id, tc);
  const Pose2 pose = truth ? truth->world_T_object : rows.front().world_T_object;
  v.center = pose.Translation();
  if (cam.mode == CameraMode::kFollowEgo)
    v.center += Vec2(std::cos(pose.yaw), std::sin(pose.yaw)) * (cam.look_ahead * cam.view_width);
  return v;
}

Image FrameRenderer::Render(Canvas& canvas, double t) const {
  Draw(canvas, t);
  return canvas.Read();
}

void FrameRenderer::RenderInto(Canvas& canvas, double t, Image& image) const {
  Draw(canvas, t);
  canvas.ReadInto(image);
}

namespace {

// One frame being drawn: what every layer reads, and what a layer leaves for the later ones
// (the screen boxes the legend must not cover, the object labels, the HUD's box).
struct SceneFrame {
  Canvas& canvas;
  const LoadedRun& record;
  const FrameOptions& options;
  View view;
  double t = 0.0;
  double ui = 1.0;       ///< UI scale: fonts and markers
  double max_age = 0.0;  ///< s an estimate stays drawn
  int W = 0, H = 0;
  std::optional<TruthRecord> ego = std::nullopt;
  std::vector<const TrackRecord*> tracks = {};
  bool place = false;                 ///< legend_auto_place: collect what is drawn
  std::vector<PixelBox> drawn = {};   ///< screen boxes of what the legend should not cover
  std::vector<std::pair<std::string, Vec2>> labels = {};
  PixelBox hud = {}, scale_bar = {};  ///< empty unless drawn
  bool any_warning = false;
  /// The styles this frame drew, by their rank in the legend: each layer adds the entry of a
  /// style when it draws it, so the legend lists what is drawn and nothing else.
  std::map<int, LegendEntry> styles = {};
  PixelBox legend_box = {};
  /// Pixel boxes of the tracked objects as drawn (true outlines of moving objects, track hulls,
  /// reference points), clipped to the frame: what the legend and the HUD must not cover.
  std::vector<PixelBox> subjects = {};
};

// Notes a subject's box if any of it is inside the frame.
void AddSubject(SceneFrame& f, const PixelBox& b) {
  if (b.x1 < 0 || b.y1 < 0 || b.x0 > f.W || b.y0 > f.H) return;
  f.subjects.push_back({std::max(b.x0, 0.0), std::max(b.y0, 0.0), std::min(b.x1, 1.0 * f.W), std::min(b.y1, 1.0 * f.H)});
}

// Legend ranks: the scene, the sweep, the grid tracker, then per tracker (in run.json order) its
// outline, point and velocity, and the warning last.
enum LegendRank {
  kRankTruth = 0, kRankTruthMarker, kRankEgo, kRankStatic, kRankFov, kRankBeam,
  kRankLayer0 = 10, kRankEcho = 14,
  kRankGridMap = 20, kRankGridHull, kRankAnchor, kRankReference,
  kRankTracker0 = 100,  // + 4 * tracker index + 0 outline, 1 mean point / reference dot, 2 velocity
  kRankWarning = 100000
};

// Notes that the frame drew a style, if what was drawn (`where`, px) reaches into the frame: a
// track beyond the view is drawn by no pixel and gets no legend entry.
void UseStyle(SceneFrame& f, int rank, LegendEntry::Kind kind, const Color& color, const std::string& label,
              const PixelBox& where) {
  if (where.x1 < 0 || where.y1 < 0 || where.x0 > f.W || where.y0 > f.H) return;
  if (!f.styles.count(rank)) f.styles.emplace(rank, LegendEntry{kind, color, label});
}

struct Alert {
  std::string text;
  Color color;
  bool bold;
};

// Metric grid lines and the lanes.
void DrawBackground(SceneFrame& f) {
  // Metric grid lines every 10 m (or a nicer step when zoomed out).
  {
    const double step = std::max(10.0, NiceLength(f.W / f.view.pixels_per_meter / 6));
    const double wx0 = f.view.center.x() - f.W / 2.0 / f.view.pixels_per_meter, wx1 = f.view.center.x() + f.W / 2.0 / f.view.pixels_per_meter;
    const double wy0 = f.view.center.y() - f.H / 2.0 / f.view.pixels_per_meter, wy1 = f.view.center.y() + f.H / 2.0 / f.view.pixels_per_meter;
    for (double x = std::floor(wx0 / step) * step; x <= wx1; x += step)
      f.canvas.StrokeLine(f.view.ToPixel({x, wy0}), f.view.ToPixel({x, wy1}), 1.0, kSceneGridLine);
    for (double y = std::floor(wy0 / step) * step; y <= wy1; y += step)
      f.canvas.StrokeLine(f.view.ToPixel({wx0, y}), f.view.ToPixel({wx1, y}), 1.0, kSceneGridLine);
  }

  // Lanes: a road band with dashed edge marks.
  for (const LaneRecord& lane : f.record.lanes) {
    const Vec2 d = lane.to - lane.from;
    if (d.norm() < 1e-6) continue;
    const Vec2 n = Vec2(-d.y(), d.x()).normalized() * (lane.width / 2);
    f.canvas.FillPolygon(ToPixels(f.view, {lane.from + n, lane.to + n, lane.to - n, lane.from - n}), kLane);
  }
  for (const LaneRecord& lane : f.record.lanes) {
    const Vec2 d = lane.to - lane.from;
    if (d.norm() < 1e-6) continue;
    const Vec2 n = Vec2(-d.y(), d.x()).normalized() * (lane.width / 2);
    for (double side : {-1.0, 1.0})
      f.canvas.StrokePolyline({f.view.ToPixel(lane.from + side * n), f.view.ToPixel(lane.to + side * n)}, 1.5 * f.ui, kLaneMark,
                            false, 12 * f.ui);
  }
}

void DrawFieldsOfView(SceneFrame& f) {
  // Sensor fields of view.
  if (f.options.draw_fov && f.ego) {
    const double reach = std::hypot(f.W, f.H) / f.view.pixels_per_meter;
    for (const tracker::SensorInfo& s : f.record.sensors) {
      const Pose2 world_T_sensor = f.ego->world_T_object * s.vehicle_T_sensor;
      const double r = std::min(s.max_range, reach);
      std::vector<Vec2> wedge = {world_T_sensor.Translation()};
      const int n = 48;
      for (int i = 0; i <= n; ++i) {
        const double a = s.min_azimuth + (s.max_azimuth - s.min_azimuth) * i / n;
        wedge.push_back(world_T_sensor * Vec2(r * std::cos(a), r * std::sin(a)));
      }
      const auto px = ToPixels(f.view, wedge);
      f.canvas.FillPolygon(px, kFov);
      f.canvas.StrokeLine(px[0], px[1], 1.0, kFovEdge);
      f.canvas.StrokeLine(px[0], px.back(), 1.0, kFovEdge);
      UseStyle(f, kRankFov, LegendEntry::kFill, kFov.WithAlpha(0.3f), "sensor FOV", BoundsOf(px));
    }
  }
}

void DrawGridMaps(SceneFrame& f) {
  // Grid maps under everything that moves.
  if (f.options.draw_grids)
    for (const GridRecord* g : f.record.GridsAt(f.t, f.max_age)) {
      DrawGrid(f.canvas, f.view, *g, 0.85f);
      const double gw = g->width * g->cell_size, gh = g->height * g->cell_size;
      const PixelBox box = BoundsOf(ToPixels(f.view, {g->world_T_grid * Vec2(0, 0), g->world_T_grid * Vec2(gw, 0),
                                                      g->world_T_grid * Vec2(gw, gh), g->world_T_grid * Vec2(0, gh)}));
      UseStyle(f, kRankGridMap, LegendEntry::kGray, kText, "grid: free / unknown / occupied", box);
      if (f.place) f.drawn.push_back(box);
    }
}

void DrawTruth(SceneFrame& f) {
  // Truth outlines.
  for (const auto& [id, obj] : f.record.objects) {
    const auto truth = f.record.TruthAt(id, f.t);
    if (!truth) continue;
    const auto px = ToPixels(f.view, tracker::TransformPolygon(truth->world_T_object, obj.polygon));
    if (id == "ego") {
      f.canvas.FillPolygon(px, kEgoFill);
      UseStyle(f, kRankEgo, LegendEntry::kFill, kEgoFill, "ego", BoundsOf(px));
    } else if (obj.kind == "static") {
      f.canvas.FillPolygon(px, kStatic.WithAlpha(0.85f));
      UseStyle(f, kRankStatic, LegendEntry::kFill, kStatic.WithAlpha(0.85f), "static obstacle", BoundsOf(px));
    } else {
      f.canvas.FillPolygon(px, kTruthFill);
      f.canvas.StrokePolyline(px, 1.6 * f.ui, kTruthEdge, true);
      UseStyle(f, kRankTruth, LegendEntry::kFill, kTruthFill, "truth", BoundsOf(px));
      AddSubject(f, BoundsOf(px));
    }
    // Statics (walls, parked cars) are part of the scene too; the label above each object counts.
    if (f.place) {
      f.drawn.push_back(Grown(BoundsOf(px), 2 * f.ui));
      f.drawn.back().y0 -= 18 * f.ui;
    }
    double top = std::numeric_limits<double>::infinity(), cx = 0;
    for (const Vec2& p : px) {
      top = std::min(top, p.y());
      cx += p.x() / px.size();
    }
    f.labels.push_back({id, Vec2(cx, top - 4 * f.ui)});
  }
  // Truth polygons of objects without objects.json entries: a marker at their position.
  for (const auto& [id, rows] : f.record.truth) {
    if (f.record.objects.count(id)) continue;
    const auto truth = f.record.TruthAt(id, f.t);
    if (!truth) continue;
    const Vec2 p = f.view.ToPixel(truth->world_T_object.Translation());
    f.canvas.StrokeCircle(p, 5 * f.ui, 1.5 * f.ui, kTruthEdge);
    UseStyle(f, kRankTruthMarker, LegendEntry::kRing, kTruthEdge, "truth position (no outline)", Grown(BoundsOf({p}), 5 * f.ui));
    if (f.place) f.drawn.push_back(PixelBox{p.x() - 6 * f.ui, p.y() - 26 * f.ui, p.x() + 6 * f.ui, p.y() + 6 * f.ui});
    f.labels.push_back({id, p - Vec2(0, 8 * f.ui)});
  }
}

void DrawScan(SceneFrame& f) {
  // Beams and scan points of the current sweep.
  const auto points = f.record.PointsIn(f.t - f.record.scan_period, f.t);
  if (f.options.draw_beams) {
    for (const PointRecord* p : points) {
      const auto ego_at = f.record.TruthAt("ego", p->time);
      if (!ego_at) continue;
      for (const tracker::SensorInfo& s : f.record.sensors)
        if (s.id == p->sensor) {
          const Vec2 origin = ego_at->world_T_object * s.vehicle_T_sensor.Translation();
          const Vec2 a = f.view.ToPixel(origin), b = f.view.ToPixel(p->p_world);
          f.canvas.StrokeLine(a, b, 0.7, LayerColor(p->layer).WithAlpha(0.18f));
          if (!f.styles.count(kRankBeam))
            UseStyle(f, kRankBeam, LegendEntry::kLine, LayerColor(0).WithAlpha(0.35f), "beam", BoundsOf({a, b}));
        }
    }
  }
  // Returns the simulator labelled as ground are drawn smaller and faded, so objects stand out.
  if (f.options.draw_points)
    for (const PointRecord* p : points) {
      const bool ground = p->label == "ground";
      // 2.2 px when zoomed out, growing to a 6 cm dot (at most 6 px) when zoomed in.
      const double r = std::clamp(0.03 * f.view.pixels_per_meter, 2.2 * f.ui, 6.0 * f.ui);
      // A later echo of its beam (through glass, past an edge: the `ldmrs` sensor) is a ring.
      const Vec2 px = f.view.ToPixel(p->p_world);
      // Thousands of points a frame: the legend entry is made once per style, not per point.
      const int layer = ((p->layer % 4) + 4) % 4;
      const int rank = p->echo > 0 ? kRankEcho : kRankLayer0 + layer;
      if (!f.styles.count(rank)) {
        const PixelBox at{px.x() - r, px.y() - r, px.x() + r, px.y() + r};
        if (p->echo > 0) UseStyle(f, rank, LegendEntry::kRing, Color::Rgb(110, 110, 110), "later echo of a beam", at);
        else UseStyle(f, rank, LegendEntry::kDot, LayerColor(layer), "scan layer " + std::to_string(layer), at);
      }
      if (p->echo > 0) {
        f.canvas.StrokeCircle(px, r * 1.2, 0.35 * r, LayerColor(p->layer).WithAlpha(ground ? 0.35f : 1.0f));
        continue;
      }
      f.canvas.FillCircle(px, ground ? r * 0.7 : r, LayerColor(p->layer).WithAlpha(ground ? 0.35f : 1.0f));
    }
}

void DrawTracks(SceneFrame& f) {
  // Tracks.
  for (const TrackRecord* tr : f.tracks) {
    const int idx = static_cast<int>(std::find(f.record.trackers.begin(), f.record.trackers.end(), tr->tracker) -
                                     f.record.trackers.begin());
    const Color color = TrackerColor(tr->tracker, idx);
    const int rank = kRankTracker0 + 4 * idx;  // idx = trackers.size() for one run.json does not list
    const Vec2 ref = f.view.ToPixel(tr->reference);
    const PixelBox ref_box = Grown(BoundsOf({ref}), 4.5 * f.ui);
    AddSubject(f, ref_box);
    if (!tr->hull.empty()) {
      const auto hull = ToPixels(f.view, tr->hull);
      AddSubject(f, BoundsOf(hull));
      if (IsGrid(tr->tracker)) {
        f.canvas.StrokePolyline(hull, 2.2 * f.ui, kHull, true);
        UseStyle(f, kRankGridHull, LegendEntry::kLine, kHull, "grid hull", BoundsOf(hull));
      } else {
        f.canvas.StrokePolyline(hull, 1.6 * f.ui, color, true, 6 * f.ui);
        UseStyle(f, rank, LegendEntry::kDashed, color, tr->tracker + " outline", BoundsOf(hull));
      }
    }
    const Vec2 tip = f.view.ToPixel(tr->reference + tr->velocity * 1.0);  // 1 s of motion
    f.canvas.Arrow(ref, tip, 2.0 * f.ui, 9 * f.ui, color);
    UseStyle(f, rank + 2, LegendEntry::kArrow, color, tr->tracker + " velocity (1 s)", BoundsOf({ref, tip}));
    if (IsGrid(tr->tracker)) {
      const Vec2 anchor = f.view.ToPixel(tr->anchor);
      f.canvas.FillCircle(anchor, 3.6 * f.ui, kAnchor);
      f.canvas.FillCircle(ref, 3.6 * f.ui, kReference);
      f.canvas.StrokeCircle(ref, 3.6 * f.ui, 1.0, kText);
      UseStyle(f, kRankAnchor, LegendEntry::kDot, kAnchor, "anchor", Grown(BoundsOf({anchor}), 3.6 * f.ui));
      UseStyle(f, kRankReference, LegendEntry::kDot, kReference, "reference point", ref_box);
    } else if (IsMeanPoint(tr->tracker)) {
      DrawDiamond(f.canvas, ref, 4.5 * f.ui, color, kText);
      UseStyle(f, rank + 1, LegendEntry::kDiamond, color, tr->tracker + " mean point", ref_box);
    } else {
      f.canvas.FillCircle(ref, 3.0 * f.ui, color);
      UseStyle(f, rank + 1, LegendEntry::kDot, color, tr->tracker + " reference point", ref_box);
    }
    if (f.place) {
      std::vector<Vec2> px = tr->hull.empty() ? std::vector<Vec2>{} : ToPixels(f.view, tr->hull);
      px.push_back(ref);
      px.push_back(tip);
      px.push_back(f.view.ToPixel(tr->anchor));
      f.drawn.push_back(Grown(BoundsOf(px), 9 * f.ui));
    }
  }
}

// Draws each warning track's outline; returns the banner's lines.
std::vector<Alert> DrawWarnings(SceneFrame& f) {
  // Collision warnings (warnings.csv): a warning track's outline in thick red, and a banner with
  // every tracker's warning and the references for the same object.
  std::vector<Alert> alerts;
  {
    std::set<std::string> objects_done;
    for (const WarningRecord* w : f.record.WarningsAt(f.t, f.max_age)) {
      if (w->warn) {
        f.any_warning = true;
        // The red frame and the banner are drawn for every warning; the legend explains the red.
        UseStyle(f, kRankWarning, LegendEntry::kLine, kWarning, "collision warning", PixelBox{0, 0, 1.0 * f.W, 1.0 * f.H});
        for (const TrackRecord* tr : f.tracks)
          if (tr->tracker == w->tracker && tr->track == w->track && tr->hull.size() >= 2)
            f.canvas.StrokePolyline(ToPixels(f.view, tr->hull), 3.5 * f.ui, kWarning, true);
        alerts.push_back({"WARNING " + w->tracker + " -> " + w->object + "   TTC " + Fixed(w->ttc, 2) + " s", kWarning, true});
      }
    }
    for (const WarningRecord* w : f.record.WarningsAt(f.t, f.max_age)) {
      if (!objects_done.insert(w->object).second) continue;
      if (w->reference_warn)
        alerts.push_back({"reference (truth) -> " + w->object + "   TTC " + Fixed(w->reference_ttc, 2) + " s", kText, false});
      if (w->actual)
        alerts.push_back({"actual collision with " + w->object + " in " + Fixed(w->actual_ttc, 2) + " s", kText, false});
    }
  }
  return alerts;
}

void DrawLabels(SceneFrame& f) {
  TextStyle label_style;
  label_style.size = 13 * f.ui;
  label_style.color = kText;
  label_style.halign = HAlign::kCenter;
  label_style.valign = VAlign::kBottom;
  if (f.options.label_objects)
    for (const auto& [id, p] : f.labels) f.canvas.Text(p.x(), p.y(), id, label_style);
}

void DrawHud(SceneFrame& f) {
  // HUD: title, time, true and estimated speeds per object.
  if (f.options.draw_hud) {
    const double size = 15 * f.ui;
    std::vector<std::pair<std::string, Color>> lines;
    lines.push_back({(f.options.title.empty() ? f.record.scenario : f.options.title) + "    t = " + Fixed(f.t, 2) + " s",
                     kText});
    if (f.ego) lines.push_back({"ego  " + Fixed(f.ego->velocity.norm(), 1) + " m/s", kText});
    std::map<std::string, std::vector<const TrackRecord*>> by_object;
    for (const TrackRecord* tr : f.tracks)
      if (!tr->object.empty()) by_object[tr->object].push_back(tr);
    for (const auto& [id, obj] : f.record.objects) {
      if (id == "ego" || obj.kind == "static") continue;
      const auto truth = f.record.TruthAt(id, f.t);
      if (!truth) continue;
      std::string line = id + "  true " + Fixed(truth->velocity.norm(), 1) + " m/s";
      for (const TrackRecord* tr : by_object[id]) line += "   " + tr->tracker + " " + Fixed(tr->speed, 1);
      lines.push_back({line, kText});
    }
    double w = 0;
    for (const auto& l : lines) w = std::max(w, f.canvas.TextWidth(l.first, size));
    const double row = size * 1.45;
    f.scale_bar = PixelBox{8, f.H - 14 * f.ui - 30, 16 + NiceLength(120.0 / f.view.pixels_per_meter) * f.view.pixels_per_meter + 30,
                           static_cast<double>(f.H)};
    const double bw = w + 20, bh = row * lines.size() + 10;
    const LegendCorner corner = f.options.hud_auto_place ? ChooseHudCorner(bw, bh, f.W, f.H, 8, f.scale_bar, f.subjects)
                                                         : f.options.hud_corner;
    f.hud = HudBox(corner, bw, bh, f.W, f.H, 8, f.scale_bar);
    f.canvas.FillRect(f.hud.x0, f.hud.y0, f.hud.x1, f.hud.y1, Color::Rgb(255, 255, 255, 0.85f));
    TextStyle ts;
    ts.size = size;
    ts.valign = VAlign::kMiddle;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      ts.color = lines[i].second;
      ts.bold = i == 0;
      f.canvas.Text(f.hud.x0 + 10, f.hud.y0 + 5 + row * (i + 0.5), lines[i].first, ts);
    }
    DrawScaleBar(f.canvas, f.view, 16, f.H - 14 * f.ui);
  }
}

void DrawAlerts(SceneFrame& f, const std::vector<Alert>& alerts) {
  if (!alerts.empty()) {  // a banner, and a red frame while a tracker warns
    const double size = 15 * f.ui, row = size * 1.45;
    double w = 0;
    for (const Alert& a : alerts) w = std::max(w, f.canvas.TextWidth(a.text, size, a.bold));
    // Bottom center: the HUD and the legend hold the top corners.
    const double x0 = (f.W - w) / 2 - 10, y1 = f.H - 12 * f.ui, y0 = y1 - row * alerts.size() - 10;
    f.canvas.FillRect(x0, y0, x0 + w + 20, y1, Color::Rgb(255, 255, 255, 0.9f));
    f.drawn.push_back(PixelBox{x0, y0, x0 + w + 20, y1});
    f.canvas.StrokePolyline({{x0, y0}, {x0 + w + 20, y0}, {x0 + w + 20, y1}, {x0, y1}}, 2.0 * f.ui,
                          f.any_warning ? kWarning : kText, true);
    TextStyle ts;
    ts.size = size;
    ts.valign = VAlign::kMiddle;
    for (std::size_t i = 0; i < alerts.size(); ++i) {
      ts.color = alerts[i].color;
      ts.bold = alerts[i].bold;
      f.canvas.Text(x0 + 10, y0 + 5 + row * (i + 0.5), alerts[i].text, ts);
    }
    if (f.any_warning) {
      const double b = 5 * f.ui;
      f.canvas.FillRect(0, 0, f.W, b, kWarning);
      f.canvas.FillRect(0, f.H - b, f.W, f.H, kWarning);
      f.canvas.FillRect(0, 0, b, f.H, kWarning);
      f.canvas.FillRect(f.W - b, 0, f.W, f.H, kWarning);
    }
  }
}

void DrawLegendLayer(SceneFrame& f) {
  if (f.options.draw_legend) {
    std::vector<LegendEntry> entries;
    for (const auto& entry : f.styles) entries.push_back(entry.second);
    const double size = 13 * f.ui, margin = 8;
    const Vec2 wh = LegendSize(f.canvas, entries, size);
    f.drawn.push_back(f.hud);
    f.drawn.push_back(f.scale_bar);
    const LegendCorner corner = f.place ? ChooseLegendCorner(wh.x(), wh.y(), f.W, f.H, margin, f.hud, f.scale_bar, f.drawn)
                                      : LegendCorner::kTopRight;
    if (entries.empty()) return;
    f.legend_box = LegendBox(corner, wh.x(), wh.y(), f.W, f.H, margin, f.hud, f.scale_bar);
    DrawLegend(f.canvas, entries, f.legend_box, size);
  }
}

}  // namespace

DrawnFrame FrameRenderer::Draw(Canvas& canvas, double t) const {
  SceneFrame f{canvas, record_, options_, ViewAt(t, canvas.width(), canvas.height())};
  f.t = t;
  f.W = canvas.width();
  f.H = canvas.height();
  f.ui = std::clamp(f.H / 720.0, 0.6, 2.0);
  f.max_age = options_.track_max_age > 0 ? options_.track_max_age : 1.5 * record_.scan_period;
  canvas.Clear(kBackground);
  // Back to front: the static scene, the maps under everything that moves, truth, the sweep,
  // the estimates and their warnings, then the labels, HUD, banner and legend over all.
  DrawBackground(f);
  f.ego = record_.TruthAt("ego", t);
  DrawFieldsOfView(f);
  f.tracks = record_.TracksAt(t, f.max_age);
  f.place = options_.draw_legend && options_.legend_auto_place;
  DrawGridMaps(f);
  DrawTruth(f);
  DrawScan(f);
  DrawTracks(f);
  const std::vector<Alert> alerts = DrawWarnings(f);
  DrawLabels(f);
  DrawHud(f);
  DrawAlerts(f, alerts);
  DrawLegendLayer(f);
  DrawnFrame drawn;
  drawn.subjects = f.subjects;
  drawn.hud = f.hud;
  drawn.scale_bar = f.scale_bar;
  if (options_.draw_legend && f.legend_box.x1 > f.legend_box.x0) {
    for (const auto& entry : f.styles) drawn.legend.push_back(entry.second.label);
    drawn.legend_box = f.legend_box;
  }
  return drawn;
}

// The same boxes DrawTruth and DrawTracks note with AddSubject, without a canvas.
std::vector<PixelBox> FrameRenderer::SubjectsAt(double t, int width, int height) const {
  const View view = ViewAt(t, width, height);
  const double ui = std::clamp(height / 720.0, 0.6, 2.0);
  const double max_age = options_.track_max_age > 0 ? options_.track_max_age : 1.5 * record_.scan_period;
  std::vector<PixelBox> out;
  auto add = [&](const PixelBox& b) {
    if (b.x1 < 0 || b.y1 < 0 || b.x0 > width || b.y0 > height) return;
    out.push_back({std::max(b.x0, 0.0), std::max(b.y0, 0.0), std::min(b.x1, 1.0 * width), std::min(b.y1, 1.0 * height)});
  };
  for (const auto& [id, obj] : record_.objects) {
    if (id == "ego" || obj.kind == "static") continue;
    const auto truth = record_.TruthAt(id, t);
    if (truth) add(BoundsOf(ToPixels(view, tracker::TransformPolygon(truth->world_T_object, obj.polygon))));
  }
  for (const TrackRecord* tr : record_.TracksAt(t, max_age)) {
    add(Grown(BoundsOf({view.ToPixel(tr->reference)}), 4.5 * ui));
    if (!tr->hull.empty()) add(BoundsOf(ToPixels(view, tr->hull)));
  }
  return out;
}

Image RenderGridSnapshot(Canvas& canvas, const LoadedRun& record, const GridRecord& grid, int size) {
  if (canvas.width() != size || canvas.height() != size) canvas.Resize(size, size);
  View view;
  view.width = size;
  view.height = size;
  const double gw = grid.width * grid.cell_size, gh = grid.height * grid.cell_size;
  view.center = grid.world_T_grid * Vec2(gw / 2, gh / 2);
  const double extent = std::hypot(gw, gh) + 1.0;
  view.pixels_per_meter = (size - 20) / extent;
  canvas.Clear(Color::Rgb(255, 255, 255));
  DrawGrid(canvas, view, grid, 1.0f);
  // The track record of the same time: hull, anchor, reference.
  const TrackRecord* match = nullptr;
  for (const TrackRecord& tr : record.tracks)
    if (tr.tracker == grid.tracker && tr.track == grid.track && std::abs(tr.time - grid.time) < 1e-6) match = &tr;
  if (match && !match->object.empty()) {
    const auto truth = record.TruthAt(match->object, grid.time);
    const auto obj = record.objects.find(match->object);
    if (truth && obj != record.objects.end())
      canvas.StrokePolyline(ToPixels(view, tracker::TransformPolygon(truth->world_T_object, obj->second.polygon)), 1.5, kTruthEdge,
                            true, 5);
  }
  if (match) {
    if (!match->hull.empty()) canvas.StrokePolyline(ToPixels(view, match->hull), 2.2, kHull, true);
    canvas.FillCircle(view.ToPixel(match->anchor), 4.0, kAnchor);
    canvas.FillCircle(view.ToPixel(match->reference), 4.0, kReference);
    canvas.StrokeCircle(view.ToPixel(match->reference), 4.0, 1.0, kText);
  }
  TextStyle ts;
  ts.size = 13;
  ts.color = kText;
  ts.valign = VAlign::kTop;
  canvas.Text(6, 5,
              grid.tracker + " track " + std::to_string(grid.track) +
                  (match && !match->object.empty() ? " (" + match->object + ")" : "") + "  t = " + Fixed(grid.time, 2) +
                  " s",
              ts);
  // 1 m scale bar, bottom left.
  const double px = view.pixels_per_meter;
  canvas.FillRect(8, size - 10, 8 + px, size - 7, kText);
  ts.valign = VAlign::kBottom;
  canvas.Text(8, size - 12, "1 m", ts);
  return canvas.Read();
}

}  // namespace shapetrack::render
