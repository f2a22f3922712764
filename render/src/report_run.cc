// report.html of one run folder: snapshots, per-object plots, warnings, metrics, maps.
#include "shapetrack/render/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include "shapetrack/render/plot.h"
#include "shapetrack/render/scene.h"
#include "shapetrack/io/csv.h"
#include "shapetrack/tracker/core/validation.h"

#include "report_common.h"

namespace shapetrack::render {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
using tracker::kPi;
using namespace detail;

// Section: speed / position error / heading error over time for one object.
std::string ObjectPlots(Canvas& canvas, const LoadedRun& rec, const std::string& object, const ReportOptions& o) {
  const auto truth_it = rec.truth.find(object);
  if (truth_it == rec.truth.end()) return "";
  LinePlot speed, pos, head;
  speed.title = object + ": speed over time";
  speed.x_label = pos.x_label = head.x_label = "time [s]";
  speed.y_label = "speed [m/s]";
  pos.title = object + ": position error of the reference point";
  pos.y_label = "error [m]";
  pos.y_min = 0.0;
  head.title = object + ": heading error";
  head.y_label = "error [deg]";
  Series truth{"truth", {}, {}, Color::Rgb(20, 20, 20), 2.0, true, false};
  for (const TruthRecord& t : truth_it->second) {
    truth.x.push_back(t.time);
    truth.y.push_back(t.velocity.norm());
  }
  speed.series.push_back(truth);
  // One series per (tracker, track) matched to the object.
  std::map<std::pair<std::string, int>, std::vector<const TrackRecord*>> by_track;
  for (const TrackRecord& tr : rec.tracks)
    if (tr.object == object) by_track[{tr.tracker, tr.track}].push_back(&tr);
  if (by_track.empty()) return "";
  std::map<std::string, int> tracks_per_tracker;
  for (const auto& [key, rows] : by_track) tracks_per_tracker[key.first]++;
  for (const auto& [key, rows] : by_track) {
    const auto& [tracker, track] = key;
    const Color c = TrackerColor(tracker, TrackerIndex(rec.trackers, tracker));
    const std::string name = tracks_per_tracker[tracker] > 1 ? tracker + " #" + std::to_string(track) : tracker;
    Series sv{name, {}, {}, c, 2.0, false, false}, sp = sv, sh = sv;
    double last_t = -1e300;
    for (const TrackRecord* tr : rows) {
      // A gap longer than 3 scans breaks the line (track lost and found again).
      if (tr->time - last_t > 3 * rec.scan_period && last_t > -1e299)
        for (Series* s : {&sv, &sp, &sh}) s->x.push_back(tr->time), s->y.push_back(std::nan(""));
      last_t = tr->time;
      sv.x.push_back(tr->time);
      sv.y.push_back(tr->speed);
      const auto t = rec.TruthAt(object, tr->time);
      sp.x.push_back(tr->time);
      sh.x.push_back(tr->time);
      sp.y.push_back(t ? (tr->reference - t->cog).norm() : std::nan(""));
      sh.y.push_back(t ? tracker::WrapAngle(tr->yaw - t->world_T_object.yaw) * 180.0 / kPi : std::nan(""));
    }
    speed.series.push_back(sv);
    pos.series.push_back(sp);
    head.series.push_back(sh);
  }
  std::string html = "<h3>" + HtmlEscape(object) + "</h3>\n<div class=\"grid\">\n";
  html += Figure(RenderLinePlot(canvas, speed, o.plot_width, o.plot_height),
                 "Speed of " + object + " over time: truth (dashed) and each tracker's estimate (cf. Fig. 8).");
  html += Figure(RenderLinePlot(canvas, pos, o.plot_width, o.plot_height),
                 "Distance between the estimated reference point and the true center of gravity.");
  html += Figure(RenderLinePlot(canvas, head, o.plot_width, o.plot_height),
                 "Estimated minus true heading, wrapped to (−180°, 180°].");
  return html + "</div>\n";
}

// Section: per tracker and object, its collision warnings over time against the references
// (warnings.csv): the predicted time to collision while each warns (a gap = no warning).
std::string WarningTimelines(Canvas& canvas, const LoadedRun& rec, const ReportOptions& o) {
  std::map<std::pair<std::string, std::string>, std::vector<const WarningRecord*>> by_pair;
  std::set<std::string> flagged;  // objects with any warning or reference
  for (const WarningRecord& w : rec.warnings) {
    by_pair[{w.tracker, w.object}].push_back(&w);
    if (w.warn || w.reference_warn || w.actual) flagged.insert(w.object);
  }
  std::string html =
      "<p class=\"note\">The collision predictor (docs/outputs.md, warnings.csv) on each tracker's estimate, on the "
      "truth (reference) and the true future (actual collision). A line is drawn while its source warns; its height "
      "is the predicted time to collision.</p>\n";
  // Per (tracker, object): warning episodes, the first warning, the first reference warning and
  // the first actual collision instant.
  html += "<table><tr><th class=\"l\">tracker</th><th class=\"l\">object</th><th>warning episodes</th>"
          "<th>first warning [s]</th><th>first reference warning [s]</th><th>actual collision at [s]</th></tr>\n";
  for (const auto& [key, rows] : by_pair) {
    int episodes = 0;
    double first = std::nan(""), first_ref = std::nan(""), collision = std::nan("");
    bool prev = false;
    for (const WarningRecord* w : rows) {
      if (w->warn && !prev) ++episodes;
      prev = w->warn;
      if (w->warn && std::isnan(first)) first = w->time;
      if (w->reference_warn && std::isnan(first_ref)) first_ref = w->time;
      if (w->actual && std::isnan(collision)) collision = w->time + w->actual_ttc;
    }
    html += "<tr><td class=\"l\">" + HtmlEscape(key.first) + "</td><td class=\"l\">" + HtmlEscape(key.second) +
            "</td><td>" + std::to_string(episodes) + "</td><td>" + Num(first, 2) + "</td><td>" + Num(first_ref, 2) +
            "</td><td>" + Num(collision, 2) + "</td></tr>\n";
  }
  html += "</table>\n";
  if (flagged.empty()) return html + "<p class=\"note\">No tracker, reference or actual collision warned in this run.</p>\n";
  std::vector<std::string> trackers = rec.trackers;
  for (const auto& entry : by_pair)
    if (std::find(trackers.begin(), trackers.end(), entry.first.first) == trackers.end())
      trackers.push_back(entry.first.first);
  html += "<div class=\"grid\">\n";
  for (const std::string& object : flagged) {
    for (const std::string& tracker : trackers) {
      const auto it = by_pair.find({tracker, object});
      if (it == by_pair.end()) continue;
      const Color c = TrackerColor(tracker, TrackerIndex(rec.trackers, tracker));
      Series mine{tracker, {}, {}, c, 2.5, false, true};
      Series ref{"reference (truth)", {}, {}, Color::Rgb(20, 20, 20), 2.0, true, false};
      Series act{"actual collision", {}, {}, Color::Rgb(130, 130, 130), 4.0, false, false};
      double top = 0.5;
      for (const WarningRecord* w : it->second) {
        for (Series* s : {&mine, &ref, &act}) s->x.push_back(w->time);
        mine.y.push_back(w->warn ? w->ttc : std::nan(""));
        ref.y.push_back(w->reference_warn ? w->reference_ttc : std::nan(""));
        act.y.push_back(w->actual ? w->actual_ttc : std::nan(""));
        for (double v : {mine.y.back(), ref.y.back(), act.y.back()})
          if (std::isfinite(v)) top = std::max(top, v);
      }
      LinePlot plot;
      plot.title = tracker + " -> " + object + ": collision warnings";
      plot.x_label = "time [s]";
      plot.y_label = "time to collision [s]";
      plot.y_min = 0.0;
      plot.y_max = top * 1.05;
      plot.series = {act, ref, mine};
      html += Figure(RenderLinePlot(canvas, plot, o.plot_width, o.plot_height),
                     tracker + " warning for " + object + " (dots) against the reference warning on the truth (dashed) "
                     "and the actual collision of the true future (gray), as time to collision.");
    }
  }
  return html + "</div>\n";
}

// metrics.json as tracker -> object -> metrics, both sorted by name (the tables' row order).
using SortedMetrics = std::map<std::string, std::map<std::string, const io::MetricValues*>>;

SortedMetrics Sorted(const io::RunMetrics& metrics) {
  SortedMetrics out;
  for (const io::TrackerMetrics& t : metrics.trackers) {
    auto& objects = out[t.tracker];
    for (const auto& [object, m] : t.objects) objects[object] = &m;
  }
  return out;
}

// The safety-margin sweep metrics of metrics.json: one row per tracker, object and sweep value.
std::string SweepTable(const std::optional<io::RunMetrics>& metrics) {
  if (!metrics) return "";
  static const char* kColumns[] = {"warn_false_per_min", "warn_false_time_share", "warn_missed",
                                   "warn_false_per_min_actual", "warn_missed_actual", "warn_lead_time",
                                   "warn_delay_reference"};
  std::string rows;
  for (const auto& [tracker, objects] : Sorted(*metrics)) {
    for (const auto& [object, m] : objects) {
      std::set<std::string> suffixes;  // "@hull0.6", in name order
      for (const auto& item : *m) {
        const std::size_t at = item.first.find('@');
        if (at != std::string::npos) suffixes.insert(item.first.substr(at));
      }
      for (const std::string& suffix : suffixes) {
        rows += "<tr><td class=\"l\">" + HtmlEscape(tracker) + "</td><td class=\"l\">" + HtmlEscape(object) +
                "</td><td class=\"l\">" + HtmlEscape(suffix.substr(1)) + "</td>";
        for (const char* c : kColumns) {
          const auto it = m->find(c + suffix);
          rows += "<td>" + (it != m->end() ? Metric(it->second) : std::string()) + "</td>";
        }
        rows += "</tr>\n";
      }
    }
  }
  if (rows.empty()) return "";
  std::string html = "<h3>Safety-margin sweep</h3>\n<table><tr><th class=\"l\">tracker</th><th class=\"l\">object</th>"
                     "<th class=\"l\">sweep</th>";
  for (const char* c : kColumns) html += "<th>" + BreakableName(c) + "</th>";  // 1400 px wide at most
  return html + "</tr>\n" + rows + "</table>\n";
}

// Whether a collision warning arose anywhere in the run: a tracker's, the reference's on the
// truth or an actual collision in warnings.csv, or a safety-margin sweep value's (a larger hull
// can warn where the tracker's own did not: a nonzero warn_* metric of metrics.json). Without
// one the collision sections would be tables of zeros and empty plots, so they are left out.
bool AnyCollisionWarning(const LoadedRun& rec) {
  for (const WarningRecord& w : rec.warnings)
    if (w.warn || w.reference_warn || w.actual) return true;
  if (rec.metrics)
    for (const io::TrackerMetrics& t : rec.metrics->trackers)
      for (const auto& object : t.objects)
        for (const auto& [name, v] : object.second)
          if (IsWarningMetric(name) && std::isfinite(v) && v != 0.0) return true;
  return false;
}

// Whether the run evaluated collision warnings at all: warnings.csv or warn_* metrics.
bool HasCollisionEvaluation(const LoadedRun& rec) {
  if (!rec.warnings.empty()) return true;
  if (rec.metrics)
    for (const io::TrackerMetrics& t : rec.metrics->trackers)
      for (const auto& object : t.objects)
        for (const auto& entry : object.second)
          if (IsWarningMetric(entry.first)) return true;
  return false;
}

constexpr const char* kNoWarningNote =
    "none in this run: no tracker, no reference on the truth and no actual collision warned (warnings.csv), so the "
    "report has no collision section and its metrics table no warn_* column (all zero or undefined; they stay in "
    "metrics.json)";

// What a recording's report says in place of the scores.
constexpr const char* kNoTruthNote =
    "A recording without truth (shapetrack track): the scans, the tracks, their hulls and grid maps are "
    "drawn in the odometry frame; without truth there are no scores, no true outlines and no collision "
    "evaluation.";

// metrics.json transposed for a reader: one row per (object, metric), one column per tracker (or
// pair), so the width grows with the trackers and not with the ~50 metrics. Objects in file order,
// the scene metrics ("_scene": GOSPA, false and missed tracks) last.
struct MetricGrid {
  std::vector<std::string> columns;  ///< trackers (or "a − b"), metrics.json order
  std::vector<std::string> objects;
  std::map<std::string, std::map<std::string, std::map<std::size_t, double>>> cells;  ///< [object][metric][column]
};

MetricGrid GridOfMetrics(const io::RunMetrics& metrics, bool with_warnings) {
  MetricGrid g;
  auto add = [&](std::size_t column, const std::string& object, const io::MetricValues& values) {
    if (std::find(g.objects.begin(), g.objects.end(), object) == g.objects.end()) g.objects.push_back(object);
    for (const auto& [name, v] : values)
      if (!IsSweepMetric(name) && (with_warnings || !IsWarningMetric(name))) g.cells[object][name][column] = v;
  };
  for (const io::TrackerMetrics& t : metrics.trackers) {
    g.columns.push_back(t.tracker);
    for (const auto& [object, values] : t.objects)
      if (object != "_scene") add(g.columns.size() - 1, object, values);
  }
  for (std::size_t c = 0; c < metrics.trackers.size(); ++c) {
    const io::TrackerMetrics& t = metrics.trackers[c];
    if (t.has_scene) add(c, "_scene", t.scene);
    for (const auto& [object, values] : t.objects)
      if (object == "_scene") add(c, "_scene", values);
  }
  return g;
}

// The metrics of one object in the report's order: key metrics first (ReportKeyMetrics order),
// then the rest by group and name; `key` selects the key metrics or the others.
std::vector<std::string> RunMetricOrder(const std::map<std::string, std::map<std::size_t, double>>& of_object, bool key,
                                        MetricGroup group) {
  std::vector<std::string> out;
  if (key) {
    for (const std::string& m : ReportKeyMetrics())
      if (of_object.count(m)) out.push_back(m);
    return out;
  }
  for (const auto& entry : of_object)
    if (!IsKeyMetric(entry.first) && GroupOf(entry.first) == group) out.push_back(entry.first);
  return out;
}

// A table of (object, metric) rows; empty if no row is selected.
std::string RunMetricRowsTable(const MetricGrid& g, bool key, MetricGroup group) {
  std::string rows;
  for (const std::string& object : g.objects) {
    const auto& of_object = g.cells.at(object);
    const std::vector<std::string> names = RunMetricOrder(of_object, key, group);
    for (std::size_t i = 0; i < names.size(); ++i) {
      rows += "<tr>";
      if (i == 0)
        rows += "<td class=\"l\" rowspan=\"" + std::to_string(names.size()) + "\">" + HtmlEscape(object) + "</td>";
      rows += "<td class=\"l k\">" + HtmlEscape(names[i]) + "</td>";
      const auto& per = of_object.at(names[i]);
      for (std::size_t c = 0; c < g.columns.size(); ++c) {
        const auto it = per.find(c);
        rows += "<td>" + (it != per.end() ? Metric(it->second) : std::string()) + "</td>";
      }
      rows += "</tr>\n";
    }
  }
  if (rows.empty()) return "";
  std::string html = "<table class=\"metrics\"><tr><th class=\"l\">object</th><th class=\"l\">metric</th>";
  for (const std::string& c : g.columns) html += "<th>" + HtmlEscape(c) + "</th>";
  return html + "</tr>\n" + rows + "</table>\n";
}

// The metrics for a reader (issue 28, item 4): the key metrics (eval's list) in a table, then
// every other metric in one closed <details> per group (position and velocity, shape and map,
// association, warnings, other). Sweep metrics ("warn_missed@hull0.6") have their own table in
// "Collision warnings"; without any warning in the run no warn_* metric is shown.
std::string MetricsTable(const std::optional<io::RunMetrics>& metrics, bool with_warnings = true) {
  if (!metrics) return "<p class=\"note\">No metrics.json in this run folder.</p>\n";
  const MetricGrid g = GridOfMetrics(*metrics, with_warnings);
  std::string html = RunMetricRowsTable(g, true, MetricGroup::kOther);
  for (int k = 0; k < kMetricGroups; ++k) {
    const MetricGroup group = static_cast<MetricGroup>(k);
    const std::string table = RunMetricRowsTable(g, false, group);
    if (table.empty()) continue;
    int n = 0;
    for (const auto& [object, per] : g.cells) n += static_cast<int>(RunMetricOrder(per, false, group).size());
    html += Details(std::string(GroupTitle(group)) + " <span class=\"note\">(" + std::to_string(n) + " more rows)</span>", table);
  }
  return html;
}

// True if `p` (world) is inside some sensor's field of view with the ego at `ego`.
bool InSomeFov(const LoadedRun& rec, const Pose2& world_T_ego, const Vec2& p) {
  for (const tracker::SensorInfo& s : rec.sensors) {
    const Vec2 q = (world_T_ego * s.vehicle_T_sensor).Inverse() * p;
    const double a = std::atan2(q.y(), q.x());
    if (q.norm() <= s.max_range && a >= s.min_azimuth && a <= s.max_azimuth) return true;
  }
  return false;
}

}  // namespace

