// report.html of a sweep folder (`mc --sweep`): per metric and object, the mean and its 95 % CI
// against the swept parameter, one line per tracker, from sweep.json and sweep.csv.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include "shapetrack/io/csv.h"
#include "shapetrack/render/plot.h"
#include "shapetrack/render/report.h"
#include "shapetrack/render/scene.h"
#include "shapetrack/tracker/core/validation.h"

#include "report_common.h"

namespace shapetrack::render {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
using namespace detail;

// The metrics plotted, in this order, where the sweep has them (the rest is in sweep.csv).
const std::vector<std::string>& SweepPlotMetrics() {
  static const std::vector<std::string> m = {
      "position_rmse", "speed_rmse", "lateral_velocity_mean", "anchor_drift_std", "heading_rmse",
      "hull_iou", "hull_iou_mean", "box_iou_mean", "leaving_speed_error_max", "gospa_mean", "id_switches",
      "warn_lead_time", "warn_false_per_min"};
  return m;
}

struct SweepCell {
  double mean = std::nan(""), lo = std::nan(""), hi = std::nan("");
  int n = 0;
};

struct SweepData {
  json sweep;
  std::vector<std::string> keys;                       // swept keys, in order
  std::vector<int> group;                              // per key: its group (keys of one group move together)
  std::vector<std::size_t> group_head;                 // per group: its first key
  std::vector<std::vector<std::string>> point_values;  // per point, per key
  std::vector<std::string> trackers;                   // plain trackers, batch order
  // [metric][object][tracker][point]
  std::map<std::string, std::map<std::string, std::map<std::string, std::map<int, SweepCell>>>> cells;
};

SweepData ReadSweep(const std::string& dir) {
  SweepData d;
  const std::string path = (fs::path(dir) / "sweep.json").string();
  try {
    d.sweep = json::parse(io::ReadFile(path));
    for (const auto& p : d.sweep.at("parameters")) {
      d.keys.push_back(p.at("key").get<std::string>());
      d.group.push_back(p.value("group", static_cast<int>(d.group.size())));
      if (d.group.back() >= static_cast<int>(d.group_head.size())) d.group_head.push_back(d.keys.size() - 1);
    }
    for (const auto& p : d.sweep.at("points")) {
      std::vector<std::string> v;
      for (const std::string& k : d.keys) v.push_back(p.at("values").at(k).get<std::string>());
      d.point_values.push_back(v);
    }
    for (const auto& t : d.sweep.at("trackers")) d.trackers.push_back(t.get<std::string>());
  } catch (const json::exception& e) {
    throw io::InputError(path, 0, std::string("not a sweep record: ") + e.what());
  }
  const std::string csv = (fs::path(dir) / "sweep.csv").string();
  const io::CsvTable t = io::CsvTable::Read(csv, {"point", "tracker", "object", "metric", "mean", "ci95_low", "ci95_high", "n"});
  for (std::size_t r = 0; r < t.rows(); ++r) {
    SweepCell c;
    auto num = [&](const char* col) { return t.Field(r, col).empty() ? std::nan("") : t.Number(r, col); };
    c.mean = num("mean");
    c.lo = num("ci95_low");
    c.hi = num("ci95_high");
    c.n = static_cast<int>(t.Integer(r, "n"));
    d.cells[t.Field(r, "metric")][t.Field(r, "object")][t.Field(r, "tracker")][static_cast<int>(t.Integer(r, "point"))] = c;
  }
  return d;
}

// A key path as a legend names it: its last key, after the object it is about
// ("objects[oncoming].motion.start.speed" -> "oncoming speed", "ego.motion.start.x" -> "ego x").
std::string ShortKeyName(const std::string& key) {
  const std::size_t dot = key.rfind('.');
  std::string out = dot == std::string::npos ? key : key.substr(dot + 1);
  const std::size_t open = key.find('['), close = key.find(']');
  if (open != std::string::npos && close != std::string::npos && close > open + 1) {
    const std::string sel = key.substr(open + 1, close - open - 1);
    if (sel.find_first_not_of("0123456789") != std::string::npos) out = sel + " " + out;
  } else if (key.rfind("ego.", 0) == 0) {
    out = "ego " + out;
  }
  return out;
}

bool AllNumeric(const std::vector<std::string>& values) {
  for (const std::string& v : values) {
    char* end = nullptr;
    std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0') return false;
  }
  return true;
}

// The plots of one metric and object. The first group's first key is the x axis; the second
// group's first key makes one line per value and tracker; every combination of the further
// groups' first keys is a plot of its own (a facet). The 95 % CI is the band of each line.
std::vector<LinePlot> SweepPlots(const SweepData& d, const std::string& metric, const std::string& object,
                                 const std::map<std::string, std::map<int, SweepCell>>& by_tracker) {
  const std::size_t n_groups = d.group_head.size();
  const std::size_t xk = d.group_head[0];
  std::vector<std::string> first;
  for (const auto& v : d.point_values) first.push_back(v[xk]);
  const bool numeric = AllNumeric(first);
  std::vector<std::string> distinct;
  for (const std::string& v : first)
    if (std::find(distinct.begin(), distinct.end(), v) == distinct.end()) distinct.push_back(v);
  auto label = [&](std::size_t pi, std::size_t g_from, std::size_t g_to, bool short_keys) {
    std::string out;
    for (std::size_t g = g_from; g < g_to && g < n_groups; ++g) {
      const std::string& k = d.keys[d.group_head[g]];
      out += (out.empty() ? "" : ", ") + (short_keys ? ShortKeyName(k) : k) + "=" + d.point_values[pi][d.group_head[g]];
    }
    return out;
  };
  std::map<std::string, LinePlot> facets;  // facet label -> plot
  std::vector<std::string> facet_order;
  for (std::size_t ti = 0; ti < d.trackers.size(); ++ti) {
    const std::string& t = d.trackers[ti];
    const auto it = by_tracker.find(t);
    if (it == by_tracker.end()) continue;
    std::map<std::string, std::map<std::string, Series>> lines;  // facet -> line label -> series
    std::vector<std::string> line_order;
    for (std::size_t pi = 0; pi < d.point_values.size(); ++pi) {
      const std::string facet = label(pi, 2, n_groups, true), line = label(pi, 1, 2, true);
      if (!facets.count(facet)) {
        LinePlot& p = facets[facet];
        facet_order.push_back(facet);
        p.title = metric + " — " + (object == "_scene" ? std::string("scene") : object) +
                  (facet.empty() ? "" : " — " + facet);
        p.x_label = d.keys[xk] + (numeric ? "" : " (value number)");
        p.y_label = metric;
        p.legend_outside = true;
      }
      Series& s = lines[facet][line];
      if (s.name.empty()) {
        if (std::find(line_order.begin(), line_order.end(), line) == line_order.end()) line_order.push_back(line);
        const int k = static_cast<int>(std::find(line_order.begin(), line_order.end(), line) - line_order.begin());
        s.name = line.empty() ? t : t + ", " + line;
        s.color = TrackerColor(t, static_cast<int>(ti));
        s.markers = true;
        s.dashed = k % 2 == 1;
        s.width = k < 2 ? 2.0 : 1.2;
      }
      const double x = numeric ? std::strtod(first[pi].c_str(), nullptr)
                               : static_cast<double>(std::find(distinct.begin(), distinct.end(), first[pi]) - distinct.begin());
      const auto c = it->second.find(static_cast<int>(pi));
      const SweepCell cell = c == it->second.end() ? SweepCell{} : c->second;
      s.x.push_back(x);
      s.y.push_back(cell.mean);
      s.band_low.push_back(cell.lo);
      s.band_high.push_back(cell.hi);
    }
    for (auto& [facet, by_line] : lines)
      for (const std::string& line : line_order) {
        if (!by_line.count(line)) continue;
        const Series& s = by_line.at(line);
        std::vector<std::size_t> order(s.x.size());  // in x order, so the line runs left to right
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.x[a] < s.x[b]; });
        Series sorted = s;
        for (std::size_t i = 0; i < order.size(); ++i) {
          sorted.x[i] = s.x[order[i]];
          sorted.y[i] = s.y[order[i]];
          sorted.band_low[i] = s.band_low[order[i]];
          sorted.band_high[i] = s.band_high[order[i]];
        }
        facets[facet].series.push_back(sorted);
      }
  }
  std::vector<LinePlot> out;
  for (const std::string& f : facet_order) out.push_back(facets[f]);
  return out;
}

