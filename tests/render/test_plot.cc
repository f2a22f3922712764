#include <gtest/gtest.h>

#include <cmath>

#include "shapetrack/render/plot.h"
#include "synthetic_run.h"

namespace shapetrack::render {
namespace {

TEST(Plot, NiceTicksAreRoundAndCoverTheRange) {
  const auto t = NiceTicks(0.13, 9.7, 5);
  ASSERT_GE(t.size(), 4u);
  EXPECT_DOUBLE_EQ(t.front(), 2.0);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 2.0);
  EXPECT_LE(t.back(), 9.7);
  const auto small = NiceTicks(-0.03, 0.07, 5);
  EXPECT_NEAR(small[1] - small[0], 0.02, 1e-12);
  EXPECT_EQ(TickLabel(0.04, 0.02), "0.04");
  EXPECT_EQ(TickLabel(10, 5), "10");
  EXPECT_EQ(TickLabel(2.5, 2.5), "2.5");
  EXPECT_FALSE(NiceTicks(3, 3).empty());  // degenerate range is widened
}

TEST(Plot, BoxStatsAreTukeys) {
  const BoxStats b = ComputeBoxStats({1, 2, 3, 4, 5, 6, 7, 8, 100, std::nan("")});
  EXPECT_EQ(b.n, 9);
  EXPECT_DOUBLE_EQ(b.median, 5);
  EXPECT_DOUBLE_EQ(b.q1, 3);
  EXPECT_DOUBLE_EQ(b.q3, 7);
  EXPECT_DOUBLE_EQ(b.whisker_high, 8);
  ASSERT_EQ(b.outliers.size(), 1u);
  EXPECT_DOUBLE_EQ(b.outliers[0], 100);
}

int CountColor(const Image& img, const Color& c, int tol) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto* p = img.Pixel(x, y);
      n += std::abs(p[0] - c.r * 255) < tol && std::abs(p[1] - c.g * 255) < tol && std::abs(p[2] - c.b * 255) < tol;
    }
  return n;
}

TEST(Plot, LinePlotDrawsSeriesInsideTheAxesAndText) {
  Canvas canvas({16, 16});
  LinePlot p;
  p.title = "speed";
  p.x_label = "time [s]";
  p.y_label = "v [m/s]";
  Series s;
  s.name = "truth";
  s.color = Color::Rgb(220, 0, 0);
  s.width = 3;
  for (int i = 0; i <= 20; ++i) {
    s.x.push_back(i * 0.5);
    s.y.push_back(5.0 + std::sin(i * 0.3));
  }
  p.series.push_back(s);
  const Image img = RenderLinePlot(canvas, p, 500, 300);
  EXPECT_EQ(img.width, 500);
  EXPECT_GT(CountColor(img, s.color, 40), 300);
  // Axis labels and ticks put dark pixels left of and below the plot area.
  int dark_left = 0, dark_below = 0;
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 500; ++x) {
      const bool dark = img.Pixel(x, y)[0] < 100 && img.Pixel(x, y)[1] < 100;
      if (dark && x < 30) ++dark_left;
      if (dark && y > 262) ++dark_below;
    }
  EXPECT_GT(dark_left, 20);
  EXPECT_GT(dark_below, 20);
  WritePng(img, testing::TestDir("LinePlot") + "/plot.png");
}

// A series' band (a 95 % CI in the sweep report) fills between band_low and band_high in its
// colour, translucent, under the line; the y range grows to hold it.
TEST(Plot, LinePlotFillsTheBandOfASeries) {
  Canvas canvas({16, 16});
  LinePlot p;
  Series s;
  s.name = "grid";
  s.color = Color::Rgb(0, 0, 230);
  for (int i = 0; i <= 4; ++i) {
    s.x.push_back(i);
    s.y.push_back(1.0);
  }
  p.series.push_back(s);
  const Image plain = RenderLinePlot(canvas, p, 400, 240);
  p.series[0].band_low = {0.5, 0.5, 0.5, 0.5, 0.5};
  p.series[0].band_high = {1.5, 1.5, 1.5, 1.5, 1.5};
  const Image band = RenderLinePlot(canvas, p, 400, 240);
  // The band: bluish pixels that are neither the line's colour nor white/grey.
  auto tinted = [](const Image& img) {
    int n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const auto* q = img.Pixel(x, y);
        n += q[2] > 200 && q[0] > 120 && q[0] < 235 && q[1] > 120 && q[1] < 235;
      }
    return n;
  };
  const int line_only = tinted(plain), with_band = tinted(band);  // the line's antialiased edge is tinted too
  EXPECT_GT(with_band - line_only, 5000) << line_only << " " << with_band;
  // A NaN end leaves that segment's band out.
  p.series[0].band_low[4] = std::nan("");
  EXPECT_LT(tinted(RenderLinePlot(canvas, p, 400, 240)), tinted(band));
}

TEST(Plot, BoxPlotDrawsOneBoxPerGroup) {
  Canvas canvas({16, 16});
  BoxPlot p;
  p.title = "position_rmse";
  p.zero_line = true;
  p.groups.push_back({"grid", {0.1, 0.2, 0.15, 0.3, 0.12}, Color::Rgb(214, 39, 40)});
  p.groups.push_back({"kf", {0.8, 1.1, 0.9, 1.4, 3.0}, Color::Rgb(31, 90, 200)});
  const Image img = RenderBoxPlot(canvas, p, 400, 300);
  EXPECT_GT(CountColor(img, Color::Rgb(214, 39, 40), 30), 20);
  EXPECT_GT(CountColor(img, Color::Rgb(31, 90, 200), 30), 20);
  WritePng(img, testing::TestDir("BoxPlot") + "/box.png");
}

}  // namespace
}  // namespace shapetrack::render
