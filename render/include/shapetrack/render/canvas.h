// Off-screen 2-D drawing surface on OSMesa (Mesa llvmpipe, GL 3.3 core), no window system.
//
// Coordinates are pixels with the origin at the top-left corner, x right, y down. Everything is
// drawn into a framebuffer object; edges of polygons, lines and glyphs are anti-aliased (by
// fringes, or by MSAA if samples > 1); Read() resolves it into an RGB Image. Text uses stb_truetype with a DejaVu font.
//
// One Canvas owns one OSMesa context; it makes its context current on every call, so several
// canvases may exist in one thread (not concurrently in several threads).
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "shapetrack/render/image.h"
#include "shapetrack/tracker/common/geometry.h"

namespace shapetrack::render {

using tracker::Vec2;

/// Straight (non-premultiplied) RGBA color, components in [0, 1].
struct Color {
  float r = 0.0f;
  float g = 0.0f;
  float b = 0.0f;
  float a = 1.0f;

  /// From 8-bit components, e.g. Color::Rgb(255, 0, 0).
  static Color Rgb(int r, int g, int b, float a = 1.0f) {
    return Color{r / 255.0f, g / 255.0f, b / 255.0f, a};
  }
  Color WithAlpha(float alpha) const { return Color{r, g, b, alpha}; }
};

/// DejaVu Sans and Sans Bold as CMake found them at configure time (render/CMakeLists.txt).
extern const char* const kDefaultFontPath;
extern const char* const kDefaultBoldFontPath;

struct CanvasOptions {
  int width = 1280;
  int height = 720;
  /// MSAA samples per pixel (clamped to what the driver offers). 1 (the default) anti-aliases
  /// edges analytically instead: every edge gets a 1 px alpha ramp ("fringe"), which on
  /// llvmpipe costs about half the CPU of 4x MSAA at the same look for 2-D drawing.
  int samples = 1;
  /// Shapes are drawn by a fragment shader without the glyph atlas lookup (the cheap one, issue 28
  /// item 9); true draws them through the glyph shader as before, which gives the same pixels at
  /// about twice llvmpipe's cost: kept for the test that proves the two equal.
  bool glyph_shader_for_shapes = false;
  /// TrueType font for text (regular weight); a bold face is looked up next to it.
  std::string font_path = kDefaultFontPath;
  std::string bold_font_path = kDefaultBoldFontPath;

  /// Problems as "key.path: message; ..." (empty if valid), collected with tracker::OptionErrors
  /// (tracker/core/validation.h), like every options struct.
  [[nodiscard]] std::string Validate() const;
};

enum class HAlign { kLeft, kCenter, kRight };
/// kBaseline puts the text's baseline at y; kTop / kMiddle / kBottom use the font's ascent/descent.
enum class VAlign { kTop, kMiddle, kBaseline, kBottom };

struct TextStyle {
  double size = 14.0;  ///< pixel height of the em box
  Color color;
  HAlign halign = HAlign::kLeft;
  VAlign valign = VAlign::kBaseline;
  bool bold = false;
  double angle = 0.0;  ///< rad, counter-clockwise on screen (pi/2 = reading upwards)
};

class Canvas {
 public:
  /// Creates the OSMesa context and framebuffers. Throws std::runtime_error if OSMesa or the
  /// font cannot be set up.
  explicit Canvas(const CanvasOptions& options = {});
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  int width() const;
  int height() const;
  /// Samples per pixel actually in use.
  int samples() const;
  /// Re-creates the framebuffers at a new size (the content is cleared).
  void Resize(int width, int height);

  void Clear(const Color& color);

  /// Any simple polygon (convex or not; self-intersections fill by the even-odd rule).
  void FillPolygon(const std::vector<Vec2>& points, const Color& color);
  void FillRect(double x0, double y0, double x1, double y1, const Color& color);
  /// Triangles given as consecutive vertex triples, one color each.
  void FillTriangles(const std::vector<Vec2>& vertices, const std::vector<Color>& colors);
  /// Axis-independent quads (4 corners each, in order), one color per quad: used for grid maps.
  void FillQuads(const std::vector<Vec2>& corners, const std::vector<Color>& colors);
  void FillCircle(const Vec2& center, double radius, const Color& color);

  /// Polyline of the given stroke width (px), mitered joins; `closed` adds the closing segment.
  /// `dash` > 0 draws dashes of that length with gaps of the same length.
  void StrokePolyline(const std::vector<Vec2>& points, double width, const Color& color,
                      bool closed = false, double dash = 0.0);
  void StrokeLine(const Vec2& a, const Vec2& b, double width, const Color& color);
  void StrokeCircle(const Vec2& center, double radius, double width, const Color& color);
  /// Line from `from` to `to` with a filled arrow head of length `head` px at `to`.
  void Arrow(const Vec2& from, const Vec2& to, double width, double head, const Color& color);

  /// Draws UTF-8 text (Latin-1 and Greek are covered) at (x, y) with the style's alignment.
  void Text(double x, double y, std::string_view text, const TextStyle& style);
  /// Advance width of `text` in pixels at `size`.
  double TextWidth(std::string_view text, double size, bool bold = false) const;

  /// Resolves the multisampled framebuffer and reads it back.
  Image Read();
  /// Same into `image`, reusing its buffer (no allocation per video frame).
  void ReadInto(Image& image);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shapetrack::render
