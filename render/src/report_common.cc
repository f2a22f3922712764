// The HTML pieces both reports share (report_common.h), and the report options.
#include "report_common.h"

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

namespace shapetrack::render {

using nlohmann::json;

namespace detail {

const char* const kStyle = R"(
body{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;margin:24px auto;max-width:1280px;color:#222;background:#fafaf7;padding:0 16px}
h1{font-size:26px;margin:0 0 4px} h2{font-size:20px;margin:32px 0 8px;border-bottom:2px solid #ddd;padding-bottom:4px}
h3{font-size:16px;margin:18px 0 6px} p.sub{color:#666;margin:0 0 16px}
table{border-collapse:collapse;margin:8px 0;font-size:13px;background:#fff}
th,td{border:1px solid #ddd;padding:4px 8px;text-align:right} th{background:#f0f0ea;position:sticky;top:0}
td.l,th.l{text-align:left} tr:nth-child(even) td{background:#fafafa}
.grid{display:flex;flex-wrap:wrap;gap:12px} figure{margin:0;background:#fff;border:1px solid #e4e4e0;padding:6px}
figcaption{font-size:12px;color:#555;padding-top:4px} img{display:block;max-width:100%;height:auto}
.kv td{text-align:left} .bad{color:#b00020} .note{color:#666;font-size:13px}
details{margin:6px 0;background:#fff;border:1px solid #e4e4e0;padding:4px 10px}
summary{cursor:pointer;font-weight:bold;font-size:15px;padding:4px 0} td.k{font-family:"DejaVu Sans Mono",monospace;font-size:12px}
)";

// Marks the body after load, for the headless browser test: data-images="decoded/total",
// data-errors="count" (resource and script errors), data-width="scrollWidth/clientWidth" of the
// page as opened, data-width-open the same with every <details> opened (then closed again), and
// data-height (scrollHeight as opened, px).
const char* const kScript = R"(<script>
window.__errors=0;
window.addEventListener('error',function(){window.__errors++;},true);
window.addEventListener('load',function(){var im=document.images,ok=0;
for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)ok++;}
document.body.setAttribute('data-images',ok+'/'+im.length);
document.body.setAttribute('data-errors',String(window.__errors));
var de=document.documentElement,ds=document.querySelectorAll('details'),was=[];
document.body.setAttribute('data-width',de.scrollWidth+'/'+de.clientWidth);
document.body.setAttribute('data-height',String(de.scrollHeight));
for(var k=0;k<ds.length;k++){was.push(ds[k].open);ds[k].open=true;}
document.body.setAttribute('data-width-open',de.scrollWidth+'/'+de.clientWidth);
for(var k=0;k<ds.length;k++){ds[k].open=was[k];}});
</script>)";

std::string Img(const Image& image, const std::string& alt) {
  return "<img alt=\"" + HtmlEscape(alt) + "\" width=\"" + std::to_string(image.width) + "\" height=\"" +
         std::to_string(image.height) + "\" src=\"data:image/png;base64," + Base64(EncodePng(image)) + "\">";
}

std::string Figure(const Image& image, const std::string& caption) {
  return "<figure>" + Img(image, caption) + "<figcaption>" + HtmlEscape(caption) + "</figcaption></figure>\n";
}

std::string FigureWith(const Image& image, const std::string& caption, const std::string& img_attributes) {
  std::string img = Img(image, caption);
  img.insert(4, img_attributes.empty() || img_attributes[0] == ' ' ? img_attributes : " " + img_attributes);
  return "<figure>" + img + "<figcaption>" + HtmlEscape(caption) + "</figcaption></figure>\n";
}

std::string Num(double v, int decimals) {
  if (!std::isfinite(v)) return std::isnan(v) ? "–" : (v > 0 ? "∞" : "−∞");
  return io::FormatFixed(v, decimals);
}

// A metric value for a table: adaptive decimals.
std::string Metric(double v) {
  if (!std::isfinite(v)) return Num(v);
  const double a = std::abs(v);
  return Num(v, a >= 100 ? 1 : a >= 10 ? 2 : a >= 0.01 || a == 0 ? 3 : 5);
}

std::string Page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + HtmlEscape(title) +
         "</title><style>" + kStyle + "</style>" + kScript + "</head>\n<body>\n" + body + "</body></html>\n";
}

double ReadDouble(const json& j) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    try {
      return std::stod(j.get<std::string>());
    } catch (...) {
    }
  }
  return std::nan("");
}

// "warn_missed@hull0.6": a safety-margin sweep metric (collision warnings), shown in its own
// table and plots instead of the generic ones.
bool IsSweepMetric(const std::string& name) { return name.find('@') != std::string::npos; }

bool IsWarningMetric(const std::string& name) { return name.rfind("warn_", 0) == 0; }

bool ParseSweep(const std::string& name, SweepKey* key) {
  const std::size_t at = name.find('@');
  if (at == std::string::npos) return false;
  key->metric = name.substr(0, at);
  std::size_t i = at + 1;
  while (i < name.size() && std::isalpha(static_cast<unsigned char>(name[i]))) ++i;
  key->family = name.substr(at + 1, i - at - 1);
  try {
    std::size_t used = 0;
    key->value = std::stod(name.substr(i), &used);
    return used == name.size() - i && !key->family.empty();
  } catch (...) {
    return false;
  }
}

MetricGroup GroupOf(const std::string& m) {
  auto starts = [&](const char* prefix) { return m.rfind(prefix, 0) == 0; };
  if (IsWarningMetric(m)) return MetricGroup::kWarnings;
  if (starts("gospa_") || starts("false_tracks") || starts("missed_objects") || starts("track_losses") ||
      starts("samples") || starts("id_switch"))
    return MetricGroup::kAssociation;
  if (starts("hull_") || starts("box_iou") || starts("cell_") || starts("map_ceiling_")) return MetricGroup::kShape;
  if (starts("position_") || starts("speed_") || starts("heading_") || starts("velocity_") || starts("yaw_rate") ||
      starts("lateral_velocity") || starts("leaving_") || starts("anchor_drift"))
    return MetricGroup::kMotion;
  return MetricGroup::kOther;  // e.g. update_ms_* (cost), a metric added later
}

const char* GroupTitle(MetricGroup g) {
  switch (g) {
    case MetricGroup::kMotion: return "Position and velocity";
    case MetricGroup::kShape: return "Shape and map";
    case MetricGroup::kAssociation: return "Association";
    case MetricGroup::kWarnings: return "Collision warnings";
    case MetricGroup::kOther: break;
  }
  return "Other";
}

// eval/src/compare.cc KeyMetrics(), copied: render must not link eval.
const std::vector<std::string>& ReportKeyMetrics() {
  static const std::vector<std::string> k = {"position_rmse", "speed_rmse", "heading_rmse", "hull_iou",
                                             "gospa_mean", "warn_lead_time", "warn_sustained_lead_time",
                                             "warn_false_per_min"};
  return k;
}

bool IsKeyMetric(const std::string& m) {
  const auto& k = ReportKeyMetrics();
  return std::find(k.begin(), k.end(), m) != k.end();
}

std::string BreakableName(const std::string& name) {
  std::string out;
  for (char c : name) out += c == '_' ? std::string("_<wbr>") : HtmlEscape(std::string(1, c));
  return out;
}

std::string Details(const std::string& summary_html, const std::string& content) {
  return "<details><summary>" + summary_html + "</summary>\n" + content + "</details>\n";
}

double Mean(const std::vector<double>& v) {
  double sum = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) sum += x, ++n;
  return n ? sum / n : std::nan("");
}

int TrackerIndex(const std::vector<std::string>& trackers, const std::string& name) {
  return static_cast<int>(std::find(trackers.begin(), trackers.end(), name) - trackers.begin());
}

}  // namespace detail

std::string ReportOptions::Validate() const {
  tracker::OptionErrors e;
  e.Check(snapshots >= 0 && snapshots <= 32, "snapshots", "must be in [0, 32]");
  e.Check(snapshot_width >= 64, "snapshot_width", "must be >= 64 (snapshot too small)");
  e.Check(snapshot_height >= 64, "snapshot_height", "must be >= 64 (snapshot too small)");
  e.Check(plot_width >= 200, "plot_width", "must be >= 200 (plot too small)");
  e.Check(plot_height >= 120, "plot_height", "must be >= 120 (plot too small)");
  e.Check(grid_size >= 64, "grid_size", "must be >= 64");
  e.Check(max_grid_tracks >= 0, "max_grid_tracks", "must be >= 0");
  return e.Join();
}

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace shapetrack::render
