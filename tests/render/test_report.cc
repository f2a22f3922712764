// The reports: self-contained HTML, opened in headless Chromium with every image decoded and no
// console or resource error, nothing wider than a 1400 px window, no snapshot legend over a tracked
// object; screenshots are kept under build/test-artifacts/render/<test folder>/ (docs/rendering.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>

#include "shapetrack/render/report.h"
#include "shapetrack/render/scene.h"
#include "shapetrack/io/files.h"
#include "synthetic_run.h"
#include "support/test_files.h"

namespace shapetrack::render {
namespace {

using shapetrack::test::Slurp;

namespace fs = std::filesystem;

int CountOf(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

struct BrowserResult {
  int status = -1;
  std::string dom, log;
};

// Headless Chromium without network, sync or GPU; a fresh profile; stderr logging to a file.
BrowserResult Chromium(const std::string& html, const std::string& extra, const std::string& tag) {
  const fs::path work = fs::path(html).parent_path();
  const std::string profile = (work / ("chromium-profile-" + tag)).string();
  fs::remove_all(profile);
  const std::string log = (work / ("chromium-" + tag + ".log")).string();
  const std::string dom = (work / ("chromium-" + tag + ".dom")).string();
  const std::string cmd =
      "timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-background-networking "
      "--disable-component-update --disable-sync --no-first-run --disable-extensions --disable-default-apps "
      "--enable-logging=stderr --v=0 --virtual-time-budget=10000 --user-data-dir='" + profile + "' " + extra +
      " 'file://" + fs::absolute(html).string() + "' >'" + dom + "' 2>'" + log + "'";
  BrowserResult r;
  r.status = std::system(cmd.c_str());
  r.dom = Slurp(dom);
  r.log = Slurp(log);
  fs::remove_all(profile);
  return r;
}

// The page's measures from the load script (report_common.cc kScript) at a 1400 px wide window:
// the document's scroll and client width as opened and with every <details> open, its height.
struct PageMeasures {
  int width = -1, client = -1, width_open = -1, client_open = -1, height = -1;
  std::vector<int> legend_covers;  ///< data-legend-covers of every image that has one
  std::vector<int> hud_covers;     ///< data-hud-covers of every image that has one
};

PageMeasures MeasuresOf(const std::string& dom) {
  PageMeasures p;
  std::smatch m;
  if (std::regex_search(dom, m, std::regex("data-width=\"(\\d+)/(\\d+)\""))) p.width = std::stoi(m[1]), p.client = std::stoi(m[2]);
  if (std::regex_search(dom, m, std::regex("data-width-open=\"(\\d+)/(\\d+)\"")))
    p.width_open = std::stoi(m[1]), p.client_open = std::stoi(m[2]);
  if (std::regex_search(dom, m, std::regex("data-height=\"(\\d+)\""))) p.height = std::stoi(m[1]);
  const std::regex covers("data-legend-covers=\"(\\d+)\"");
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), covers); it != std::sregex_iterator(); ++it)
    p.legend_covers.push_back(std::stoi((*it)[1]));
  const std::regex hud("data-hud-covers=\"(\\d+)\"");
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), hud); it != std::sregex_iterator(); ++it)
    p.hud_covers.push_back(std::stoi((*it)[1]));
  return p;
}

constexpr const char* kPageWindow = "--window-size=1400,900";  // the page the reports must fit

// Opens the report in headless Chromium at 1400 x 900 px and checks that every image decoded,
// nothing was logged, nothing overflows the page width (as opened and with every <details>
// open), and no snapshot's legend covers a tracked object; keeps a screenshot of the first
// 1400 x 3600 px (4 screens) as <tag>-screenshot.png next to the report, under
// <build>/test-artifacts/render/<test>/ (docs/rendering.md). Returns the measures.
PageMeasures ExpectOpensCleanly(const std::string& html_path, const std::string& tag) {
  PageMeasures p;
  EXPECT_TRUE(fs::exists("/usr/bin/chromium")) << "chromium is a project dependency (apt-get install chromium)";
  const std::string html = Slurp(html_path);
  const int images = CountOf(html, "<img ");
  EXPECT_GT(images, 0);
  const BrowserResult r = Chromium(html_path, std::string("--dump-dom ") + kPageWindow, tag);
  EXPECT_EQ(r.status, 0) << r.log;
  std::smatch m;
  if (!std::regex_search(r.dom, m, std::regex("data-images=\"(\\d+)/(\\d+)\""))) {
    ADD_FAILURE() << "load marker missing";
    return p;
  }
  EXPECT_EQ(std::stoi(m[1]), images) << "not every image decoded";
  EXPECT_EQ(std::stoi(m[2]), images);
  EXPECT_NE(r.dom.find("data-errors=\"0\""), std::string::npos) << "page reported errors";
  // Any console message (errors included) is logged as CONSOLE; the page logs nothing itself.
  EXPECT_EQ(r.log.find(":CONSOLE"), std::string::npos) << r.log;  // e.g. "INFO:CONSOLE:56] \"boom\""
  p = MeasuresOf(r.dom);
  EXPECT_GT(p.client, 1000) << "the window is 1400 px wide";
  EXPECT_LE(p.width, p.client) << "the page overflows its width as opened";
  EXPECT_LE(p.width_open, p.client_open) << "the page overflows its width with every <details> open";
  EXPECT_GT(p.height, 0);
  EXPECT_EQ(static_cast<int>(p.legend_covers.size()), CountOf(html, "data-legend-covers=\""));
  for (std::size_t i = 0; i < p.legend_covers.size(); ++i)
    EXPECT_EQ(p.legend_covers[i], 0) << "the legend of snapshot " << i << " covers a tracked object";
  EXPECT_EQ(p.hud_covers.size(), p.legend_covers.size());
  for (std::size_t i = 0; i < p.hud_covers.size(); ++i)
    EXPECT_EQ(p.hud_covers[i], 0) << "the HUD of snapshot " << i << " covers a tracked object";
  const std::string shot = (fs::path(html_path).parent_path() / (tag + "-screenshot.png")).string();
  fs::remove(shot);
  const BrowserResult s = Chromium(html_path, "--hide-scrollbars --window-size=1400,3600 --screenshot='" + shot + "'", tag + "-shot");
  EXPECT_EQ(s.status, 0) << s.log;
  EXPECT_TRUE(fs::exists(shot)) << s.log;
  if (fs::exists(shot)) {
    EXPECT_GT(fs::file_size(shot), 20000u);  // a real page, not a blank one
  }
  return p;
}

