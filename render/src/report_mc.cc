// report.html of a Monte-Carlo folder: per-metric box plots, paired differences, warnings.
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

using MetricValues = std::map<std::string, std::map<std::string, std::vector<double>>>;  // [metric][tracker]

// A warning metric of one tracker over runs and objects.
class WarningValues {
 public:
  explicit WarningValues(const MetricValues& values) : values_(values) {}
  const std::vector<double>* Get(const std::string& m, const std::string& t) const {
    const auto it = values_.find(m);
    if (it == values_.end()) return nullptr;
    const auto jt = it->second.find(t);
    return jt == it->second.end() ? nullptr : &jt->second;
  }
  double Mean(const std::string& m, const std::string& t) const {
    const auto* v = Get(m, t);
    return v ? detail::Mean(*v) : std::nan("");
  }
  double SharePositive(const std::string& m, const std::string& t) const {
    const auto* v = Get(m, t);
    if (!v || v->empty()) return std::nan("");
    return static_cast<double>(std::count_if(v->begin(), v->end(), [](double x) { return x > 0; })) / v->size();
  }

 private:
  const MetricValues& values_;
};

// The heading, note and table of the section: per tracker the means of its warning metrics.
std::string WarningMetricsTable(const WarningValues& w, const std::vector<std::string>& trackers) {
  std::string html =
      "<h3>Warning metrics per tracker</h3>\n<p class=\"note\">The collision predictor on each tracker's estimate against "
      "the same predictor on the truth (reference) and the true future (actual collision); docs/outputs.md. Means over "
      "runs and objects; \"share\" = fraction of (run, object) rows with at least one false warning.</p>\n"
      "<table><tr><th class=\"l\">tracker</th><th>false / min (reference)</th><th>share with false</th>"
      "<th>time under false warning</th>"
      "<th>missed (reference)</th><th>false / min (actual)</th><th>missed (actual)</th><th>lead time [s]</th>"
      "<th>delay vs reference [s]</th><th>TTC error mean [s]</th><th>TTC error RMS [s]</th>"
      "<th>reference warnings</th><th>actual collisions</th><th>rows</th></tr>\n";
  for (const std::string& t : trackers) {
    const auto* n = w.Get("warn_events", t);
    html += "<tr><td class=\"l\">" + HtmlEscape(t) + "</td><td>" + Metric(w.Mean("warn_false_per_min", t)) +
            "</td><td>" + Metric(w.SharePositive("warn_false_per_min", t)) + "</td><td>" +
            Metric(w.Mean("warn_false_time_share", t)) + "</td><td>" + Metric(w.Mean("warn_missed", t)) + "</td><td>" + Metric(w.Mean("warn_false_per_min_actual", t)) + "</td><td>" +
            Metric(w.Mean("warn_missed_actual", t)) + "</td><td>" + Metric(w.Mean("warn_lead_time", t)) + "</td><td>" +
            Metric(w.Mean("warn_delay_reference", t)) + "</td><td>" + Metric(w.Mean("warn_ttc_error_mean", t)) +
            "</td><td>" + Metric(w.Mean("warn_ttc_error_rmse", t)) + "</td><td>" +
            Metric(w.Mean("warn_reference_events", t)) + "</td><td>" + Metric(w.Mean("warn_actual_events", t)) +
            "</td><td>" + std::to_string(n ? n->size() : 0) + "</td></tr>\n";
  }
  return html + "</table>\n";
}

// Sweeps: (tracker, family) -> value -> metric -> mean.
using SweepCurves = std::map<std::pair<std::string, std::string>, std::map<double, std::map<std::string, double>>>;

SweepCurves CollectSweepCurves(const MetricValues& values) {
  SweepCurves curves;
  for (const auto& [name, per] : values) {
    SweepKey k;
    if (!ParseSweep(name, &k)) continue;
    for (const auto& [t, v] : per) curves[{t, k.family}][k.value][k.metric] = Mean(v);
  }
  return curves;
}

double MetricAt(const std::map<std::string, double>& m, const char* k) {
  const auto it = m.find(k);
  return it == m.end() ? std::nan("") : it->second;
}

std::string FamilyName(const std::string& f) {
  return f == "hull" ? std::string("hull threshold") : f == "box" ? std::string("box margin [m]") : f;
}

