// The CSV files of the run folder (run_folder.h): scans, truth, ego, visibility, tracks, shapes
// and warnings. Column names appear here and in the headers of run_folder.h only.
#include <charconv>
#include <cmath>
#include <system_error>

#include "shapetrack/io/csv.h"
#include "shapetrack/io/run_folder.h"

namespace shapetrack::io {

namespace {

// Appends FormatFixed(value, decimals) without a temporary string: std::to_chars in fixed
// notation is correctly rounded like printf("%.*f"); same "-0" and nan/inf rules. scans.csv
// has millions of rows, so its writer avoids the allocations.
void AppendFixed(std::string& out, double value, int decimals) {
  if (std::isnan(value)) { out += "nan"; return; }
  if (std::isinf(value)) { out += value > 0 ? "inf" : "-inf"; return; }
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed, decimals);
  if (res.ec != std::errc()) {
    out += FormatFixed(value, decimals);
    return;
  }
  const char* begin = buf;
  if (buf[0] == '-') {
    bool all_zero = true;
    for (const char* p = buf + 1; p < res.ptr; ++p) if (*p != '0' && *p != '.') all_zero = false;
    if (all_zero) begin = buf + 1;
  }
  out.append(begin, static_cast<std::size_t>(res.ptr - begin));
}

// The column names of a header constant; the first `count` (all if 0) are required on reading.
std::vector<std::string> Columns(std::string_view header, std::size_t count = 0) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < header.size()) {
    std::size_t end = header.find_first_of(",\n", start);
    if (end == std::string_view::npos) end = header.size();
    out.emplace_back(header.substr(start, end - start));
    start = end + 1;
  }
  if (count > 0 && count < out.size()) out.resize(count);
  return out;
}

int Int(const CsvTable& t, std::size_t r, const char* column) { return static_cast<int>(t.Integer(r, column)); }

bool Flag(const CsvTable& t, std::size_t r, const char* column) {
  const std::string& f = t.Field(r, column);
  if (f != "0" && f != "1")
    throw InputError(t.name(), t.Line(r), std::string("column '") + column + "': '" + f + "' is not 0 or 1");
  return f == "1";
}

std::string Ttc(double v) { return std::isfinite(v) ? FormatFixed(v, 4) : "nan"; }

}  // namespace

// ---- scans.csv ----
void AppendScanRow(std::string& out, const ScanRow& row, bool echoes) {
  const tracker::ScanPoint& p = row.point;
  AppendFixed(out, p.time, 6);
  out += ',';
  out += std::to_string(p.sensor);
  out += ',';
  out += std::to_string(p.layer);
  out += ',';
  AppendFixed(out, p.azimuth, 6);
  out += ',';
  AppendFixed(out, p.range, 4);
  out += ',';
  AppendFixed(out, p.p_vehicle.x(), 4);
  out += ',';
  AppendFixed(out, p.p_vehicle.y(), 4);
  out += ',';
  out += CsvEscape(row.label);
  out += ',';
  AppendFixed(out, row.true_world.x(), 4);
  out += ',';
  AppendFixed(out, row.true_world.y(), 4);
  if (echoes) {
    out += ',';
    out += std::to_string(p.echo);
    out += ',';
    AppendFixed(out, p.echo_width, 3);
    out += ',';
    out += std::to_string(p.flags);
    out += ',';
    AppendFixed(out, row.share, 3);
  }
  out += '\n';
}

std::vector<ScanRow> ReadScansCsv(const std::string& path, bool with_truth) {
  return ParseScansCsv(ReadFile(path), path, with_truth);
}