std::string PointsTable(const SweepData& d) {
  std::string html = "<table class=\"metrics\"><tr><th>point</th>";
  for (const std::string& k : d.keys) html += "<th>" + HtmlEscape(k) + "</th>";
  html += "<th>batch</th></tr>\n";
  for (std::size_t i = 0; i < d.point_values.size(); ++i) {
    const std::string folder = d.sweep["points"][i].value("folder", "");
    html += "<tr><td>" + std::to_string(i) + "</td>";
    for (const std::string& v : d.point_values[i]) html += "<td>" + HtmlEscape(v) + "</td>";
    html += "<td><a href=\"" + HtmlEscape(folder) + "/report.html\">" + HtmlEscape(folder) + "</a></td></tr>\n";
  }
  return html + "</table>\n";
}

}  // namespace

std::string SweepReportHtml(const std::string& sweep_dir, const ReportOptions& o) {
  tracker::ThrowIfInvalid("report options", o.Validate());
  const SweepData d = ReadSweep(sweep_dir);
  const std::string scenario = d.sweep.value("scenario", std::string("sweep"));
  std::string body = "<h1>" + HtmlEscape(scenario) + " — sweep of " + std::to_string(d.point_values.size()) +
                     " points</h1>\n<p class=\"note\">Each point is a Monte-Carlo batch of " +
                     std::to_string(d.sweep.value("runs", 0)) + " runs (seed " +
                     std::to_string(d.sweep.value("seed", 0ull)) +
                     ", the same at every point: paired noise draws) of the scenario with the values below " +
                     "(mode " + HtmlEscape(d.sweep.value("mode", std::string("grid"))) +
                     "). Lines: the mean over runs; bands: its 95 % CI. Every value is in sweep.csv.</p>\n" +
                     PointsTable(d);
  CanvasOptions co;
  co.width = o.plot_width;
  co.height = o.plot_height;
  Canvas canvas(co);
  for (const std::string& metric : SweepPlotMetrics()) {
    const auto m = d.cells.find(metric);
    if (m == d.cells.end()) continue;
    std::string section;
    for (const auto& [object, by_tracker] : m->second) {
      bool any = false;
      for (const auto& [t, points] : by_tracker)
        for (const auto& [pi, c] : points) any = any || (std::isfinite(c.mean) && c.n > 0);
      if (!any) continue;
      for (const LinePlot& p : SweepPlots(d, metric, object, by_tracker))
        section += Figure(RenderLinePlot(canvas, p, o.plot_width, o.plot_height),
                          p.title + " against " + d.keys[d.group_head[0]] + ": mean over runs and its 95 % CI");
    }
    if (!section.empty()) body += "<h2>" + HtmlEscape(metric) + "</h2>\n" + section;
  }
  return Page(scenario + " — shapetrack sweep report", body);
}

void WriteSweepReport(const std::string& sweep_dir, const ReportOptions& options) {
  io::WriteFileAtomic((fs::path(sweep_dir) / "report.html").string(), SweepReportHtml(sweep_dir, options));
}

}  // namespace shapetrack::render