// The safety-margin trade-off: false against missed warnings (reference, time share, actual), the
// lead time per sweep family, and the table of every sweep value.
struct TradeOff {
  LinePlot vs_ref, vs_time, vs_act;
  std::map<std::string, LinePlot> lead;  // per family
  std::string table;
};

TradeOff SweepTradeOff(const SweepCurves& curves, const std::vector<std::string>& trackers) {
  TradeOff p;
  p.vs_ref.title = "Safety margin: false vs missed warnings (reference)";
  p.vs_time.title = "Safety margin: time under false warning vs missed (reference)";
  p.vs_act.title = "Safety margin: false vs missed warnings (actual collision)";
  p.vs_ref.x_label = p.vs_time.x_label = p.vs_act.x_label = "missed warnings per run and object";
  p.vs_ref.y_label = p.vs_act.y_label = "false warnings per minute";
  p.vs_time.y_label = "share of the time under a false warning";
  p.vs_ref.y_min = p.vs_time.y_min = p.vs_act.y_min = 0.0;
  p.table = "<table><tr><th class=\"l\">tracker</th><th class=\"l\">sweep</th><th>value</th>"
            "<th>false / min (reference)</th><th>time under false warning</th><th>missed (reference)</th>"
            "<th>false / min (actual)</th>"
            "<th>missed (actual)</th><th>lead time [s]</th><th>delay vs reference [s]</th></tr>\n";
  for (const auto& [key, points] : curves) {
    const std::string& tracker = key.first;
    const Color c = TrackerColor(tracker, TrackerIndex(trackers, tracker));
    const std::string label = tracker + ": " + (key.second == "hull" ? "hull threshold" : key.second == "box" ? "margin" : key.second);
    Series r{label, {}, {}, c, 2.0, key.second == "box", true}, a = r, ts = r;
    LinePlot& lp = p.lead[key.second];
    lp.title = "Lead time before the actual collision vs " + FamilyName(key.second);
    lp.x_label = FamilyName(key.second);
    lp.y_label = "lead time [s]";
    lp.y_min = 0.0;
    Series l{tracker, {}, {}, c, 2.0, false, true};
    for (const auto& [value, m] : points) {
      r.x.push_back(MetricAt(m, "warn_missed"));
      r.y.push_back(MetricAt(m, "warn_false_per_min"));
      ts.x.push_back(MetricAt(m, "warn_missed"));
      ts.y.push_back(MetricAt(m, "warn_false_time_share"));
      a.x.push_back(MetricAt(m, "warn_missed_actual"));
      a.y.push_back(MetricAt(m, "warn_false_per_min_actual"));
      l.x.push_back(value);
      l.y.push_back(MetricAt(m, "warn_lead_time"));
      p.table += "<tr><td class=\"l\">" + HtmlEscape(tracker) + "</td><td class=\"l\">" +
                 HtmlEscape(FamilyName(key.second)) + "</td><td>" + Metric(value) + "</td><td>" +
                 Metric(MetricAt(m, "warn_false_per_min")) + "</td><td>" + Metric(MetricAt(m, "warn_false_time_share")) +
                 "</td><td>" + Metric(MetricAt(m, "warn_missed")) + "</td><td>" +
                 Metric(MetricAt(m, "warn_false_per_min_actual")) + "</td><td>" + Metric(MetricAt(m, "warn_missed_actual")) +
                 "</td><td>" + Metric(MetricAt(m, "warn_lead_time")) + "</td><td>" + Metric(MetricAt(m, "warn_delay_reference")) +
                 "</td></tr>\n";
    }
    p.vs_ref.series.push_back(r);
    p.vs_time.series.push_back(ts);
    p.vs_act.series.push_back(a);
    lp.series.push_back(l);
  }
  return p;
}