// The checks can fail: the synthetic run report with a table 3000 px wide added, once in the
// page and once inside a closed <details>, overflows (issue 28, item 8).
TEST(Report, BrowserCheckCatchesAPageWiderThanTheWindow) {
  const std::string dir = testing::TestDir("ReportTooWide");
  testing::WriteSyntheticRun(dir);
  WriteRunReport(dir);
  const std::string html = Slurp(dir + "/report.html");
  const std::size_t end = html.rfind("</body>");
  ASSERT_NE(end, std::string::npos);
  const std::string wide = "<table><tr><td style=\"min-width:3000px\">wide</td></tr></table>";
  io::WriteFileAtomic(dir + "/wide.html", html.substr(0, end) + wide + html.substr(end));
  io::WriteFileAtomic(dir + "/hidden.html", html.substr(0, end) + "<details><summary>more</summary>" + wide +
                                                "</details>" + html.substr(end));
  const PageMeasures open = MeasuresOf(Chromium(dir + "/wide.html", std::string("--dump-dom ") + kPageWindow, "wide").dom);
  EXPECT_GT(open.width, open.client);
  const PageMeasures hidden = MeasuresOf(Chromium(dir + "/hidden.html", std::string("--dump-dom ") + kPageWindow, "hidden").dom);
  EXPECT_LE(hidden.width, hidden.client);  // closed: nothing shows...
  EXPECT_GT(hidden.width_open, hidden.client_open);  // ... but opened it would overflow
  const PageMeasures plain = MeasuresOf(Chromium(dir + "/report.html", std::string("--dump-dom ") + kPageWindow, "plain").dom);
  EXPECT_LE(plain.width_open, plain.client_open);
  EXPECT_FALSE(plain.legend_covers.empty());
}

TEST(Report, RunReportIsSelfContainedAndHasEverySection) {
  const std::string dir = testing::TestDir("RunReport");
  testing::WriteSyntheticRun(dir);
  WriteRunReport(dir);
  const std::string html = Slurp(dir + "/report.html");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  for (const char* section : {"Scenario", "Snapshots", "Final grid maps", "Estimates over time", "Metrics"})
    EXPECT_NE(html.find(std::string(">") + section + "</h2>"), std::string::npos) << section;
  // Snapshots: car1's 3 moments (first track, middle, last scan) x (ego view + zoom) + the
  // whole scene; + 1 grid map + 3 plots for car1.
  EXPECT_EQ(CountOf(html, "<img "), 11);
  EXPECT_EQ(CountOf(html, "src=\"data:image/png;base64,"), 11);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_NE(html.find("position_rmse"), std::string::npos);
  EXPECT_NE(html.find("0.120"), std::string::npos);  // grid's position_rmse from metrics.json
  ExpectOpensCleanly(dir + "/report.html", "run");
}

TEST(Report, MonteCarloReportShowsDistributionsFailuresAndPairs) {
  const std::string dir = testing::TestDir("McReport");
  testing::WriteSyntheticMonteCarlo(dir);
  ASSERT_TRUE(IsMonteCarloDir(dir));
  WriteMonteCarloReport(dir);
  const std::string html = Slurp(dir + "/report.html");
  EXPECT_NE(html.find(">Summary</h2>"), std::string::npos);
  // The distributions and the paired comparison are in the metric groups' <details>.
  for (const char* section : {"Distributions per tracker", "Paired comparison"})
    EXPECT_NE(html.find(std::string(">") + section + "</h3>"), std::string::npos) << section;
  EXPECT_GT(html.find(">Distributions per tracker</h3>"), html.find("<details><summary>Position and velocity"));
  EXPECT_NE(html.find("diverged, reset"), std::string::npos);  // the failed run is listed
  EXPECT_NE(html.find("grid-kf"), std::string::npos);
  // 3 metric box plots + 2 paired-difference plots (hull_iou has no kf values: no pair plot).
  EXPECT_EQ(CountOf(html, "<img "), 5);
  const PageMeasures mc = ExpectOpensCleanly(dir + "/report.html", "mc");
  EXPECT_LE(mc.height, 4 * 900) << "at most 4 screens before anything is expanded";
}

TEST(Report, RunReportShowsCollisionWarningTimelines) {
  const std::string dir = testing::TestDir("RunReportWarnings");
  testing::SyntheticRunOptions so;
  so.with_warnings = true;
  testing::WriteSyntheticRun(dir, so);
  WriteRunReport(dir);
  const std::string html = Slurp(dir + "/report.html");
  EXPECT_NE(html.find(">Collision warnings</h2>"), std::string::npos);
  // The plain report's 11 images + one timeline per tracker of the flagged object (grid, kf).
  EXPECT_EQ(CountOf(html, "<img "), 13);
  EXPECT_NE(html.find("grid warning for car1 (dots)"), std::string::npos);
  // The episode table: grid warns once from t = 1.04 (the first sweep at or after 1.0), the reference from 0.80, collision at 2.40.
  EXPECT_NE(html.find("<td class=\"l\">grid</td><td class=\"l\">car1</td><td>1</td><td>1.04</td><td>0.80</td><td>2.40</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td class=\"l\">kf</td><td class=\"l\">car1</td><td>0</td><td>–</td>"), std::string::npos);
  // With safety-margin sweeps: the sweep table's long column names (warn_false_per_min_actual,
  // ...) still fit a 1400 px page.
  LoadedRun rec = LoadRun(dir);
  for (io::TrackerMetrics& t : rec.metrics->trackers)
    for (auto& object : t.objects)
      for (const char* m : {"warn_false_per_min", "warn_false_time_share", "warn_missed", "warn_false_per_min_actual",
                            "warn_missed_actual", "warn_lead_time", "warn_delay_reference"})
        for (const char* v : {"@hull0.6", "@hull0.8"}) object.second[std::string(m) + v] = 0.25;
  const std::string with_sweep = RunReportHtml(rec);
  EXPECT_NE(with_sweep.find("Safety-margin sweep"), std::string::npos);
  io::WriteFileAtomic(dir + "/report-sweep.html", with_sweep);
  ExpectOpensCleanly(dir + "/report-sweep.html", "run-warnings");
}

