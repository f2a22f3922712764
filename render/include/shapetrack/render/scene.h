// Top-view frames of a recorded run: lanes, statics, truth polygons, the ego with each sensor's
// field of view (optionally the beams), scan points colored by layer, per grid track its grid
// map in gray levels as in the paper's Fig. 6/7 (unknown light gray, occupied dark), the anchor
// (red), the reference point (cyan), the convex hull (green), the velocity arrow, the Kalman
// baseline's mean point, a legend, the time and true/estimated speeds.
#pragma once

#include <string>
#include <vector>

#include "shapetrack/render/canvas.h"
#include "shapetrack/render/run_record.h"

namespace shapetrack::render {

enum class CameraMode { kFixed, kFollowEgo, kFollowObject };

/// A frame corner: where the legend and the HUD go.
enum class LegendCorner { kTopRight, kBottomRight, kTopLeft, kBottomLeft };

struct CameraOptions {
  CameraMode mode = CameraMode::kFollowEgo;
  std::string object;       ///< kFollowObject: the truth id to follow
  double view_width = 70.0; ///< m across the image for the follow modes
  /// kFollowEgo: the view center sits this fraction of view_width ahead of the ego (along its
  /// heading), so the sensors' field of view fills the frame.
  double look_ahead = 0.25;
  double margin = 5.0;      ///< m around everything for kFixed (which fits the whole run)

  /// Problems as "key.path: message; ..." (empty if valid), collected with tracker::OptionErrors
  /// (tracker/core/validation.h), like every options struct.
  [[nodiscard]] std::string Validate() const;
};

/// "ego" -> follow ego, "fixed" -> fixed, anything else -> follow that object.
CameraOptions CameraFromString(const std::string& follow);

struct FrameOptions {
  CameraOptions camera;
  bool draw_points = true;
  bool draw_beams = false;
  bool draw_fov = true;
  bool draw_grids = true;
  bool draw_legend = true;
  /// false (video, preview): the legend stays in the top-right corner in every frame, so a video's
  /// legend never changes corner (it lists the styles each frame draws, so its height may change).
  /// true (report snapshots): the legend goes to the corner where it covers
  /// the least of the drawn truth objects, tracks, ego, HUD and scale bar (ChooseLegendCorner).
  bool legend_auto_place = false;
  bool draw_hud = true;
  /// Where the HUD (title, time, speeds) goes. false (video, preview): `hud_corner` in every frame
  /// (a video chooses it once per scene, VideoHudCorner in video.h, so it never moves within a
  /// shot). true (report snapshots): the corner where it covers the least of the frame's
  /// subjects (ChooseHudCorner: true outlines, track hulls, reference points).
  bool hud_auto_place = false;
  LegendCorner hud_corner = LegendCorner::kTopLeft;  ///< today's place; bottom left sits above the scale bar
  bool label_objects = true;   ///< each truth object's id next to it
  /// A track is drawn while its latest record is younger than this (s); <= 0: 1.5 scan periods.
  double track_max_age = 0.0;
  std::string title;           ///< shown in the HUD; default: the scenario name