// Each tracker's own setting as one point of the trade-off plots.
void AddOwnSettings(const WarningValues& w, const std::vector<std::string>& trackers, TradeOff* p) {
  for (const std::string& t : trackers) {
    if (!w.Get("warn_missed", t)) continue;
    const Color c = TrackerColor(t, TrackerIndex(trackers, t));
    p->vs_ref.series.push_back({t + " (own setting)", {w.Mean("warn_missed", t)}, {w.Mean("warn_false_per_min", t)}, c, 4.0,
                                false, true});
    p->vs_time.series.push_back({t + " (own setting)", {w.Mean("warn_missed", t)}, {w.Mean("warn_false_time_share", t)}, c,
                                 4.0, false, true});
    p->vs_act.series.push_back({t + " (own setting)", {w.Mean("warn_missed_actual", t)},
                                {w.Mean("warn_false_per_min_actual", t)}, c, 4.0, false, true});
  }
}

std::string TradeOffHtml(Canvas& canvas, const TradeOff& p, const ReportOptions& o) {
  std::string html =
      "<h3>Safety-margin trade-off</h3>\n<p class=\"note\">Each point is one sweep value of the grid tracker's "
      "hull threshold (cells with P &ge; value; lower = larger hull, Sec. V) or of the box tracker's box grown by a "
      "margin, evaluated on the same estimates; big dots: every tracker with its own setting.</p>\n"
      "<div class=\"grid\">\n";
  html += Figure(RenderLinePlot(canvas, p.vs_ref, o.plot_width, o.plot_height),
                 "Missed against false warnings with respect to the reference warning on the truth.");
  html += Figure(RenderLinePlot(canvas, p.vs_time, o.plot_width, o.plot_height),
                 "Missed warnings against the share of the time under a false warning (monotone in the outline size: "
                 "a larger outline can merge false episodes but not shorten them).");
  html += Figure(RenderLinePlot(canvas, p.vs_act, o.plot_width, o.plot_height),
                 "Missed against false warnings with respect to the actual collision of the true future.");
  for (const auto& [family, lp] : p.lead)
    html += Figure(RenderLinePlot(canvas, lp, o.plot_width, o.plot_height),
                   "Mean lead time of the first warning before the actual collision (0 if missed) against the " +
                       FamilyName(family) + ".");
  return html + "</div>\n" + p.table + "</table>\n";
}

// Monte-Carlo section "Collision warnings": per tracker the warning metrics over runs and
// objects, and the safety-margin sweeps (grid hull threshold, box margin, Sec. V) as false
// against missed warnings and as lead time against the sweep value.
std::string McWarningSection(Canvas& canvas, const MetricValues& values, const std::vector<std::string>& trackers,
                             const ReportOptions& o) {
  if (!values.count("warn_events")) return "";
  const WarningValues w(values);
  std::string html = WarningMetricsTable(w, trackers);
  const SweepCurves curves = CollectSweepCurves(values);
  if (curves.empty()) return html;
  TradeOff p = SweepTradeOff(curves, trackers);
  AddOwnSettings(w, trackers, &p);
  return html + TradeOffHtml(canvas, p, o);
}

}  // namespace

bool IsMonteCarloDir(const std::string& dir) {
  return fs::exists(fs::path(dir) / "runs.csv") || fs::exists(fs::path(dir) / "summary.json");
}

