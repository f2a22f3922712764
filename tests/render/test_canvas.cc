// Pixel tests of the OSMesa canvas: known shapes cover the expected pixels in the expected color.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "shapetrack/render/canvas.h"

namespace shapetrack::render {
namespace {

struct Rgb {
  int r, g, b;
};
Rgb At(const Image& img, int x, int y) {
  const auto* p = img.Pixel(x, y);
  return {p[0], p[1], p[2]};
}
bool Near(Rgb a, Rgb b, int tol = 2) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

TEST(Canvas, ClearFillsEveryPixel) {
  Canvas canvas({64, 48});
  canvas.Clear(Color::Rgb(10, 200, 30));
  const Image img = canvas.Read();
  ASSERT_EQ(img.width, 64);
  ASSERT_EQ(img.height, 48);
  for (int y = 0; y < 48; y += 7)
    for (int x = 0; x < 64; x += 5) EXPECT_TRUE(Near(At(img, x, y), {10, 200, 30}));
}

TEST(Canvas, RectCoversExactlyItsPixelsTopLeftOrigin) {
  Canvas canvas({40, 30});
  canvas.Clear(Color::Rgb(255, 255, 255));
  canvas.FillRect(10, 5, 20, 15, Color::Rgb(255, 0, 0));
  const Image img = canvas.Read();
  int red = 0;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const bool inside = x >= 10 && x < 20 && y >= 5 && y < 15;
      const Rgb c = At(img, x, y);
      if (inside) {
        EXPECT_TRUE(Near(c, {255, 0, 0})) << x << "," << y;
        ++red;
      } else {
        EXPECT_TRUE(Near(c, {255, 255, 255})) << x << "," << y;
      }
    }
  EXPECT_EQ(red, 100);
}

TEST(Canvas, ConcavePolygonLeavesItsNotchEmpty) {
  // An L shape: the notch (upper right quadrant) must stay background.
  Canvas canvas({40, 40});
  canvas.Clear(Color::Rgb(0, 0, 0));
  canvas.FillPolygon({{5, 5}, {20, 5}, {20, 20}, {35, 20}, {35, 35}, {5, 35}}, Color::Rgb(0, 0, 255));
  const Image img = canvas.Read();
  EXPECT_TRUE(Near(At(img, 10, 10), {0, 0, 255}));
  EXPECT_TRUE(Near(At(img, 30, 30), {0, 0, 255}));
  EXPECT_TRUE(Near(At(img, 10, 30), {0, 0, 255}));
  EXPECT_TRUE(Near(At(img, 28, 12), {0, 0, 0}));  // notch
  EXPECT_TRUE(Near(At(img, 2, 2), {0, 0, 0}));
}

class AntiAliasing : public ::testing::TestWithParam<int> {};

TEST_P(AntiAliasing, EdgesAreAntiAliased) {
  CanvasOptions o{40, 40};
  o.samples = GetParam();
  Canvas canvas(o);
  if (GetParam() > 1) {
    ASSERT_GT(canvas.samples(), 1) << "MSAA unavailable";
  }
  canvas.Clear(Color::Rgb(255, 255, 255));
  // Diagonal edge through pixel centers: some pixels must be intermediate gray.
  canvas.FillPolygon({{0, 0}, {40, 0}, {0, 40}}, Color::Rgb(0, 0, 0));
  const Image img = canvas.Read();
  int partial = 0;
  for (int x = 0; x < 40; ++x) {
    const int v = At(img, x, 39 - x).r;
    if (v > 20 && v < 235) ++partial;
  }
  EXPECT_GT(partial, 20);
  // Away from the edge the fill and the background are exact.
  EXPECT_TRUE(Near(At(img, 5, 5), {0, 0, 0}));
  EXPECT_TRUE(Near(At(img, 35, 35), {255, 255, 255}));
  // A thin line still leaves a visible (partial) trace.
  canvas.Clear(Color::Rgb(255, 255, 255));
  canvas.StrokeLine({0, 20.3}, {40, 20.3}, 0.6, Color::Rgb(0, 0, 0));
  const Image thin = canvas.Read();
  EXPECT_LT(At(thin, 20, 20).r, 235);
  EXPECT_GT(At(thin, 20, 20).r, 60);
  EXPECT_TRUE(Near(At(thin, 20, 25), {255, 255, 255}));
}
INSTANTIATE_TEST_SUITE_P(FringeAndMsaa, AntiAliasing, ::testing::Values(1, 4));

TEST(Canvas, TranslucentFillBlendsWithBackground) {
  Canvas canvas({16, 16});
  canvas.Clear(Color::Rgb(255, 255, 255));
  canvas.FillRect(0, 0, 16, 16, Color::Rgb(0, 0, 0, 0.5f));
  const Image img = canvas.Read();
  EXPECT_TRUE(Near(At(img, 8, 8), {128, 128, 128}, 3));
}

TEST(Canvas, LineAndCircleCoverTheirCenters) {
  Canvas canvas({60, 60});
  canvas.Clear(Color::Rgb(255, 255, 255));
  canvas.StrokeLine({5, 10}, {55, 10}, 4.0, Color::Rgb(0, 128, 0));
  canvas.FillCircle({30, 40}, 8, Color::Rgb(200, 0, 0));
  const Image img = canvas.Read();
  EXPECT_TRUE(Near(At(img, 30, 9), {0, 128, 0}));
  EXPECT_TRUE(Near(At(img, 30, 10), {0, 128, 0}));
  EXPECT_TRUE(Near(At(img, 30, 14), {255, 255, 255}));
  EXPECT_TRUE(Near(At(img, 30, 40), {200, 0, 0}));
  EXPECT_TRUE(Near(At(img, 35, 40), {200, 0, 0}));
  EXPECT_TRUE(Near(At(img, 30, 50), {255, 255, 255}));
}

TEST(Canvas, TextIsDrawnInsideItsBoxAndWidthGrowsWithLength) {
  Canvas canvas({120, 40});
  canvas.Clear(Color::Rgb(255, 255, 255));
  TextStyle style;
  style.size = 20;
  style.color = Color::Rgb(0, 0, 0);
  style.valign = VAlign::kTop;
  canvas.Text(10, 5, "Hello", style);
  const double w = canvas.TextWidth("Hello", 20);
  EXPECT_GT(w, 30);
  EXPECT_LT(w, 80);
  EXPECT_GT(canvas.TextWidth("Hello world", 20), w);
  const Image img = canvas.Read();
  int dark_inside = 0, dark_outside = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 120; ++x) {
      const bool dark = At(img, x, y).r < 128;
      const bool inside = x >= 9 && x <= 10 + w + 1 && y >= 4 && y <= 5 + 20 + 1;
      if (dark) (inside ? dark_inside : dark_outside)++;
    }
  EXPECT_GT(dark_inside, 40);
  EXPECT_EQ(dark_outside, 0);
}