// A sweep folder as `mc --sweep` writes it (docs/outputs.md): two groups (ego speed with its
// start x; the target's side), long key paths, two trackers and their pair.
void WriteSyntheticSweepFolder(const std::string& dir) {
  const std::string ks = "ego.motion.start.speed", kx = "ego.motion.start.x",
                    ky = "objects[oncoming].motion.start.y";
  std::string json = R"({"kind": "shapetrack sweep", "scenario": "synthetic", "mode": "grid", "runs": 3, "seed": 1,
    "trackers": ["grid", "box"], "parameters": [
      {"key": ")" + ks + R"(", "values": ["0", "10", "20"], "group": 0},
      {"key": ")" + kx + R"(", "values": ["0", "-164", "-328"], "group": 0},
      {"key": ")" + ky + R"(", "values": ["3.5", "-3.5"], "group": 1}], "points": [)";
  std::string csv = "point," + ks + "," + kx + "," + ky + ",tracker,object,metric,mean,ci95_low,ci95_high,n\n";
  const char* speeds[] = {"0", "10", "20"};
  const char* xs[] = {"0", "-164", "-328"};
  const char* ys[] = {"3.5", "-3.5"};
  int i = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 2; ++b, ++i) {
      json += std::string(i ? "," : "") + R"({"index": )" + std::to_string(i) + R"(, "folder": "points/p00)" +
              std::to_string(i) + R"(", "values": {")" + ks + "\": \"" + speeds[a] + "\", \"" + kx + "\": \"" + xs[a] +
              "\", \"" + ky + "\": \"" + ys[b] + "\"}}";
      const std::string prefix = std::to_string(i) + "," + speeds[a] + "," + xs[a] + "," + ys[b] + ",";
      for (const char* t : {"grid", "box", "grid-box"})
        for (const char* m : {"speed_rmse", "anchor_drift_std", "update_ms_mean"}) {
          const double v = (std::string(t) == "grid" ? 0.2 : 0.3) + 0.01 * a + 0.02 * b;
          csv += prefix + t + ",oncoming," + m + "," + std::to_string(v) + "," + std::to_string(v - 0.05) + "," +
                 std::to_string(v + 0.05) + ",3\n";
        }
    }
  json += "]}\n";
  fs::create_directories(dir);
  std::ofstream(dir + "/sweep.json") << json;
  std::ofstream(dir + "/sweep.csv") << csv;
}

TEST(Report, SweepReportPlotsEachKeyMetricAgainstTheParameterAndFitsThePage) {
  const std::string dir = testing::TestDir("SweepReport");
  WriteSyntheticSweepFolder(dir);
  WriteSweepReport(dir);
  const std::string html = Slurp(dir + "/report.html");
  // speed_rmse and anchor_drift_std are plotted (update_ms_mean is not a plotted metric), against
  // the first group's first key, a line per tracker and value of the second group: 2 images.
  EXPECT_EQ(CountOf(html, "<img "), 2);
  EXPECT_NE(html.find(">speed_rmse</h2>"), std::string::npos);
  EXPECT_EQ(html.find(">update_ms_mean</h2>"), std::string::npos);
  EXPECT_NE(html.find("speed_rmse — oncoming against ego.motion.start.speed"), std::string::npos);
  EXPECT_NE(html.find("points/p005/report.html"), std::string::npos);                 // the points table links
  ExpectOpensCleanly(dir + "/report.html", "sweep");
  // A folder without sweep.csv is refused with the file named.
  fs::remove(dir + "/sweep.csv");
  EXPECT_THROW(WriteSweepReport(dir), io::InputError);
}

TEST(Report, MonteCarloReportShowsTheSafetyMarginTradeOff) {
  const std::string dir = testing::TestDir("McReportWarnings");
  testing::WriteSyntheticMonteCarloWarnings(dir);
  WriteMonteCarloReport(dir);
  const std::string html = Slurp(dir + "/report.html");
  EXPECT_NE(html.find("<details><summary>Collision warnings"), std::string::npos);  // the warnings group
  EXPECT_GT(html.find("Safety-margin trade-off"), html.find("<details><summary>Collision warnings"));
  // The base warn_* box plots that vary over the runs stay (warn_events and warn_lead_time are
  // constant per tracker: none); the 12 sweep columns get no box plot: the trade-off plots and
  // 2 lead-time plots (hull, box) instead.
  EXPECT_EQ(html.find("<img alt=\"warn_missed@hull0.6"), std::string::npos);
  EXPECT_NE(html.find("<img alt=\"warn_false_per_min over runs"), std::string::npos);
  EXPECT_EQ(html.find("<img alt=\"warn_events over runs"), std::string::npos);
  EXPECT_NE(html.find("(0 if missed) against the hull threshold."), std::string::npos);
  EXPECT_NE(html.find("(0 if missed) against the box margin [m]."), std::string::npos);
  // Means over the 6 runs: grid false/min 0.5, kf 4.0; share of grid rows with a false warning 0.5.
  EXPECT_NE(html.find("<tr><td class=\"l\">grid</td><td>0.500</td><td>0.500</td>"), std::string::npos) << html.substr(0, 4000);
  EXPECT_NE(html.find("<tr><td class=\"l\">kf</td><td>4.000</td><td>1.000</td>"), std::string::npos);
  // Sweep table rows: grid at hull 0.6 has 2.5 false warnings per minute on average.
  EXPECT_NE(html.find("<td class=\"l\">hull threshold</td><td>0.600</td><td>2.500</td>"), std::string::npos);
  ExpectOpensCleanly(dir + "/report.html", "mc-warnings");
}