namespace {

// Whether `id` has returns in the sweep drawn at t, (t - scan_period, t].
bool HasReturnsAt(const LoadedRun& rec, const std::string& id, double t) {
  for (const PointRecord* p : rec.PointsIn(t - rec.scan_period, t))
    if (p->label == id) return true;
  return false;
}

// How much of `id`'s true outline the view drawn at t shows: 2 all of it, at least 5% of the
// frame's width from its edges (room for its label and its estimates' drawings), 1 part of it,
// 0 none.
int InViewAt(const LoadedRun& rec, const FrameRenderer& view_of, int width, int height, const std::string& id, double t) {
  const auto truth = rec.TruthAt(id, t);
  if (!truth) return 0;
  const auto obj = rec.objects.find(id);
  const std::vector<Vec2> outline = obj != rec.objects.end() && !obj->second.polygon.empty()
                                        ? tracker::TransformPolygon(truth->world_T_object, obj->second.polygon)
                                        : std::vector<Vec2>{truth->world_T_object.Translation()};
  const View view = view_of.ViewAt(t, width, height);
  const double m = 0.05 * width;
  std::size_t inside = 0, well_inside = 0;
  for (const Vec2& p : outline) {
    const Vec2 px = view.ToPixel(p);
    inside += px.x() >= 0 && px.y() >= 0 && px.x() <= width && px.y() <= height;
    well_inside += px.x() >= m && px.y() >= m && px.x() <= width - m && px.y() <= height - m;
  }
  return well_inside == outline.size() ? 2 : inside > 0 ? 1 : 0;
}

}  // namespace