TEST(Canvas, ResizeChangesTheImageSize) {
  Canvas canvas({20, 20});
  canvas.Resize(33, 17);
  canvas.Clear(Color::Rgb(1, 2, 3));
  const Image img = canvas.Read();
  EXPECT_EQ(img.width, 33);
  EXPECT_EQ(img.height, 17);
  EXPECT_TRUE(Near(At(img, 32, 16), {1, 2, 3}));
}

TEST(Canvas, PngRoundTripStartsWithSignature) {
  Canvas canvas({8, 8});
  canvas.Clear(Color::Rgb(9, 9, 9));
  const std::string png = EncodePng(canvas.Read());
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_EQ(Base64("Man"), "TWFu");
  EXPECT_EQ(Base64("Ma"), "TWE=");
  EXPECT_EQ(Base64("M"), "TQ==");
}

TEST(CanvasOptions, ValidateRejectsBadSizes) {
  CanvasOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.width = 0;
  EXPECT_EQ(o.Validate(), "width: must be in [1, 8192]");
  o.width = 10;
  o.samples = 0;
  o.font_path.clear();
  EXPECT_EQ(o.Validate(), "samples: must be in [1, 16]; font_path: must not be empty");
}

}  // namespace
}  // namespace shapetrack::render

#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb/stb_image.h>

namespace shapetrack::render {
namespace {
// Issue 28, item 9: the PNGs are deflated by zlib, not stb's own deflate. A decoder must give
// back every byte of a busy frame (text, translucent fills, thin strokes: every PNG row filter
// in play), and the stream must be zlib's (its header says level 6: 0x78 0x9c).
TEST(Canvas, PngDeflatedByZlibDecodesToTheSamePixels) {
  Canvas canvas({300, 200});
  canvas.Clear(Color::Rgb(250, 250, 247));
  for (int i = 0; i < 40; ++i) {
    canvas.FillCircle({7.0 * i + 5, 100 + 60 * std::sin(i * 0.7)}, 3 + i % 5, Color::Rgb(20 * (i % 12), 90, 200, 0.6f));
    canvas.StrokeLine({0, 5.0 * i}, {300, 200 - 5.0 * i}, 0.7 + 0.1 * (i % 4), Color::Rgb(200, 40, i * 6));
  }
  TextStyle ts;
  ts.size = 15;
  canvas.Text(10, 20, "paper-2    t = 12.34 s", ts);
  const Image img = canvas.Read();
  const std::string png = EncodePng(img);
  // The IDAT chunk's data starts with the zlib header.
  const std::size_t idat = png.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  EXPECT_EQ(static_cast<unsigned char>(png[idat + 4]), 0x78);
  EXPECT_EQ(static_cast<unsigned char>(png[idat + 5]), 0x9c);
  int w = 0, h = 0, n = 0;
  unsigned char* back = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(png.data()),
                                              static_cast<int>(png.size()), &w, &h, &n, 3);
  ASSERT_NE(back, nullptr) << stbi_failure_reason();
  ASSERT_EQ(w, img.width);
  ASSERT_EQ(h, img.height);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < img.rgb.size(); ++i) differ += back[i] != img.rgb[i];
  stbi_image_free(back);
  EXPECT_EQ(differ, 0u);
}
}  // namespace
}  // namespace shapetrack::render