// A recording (`shapetrack track`, no truth): the report draws the scans, tracks and maps, and
// says there are no scores instead of a metrics table.
TEST(Report, RecordingReportDrawsWhatThereIsAndSaysThereAreNoScores) {
  const std::string dir = testing::TestDir("RecordingReport");
  testing::WriteSyntheticRecording(dir);
  WriteRunReport(dir);
  const std::string html = Slurp(dir + "/report.html");
  EXPECT_NE(html.find("recording report (no truth)"), std::string::npos);
  for (const char* section : {"Scenario", "Snapshots", "Final grid maps", "Metrics"})
    EXPECT_NE(html.find(std::string(">") + section + "</h2>"), std::string::npos) << section;
  EXPECT_EQ(html.find(">Estimates over time</h2>"), std::string::npos);  // per true object only
  EXPECT_EQ(html.find("<h3>Objects</h3>"), std::string::npos);
  EXPECT_EQ(html.find("position_rmse"), std::string::npos);
  EXPECT_GE(CountOf(html, "without truth there are no scores"), 2);
  // Snapshots spread over the recording (4 by default: 3 ego views) + the whole scene + the map.
  EXPECT_GE(CountOf(html, "<img "), 5);
  EXPECT_NE(html.find("scans drawn from"), std::string::npos);
  ExpectOpensCleanly(dir + "/report.html", "recording");
}