std::vector<SnapshotMoment> SnapshotMoments(const LoadedRun& rec, int max_per_object, int view_width, int view_height) {
  std::vector<SnapshotMoment> out;
  const double min_gap = std::max(0.5, 2 * rec.scan_period);
  FrameOptions fo;  // the report's ego view (SnapshotsSection)
  const FrameRenderer ego_view(rec, fo);
  for (const auto& entry : rec.objects) {
    const std::string& id = entry.first;
    if (id == "ego") continue;
    std::vector<double> times;  // this object's track record times (any tracker), sorted, distinct
    for (const TrackRecord& tr : rec.tracks)
      if (tr.object == id) times.push_back(tr.time);
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
                times.end());
    const auto truth = rec.truth.find(id);
    if (times.empty() || truth == rec.truth.end() || truth->second.empty()) continue;
    // The scans a snapshot may show: an estimate is drawn, the object has returns, and the ego view
    // shows all of its outline; failing any such scan, part of it; failing that, returns only (the
    // zoom still shows the object and its estimate).
    std::vector<double> shown[3];
    for (double t : times) {
      if (!HasReturnsAt(rec, id, t)) continue;
      const int in_view = InViewAt(rec, ego_view, view_width, view_height, id, t);
      shown[in_view].push_back(t);
    }
    const std::vector<double>& good = !shown[2].empty() ? shown[2] : !shown[1].empty() ? shown[1] : shown[0];
    if (good.empty()) continue;
    const double first = good.front(), last = good.back(), mid_target = (first + last) / 2;
    const double middle = *std::min_element(good.begin(), good.end(), [&](double a, double b) {
      return std::abs(a - mid_target) < std::abs(b - mid_target);
    });
    const bool first_is_track = std::abs(first - times.front()) < 1e-9;
    // Why the last shown scan is the last: the run or the object ends, the track ends, the
    // object leaves the drawn view while it still has returns, or its returns end.
    std::string last_reason = "last returns";
    if (last >= truth->second.back().time - 1.5 * rec.scan_period) last_reason = "last scan";
    else if (last >= times.back() - 1e-9) last_reason = "last estimate";
    else if (std::any_of(times.begin(), times.end(), [&](double t) { return t > last + 1e-9 && HasReturnsAt(rec, id, t); }))
      last_reason = "last in view";
    // Leaving the FOV or occluded: the first scan (truth row) after the first track at which the
    // object had points in the previous sweep and has none in this one; the moment is the last
    // shown scan before it (the object with its last returns).
    std::optional<std::pair<double, std::string>> leave;
    bool was_visible = false;
    for (const TruthRecord& row : truth->second) {
      if (row.time < times.front() - 1e-9) continue;
      const bool visible = HasReturnsAt(rec, id, row.time);
      if (was_visible && !visible && row.time > times.front() + 1e-9) {
        const auto ego = rec.TruthAt("ego", row.time);
        const bool in_fov = ego && InSomeFov(rec, ego->world_T_object, row.world_T_object.Translation());
        const auto before = std::lower_bound(good.begin(), good.end(), row.time - 1e-9);
        if (before != good.begin())
          leave = std::make_pair(*(before - 1), std::string(in_fov ? "occluded" : "leaves the FOV"));
        break;
      }
      was_visible = visible;
    }
    // Priority order (first, last, leave, middle), cut to max_per_object; a moment closer than
    // min_gap to one already kept adds its reason to that one instead; then time order.
    std::vector<SnapshotMoment> mine = {{first, id, {first_is_track ? "first track" : "first track in view"}},
                                        {last, id, {last_reason}}};
    if (leave) mine.push_back({leave->first, id, {leave->second}});
    mine.push_back({middle, id, {"middle of the track"}});
    if (static_cast<int>(mine.size()) > max_per_object) mine.resize(static_cast<std::size_t>(std::max(max_per_object, 0)));
    std::vector<SnapshotMoment> merged;
    for (SnapshotMoment& m : mine) {
      SnapshotMoment* near = nullptr;
      for (SnapshotMoment& k : merged)
        if (std::abs(k.time - m.time) < min_gap && (!near || std::abs(k.time - m.time) < std::abs(near->time - m.time)))
          near = &k;
      if (near) near->reasons.push_back(m.reasons.front());
      else merged.push_back(std::move(m));
    }
    std::stable_sort(merged.begin(), merged.end(), [](const SnapshotMoment& a, const SnapshotMoment& b) { return a.time < b.time; });
    out.insert(out.end(), merged.begin(), merged.end());
  }
  return out;
}

