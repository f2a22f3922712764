// Private to render: the HTML pieces the run report (report_run.cc) and the Monte-Carlo report
// (report_mc.cc) share.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "shapetrack/render/image.h"

namespace shapetrack::render::detail {

extern const char* const kStyle;   ///< the page's CSS
extern const char* const kScript;  ///< marks the body after load, for the headless browser test

std::string Img(const Image& image, const std::string& alt);       ///< an inline PNG
std::string Figure(const Image& image, const std::string& caption);
/// The same with extra attributes on the <img> (e.g. ` data-legend-covers="0"`).
std::string FigureWith(const Image& image, const std::string& caption, const std::string& img_attributes);
std::string Num(double v, int decimals = 3);  ///< fixed decimals; "–" for NaN, "∞" for infinity
std::string Metric(double v);                 ///< a metric for a table: adaptive decimals
std::string Page(const std::string& title, const std::string& body);
double ReadDouble(const nlohmann::json& j);   ///< a number or a numeric string; NaN otherwise

/// "warn_missed@hull0.6": a safety-margin sweep metric (collision warnings), shown in its own
/// table and plots instead of the generic ones.
bool IsSweepMetric(const std::string& name);
struct SweepKey {  // "warn_missed@hull0.6" -> metric "warn_missed", family "hull", value 0.6
  std::string metric, family;
  double value = 0.0;
};
bool ParseSweep(const std::string& name, SweepKey* key);
/// "warn_*" (sweeps included): a metric of the collision warnings (docs/outputs.md).
bool IsWarningMetric(const std::string& name);
/// The reader's metric groups, in the order the tables show them (docs/rendering.md).
enum class MetricGroup { kMotion, kShape, kAssociation, kWarnings, kOther };
constexpr int kMetricGroups = 5;
MetricGroup GroupOf(const std::string& metric);
const char* GroupTitle(MetricGroup group);  ///< "Position and velocity", ...
/// The few metrics a reader looks at first, in this order: a copy of eval's list
/// (eval/src/compare.cc, KeyMetrics(); render does not link eval). Keep the two in step.
const std::vector<std::string>& ReportKeyMetrics();
bool IsKeyMetric(const std::string& metric);
/// HtmlEscape(name) that may break after each '_': a long metric name as a column header.
std::string BreakableName(const std::string& name);
/// `<details>` with a `<summary>` title, closed: a section the reader opens on demand.
std::string Details(const std::string& summary_html, const std::string& content);
double Mean(const std::vector<double>& v);  ///< of the finite values; NaN if none
int TrackerIndex(const std::vector<std::string>& trackers, const std::string& name);

}  // namespace shapetrack::render::detail