namespace {

// runs.csv (and summary.json) of a Monte-Carlo folder, as the sections read them.
struct McTable {
  json summary;
  std::vector<std::string> metrics;   ///< runs.csv's metric columns
  std::vector<std::string> trackers;  ///< in runs.csv's order
  /// values[metric][tracker] over every (run, object); keyed[metric][(run, object)][tracker] for pairing.
  std::map<std::string, std::map<std::string, std::vector<double>>> values;
  std::map<std::string, std::map<std::pair<std::string, std::string>, std::map<std::string, double>>> keyed;
  std::map<std::string, std::map<std::string, int>> status_count;
  std::vector<std::string> errors;  ///< the first 20 failed rows
};

McTable ReadMcTable(const std::string& mc_dir) {
  McTable d;
  const std::string runs_path = (fs::path(mc_dir) / "runs.csv").string();
  const std::string summary_path = (fs::path(mc_dir) / "summary.json").string();
  if (!fs::exists(runs_path)) throw io::InputError(runs_path, 0, "missing: not a Monte-Carlo folder");
  const io::CsvTable runs =
      io::CsvTable::Read(runs_path, {"run", "seed", "tracker", "object", "status", "error"});
  if (fs::exists(summary_path)) {
    try {
      d.summary = json::parse(io::ReadFile(summary_path));
    } catch (const json::parse_error& e) {
      throw io::InputError(summary_path, 0, std::string("invalid JSON: ") + e.what());
    }
  }
  static const std::set<std::string> kFixed = {"run", "seed", "tracker", "object", "status", "error"};
  for (const std::string& h : runs.header())
    if (!kFixed.count(h)) d.metrics.push_back(h);
  for (std::size_t r = 0; r < runs.rows(); ++r) {
    const std::string& tracker = runs.Field(r, "tracker");
    if (std::find(d.trackers.begin(), d.trackers.end(), tracker) == d.trackers.end()) d.trackers.push_back(tracker);
    const std::string& status = runs.Field(r, "status");
    d.status_count[tracker][status]++;
    if (status != "ok") {
      if (d.errors.size() < 20)
        d.errors.push_back("run " + runs.Field(r, "run") + " (seed " + runs.Field(r, "seed") + ") " + tracker + " " +
                         runs.Field(r, "object") + ": " + status + " " + runs.Field(r, "error"));
      continue;
    }
    for (const std::string& m : d.metrics) {
      const std::string& f = runs.Field(r, m);
      if (f.empty()) continue;
      const double v = runs.Number(r, m);
      if (!std::isfinite(v)) continue;
      d.values[m][tracker].push_back(v);
      d.keyed[m][{runs.Field(r, "run"), runs.Field(r, "object")}][tracker] = v;
    }
  }
  return d;
}

// Whether any collision warning arose in any run: a nonzero warn_* value (a tracker's warning,
// the reference's, an actual collision, a sweep value's false warning). Without one the
// collision section would be zeros, and the warn_* metrics are left out of every table and plot.
bool McAnyCollisionWarning(const McTable& d) {
  for (const auto& [metric, per] : d.values) {
    if (!IsWarningMetric(metric)) continue;
    for (const auto& entry : per)
      for (double v : entry.second)
        if (v != 0.0) return true;
  }
  return false;
}

bool McHasWarningMetrics(const McTable& d) {
  return std::any_of(d.metrics.begin(), d.metrics.end(), [](const std::string& m) { return IsWarningMetric(m); });
}

// True if every group's values are one value (over the runs): its box plot would be flat lines.
bool ConstantOverRuns(const std::vector<std::vector<double>>& groups) {
  for (const std::vector<double>& g : groups) {
    if (g.empty()) continue;
    const auto [lo, hi] = std::minmax_element(g.begin(), g.end());
    if (*hi - *lo > 1e-9 * std::max(1.0, std::max(std::abs(*lo), std::abs(*hi)))) return false;
  }
  return true;
}

// A metric shown in the summary, box plots and paired tables: not a sweep column (those are in
// "Collision warnings"), and no warn_* metric when no warning arose in any run.
bool McShowsMetric(const std::string& m, bool warned) { return !IsSweepMetric(m) && (warned || !IsWarningMetric(m)); }

// Shown, and in `group`: the metrics of one group's <details>.
bool McShowsInGroup(const std::string& m, bool warned, MetricGroup group) {
  return McShowsMetric(m, warned) && GroupOf(m) == group;
}

// "m (grid 0, kf 1.5)": the constant values of a metric left without a box plot.
std::string ConstantValues(const std::string& m, const std::vector<std::pair<std::string, std::vector<double>>>& groups) {
  std::string out = "<code>" + HtmlEscape(m) + "</code> (";
  bool first = true;
  for (const auto& [name, values] : groups) {
    if (values.empty()) continue;
    out += (first ? "" : ", ") + HtmlEscape(name) + " " + Metric(values.front());
    first = false;
  }
  return out + ")";
}

std::string HeaderSection(McTable& d, const std::string& scenario) {
  std::string body = "<h1>" + HtmlEscape(scenario) + " — Monte Carlo</h1>\n<p class=\"sub\">shapetrack Monte-Carlo report</p>\n<table class=\"kv\">\n";
  auto kv = [&](const std::string& k, const std::string& v) {
    body += "<tr><th class=\"l\">" + HtmlEscape(k) + "</th><td>" + HtmlEscape(v) + "</td></tr>\n";
  };
  if (d.summary.is_object() && d.summary.contains("runs")) kv("runs", d.summary["runs"].dump());
  if (d.summary.is_object() && d.summary.contains("seed")) kv("seed", d.summary["seed"].dump());
  for (const std::string& t : d.trackers) {
    std::string s;
    for (const auto& [status, n] : d.status_count[t]) s += (s.empty() ? "" : ", ") + status + ": " + std::to_string(n);
    kv("rows of " + t, s);
  }
  if (McHasWarningMetrics(d) && !McAnyCollisionWarning(d))
    kv("collision warnings",
       "none in any run: no tracker, no reference on the truth, no actual collision and no safety-margin sweep value "
       "warned, so the report has no collision section and no warn_* metric (all zero or undefined; they stay in "
       "runs.csv and summary.json)");
  body += "</table>\n";
  if (!d.errors.empty()) {
    body += "<h3 class=\"bad\">Failed runs</h3>\n<ul>\n";
    for (const std::string& e : d.errors) body += "<li class=\"bad\">" + HtmlEscape(e) + "</li>\n";
    body += "</ul>\n";
  }

  return body;
}

// One group's statistics from summary.json (pooled over objects): metric rows x tracker columns.
std::string GroupStatsTable(const McTable& d, bool warned, MetricGroup group) {
  std::string body;
  const json& st = d.summary.is_object() && d.summary.contains("trackers") ? d.summary["trackers"] : json();
  if (!st.is_object()) return body;
  for (const std::string& m : d.metrics) {
    if (!McShowsInGroup(m, warned, group)) continue;
    body += "<tr><td class=\"l k\">" + HtmlEscape(m) + "</td>";
    for (const std::string& t : d.trackers) {
      std::string cell;
      if (st.contains(t) && st[t].is_object() && st[t].contains(m) && st[t][m].is_object()) {
        const json& s = st[t][m];
        auto g = [&](const char* k) { return s.contains(k) ? ReadDouble(s[k]) : std::nan(""); };
        cell = Metric(g("mean")) + " ± " + Metric(g("std")) + "<br>median " + Metric(g("median")) + " [" +
               Metric(g("p5")) + ", " + Metric(g("p95")) + "]<br>CI [" + Metric(g("ci95_low")) + ", " +
               Metric(g("ci95_high")) + "], n=" + (s.contains("n") ? s["n"].dump() : "?");
      }
      body += "<td>" + cell + "</td>";
    }
    body += "</tr>\n";
  }
  if (body.empty()) return body;
  std::string head = "<h3>Statistics over runs and objects</h3>\n<p class=\"note\">mean ± std, median, [p5, p95] and "
                     "the 95% confidence interval of the mean over runs.</p>\n<table><tr><th class=\"l\">metric</th>";
  for (const std::string& t : d.trackers) head += "<th>" + HtmlEscape(t) + "</th>";
  return head + "</tr>\n" + body + "</table>\n";
}

// "mean [CI low, CI high]" of a summary.json stats object; bold when the CI excludes 0 and
// `mark_significant`.
std::string MeanWithCi(const json& s, bool mark_significant) {
  auto g = [&](const char* k) { return s.is_object() && s.contains(k) ? ReadDouble(s[k]) : std::nan(""); };
  const double lo = g("ci95_low"), hi = g("ci95_high");
  if (!std::isfinite(g("mean"))) return Metric(g("mean"));  // no value in any run (kf's hull_iou)
  std::string cell = Metric(g("mean")) + " <span class=\"note\">[" + Metric(lo) + ", " + Metric(hi) + "]</span>";
  if (mark_significant && std::isfinite(lo) && std::isfinite(hi) && (lo > 0 || hi < 0)) cell = "<b>" + cell + "</b>";
  return cell;
}

// The summary's table: (object, key metric) rows, one column per tracker or pair; `per_object` is
// summary.json's "objects" / "paired_objects" ({column: {object: {metric: stats}}}), `pooled` its
// "trackers" / "paired" ({column: {metric: stats}}, used as one "all objects" row when the
// folder has no per-object statistics).
std::string KeySummaryTable(const std::vector<std::string>& columns, const json& per_object, const json& pooled,
                            bool warned, bool differences) {
  std::vector<std::string> objects;
  const bool by_object = per_object.is_object() && !per_object.empty();
  const json& source = by_object ? per_object : pooled;
  if (!source.is_object()) return "";
  if (by_object) {
    for (const std::string& c : columns)
      if (source.contains(c) && source[c].is_object())
        for (const auto& item : source[c].items())
          if (item.key() != "_scene" && std::find(objects.begin(), objects.end(), item.key()) == objects.end())
            objects.push_back(item.key());
    objects.push_back("_scene");  // the scene metrics (GOSPA) last
  } else {
    objects.push_back("all objects");
  }
  auto stats = [&](const std::string& c, const std::string& object, const std::string& m) -> const json* {
    const auto ic = source.find(c);
    if (ic == source.end() || !ic->is_object()) return nullptr;
    const json* of = &*ic;
    if (by_object) {
      const auto io = of->find(object);
      if (io == of->end() || !io->is_object()) return nullptr;
      of = &*io;
    }
    const auto im = of->find(m);
    return im != of->end() && im->is_object() ? &*im : nullptr;
  };
  std::string rows;
  for (const std::string& object : objects) {
    std::vector<std::string> names;
    for (const std::string& m : ReportKeyMetrics()) {
      if (!McShowsMetric(m, warned)) continue;
      for (const std::string& c : columns)
        if (stats(c, object, m)) {
          names.push_back(m);
          break;
        }
    }
    for (std::size_t i = 0; i < names.size(); ++i) {
      rows += "<tr>";
      if (i == 0)
        rows += "<td class=\"l\" rowspan=\"" + std::to_string(names.size()) + "\">" + HtmlEscape(object) + "</td>";
      rows += "<td class=\"l k\">" + HtmlEscape(names[i]) + "</td>";
      for (const std::string& c : columns) {
        const json* s = stats(c, object, names[i]);
        rows += "<td>" + (s ? MeanWithCi(*s, differences) : std::string()) + "</td>";
      }
      rows += "</tr>\n";
    }
  }
  if (rows.empty()) return "";
  std::string html = "<table class=\"metrics\"><tr><th class=\"l\">object</th><th class=\"l\">metric</th>";
  for (const std::string& c : columns) {
    std::string name = c;
    const std::size_t dash = differences ? c.find('-') : std::string::npos;
    if (dash != std::string::npos) name = c.substr(0, dash) + " \u2212 " + c.substr(dash + 1);
    html += "<th>" + HtmlEscape(name) + "</th>";
  }
  return html + "</tr>\n" + rows + "</table>\n";
}

// The summary page (issue 28, item 6): per tracker and object the key metrics (eval's list) with
// their 95% CIs, and the paired differences a − b in summary.json's sign; all else on demand.
std::string SummarySection(const McTable& d, bool warned) {
  std::string body = "<h2>Summary</h2>\n<p class=\"note\">The key metrics per object (<code>_scene</code>: the scene "
                     "metrics): mean over runs and its 95% confidence interval [low, high]. Every metric, its "
                     "distribution and its paired differences are in the groups below, on demand.</p>\n";
  const json none;
  const json& summary = d.summary.is_object() ? d.summary : none;
  auto member = [&](const char* k) -> const json& { return summary.contains(k) ? summary[k] : none; };
  body += KeySummaryTable(d.trackers, member("objects"), member("trackers"), warned, false);
  std::vector<std::string> pairs;
  if (member("paired").is_object())
    for (const auto& item : member("paired").items()) pairs.push_back(item.key());
  if (pairs.empty() && member("paired_objects").is_object())
    for (const auto& item : member("paired_objects").items()) pairs.push_back(item.key());
  const std::string paired = KeySummaryTable(pairs, member("paired_objects"), member("paired"), warned, true);
  if (!paired.empty())
    body += "<h3>Paired differences</h3>\n<p class=\"note\">a \u2212 b on the same run and object (same seed, same "
            "sensor noise): negative means a has the smaller value. Bold: the 95% confidence interval excludes 0.</p>\n" +
            paired;
  return body;
}

std::string DistributionsSection(Canvas& canvas, McTable& d, const ReportOptions& o, int box_w, bool warned,
                                 MetricGroup group) {
  std::string body, plots, constant;
  for (const std::string& m : d.metrics) {
    if (!McShowsInGroup(m, warned, group)) continue;
    if (!d.values.count(m)) continue;
    BoxPlot bp;
    bp.title = m;
    bp.y_label = m;
    std::vector<std::vector<double>> groups;
    std::vector<std::pair<std::string, std::vector<double>>> named;
    for (std::size_t i = 0; i < d.trackers.size(); ++i) {
      bp.groups.push_back({d.trackers[i], d.values[m][d.trackers[i]], TrackerColor(d.trackers[i], static_cast<int>(i))});
      groups.push_back(d.values[m][d.trackers[i]]);
      named.emplace_back(d.trackers[i], d.values[m][d.trackers[i]]);
    }
    if (ConstantOverRuns(groups)) {  // flat lines: the value is the plot's whole content
      constant += (constant.empty() ? "" : ", ") + ConstantValues(m, named);
      continue;
    }
    plots += Figure(RenderBoxPlot(canvas, bp, box_w, o.plot_height),
                    m + " over runs and objects (box: quartiles, bar: median, whiskers: 1.5 IQR, circles: outliers)");
  }
  if (plots.empty() && constant.empty()) return "";
  body += "<h3>Distributions per tracker</h3>\n";
  if (!constant.empty())
    body += "<p class=\"note\">The same value in every run, so no box plot: " + constant + ".</p>\n";
  body += "<div class=\"grid\">\n" + plots + "</div>\n";
  return body;
}

// Paired comparison: every pair of trackers on the same (run, object).
std::string PairedSection(Canvas& canvas, McTable& d, const ReportOptions& o, int box_w, bool warned,
                          MetricGroup group) {
  std::string body, rows;
  const json& paired = d.summary.is_object() && d.summary.contains("paired") ? d.summary["paired"] : json();
  if (paired.is_object() && !paired.empty()) {
    for (const auto& [pair, ms] : paired.items()) {
      if (!ms.is_object()) continue;
      for (const auto& item : ms.items()) {
        // Named variables, not structured bindings: the lambda below captures s (C++17).
        const std::string m = item.key();
        const json& s = item.value();
        if (!s.is_object() || !McShowsInGroup(m, warned, group)) continue;
        auto g = [&](const char* k) { return s.contains(k) ? Metric(ReadDouble(s[k])) : std::string(); };
        const double lo = s.contains("ci95_low") ? ReadDouble(s["ci95_low"]) : std::nan("");
        const double hi = s.contains("ci95_high") ? ReadDouble(s["ci95_high"]) : std::nan("");
        const bool significant = std::isfinite(lo) && std::isfinite(hi) && (lo > 0 || hi < 0);
        rows += std::string("<tr") + (significant ? " style=\"font-weight:bold\"" : "") + "><td class=\"l\">" +
                HtmlEscape(pair) + "</td><td class=\"l\">" + HtmlEscape(m) + "</td><td>" + g("mean") + "</td><td>" +
                g("std") + "</td><td>" + g("median") + "</td><td>" + g("p5") + "</td><td>" + g("p95") + "</td><td>" +
                g("ci95_low") + "</td><td>" + g("ci95_high") + "</td><td>" + (s.contains("n") ? s["n"].dump() : "") +
                "</td></tr>\n";
      }
    }
  }
  if (!rows.empty())
    body += "<table><tr><th class=\"l\">pair</th><th class=\"l\">metric</th><th>mean</th><th>std</th><th>median</th>"
            "<th>p5</th><th>p95</th><th>CI low</th><th>CI high</th><th>n</th></tr>\n" + rows +
            "</table>\n<p class=\"note\">Bold: the 95% confidence interval excludes 0.</p>\n";
  // The plots' pairs in the table's order and sign: d.summary.json's "a-b" keys (a before b in
  // `mc --d.trackers` order); runs.csv lists the d.trackers alphabetically, which flips some.
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  if (paired.is_object())
    for (const auto& item : paired.items())
      for (std::size_t a = 0; a < d.trackers.size(); ++a)
        for (std::size_t b = 0; b < d.trackers.size(); ++b)
          if (a != b && d.trackers[a] + "-" + d.trackers[b] == item.key()) pairs.emplace_back(a, b);
  if (pairs.empty())
    for (std::size_t a = 0; a < d.trackers.size(); ++a)
      for (std::size_t b = a + 1; b < d.trackers.size(); ++b) pairs.emplace_back(a, b);
  std::string plots, constant;
  for (const std::string& m : d.metrics) {
    if (!McShowsInGroup(m, warned, group)) continue;
    if (!d.keyed.count(m)) continue;
    BoxPlot bp;
    bp.title = m + " (paired differences)";
    bp.y_label = "difference";
    bp.zero_line = true;
    for (const auto& [a, b] : pairs) {
      BoxGroup g{d.trackers[a] + " − " + d.trackers[b], {}, TrackerColor(d.trackers[a], static_cast<int>(a))};
      for (const auto& [key, per] : d.keyed[m]) {
        const auto ia = per.find(d.trackers[a]), ib = per.find(d.trackers[b]);
        if (ia != per.end() && ib != per.end()) g.values.push_back(ia->second - ib->second);
      }
      if (!g.values.empty()) bp.groups.push_back(g);
    }
    if (bp.groups.empty()) continue;
    std::vector<std::vector<double>> groups;
    std::vector<std::pair<std::string, std::vector<double>>> named;
    for (const BoxGroup& g : bp.groups) {
      groups.push_back(g.values);
      named.emplace_back(g.name, g.values);
    }
    if (ConstantOverRuns(groups)) {
      constant += (constant.empty() ? "" : ", ") + ConstantValues(m, named);
      continue;
    }
    plots += Figure(RenderBoxPlot(canvas, bp, box_w, o.plot_height), m + ": paired differences over runs and objects");
  }
  if (rows.empty() && plots.empty() && constant.empty()) return "";
  if (!constant.empty())
    body += "<p class=\"note\">The same difference in every run, so no box plot: " + constant + ".</p>\n";
  body += "<div class=\"grid\">\n" + plots + "</div>\n";
  return "<h3>Paired comparison</h3>\n<p class=\"note\">Differences a − b on the same run and object (same seed, same "
         "sensor noise): negative means a has the smaller value.</p>\n" + body;
}

}  // namespace