std::vector<ScanRow> ParseScansCsv(const std::string& text, const std::string& path, bool with_truth) {
  // Streamed: the file has a row per return (hundreds of thousands); the rows are converted as
  // they are split, with the column indices looked up once.
  std::vector<ScanRow> rows;
  bool has_label = false, has_echo = false, has_width = false, has_flags = false, has_share = false;
  std::size_t c_time = 0, c_sensor = 0, c_layer = 0, c_az = 0, c_range = 0, c_x = 0, c_y = 0, c_label = 0,
              c_tx = 0, c_ty = 0, c_echo = 0, c_width = 0, c_flags = 0, c_share = 0;
  CsvTable::StreamText(
      text, path, with_truth ? Columns(kScansCsvHeader) : Columns(kScansCsvHeader, 7),
      [&](const CsvTable& t) {
        has_label = t.HasColumn("label");
        c_time = t.Column("time");
        c_sensor = t.Column("sensor");
        c_layer = t.Column("layer");
        c_az = t.Column("azimuth");
        c_range = t.Column("range");
        c_x = t.Column("x");
        c_y = t.Column("y");
        if (has_label) c_label = t.Column("label");
        has_echo = t.HasColumn("echo");
        has_width = t.HasColumn("echo_width");
        has_flags = t.HasColumn("flags");
        has_share = t.HasColumn("share");
        if (has_echo) c_echo = t.Column("echo");
        if (has_width) c_width = t.Column("echo_width");
        if (has_flags) c_flags = t.Column("flags");
        if (has_share) c_share = t.Column("share");
        if (with_truth) c_tx = t.Column("true_x"), c_ty = t.Column("true_y");
      },
      [&](const CsvRow& r) {
        ScanRow s;
        s.point.time = r.Number(c_time);
        s.point.sensor = static_cast<int>(r.Integer(c_sensor));
        s.point.layer = static_cast<int>(r.Integer(c_layer));
        s.point.azimuth = r.Number(c_az);
        s.point.range = r.Number(c_range);
        s.point.p_vehicle = tracker::Vec2(r.Number(c_x), r.Number(c_y));
        if (has_label) s.label = r.Field(c_label);
        if (has_echo) s.point.echo = static_cast<int>(r.Integer(c_echo));
        if (has_width) s.point.echo_width = r.Number(c_width);
        if (has_flags) s.point.flags = static_cast<int>(r.Integer(c_flags));
        if (has_share) s.share = r.Number(c_share);
        if (with_truth) s.true_world = tracker::Vec2(r.Number(c_tx), r.Number(c_ty));
        s.line = r.line();
        rows.push_back(std::move(s));
      });
  return rows;
}

// ---- truth.csv ----
void AppendTruthRow(std::string& out, const TruthRow& row) {
  const double v[] = {row.world_T_object.x, row.world_T_object.y, row.world_T_object.yaw, row.velocity.x(),
                      row.velocity.y(), row.yaw_rate, row.cog.x(), row.cog.y()};
  AppendFixed(out, row.time, 6);
  out += ',';
  out += CsvEscape(row.object);
  for (double x : v) {
    out += ',';
    AppendFixed(out, x, 6);
  }
  out += '\n';
}

namespace {
// What the renderer and the scorer can take, checked where truth enters (issue 29): a time of
// 1e300 reached vector::reserve in `video --run`, a row out of order set it rendering 200,000
// frames. The simulator writes rows in time order, finite, within a scenario's reach (positions
// start within 1e4 m and move at most 200 m/s for 3600 s).
constexpr double kMaxTruthTime = 1e7;      // s
constexpr double kMaxTruthPosition = 1e7;  // m

void CheckTruthRow(const TruthRow& tr, const TruthRow* previous, const std::string& path) {
  const auto fail = [&](const std::string& what) { throw InputError(path, tr.line, what); };
  if (!std::isfinite(tr.time) || std::abs(tr.time) > kMaxTruthTime)
    fail("column 'time': " + FormatFixed(tr.time, 6) + " is not a time within +-1e7 s");
  if (previous && tr.time < previous->time)
    fail("column 'time': " + FormatFixed(tr.time, 6) + " is before the previous row's " +
         FormatFixed(previous->time, 6) + " (line " + std::to_string(previous->line) +
         "): truth rows must be in time order");
  const std::pair<const char*, double> positions[] = {{"x", tr.world_T_object.x},
                                                      {"y", tr.world_T_object.y},
                                                      {"cog_x", tr.cog.x()},
                                                      {"cog_y", tr.cog.y()}};
  for (const auto& [column, v] : positions)
    if (!std::isfinite(v) || std::abs(v) > kMaxTruthPosition)
      fail(std::string("column '") + column + "': " + FormatFixed(v, 6) + " is not a position within +-1e7 m");
  const std::pair<const char*, double> rates[] = {{"yaw", tr.world_T_object.yaw},
                                                  {"vx", tr.velocity.x()},
                                                  {"vy", tr.velocity.y()},
                                                  {"yaw_rate", tr.yaw_rate}};
  for (const auto& [column, v] : rates)
    if (!std::isfinite(v) || std::abs(v) > 1e6)
      fail(std::string("column '") + column + "': " + FormatFixed(v, 6) + " is not finite or beyond +-1e6");
}
}  // namespace