TEST(Report, BadFoldersAreInputErrors) {
  const std::string dir = testing::TestDir("ReportBad");
  EXPECT_THROW(WriteRunReport(dir), io::InputError);
  EXPECT_THROW(WriteMonteCarloReport(dir), io::InputError);
  EXPECT_FALSE(fs::exists(dir + "/report.html"));
  EXPECT_EQ(HtmlEscape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
}

// Paper-2-like: the target is tracked from the third scan, loses its scan points for two sweeps
// in the middle (t in (1.2, 1.4]) and lives to the end of the run.
TEST(Report, SnapshotMomentsFollowTheTrackedObject) {
  const std::string dir = testing::TestDir("SnapshotMoments");
  testing::WriteSyntheticRun(dir);
  LoadedRun rec = LoadRun(dir);
  rec.points.erase(std::remove_if(rec.points.begin(), rec.points.end(),
                                  [](const PointRecord& p) { return p.time > 1.2 && p.time <= 1.4; }),
                   rec.points.end());
  double first_track = 1e300;
  for (const TrackRecord& tr : rec.tracks)
    if (tr.object == "car1") first_track = std::min(first_track, tr.time);
  const double last_scan = rec.truth.at("car1").back().time;
  ASSERT_NEAR(first_track, 0.16, 1e-9);
  ASSERT_NEAR(last_scan, 2.0, 1e-9);

  const std::vector<SnapshotMoment> moments = SnapshotMoments(rec, 4);
  ASSERT_EQ(moments.size(), 3u);  // the middle (1.04) is merged into the occlusion (1.20)
  for (const SnapshotMoment& m : moments) EXPECT_EQ(m.object, "car1");
  EXPECT_DOUBLE_EQ(moments[0].time, first_track);
  EXPECT_EQ(moments[0].reasons, std::vector<std::string>{"first track"});
  // The last scan with points of car1 before the first without (1.28): never a scan without returns.
  EXPECT_NEAR(moments[1].time, 1.20, 1e-9);
  ASSERT_EQ(moments[1].reasons.size(), 2u);
  EXPECT_TRUE(moments[1].reasons[0] == "occluded" || moments[1].reasons[0] == "leaves the FOV") << moments[1].reasons[0];
  EXPECT_EQ(moments[1].reasons[1], "middle of the track");
  EXPECT_DOUBLE_EQ(moments[2].time, last_scan);
  EXPECT_EQ(moments[2].reasons, std::vector<std::string>{"last scan"});
  // Fewer allowed: the first track and the last scan come first.
  const auto two = SnapshotMoments(rec, 2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_DOUBLE_EQ(two[0].time, first_track);
  EXPECT_DOUBLE_EQ(two[1].time, last_scan);

  // Every moment has its ego view and its zoom on the object in the report.
  const std::string html = RunReportHtml(rec);
  for (const SnapshotMoment& m : moments) {
    const std::string t = io::FormatFixed(m.time, 2);
    EXPECT_NE(html.find("<figcaption>Following the ego at t = " + t + " s: car1, "), std::string::npos) << t;
    EXPECT_NE(html.find("<figcaption>Zoom on car1 at t = " + t + " s ("), std::string::npos) << t;
  }
  EXPECT_EQ(CountOf(html, "<figcaption>Zoom on car1 at t = "), 3);
  EXPECT_EQ(CountOf(html, "<figcaption>Whole scene at t = "), 1);
  // The zoom is a square image of snapshot_height (540) px.
  EXPECT_NE(html.find("alt=\"Zoom on car1 at t = 0.16 s (first track)\" width=\"540\" height=\"540\""),
            std::string::npos);
}

// Moves car1 (truth, its returns, its estimates) by `dx` m along x.
void ShiftCar1ForSnapshots(LoadedRun& rec, double dx) {
  const Vec2 d(dx, 0.0);
  for (TruthRecord& t : rec.truth.at("car1")) {
    t.world_T_object.x += dx;
    t.cog += d;
  }
  for (PointRecord& p : rec.points)
    if (p.label == "car1") p.p_world += d;
  for (TrackRecord& tr : rec.tracks) {
    if (tr.object != "car1") continue;
    tr.reference += d;
    tr.anchor += d;
    for (Vec2& v : tr.hull) v += d;
  }
}

// 0: car1's outline is outside the report's ego view at t, 1: partly inside, 2: inside, 5% of
// the width (48 px) away from the edges.
int Car1InReportView(const LoadedRun& rec, double t) {
  const FrameRenderer ego_view(rec, FrameOptions{});
  const View v = ego_view.ViewAt(t, 960, 540);
  const auto truth = rec.TruthAt("car1", t);
  if (!truth) return 0;
  std::size_t in = 0, well_in = 0;
  const auto outline = tracker::TransformPolygon(truth->world_T_object, rec.objects.at("car1").polygon);
  for (const Vec2& p : outline) {
    const Vec2 px = v.ToPixel(p);
    in += px.x() >= 0 && px.x() <= 960 && px.y() >= 0 && px.y() <= 540;
    well_in += px.x() >= 48 && px.x() <= 912 && px.y() >= 48 && px.y() <= 492;
  }
  return well_in == outline.size() ? 2 : in > 0 ? 1 : 0;
}

// What a snapshot at t shows of car1: an estimate drawn, returns in the drawn sweep.
bool Car1HasEstimateAndReturns(const LoadedRun& rec, double t) {
  bool estimate = false, returns = false;
  for (const TrackRecord* tr : rec.TracksAt(t, 1.5 * rec.scan_period)) estimate |= tr->object == "car1";
  for (const PointRecord* p : rec.PointsIn(t - rec.scan_period, t)) returns |= p->label == "car1";
  return estimate && returns;
}

// Issue 28, item 1: car1 30 m further away is tracked from t = 0.16 while it is beyond the ego
// view's right edge; its first moment is the first scan where the view shows it, never before.
TEST(Report, SnapshotOfAnObjectFirstTrackedOutsideTheViewIsTakenWhereItIsInside) {
  const std::string dir = testing::TestDir("SnapshotFirstOutsideView");
  testing::WriteSyntheticRun(dir);
  LoadedRun rec = LoadRun(dir);
  ShiftCar1ForSnapshots(rec, 30.0);
  double first_track = 1e300;
  for (const TrackRecord& tr : rec.tracks)
    if (tr.object == "car1") first_track = std::min(first_track, tr.time);
  ASSERT_NEAR(first_track, 0.16, 1e-9);
  ASSERT_EQ(Car1InReportView(rec, first_track), 0);  // the reproduction: beyond the view
  const std::vector<SnapshotMoment> moments = SnapshotMoments(rec, 4);
  ASSERT_FALSE(moments.empty());
  EXPECT_GT(moments[0].time, first_track);
  EXPECT_EQ(moments[0].reasons.front(), "first track in view");
  // The first scan (track record) at which all of car1 is in the view, not one later.
  double expected = 1e300;
  for (const TrackRecord& tr : rec.tracks)
    if (tr.object == "car1" && Car1InReportView(rec, tr.time) == 2) expected = std::min(expected, tr.time);
  EXPECT_NEAR(moments[0].time, expected, 1e-9);
  for (const SnapshotMoment& m : moments) {
    EXPECT_EQ(Car1InReportView(rec, m.time), 2) << m.time;
    EXPECT_TRUE(Car1HasEstimateAndReturns(rec, m.time)) << m.time;
  }
  // The report's caption says so.
  const std::string html = RunReportHtml(rec);
  EXPECT_NE(html.find("<figcaption>Following the ego at t = " + io::FormatFixed(expected, 2) + " s: car1, first track in view"),
            std::string::npos);
}

// A track that ends before its object does: the last moment is the last scan with an estimate,
// so the zoom is never empty.
TEST(Report, SnapshotAfterTheTrackEndedIsItsLastEstimate) {
  const std::string dir = testing::TestDir("SnapshotTrackEnded");
  testing::WriteSyntheticRun(dir);
  LoadedRun rec = LoadRun(dir);
  rec.tracks.erase(std::remove_if(rec.tracks.begin(), rec.tracks.end(), [](const TrackRecord& t) { return t.time > 1.0; }),
                   rec.tracks.end());
  ASSERT_NEAR(rec.truth.at("car1").back().time, 2.0, 1e-9);  // the object lives on to 2.0 s
  const std::vector<SnapshotMoment> moments = SnapshotMoments(rec, 4);
  ASSERT_FALSE(moments.empty());
  EXPECT_NEAR(moments.back().time, 0.96, 1e-9);  // the last track record at or before 1.0
  EXPECT_EQ(moments.back().reasons.front(), "last estimate");
  for (const SnapshotMoment& m : moments) EXPECT_TRUE(Car1HasEstimateAndReturns(rec, m.time)) << m.time;
}

// Issue 28, item 5: a run in which no warning can arise (here: warnings.csv of zeros, the
// warn_* metrics zero or undefined, as paper-1 with its standing ego far from the estate) has no
// collision section and no warn_* column; one warning of any source brings them back.
LoadedRun RunWithoutAnyWarningForReport(const std::string& dir) {
  testing::SyntheticRunOptions so;
  so.with_warnings = true;
  testing::WriteSyntheticRun(dir, so);
  LoadedRun rec = LoadRun(dir);
  for (WarningRecord& w : rec.warnings) {
    w.warn = w.reference_warn = w.actual = false;
    w.ttc = w.reference_ttc = w.actual_ttc = std::nan("");
  }
  for (io::TrackerMetrics& t : rec.metrics->trackers)
    for (auto& object : t.objects) {
      object.second["warn_events"] = 0.0;
      object.second["warn_lead_time"] = std::nan("");
      if (t.tracker == "grid") object.second["warn_false_per_min@hull0.6"] = 0.0;
    }
  return rec;
}

TEST(Report, RunWithoutAnyPossibleWarningHasNoCollisionSection) {
  LoadedRun rec = RunWithoutAnyWarningForReport(testing::TestDir("RunReportNoWarning"));
  ASSERT_FALSE(rec.warnings.empty());
  const std::string html = RunReportHtml(rec);
  EXPECT_EQ(html.find(">Collision warnings</h2>"), std::string::npos);
  EXPECT_EQ(html.find("Safety-margin sweep"), std::string::npos);
  EXPECT_EQ(html.find(">warn_events</td>"), std::string::npos);
  EXPECT_EQ(CountOf(html, "<img "), 11);  // the plain report's images, no timeline
  EXPECT_NE(html.find("<th class=\"l\">collision warnings</th><td>none in this run"), std::string::npos);
  EXPECT_NE(html.find(">position_rmse</td>"), std::string::npos);  // the other metrics stay

  // Any source of a warning brings the section back: the reference on the truth...
  LoadedRun ref = rec;
  ref.warnings[10].reference_warn = true;
  ref.warnings[10].reference_ttc = 1.0;
  const std::string with_ref = RunReportHtml(ref);
  EXPECT_NE(with_ref.find(">Collision warnings</h2>"), std::string::npos);
  EXPECT_NE(with_ref.find(">warn_events</td>"), std::string::npos);
  EXPECT_EQ(with_ref.find("none in this run"), std::string::npos);
  // ... or a safety-margin sweep value that warned falsely where the tracker's own hull did not.
  LoadedRun sweep = rec;
  for (io::TrackerMetrics& t : sweep.metrics->trackers)
    for (auto& object : t.objects)
      if (t.tracker == "grid") object.second["warn_false_per_min@hull0.6"] = 1.5;
  EXPECT_NE(RunReportHtml(sweep).find(">Collision warnings</h2>"), std::string::npos);
}

// Issue 28, item 5 in the Monte-Carlo report: a metric with the same value in every run gets no
// box plot (nor its paired differences) but a line naming the value; with no warning in any run
// there is no collision section and no warn_* metric.
TEST(Report, MonteCarloReportHasNoBoxPlotOfAConstantMetricNorACollisionSectionWithoutWarnings) {
  const std::string dir = testing::TestDir("McReportConstant");
  std::ostringstream runs;
  runs << "run,seed,tracker,object,status,error,position_rmse,track_losses,hull_iou,warn_events,warn_missed,"
          "warn_false_per_min@hull0.6\n";
  for (int r = 0; r < 6; ++r) {
    runs << r << "," << 300 + r << ",grid,car1,ok,," << io::FormatFixed(0.1 + 0.02 * r, 4) << ",0,0.8,0,0,0\n";
    runs << r << "," << 300 + r << ",kf,car1,ok,," << io::FormatFixed(1.0 + 0.1 * r, 4) << ",0,0.3,0,0,0\n";
  }
  io::WriteFileAtomic(dir + "/runs.csv", runs.str());
  io::WriteFileAtomic(dir + "/summary.json", R"({"scenario": "constant", "runs": 6, "seed": 300,
 "trackers": {"grid": {"track_losses": {"mean": 0, "std": 0, "n": 6}, "warn_events": {"mean": 0, "std": 0, "n": 6}}}})");
  WriteMonteCarloReport(dir);
  const std::string html = Slurp(dir + "/report.html");
  // position_rmse varies: its box plot and its paired plot.
  EXPECT_NE(html.find("<img alt=\"position_rmse over runs and objects"), std::string::npos);
  EXPECT_NE(html.find("<img alt=\"position_rmse: paired differences"), std::string::npos);
  // track_losses (0 for both) and hull_iou (0.8 and 0.3 in every run): no box plot, no paired plot.
  for (const char* m : {"track_losses", "hull_iou"}) {
    EXPECT_EQ(html.find(std::string("<img alt=\"") + m + " over runs"), std::string::npos) << m;
    EXPECT_EQ(html.find(std::string("<img alt=\"") + m + ": paired"), std::string::npos) << m;
  }
  // Each in its group (association, shape and map).
  EXPECT_NE(html.find("The same value in every run, so no box plot: <code>track_losses</code> (grid 0.000, kf 0.000)."),
            std::string::npos)
      << html.substr(0, 6000);
  EXPECT_NE(html.find("The same value in every run, so no box plot: <code>hull_iou</code> (grid 0.800, kf 0.300)."),
            std::string::npos);
  EXPECT_EQ(CountOf(html, "<img "), 2);
  // No warning anywhere: no collision section, no warn_* row or plot, a line saying so.
  EXPECT_EQ(html.find(">Collision warnings</h2>"), std::string::npos);
  EXPECT_EQ(html.find("<summary>Collision warnings"), std::string::npos);
  EXPECT_EQ(html.find(">warn_events<"), std::string::npos);
  EXPECT_NE(html.find("<th class=\"l\">collision warnings</th><td>none in any run"), std::string::npos);
  EXPECT_NE(html.find(">track_losses</td>"), std::string::npos);  // the summary table keeps it
}

// Issue 28, item 4: the run report's metrics are metric rows x tracker columns (the width grows
// with the trackers, not the ~50 metrics), the key metrics (eval's list) first, every other
// metric in a closed <details> of its group.
TEST(Report, RunReportMetricsAreKeyRowsFirstThenGroupsOnDemand) {
  const std::string dir = testing::TestDir("RunReportMetricsGrouped");
  testing::WriteSyntheticRun(dir);
  LoadedRun rec = LoadRun(dir);
  for (io::TrackerMetrics& t : rec.metrics->trackers) {
    for (auto& object : t.objects) {
      for (const char* m : {"anchor_drift_max", "velocity_rmse", "cell_precision", "map_ceiling_iou", "track_losses",
                            "warn_events", "warn_lead_time", "update_ms_mean", "heading_rmse"})
        object.second[m] = 0.5;
      object.second["warn_events"] = 1.0;  // a warning arose: the warnings group is shown
    }
    t.has_scene = true;
    t.scene["gospa_mean"] = 0.25;
    t.scene["false_tracks_mean"] = 0.0;
  }
  const std::string html = RunReportHtml(rec);
  const std::size_t metrics = html.find(">Metrics</h2>");
  ASSERT_NE(metrics, std::string::npos);
  const std::string section = html.substr(metrics);
  // The key table: one column per tracker (grid, kf) beside object and metric.
  EXPECT_NE(section.find("<table class=\"metrics\"><tr><th class=\"l\">object</th><th class=\"l\">metric</th>"
                         "<th>grid</th><th>kf</th></tr>"),
            std::string::npos);
  const std::size_t first_details = section.find("<details>");
  ASSERT_NE(first_details, std::string::npos);
  const std::string key = section.substr(0, first_details);
  for (const char* m : {"position_rmse", "speed_rmse", "heading_rmse", "hull_iou", "gospa_mean", "warn_lead_time"})
    EXPECT_NE(key.find(std::string(">") + m + "</td>"), std::string::npos) << m;
  for (const char* m : {"anchor_drift_max", "velocity_rmse", "cell_precision", "track_losses", "warn_events", "update_ms_mean"})
    EXPECT_EQ(key.find(std::string(">") + m + "</td>"), std::string::npos) << m;
  // Key rows in eval's order: position before speed before heading; the scene's GOSPA after car1.
  EXPECT_LT(key.find(">position_rmse<"), key.find(">speed_rmse<"));
  EXPECT_LT(key.find(">speed_rmse<"), key.find(">heading_rmse<"));
  EXPECT_LT(key.find(">car1</td>"), key.find(">_scene</td>"));
  // Then the groups, closed, in the reader's order, each metric in its own group.
  std::vector<std::size_t> at;
  for (const char* g : {"Position and velocity", "Shape and map", "Association", "Collision warnings", "Other"}) {
    at.push_back(section.find(std::string("<details><summary>") + g));
    ASSERT_NE(at.back(), std::string::npos) << g;
  }
  EXPECT_TRUE(std::is_sorted(at.begin(), at.end()));
  auto in_group = [&](const char* m, int g) {
    const std::size_t p = section.find(std::string(">") + m + "</td>", first_details);
    return p != std::string::npos && p > at[g] && (g + 1 == 5 || p < at[g + 1]);
  };
  EXPECT_TRUE(in_group("anchor_drift_max", 0));
  EXPECT_TRUE(in_group("velocity_rmse", 0));
  EXPECT_TRUE(in_group("cell_precision", 1));
  EXPECT_TRUE(in_group("map_ceiling_iou", 1));
  EXPECT_TRUE(in_group("track_losses", 2));
  EXPECT_TRUE(in_group("false_tracks_mean", 2));
  EXPECT_TRUE(in_group("warn_events", 3));
  EXPECT_TRUE(in_group("update_ms_mean", 4));
  EXPECT_EQ(section.find("<details open"), std::string::npos);  // nothing expanded
}

// Issue 28, items 4 and 6: the Monte-Carlo report opens on its summary (per tracker and object
// the key metrics with their 95% CIs from summary.json, the paired differences a − b in
// summary.json's sign, bold where the CI excludes 0); every other metric, box plot and table is
// in a closed <details> per metric group.
TEST(Report, MonteCarloReportIsASummaryWithGroupsOnDemand) {
  const std::string dir = testing::TestDir("McReportSummary");
  std::ostringstream runs;
  runs << "run,seed,tracker,object,status,error,position_rmse,velocity_rmse,hull_iou,track_losses\n";
  for (int r = 0; r < 4; ++r) {
    runs << r << "," << 10 + r << ",grid,car1,ok,," << 0.1 + 0.01 * r << "," << 0.2 + 0.01 * r << ",0." << 7 + r % 2 << "," << r % 2 << "\n";
    runs << r << "," << 10 + r << ",kf,car1,ok,," << 1.0 + 0.1 * r << "," << 0.5 + 0.02 * r << ",," << r % 2 << "\n";
  }
  io::WriteFileAtomic(dir + "/runs.csv", runs.str());
  io::WriteFileAtomic(dir + "/summary.json", R"({"scenario": "summary", "runs": 4, "seed": 10,
 "trackers": {"grid": {"position_rmse": {"mean": 0.115, "ci95_low": 0.1, "ci95_high": 0.13, "n": 4}},
              "kf": {"position_rmse": {"mean": 1.15, "ci95_low": 1.0, "ci95_high": 1.3, "n": 4}}},
 "objects": {"grid": {"car1": {"position_rmse": {"mean": 0.115, "ci95_low": 0.1, "ci95_high": 0.13, "n": 4},
                                "velocity_rmse": {"mean": 0.215, "ci95_low": 0.2, "ci95_high": 0.23, "n": 4}},
                      "_scene": {"gospa_mean": {"mean": 0.25, "ci95_low": 0.2, "ci95_high": 0.3, "n": 4}}},
             "kf": {"car1": {"position_rmse": {"mean": 1.15, "ci95_low": 1.0, "ci95_high": 1.3, "n": 4}},
                    "_scene": {"gospa_mean": {"mean": 1.5, "ci95_low": 1.2, "ci95_high": 1.8, "n": 4}}}},
 "paired": {"grid-kf": {"position_rmse": {"mean": -1.035, "ci95_low": -1.2, "ci95_high": -0.9, "n": 4}}},
 "paired_objects": {"grid-kf": {"car1": {"position_rmse": {"mean": -1.035, "ci95_low": -1.2, "ci95_high": -0.9, "n": 4}},
                                "_scene": {"gospa_mean": {"mean": -1.25, "ci95_low": -2.5, "ci95_high": 0.1, "n": 4}}}}})");
  WriteMonteCarloReport(dir);
  const std::string html = Slurp(dir + "/report.html");
  const std::size_t details = html.find("<details>");
  ASSERT_NE(details, std::string::npos);
  const std::string summary = html.substr(0, details);
  // Key metrics per object with their CI; velocity_rmse (not a key metric) only in its group.
  EXPECT_NE(summary.find("<td class=\"l k\">position_rmse</td><td>0.115 <span class=\"note\">[0.100, 0.130]</span></td>"
                         "<td>1.150 <span class=\"note\">[1.000, 1.300]</span></td>"),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find(">_scene</td><td class=\"l k\">gospa_mean</td><td>0.250 "), std::string::npos);
  EXPECT_EQ(summary.find("velocity_rmse"), std::string::npos);
  EXPECT_EQ(summary.find("<img "), std::string::npos);  // no plot before a group is opened
  // The paired differences in summary.json's sign, a CI excluding 0 in bold, one including it not.
  EXPECT_NE(summary.find("<th>grid \u2212 kf</th>"), std::string::npos);
  EXPECT_NE(summary.find("<td><b>-1.035 <span class=\"note\">[-1.200, -0.900]</span></b></td>"), std::string::npos);
  EXPECT_NE(summary.find("<td>-1.250 <span class=\"note\">[-2.500, 0.100]</span></td>"), std::string::npos);
  // The groups, all closed; velocity_rmse's box plot is in "Position and velocity".
  EXPECT_EQ(html.find("<details open"), std::string::npos);
  const std::size_t motion = html.find("<details><summary>Position and velocity");
  const std::size_t shape = html.find("<details><summary>Shape and map");
  ASSERT_NE(motion, std::string::npos);
  ASSERT_NE(shape, std::string::npos);
  const std::size_t plot = html.find("<img alt=\"velocity_rmse over runs");
  EXPECT_GT(plot, motion);
  EXPECT_LT(plot, shape);
  EXPECT_NE(html.find("<details><summary>Association"), std::string::npos);  // track_losses
}

}  // namespace
}  // namespace shapetrack::render