std::string MonteCarloReportHtml(const std::string& mc_dir, const ReportOptions& o) {
  tracker::ThrowIfInvalid("report options", o.Validate());
  McTable d = ReadMcTable(mc_dir);
  const std::string scenario =
      d.summary.is_object() && d.summary.contains("scenario") && d.summary["scenario"].is_string()
          ? d.summary["scenario"].get<std::string>()
          : fs::path(mc_dir).lexically_normal().filename().string();
  const bool warned = McAnyCollisionWarning(d);
  std::string body = HeaderSection(d, scenario) + SummarySection(d, warned);
  CanvasOptions co;
  co.width = o.plot_width;
  co.height = o.plot_height;
  Canvas canvas(co);
  const int box_w = std::max(300, o.plot_width / 2 - 10);
  // Details per metric group, closed (issue 28, item 6): the page is the summary until the reader
  // opens a group; the collision warnings' tables and trade-off plots are in their group.
  body += "<h2>Details per metric group</h2>\n";
  for (int k = 0; k < kMetricGroups; ++k) {
    const MetricGroup group = static_cast<MetricGroup>(k);
    if (group == MetricGroup::kWarnings && !warned) continue;
    int n = 0;
    for (const std::string& m : d.metrics) n += McShowsInGroup(m, warned, group);
    if (n == 0) continue;
    std::string content = GroupStatsTable(d, warned, group);
    if (group == MetricGroup::kWarnings) content = McWarningSection(canvas, d.values, d.trackers, o) + content;
    content += DistributionsSection(canvas, d, o, box_w, warned, group);
    if (d.trackers.size() >= 2) content += PairedSection(canvas, d, o, box_w, warned, group);
    body += Details(std::string(GroupTitle(group)) + " <span class=\"note\">(" + std::to_string(n) + " metrics)</span>",
                    content);
  }
  return Page(scenario + " — shapetrack Monte-Carlo report", body);
}

void WriteMonteCarloReport(const std::string& mc_dir, const ReportOptions& options) {
  io::WriteFileAtomic((fs::path(mc_dir) / "report.html").string(), MonteCarloReportHtml(mc_dir, options));
}

}  // namespace shapetrack::render