namespace {

// The scenario's settings and its objects.
std::string ScenarioSection(const LoadedRun& rec) {
  const double t0 = rec.StartTime(), t1 = rec.EndTime();
  std::string body;
  body += "<h2>Scenario</h2>\n<table class=\"kv\">\n";
  auto row = [&](const std::string& k, const std::string& v) {
    body += "<tr><th class=\"l\">" + HtmlEscape(k) + "</th><td>" + HtmlEscape(v) + "</td></tr>\n";
  };
  if (rec.run && !rec.run->scenario_file.empty()) row("scenario file", rec.run->scenario_file);
  if (rec.recorded) {
    row("recorded scans", rec.run->inputs.scans_file);
    row("scans drawn from", rec.scans_from.empty() ? "(none readable: no points are drawn)" : rec.scans_from);
    row("ego motion from", rec.ego_from);
    row("frame", rec.run->inputs.frame);
  }
  row("seed", std::to_string(rec.seed));
  row("duration", Num(t1 - t0, 2) + " s");
  row("scan period", Num(rec.scan_period, 3) + " s");
  std::string trackers;
  for (const std::string& t : rec.trackers) trackers += (trackers.empty() ? "" : ", ") + t;
  row("trackers", trackers.empty() ? "(none)" : trackers);
  if (!rec.association.empty()) row("association", rec.association);
  row("sensors", std::to_string(rec.sensors.size()));
  row("scan points", std::to_string(rec.scan_rows));
  if (HasCollisionEvaluation(rec) && !AnyCollisionWarning(rec)) row("collision warnings", kNoWarningNote);
  if (rec.recorded) return body + "</table>\n<p class=\"note\">" + kNoTruthNote + "</p>\n";
  body += "</table>\n<h3>Objects</h3>\n<table><tr><th class=\"l\">id</th><th class=\"l\">kind</th><th>length [m]</th>"
          "<th>width [m]</th><th>mean speed [m/s]</th><th>visible [s]</th><th>tracks</th></tr>\n";
  for (const auto& [id, obj] : rec.objects) {
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const Vec2& p : obj.polygon) {
      x0 = std::min(x0, p.x()); x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y()); y1 = std::max(y1, p.y());
    }
    double speed = 0, first = 0, last = 0;
    const auto it = rec.truth.find(id);
    if (it != rec.truth.end() && !it->second.empty()) {
      for (const TruthRecord& t : it->second) speed += t.velocity.norm() / it->second.size();
      first = it->second.front().time;
      last = it->second.back().time;
    }
    std::set<std::string> tracks;
    for (const TrackRecord& tr : rec.tracks)
      if (tr.object == id) tracks.insert(tr.tracker + " #" + std::to_string(tr.track));
    std::string tl;
    for (const std::string& t : tracks) tl += (tl.empty() ? "" : ", ") + t;
    body += "<tr><td class=\"l\">" + HtmlEscape(id) + "</td><td class=\"l\">" + HtmlEscape(obj.kind) + "</td><td>" +
            Num(x1 - x0, 2) + "</td><td>" + Num(y1 - y0, 2) + "</td><td>" + Num(speed, 2) + "</td><td>" +
            Num(first, 2) + "–" + Num(last, 2) + "</td><td class=\"l\">" + HtmlEscape(tl) + "</td></tr>\n";
  }
  body += "</table>\n";

  return body;
}