namespace shapetrack::render {
namespace {
// Issue 28, item 9: the report reads scans.csv's object rows (which say when an object has
// returns) and every row of the sweeps it draws, and nothing else, and its page is the page of
// the full load, byte for byte. The synthetic run gets ground and clutter rows in every sweep
// (the bulk of a real scans.csv) so that there is something to leave out.
TEST(ReportScans, ReadsOnlyTheSweepsItDrawsAndShowsTheSameSnapshots) {
  const std::string dir = testing::TestDir("ReportScanSpans");
  testing::WriteSyntheticRun(dir);
  {
    std::string scans = io::ReadFile(dir + "/scans.csv");
    for (int k = 1; k <= 25; ++k)
      for (int i = 0; i < 40; ++i) {
        const double t = k * 0.08 - 0.08 + (i + 0.5) * 0.08 / 40;
        const double x = 4 + 0.5 * i, y = (i % 2 ? 1.5 : -1.5);
        scans += io::FormatFixed(t, 4) + ",0," + std::to_string(i % 4) + ",0.1," + io::FormatFixed(std::hypot(x, y), 4) +
                 "," + io::FormatFixed(x, 4) + "," + io::FormatFixed(y, 4) + "," + (i % 10 ? "ground" : "clutter") +
                 ",0,0\n";
      }
    io::WriteFileAtomic(dir + "/scans.csv", scans);
  }
  const LoadedRun full = LoadRun(dir);
  const LoadedRun part = LoadRunForReport(dir);
  EXPECT_EQ(part.scan_rows, full.points.size());
  EXPECT_EQ(full.scan_rows, full.points.size());
  EXPECT_LT(part.points.size(), full.points.size() / 2) << "the report read rows it does not draw";
  const std::vector<double> drawn = ReportFrameTimes(part);
  ASSERT_GE(drawn.size(), 2u);
  EXPECT_EQ(drawn, ReportFrameTimes(full));
  // Every row read is an object's or in a drawn sweep; every drawn sweep has what the full load has.
  for (const PointRecord& p : part.points) {
    const bool object = p.label != "ground" && p.label != "clutter" && !p.label.empty();
    const bool in_drawn = std::any_of(drawn.begin(), drawn.end(), [&](double t) {
      return p.time > t - part.scan_period - 1e-6 && p.time <= t + 1e-6;
    });
    EXPECT_TRUE(object || in_drawn) << "line " << p.line << " at t = " << p.time;
  }
  for (double t : drawn) {
    std::vector<std::size_t> a, b;
    for (const PointRecord* p : full.PointsIn(t - full.scan_period, t)) a.push_back(p->line);
    for (const PointRecord* p : part.PointsIn(t - part.scan_period, t)) b.push_back(p->line);
    EXPECT_EQ(a, b) << "t = " << t;
    EXPECT_GT(a.size(), 8u) << "t = " << t;  // the ground rows are there
  }
  EXPECT_TRUE(RunReportHtml(part) == RunReportHtml(full)) << "the report differs from the full load's";
  // A bad row the report reads is reported at its line of the file, as a full read does.
  {
    std::string scans = io::ReadFile(dir + "/scans.csv");
    const std::size_t line2 = scans.find('\n') + 1;
    const std::size_t comma = scans.find(',', line2);
    scans.replace(comma + 1, 1, "x");  // line 2's sensor: not an integer
    io::WriteFileAtomic(dir + "/scans.csv", scans);
    try {
      LoadRunForReport(dir);
      FAIL() << "expected InputError";
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("scans.csv:2"), std::string::npos) << e.what();
    }
  }
}
}  // namespace
}  // namespace shapetrack::render