  /// Problems as "key.path: message; ..." (empty if valid), collected with tracker::OptionErrors
  /// (tracker/core/validation.h), like every options struct.
  [[nodiscard]] std::string Validate() const;  ///< camera problems nested under "camera."
};

/// World-to-pixel mapping of one frame (north-up, y up in the world, down on screen).
struct View {
  Vec2 center = Vec2::Zero();
  double pixels_per_meter = 10.0;
  int width = 0, height = 0;
  Vec2 ToPixel(const Vec2& world) const {
    return Vec2(width / 2.0 + (world.x() - center.x()) * pixels_per_meter,
                height / 2.0 - (world.y() - center.y()) * pixels_per_meter);
  }
};

/// An axis-aligned rectangle in pixels (x right, y down).
struct PixelBox {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double Overlap(const PixelBox& o) const;  ///< area of the intersection, 0 if disjoint
};

/// The legend's rectangle of size w x h in `corner` of a width x height frame, `margin` px from
/// the edges; a corner holding `hud` stacks the legend below (top) or above (bottom) it, and the
/// bottom-left one sits above `scale_bar`
/// (either may be empty: x1 <= x0).
PixelBox LegendBox(LegendCorner corner, double w, double h, int width, int height, double margin,
                   const PixelBox& hud, const PixelBox& scale_bar);
/// The corner whose legend rectangle overlaps `drawn` (summed intersection areas) least, in the
/// order top-right (today's place, so it wins ties), bottom-right, top-left, bottom-left;
/// candidates that do not fit inside the frame are skipped.
LegendCorner ChooseLegendCorner(double w, double h, int width, int height, double margin, const PixelBox& hud,
                                const PixelBox& scale_bar, const std::vector<PixelBox>& drawn);

/// The HUD's rectangle of size w x h in `corner`, `margin` px from the edges; the bottom-left one
/// sits above `scale_bar` (may be empty).
PixelBox HudBox(LegendCorner corner, double w, double h, int width, int height, double margin, const PixelBox& scale_bar);
/// The corner whose HUD rectangle overlaps `subjects` least (summed areas), in the order top left
/// (today's place, so it wins ties), top right, bottom left, bottom right.
LegendCorner ChooseHudCorner(double w, double h, int width, int height, double margin, const PixelBox& scale_bar,
                             const std::vector<PixelBox>& subjects);

/// What a frame drew that a caller may check: the legend lists exactly the styles the frame
/// drew inside its pixels (a track beyond the view adds none), in a fixed order.
struct DrawnFrame {
  std::vector<std::string> legend;  ///< the legend's labels, top to bottom; empty without a legend
  PixelBox legend_box;              ///< empty (x1 <= x0) without a legend
  PixelBox hud;                     ///< the HUD's box; empty without a HUD
  PixelBox scale_bar;               ///< the scale bar's box (drawn with the HUD)
  /// The tracked objects as drawn, clipped to the frame: each moving object's true outline, each
  /// track's hull and reference point (pixel bounding boxes). The legend and the HUD should
  /// cover none of them (LegendCovers).
  std::vector<PixelBox> subjects;
};

/// How many of `frame.subjects` its legend box overlaps (0 without a legend).
int LegendCovers(const DrawnFrame& frame);
/// How many of `frame.subjects` its HUD box overlaps (0 without a HUD).
int HudCovers(const DrawnFrame& frame);

class FrameRenderer {
 public:
  /// Keeps a reference to `record`; it must outlive the renderer.
  FrameRenderer(const LoadedRun& record, const FrameOptions& options);

  View ViewAt(double t, int width, int height) const;
  /// Clears `canvas` and draws the frame at time `t` into it (call canvas.Read() for pixels).
  DrawnFrame Draw(Canvas& canvas, double t) const;
  /// The subjects (DrawnFrame::subjects) of the frame at t in a width x height image, without
  /// drawing it: what VideoHudCorner sums over a scene.
  std::vector<PixelBox> SubjectsAt(double t, int width, int height) const;
  Image Render(Canvas& canvas, double t) const;
  void RenderInto(Canvas& canvas, double t, Image& image) const;

 private:
  const LoadedRun& record_;
  FrameOptions options_;
  Vec2 fixed_center_ = Vec2::Zero();
  double fixed_width_ = 1.0, fixed_height_ = 1.0;
};

/// A track's grid map with its hull, anchor and reference point, framed tightly (Fig. 6/7),
/// with the truth outline of its matched object at the same time and a 1 m scale bar.
Image RenderGridSnapshot(Canvas& canvas, const LoadedRun& record, const GridRecord& grid, int size);

/// Gray level of an occupancy probability: free white, unknown (0.5) light gray, occupied dark.
Color OccupancyColor(std::uint8_t p255);

/// Display color of a tracker (grid red, kf blue, box orange, ... as in the paper's Fig. 8).
Color TrackerColor(const std::string& tracker, int index);
/// Color of scan layer 0..3.
Color LayerColor(int layer);

}  // namespace shapetrack::render