// A frame with a legend as a figure whose image says how many tracked objects the legend and the
// HUD cover (data-legend-covers, data-hud-covers: 0 wanted; the browser test reads them back).
std::string LegendFigure(Canvas& canvas, const FrameRenderer& renderer, double t, const std::string& caption) {
  const DrawnFrame drawn = renderer.Draw(canvas, t);
  return FigureWith(canvas.Read(), caption,
                    "data-legend-covers=\"" + std::to_string(LegendCovers(drawn)) + "\" data-hud-covers=\"" +
                        std::to_string(HudCovers(drawn)) + "\"");
}

// Without tracked objects: the times of the frames spread over the run (t0, t1).
std::vector<double> SpreadSnapshotTimes(double t0, double t1, int snapshots) {
  std::vector<double> out;
  for (int k = 0; k + 1 < snapshots; ++k) out.push_back(t0 + (t1 - t0) * (k + 1) / snapshots);
  return out;
}

// Per tracked object its moments (SnapshotMoments), each in a view that follows the ego and in
// one that follows and zooms on the object; then the whole scene at the end.
std::string SnapshotsSection(Canvas& canvas, const LoadedRun& rec, const ReportOptions& o) {
  const double t0 = rec.StartTime(), t1 = rec.EndTime();
  std::string body;
  body += "<h2>Snapshots</h2>\n";
  FrameOptions fo;
  fo.legend_auto_place = true;
  fo.hud_auto_place = true;  // the HUD, then the legend, where they cover no tracked object
  const FrameRenderer follow(rec, fo);
  const std::vector<SnapshotMoment> moments = SnapshotMoments(rec, o.snapshots, o.snapshot_width, o.snapshot_height);
  std::string current;
  for (const SnapshotMoment& m : moments) {
    if (m.object != current) {
      body += std::string(current.empty() ? "" : "</div>\n") + "<h3>" + HtmlEscape(m.object) + "</h3>\n<div class=\"grid\">\n";
      current = m.object;
    }
    std::string why;
    for (const std::string& r : m.reasons) why += (why.empty() ? "" : ", ") + r;
    canvas.Resize(o.snapshot_width, o.snapshot_height);
    body += LegendFigure(canvas, follow, m.time, "Following the ego at t = " + Num(m.time, 2) + " s: " + m.object + ", " + why);
    FrameOptions zo;
    zo.camera.mode = CameraMode::kFollowObject;
    zo.camera.object = m.object;
    double diag = 5.0;  // m; a box of the object's outline, a few metres around it
    const auto obj = rec.objects.find(m.object);
    if (obj != rec.objects.end() && !obj->second.polygon.empty()) {
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      for (const Vec2& p : obj->second.polygon) {
        x0 = std::min(x0, p.x()); x1 = std::max(x1, p.x());
        y0 = std::min(y0, p.y()); y1 = std::max(y1, p.y());
      }
      diag = std::hypot(x1 - x0, y1 - y0);
    }
    zo.camera.view_width = 2.0 * diag + 6.0;
    zo.draw_legend = false;  // the ego view beside it has the legend
    zo.hud_auto_place = true;
    const FrameRenderer zoom(rec, zo);
    canvas.Resize(o.snapshot_height, o.snapshot_height);
    body += LegendFigure(canvas, zoom, m.time,
                         "Zoom on " + m.object + " at t = " + Num(m.time, 2) + " s (" + why + ")");
  }
  if (!current.empty()) body += "</div>\n";
  body += "<div class=\"grid\">\n";
  if (moments.empty()) {  // nothing tracked: frames spread over the run, following the ego
    for (double t : SpreadSnapshotTimes(t0, t1, o.snapshots)) {
      canvas.Resize(o.snapshot_width, o.snapshot_height);
      body += LegendFigure(canvas, follow, t, "Following the ego at t = " + Num(t, 2) + " s");
    }
  }
  fo.camera.mode = CameraMode::kFixed;
  fo.draw_fov = false;
  const FrameRenderer overview(rec, fo);
  canvas.Resize(o.snapshot_width, o.snapshot_height);
  body += LegendFigure(canvas, overview, t1, "Whole scene at t = " + Num(t1, 2) + " s");
  body += "</div>\n";
  return body;
}