std::vector<TruthRow> ReadTruthCsv(const std::string& path) {
  const CsvTable t = CsvTable::Read(path, Columns(kTruthCsvHeader));
  std::vector<TruthRow> rows;
  rows.reserve(t.rows());
  for (std::size_t r = 0; r < t.rows(); ++r) {
    TruthRow tr;
    tr.time = t.Number(r, "time");
    tr.world_T_object = tracker::Pose2{t.Number(r, "x"), t.Number(r, "y"), t.Number(r, "yaw")};
    tr.velocity = tracker::Vec2(t.Number(r, "vx"), t.Number(r, "vy"));
    tr.yaw_rate = t.Number(r, "yaw_rate");
    tr.cog = tracker::Vec2(t.Number(r, "cog_x"), t.Number(r, "cog_y"));
    tr.object = t.Field(r, "object");
    if (tr.object.empty()) throw InputError(path, t.Line(r), "column 'object' is empty");
    tr.line = t.Line(r);
    CheckTruthRow(tr, rows.empty() ? nullptr : &rows.back(), path);
    rows.push_back(std::move(tr));
  }
  return rows;
}

// ---- ego.csv ----
void AppendEgoRow(std::string& out, const EgoRow& row) {
  AppendFixed(out, row.time, 6);
  out += ',';
  AppendFixed(out, row.speed, 6);
  out += ',';
  AppendFixed(out, row.yaw_rate, 6);
  out += '\n';
}

std::vector<EgoRow> ReadEgoCsv(const std::string& path) {
  const CsvTable t = CsvTable::Read(path, Columns(kEgoCsvHeader));
  std::vector<EgoRow> rows;
  for (std::size_t r = 0; r < t.rows(); ++r)
    rows.push_back({t.Number(r, "time"), t.Number(r, "speed"), t.Number(r, "yaw_rate"), t.Line(r)});
  return rows;
}

// ---- visibility.csv ----
void AppendVisibilityRow(std::string& out, const VisibilityRow& row) {
  AppendFixed(out, row.time, 6);
  out += ',';
  out += CsvEscape(row.object);
  out += ',' + std::to_string(row.sensor) + ',' + std::to_string(row.points) + ',' + (row.in_fov ? "1" : "0") + ',';
  AppendFixed(out, row.visible_fraction, 4);
  out += '\n';
}

std::vector<VisibilityRow> ReadVisibilityCsv(const std::string& path) {
  const CsvTable t = CsvTable::Read(path, Columns(kVisibilityCsvHeader));
  std::vector<VisibilityRow> rows;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    VisibilityRow v;
    v.time = t.Number(r, "time");
    v.object = t.Field(r, "object");
    v.sensor = Int(t, r, "sensor");
    v.points = Int(t, r, "points");
    v.in_fov = Flag(t, r, "in_fov");
    v.visible_fraction = t.Number(r, "visible_fraction");
    v.line = t.Line(r);
    rows.push_back(std::move(v));
  }
  return rows;
}

// ---- tracks.csv ----
void AppendTrackRow(std::string& out, const TrackRow& row) {
  out += FormatFixed(row.time, 6) + "," + CsvEscape(row.tracker) + "," + std::to_string(row.track) + "," +
         CsvEscape(row.object) + "," + FormatFixed(row.reference.x(), 4) + "," + FormatFixed(row.reference.y(), 4) +
         "," + FormatFixed(row.yaw, 6) + "," + FormatFixed(row.speed, 4) + "," + FormatFixed(row.yaw_rate, 6) + "," +
         FormatFixed(row.velocity.x(), 4) + "," + FormatFixed(row.velocity.y(), 4) + "," +
         FormatFixed(row.anchor.x(), 4) + "," + FormatFixed(row.anchor.y(), 4) + "," + FormatFixed(row.ess, 2) +
         "," + (row.resampled ? "1" : "0") + "," + (row.confirmed ? "1" : "0") + "," + (row.moving ? "1" : "0") +
         "," + (row.coasting ? "1" : "0") + "," + (row.scored ? "1" : "0") + "\n";
}