// Each grid track's final map (Fig. 6/7), longest-lived tracks first.
std::string FinalMapsSection(Canvas& canvas, const LoadedRun& rec, const ReportOptions& o) {
  std::string body;
  const auto finals = rec.FinalGrids();
  if (!finals.empty()) {
    std::map<std::pair<std::string, int>, double> first_seen;
    for (const GridRecord& g : rec.grids)
      if (!first_seen.count({g.tracker, g.track})) first_seen[{g.tracker, g.track}] = g.time;
    std::vector<const GridRecord*> order(finals.begin(), finals.end());
    std::stable_sort(order.begin(), order.end(), [&](const GridRecord* a, const GridRecord* b) {
      return a->time - first_seen[{a->tracker, a->track}] > b->time - first_seen[{b->tracker, b->track}];
    });
    if (static_cast<int>(order.size()) > o.max_grid_tracks) order.resize(static_cast<std::size_t>(o.max_grid_tracks));
    body += "<h2>Final grid maps</h2>\n<p class=\"note\">Each grid track's shape map at its last update "
            "(cf. the paper's Fig. 6/7): white free, light gray unknown, dark occupied; green the extracted "
            "convex hull, red the anchor, cyan the reference point, dashed blue the true outline.</p>\n"
            "<div class=\"grid\">\n";
    for (const GridRecord* g : order)
      body += Figure(RenderGridSnapshot(canvas, rec, *g, o.grid_size),
                     g->tracker + " track " + std::to_string(g->track) + ", " + std::to_string(g->width) + "×" +
                         std::to_string(g->height) + " cells of " + Num(g->cell_size, 2) + " m");
    body += "</div>\n";
  }

  return body;
}

// Speed, position and heading errors over time, per tracked object.
std::string EstimatesSection(Canvas& canvas, const LoadedRun& rec, const ReportOptions& o) {
  std::string body;
  std::vector<std::string> objects;
  for (const auto& entry : rec.objects) {
    const std::string& id = entry.first;  // named, not a structured binding: lambdas capture it (C++17)
    if (id == "ego") continue;
    const bool tracked = std::any_of(rec.tracks.begin(), rec.tracks.end(), [&](const TrackRecord& t) { return t.object == id; });
    if (tracked) objects.push_back(id);
  }
  if (!objects.empty()) {
    body += "<h2>Estimates over time</h2>\n";
    for (const std::string& id : objects) body += ObjectPlots(canvas, rec, id, o);
  }
  return body;
}

}  // namespace

std::string RunReportHtml(const LoadedRun& rec, const ReportOptions& o) {
  tracker::ThrowIfInvalid("report options", o.Validate());
  CanvasOptions co;
  co.width = o.snapshot_width;
  co.height = o.snapshot_height;
  Canvas canvas(co);
  std::string body;
  body += "<h1>" + HtmlEscape(rec.scenario) + "</h1>\n<p class=\"sub\">shapetrack " +
          (rec.recorded ? "recording report (no truth)" : "run report") + "</p>\n";
  body += ScenarioSection(rec);
  if (o.snapshots > 0) body += SnapshotsSection(canvas, rec, o);
  body += FinalMapsSection(canvas, rec, o);
  body += EstimatesSection(canvas, rec, o);
  const bool warned = AnyCollisionWarning(rec);
  if (!rec.warnings.empty() && warned)
    body += "<h2>Collision warnings</h2>\n" + WarningTimelines(canvas, rec, o) + SweepTable(rec.metrics);
  body += "<h2>Metrics</h2>\n<p class=\"note\">The key metrics first (per object; <code>_scene</code>: the scene "
          "metrics), every other metric of metrics.json by group on demand; docs/outputs.md defines them.</p>\n" +
          (rec.recorded && !rec.metrics ? "<p class=\"note\">" + std::string(kNoTruthNote) + "</p>\n"
                                                              : MetricsTable(rec.metrics, warned));
  if (!rec.paired.empty()) {  // `shapetrack score`: the scored tracker against the others
    io::RunMetrics differences;
    for (const io::PairedMetrics& p : rec.paired) {
      io::TrackerMetrics t;
      t.tracker = p.a + " \u2212 " + p.b;
      t.objects = p.objects;
      if (p.has_scene) t.objects.emplace_back("_scene", p.scene);
      differences.trackers.push_back(std::move(t));
    }
    body += "<h2>Paired differences</h2>\n<p class=\"note\">a \u2212 b of the same run, per object "
            "(<code>_scene</code>: the scene metrics); metrics.json <code>paired</code>.</p>\n" +
            MetricsTable(differences, warned);
  }
  return Page(rec.scenario + " — shapetrack report", body);
}

std::vector<double> ReportFrameTimes(const LoadedRun& rec, const ReportOptions& o) {
  std::vector<double> times;
  for (const SnapshotMoment& m : SnapshotMoments(rec, o.snapshots, o.snapshot_width, o.snapshot_height))
    times.push_back(m.time);
  if (times.empty()) times = SpreadSnapshotTimes(rec.StartTime(), rec.EndTime(), o.snapshots);
  times.push_back(rec.EndTime());  // the whole scene
  return times;
}

LoadedRun LoadRunForReport(const std::string& run_dir, const ReportOptions& options) {
  LoadedRun rec = LoadRun(run_dir, ScanRows::kObjects);  // which objects have returns when
  std::vector<std::pair<double, double>> sweeps;         // and every row of the sweeps drawn
  for (double t : ReportFrameTimes(rec, options)) sweeps.emplace_back(t - rec.scan_period, t);
  LoadScanSpans(rec, sweeps);
  return rec;
}

void WriteRunReport(const std::string& run_dir, const ReportOptions& options) {
  const LoadedRun rec = LoadRunForReport(run_dir, options);
  io::WriteFileAtomic((fs::path(run_dir) / "report.html").string(), RunReportHtml(rec, options));
}

}  // namespace shapetrack::render