std::vector<TrackRow> ReadTracksCsv(const std::string& path) {
  const CsvTable t = CsvTable::Read(path, Columns(kTracksCsvHeader, 13));
  const bool has_ess = t.HasColumn("ess"), has_resampled = t.HasColumn("resampled");
  const bool has_flags = t.HasColumn("confirmed") && t.HasColumn("moving") && t.HasColumn("coasting") &&
                         t.HasColumn("scored");
  std::vector<TrackRow> rows;
  rows.reserve(t.rows());
  for (std::size_t r = 0; r < t.rows(); ++r) {
    TrackRow tr;
    tr.time = t.Number(r, "time");
    tr.tracker = t.Field(r, "tracker");
    tr.track = Int(t, r, "track");
    tr.object = t.Field(r, "object");
    tr.reference = tracker::Vec2(t.Number(r, "x"), t.Number(r, "y"));
    tr.yaw = t.Number(r, "yaw");
    tr.speed = t.Number(r, "v");
    tr.yaw_rate = t.Number(r, "yaw_rate");
    tr.velocity = tracker::Vec2(t.Number(r, "vx"), t.Number(r, "vy"));
    tr.anchor = tracker::Vec2(t.Number(r, "anchor_x"), t.Number(r, "anchor_y"));
    if (has_ess) tr.ess = t.Number(r, "ess");
    if (has_resampled) tr.resampled = Flag(t, r, "resampled");
    if (has_flags) {
      tr.has_flags = true;
      tr.confirmed = Flag(t, r, "confirmed");
      tr.moving = Flag(t, r, "moving");
      tr.coasting = Flag(t, r, "coasting");
      tr.scored = Flag(t, r, "scored");
    }
    tr.line = t.Line(r);
    rows.push_back(std::move(tr));
  }
  return rows;
}

// ---- shapes.csv ----
void AppendShapeRow(std::string& out, const ShapeRow& row) {
  out += FormatFixed(row.time, 6) + "," + CsvEscape(row.tracker) + "," + std::to_string(row.track) + "," +
         std::to_string(row.vertex) + "," + FormatFixed(row.point.x(), 4) + "," + FormatFixed(row.point.y(), 4) +
         "\n";
}

std::vector<ShapeRow> ReadShapesCsv(const std::string& path) {
  const CsvTable t = CsvTable::Read(path, Columns(kShapesCsvHeader));
  std::vector<ShapeRow> rows;
  rows.reserve(t.rows());
  for (std::size_t r = 0; r < t.rows(); ++r)
    rows.push_back({t.Number(r, "time"), t.Field(r, "tracker"), Int(t, r, "track"), Int(t, r, "vertex"),
                    tracker::Vec2(t.Number(r, "x"), t.Number(r, "y")), t.Line(r)});
  return rows;
}

// ---- warnings.csv ----
void AppendWarningRow(std::string& out, const WarningRow& s) {
  out += FormatFixed(s.time, 6) + "," + CsvEscape(s.tracker) + "," +
         (s.track >= 0 ? std::to_string(s.track) : std::string()) + "," + CsvEscape(s.object) + "," +
         (s.warn ? "1" : "0") + "," + Ttc(s.ttc) + "," + (s.reference_warn ? "1" : "0") + "," +
         Ttc(s.reference_ttc) + "," + (s.actual ? "1" : "0") + "," + Ttc(s.actual_ttc) + "\n";
}

std::vector<WarningRow> ParseWarningsCsv(const std::string& text, const std::string& name) {
  const CsvTable t = CsvTable::Parse(text, name, Columns(kWarningsCsvHeader));
  std::vector<WarningRow> rows;
  rows.reserve(t.rows());
  for (std::size_t r = 0; r < t.rows(); ++r) {
    WarningRow w;
    w.time = t.Number(r, "time");
    w.tracker = t.Field(r, "tracker");
    w.track = t.Field(r, "track").empty() ? -1 : Int(t, r, "track");
    w.object = t.Field(r, "object");
    w.warn = Flag(t, r, "warn");
    w.ttc = t.Number(r, "ttc");
    w.reference_warn = Flag(t, r, "reference_warn");
    w.reference_ttc = t.Number(r, "reference_ttc");
    w.actual = Flag(t, r, "actual_collision");
    w.actual_ttc = t.Number(r, "actual_ttc");
    w.line = t.Line(r);
    rows.push_back(std::move(w));
  }
  return rows;
}

std::vector<WarningRow> ReadWarningsCsv(const std::string& path) { return ParseWarningsCsv(ReadFile(path), path); }

}  // namespace shapetrack::io
