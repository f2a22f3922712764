#include "shapetrack/render/run_record.h"

#include "shapetrack/io/files.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <set>
#include <string_view>
#include <tuple>

namespace shapetrack::render {

namespace fs = std::filesystem;
using io::InputError;

namespace {

double Lerp(double a, double b, double s) { return a + (b - a) * s; }

// Latest record per (tracker, track) with time in (t - max_age, t], from a time-sorted vector.
template <typename R>
std::vector<const R*> LatestPerTrack(const std::vector<R>& rows, double t, double max_age) {
  std::map<std::pair<std::string, int>, const R*> latest;
  auto end = std::upper_bound(rows.begin(), rows.end(), t + 1e-9,
                              [](double v, const R& r) { return v < r.time; });
  auto begin = std::upper_bound(rows.begin(), end, t - max_age + 1e-9,
                                [](double v, const R& r) { return v < r.time; });
  for (auto it = begin; it != end; ++it) latest[{it->tracker, it->track}] = &*it;
  std::vector<const R*> out;
  for (const auto& [key, r] : latest) out.push_back(r);
  return out;
}

template <typename R>
void SortByTime(std::vector<R>& rows) {
  std::stable_sort(rows.begin(), rows.end(), [](const R& a, const R& b) { return a.time < b.time; });
}

void LoadObjects(LoadedRun& rec, const std::string& path) {
  for (io::ObjectRecord& obj : io::ReadObjectsJson(path)) {
    if (obj.id == "ego" && obj.kind.empty()) obj.kind = "ego";
    const std::string id = obj.id;
    rec.objects[id] = std::move(obj);
  }
}

void LoadTruth(LoadedRun& rec, const std::string& path) {
  // The simulator writes truth from 0 to the scenario's duration: a row beyond it (an edited
  // last row at t = 100000) would make the video render days of frames.
  const double duration = rec.run && !rec.run->recorded && rec.run->duration > 0 ? rec.run->duration : -1.0;
  for (const io::TruthRow& t : io::ReadTruthCsv(path)) {
    if (duration > 0 && !(t.time >= -1e-6 && t.time <= duration + 1e-6))
      throw InputError(path, t.line, "column 'time': " + io::FormatFixed(t.time, 6) + " is outside the run's 0 to " +
                                         io::FormatFixed(duration, 6) + " s (duration in run.json)");
    rec.truth[t.object].push_back({t.time, t.world_T_object, t.velocity, t.yaw_rate, t.cog});
  }
  for (auto& [id, rows] : rec.truth) SortByTime(rows);
}

// Whether a scans.csv label names an object: the rows ScanRows::kObjects keeps.
bool IsObjectScanLabel(std::string_view label) { return !label.empty() && label != "ground" && label != "clutter"; }

// scans.csv's text with the data lines `keep(line, time, label)` refuses blanked, their newline
// kept so that the parser's line numbers stay the file's; `rows` counts the data lines. A line
// this quick look cannot read (a quote, too few fields, a time that is not a number, no final
// newline) is kept, so the parser reports it as a full read would.
template <typename Keep>
std::string KeepScanLines(const std::string& text, Keep&& keep, std::size_t& rows) {
  rows = 0;
  std::string out;
  out.reserve(text.size() / 16);
  std::size_t pos = 0, line_no = 0, c_time = std::string::npos, c_label = std::string::npos;
  bool header = true;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    const bool complete = end != std::string::npos;
    if (!complete) end = text.size();
    const std::string_view line(text.data() + pos, end - pos);
    const std::size_t begin = pos;
    pos = end + 1;
    ++line_no;
    auto copy = [&] { out.append(text, begin, std::min(end + 1, text.size()) - begin); };
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) {
      copy();
      continue;
    }
    if (header) {
      header = false;
      copy();
      std::size_t k = 0, b = 0;
      while (true) {
        const std::size_t e = line.find(',', b);
        std::string_view f = line.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b);
        while (!f.empty() && (f.back() == '\r' || f.back() == ' ' || f.back() == '\t')) f.remove_suffix(1);
        while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
        if (f == "time") c_time = k;
        if (f == "label") c_label = k;
        if (e == std::string_view::npos) break;
        b = e + 1;
        ++k;
      }
      if (c_time == std::string::npos || line.find('"') != std::string_view::npos) return text;  // the parser's to refuse
      continue;
    }
    ++rows;
    if (!complete || line.find('"') != std::string_view::npos) {
      copy();
      continue;
    }
    std::string_view time_field, label_field;
    bool found_time = false;
    std::size_t k = 0, b = 0;
    while (true) {
      const std::size_t e = line.find(',', b);
      const std::string_view f = line.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b);
      if (k == c_time) time_field = f, found_time = true;
      if (k == c_label) label_field = f;
      if (e == std::string_view::npos || (found_time && (c_label == std::string::npos || k >= c_label))) break;
      b = e + 1;
      ++k;
    }
    if (!label_field.empty() && label_field.back() == '\r') label_field.remove_suffix(1);
    char* stop = nullptr;
    const double t = found_time ? std::strtod(time_field.data(), &stop) : 0.0;
    if (!found_time || stop != time_field.data() + time_field.size() || !std::isfinite(t) ||
        keep(line_no, t, label_field))
      copy();
    else
      out += '\n';
  }
  return out;
}

void AppendScanPoints(LoadedRun& rec, const std::vector<io::ScanRow>& rows) {
  rec.points.reserve(rec.points.size() + rows.size());
  for (const io::ScanRow& r : rows) {
    PointRecord p;
    p.time = r.point.time;
    p.sensor = r.point.sensor;
    p.layer = r.point.layer;
    p.azimuth = r.point.azimuth;
    p.range = r.point.range;
    p.p_vehicle = r.point.p_vehicle;
    p.label = r.label;
    p.echo = r.point.echo;
    p.line = r.line;
    rec.points.push_back(std::move(p));
  }
}

void LoadScans(LoadedRun& rec, const std::string& path, ScanRows which) {
  const std::string text = io::ReadFile(path);
  rec.scans_path = path;
  if (which == ScanRows::kAll) {
    const std::vector<io::ScanRow> rows = io::ParseScansCsv(text, path);
    rec.scan_rows = rows.size();
    AppendScanPoints(rec, rows);
  } else {
    const std::string kept = KeepScanLines(
        text, [](std::size_t, double, std::string_view label) { return IsObjectScanLabel(label); }, rec.scan_rows);
    AppendScanPoints(rec, io::ParseScansCsv(kept, path));
  }
  SortByTime(rec.points);
}

void LoadTracks(LoadedRun& rec, const std::string& path) {
  for (const io::TrackRow& r : io::ReadTracksCsv(path)) {
    TrackRecord tr;
    tr.time = r.time;
    tr.tracker = r.tracker;
    tr.track = r.track;
    tr.object = r.object;
    tr.reference = r.reference;
    tr.yaw = r.yaw;
    tr.speed = r.speed;
    tr.yaw_rate = r.yaw_rate;
    tr.velocity = r.velocity;
    tr.anchor = r.anchor;
    rec.tracks.push_back(std::move(tr));
  }
  SortByTime(rec.tracks);
}

void LoadShapes(LoadedRun& rec, const std::string& path) {
  // (time bits, tracker, track) -> vertices ordered by vertex index.
  std::map<std::tuple<double, std::string, int>, std::map<long long, Vec2>> hulls;
  for (const io::ShapeRow& r : io::ReadShapesCsv(path)) hulls[{r.time, r.tracker, r.track}][r.vertex] = r.point;
  for (TrackRecord& tr : rec.tracks) {
    auto it = hulls.find({tr.time, tr.tracker, tr.track});
    if (it == hulls.end()) continue;
    for (const auto& [i, v] : it->second) tr.hull.push_back(v);
  }
}

void LoadRunJson(LoadedRun& rec, const std::string& path) {
  rec.run = io::ReadRunJson(path);
  const io::RunInfo& r = *rec.run;
  if (!r.scenario.empty()) rec.scenario = r.scenario;
  rec.seed = r.seed;
  if (std::isfinite(r.scan_period)) rec.scan_period = r.scan_period;
  rec.association = r.association;
  rec.trackers = r.trackers;
  rec.sensors = r.sensors;
  rec.lanes = r.lanes;
}

// A recorded input file run.json names, if it is a readable CSV file (a bag is not: render does
// not read bags; `track --bag --write-scans` keeps its scans and ego motion as CSV in the folder).
std::string RecordedInput(const std::string& dir, const char* name, const std::string& named) {
  const fs::path here = fs::path(dir) / name;
  if (fs::exists(here)) return here.string();
  if (named.empty() || fs::path(named).extension() == ".bag") return "";
  std::error_code ec;
  return fs::is_regular_file(named, ec) ? named : "";
}

// The odometry frame of `shapetrack track` (eval/src/recorded.cc, TrackOneTracker): identity at
// the end of the first sweep, each sweep's reported ego motion integrated by CTRV from the end of
// the previous one (row i of ego.csv is the motion over (time[i-1], time[i]]; the first sweep
// starts one period before time[0]). The ego's truth rows sample it 8 times per sweep, so the
// linear interpolation of TruthAt stays within millimetres of the dead-reckoned pose.
void DeadReckonEgo(LoadedRun& rec) {
  std::vector<TruthRecord>& rows = rec.truth["ego"];
  constexpr int kSteps = 8;
  auto add = [&](const Pose2& pose, const io::EgoRow& e, double t) {
    TruthRecord r;
    r.time = t;
    r.world_T_object = pose;
    r.velocity = Vec2(std::cos(pose.yaw), std::sin(pose.yaw)) * e.speed;
    r.yaw_rate = e.yaw_rate;
    r.cog = pose.Translation();
    if (rows.empty() || t > rows.back().time + 1e-9) rows.push_back(r);
  };
  Pose2 end_pose;                          // odometry pose at the end of the previous sweep
  double end_time = rec.ego.front().time;  // ... and its time (sweep 0: its own end, identity)
  for (std::size_t i = 0; i < rec.ego.size(); ++i) {
    const io::EgoRow& e = rec.ego[i];
    const double period = i > 0 ? e.time - rec.ego[i - 1].time
                                : (rec.ego.size() > 1 ? rec.ego[1].time - rec.ego[0].time : rec.scan_period);
    const double start = e.time - period;
    for (int k = 0; k <= kSteps; ++k) {
      const double t = start + period * k / kSteps;
      add(end_pose * tracker::CtrvDelta(e.speed, e.yaw_rate, t - end_time), e, t);
    }
    end_pose = end_pose * tracker::CtrvDelta(e.speed, e.yaw_rate, e.time - end_time);
    end_time = e.time;
  }
}

void LoadRecording(LoadedRun& rec, const std::string& dir) {
  const std::string run_json = (fs::path(dir) / "run.json").string();
  rec.recorded = true;
  rec.ego_from = RecordedInput(dir, "ego.csv", rec.run->inputs.ego_file);
  if (rec.ego_from.empty())
    throw InputError(run_json, 0,
                     "a recording (shapetrack track) without its ego motion: no ego.csv in the folder and the "
                     "ego_file it names ('" + rec.run->inputs.ego_file + "') is not a readable CSV file (a bag's "
                     "folder needs `track --bag ... --write-scans`)");
  rec.ego = io::ReadEgoCsv(rec.ego_from);
  if (rec.ego.empty()) throw InputError(rec.ego_from, 0, "no rows: the ego's odometry cannot be drawn");
  DeadReckonEgo(rec);
  io::ObjectRecord ego;  // a nominal outline (m, vehicle frame: rear axle at the origin)
  ego.id = "ego";
  ego.kind = "ego";
  ego.polygon = {Vec2(-1.0, -0.9), Vec2(3.6, -0.9), Vec2(3.6, 0.9), Vec2(-1.0, 0.9)};
  rec.objects["ego"] = ego;
  rec.scans_from = RecordedInput(dir, "scans.csv", rec.run->inputs.scans_file);
  if (!rec.scans_from.empty()) {
    LoadScans(rec, rec.scans_from, ScanRows::kAll);  // unlabelled: every row is kept anyway
    for (PointRecord& p : rec.points) p.label.clear();  // a recording has no truth labels
  }
}

}  // namespace

LoadedRun LoadRun(const std::string& dir, ScanRows scans) {
  LoadedRun rec;
  rec.dir = dir;
  if (!fs::is_directory(dir)) throw InputError(dir, 0, "not a run folder (no such directory)");
  auto file = [&](const char* name) { return (fs::path(dir) / name).string(); };
  auto exists = [&](const char* name) { return fs::exists(fs::path(dir) / name); };
  rec.scenario = fs::path(dir).lexically_normal().filename().string();
  if (rec.scenario.empty()) rec.scenario = fs::path(dir).lexically_normal().parent_path().filename().string();
  if (!exists("truth.csv")) {
    if (exists("run.json")) LoadRunJson(rec, file("run.json"));
    if (!rec.run || !rec.run->recorded)
      throw InputError(file("truth.csv"), 0, "missing: not a run folder (nor a recording of shapetrack track)");
    LoadRecording(rec, dir);
  } else {
    if (!exists("objects.json")) throw InputError(file("objects.json"), 0, "missing: not a run folder");
    if (exists("run.json")) LoadRunJson(rec, file("run.json"));
    LoadObjects(rec, file("objects.json"));
    LoadTruth(rec, file("truth.csv"));
    if (exists("scans.csv")) LoadScans(rec, file("scans.csv"), scans);
    if (exists("ego.csv")) rec.ego = io::ReadEgoCsv(file("ego.csv"));
  }
  if (exists("tracks.csv")) LoadTracks(rec, file("tracks.csv"));
  if (exists("shapes.csv")) LoadShapes(rec, file("shapes.csv"));
  if (exists("grids.jsonl")) {
    rec.grids = io::ReadGridsJsonl(file("grids.jsonl"));
    SortByTime(rec.grids);
  }
  if (exists("warnings.csv")) {
    rec.warnings = io::ReadWarningsCsv(file("warnings.csv"));
    SortByTime(rec.warnings);
  }
  if (exists("metrics.json")) {
    rec.metrics = io::ReadMetricsJson(file("metrics.json"));
    rec.paired = io::ReadPairedMetrics(file("metrics.json"));
  }
  // Scan points to the world frame through the ego's truth pose at each point's time.
  for (PointRecord& p : rec.points) {
    const auto ego = rec.TruthAt("ego", p.time);
    p.p_world = ego ? ego->world_T_object * p.p_vehicle : p.p_vehicle;
  }
  if (rec.trackers.empty()) {
    std::set<std::string> seen;
    for (const TrackRecord& t : rec.tracks)
      if (seen.insert(t.tracker).second) rec.trackers.push_back(t.tracker);
  }
  // Scan period from the data when run.json has none: the median gap between distinct truth times.
  if (!rec.run || !std::isfinite(rec.run->scan_period)) {
    if (rec.truth.empty()) throw InputError(file("truth.csv"), 0, "no rows");
    auto it = rec.truth.find("ego");
    const auto& rows = it != rec.truth.end() ? it->second : rec.truth.begin()->second;
    std::vector<double> gaps;
    for (std::size_t i = 1; i < rows.size(); ++i)
      if (rows[i].time - rows[i - 1].time > 1e-6) gaps.push_back(rows[i].time - rows[i - 1].time);
    if (!gaps.empty()) {
      std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
      rec.scan_period = gaps[gaps.size() / 2];
    }
  }
  if (rec.truth.empty()) throw InputError(file("truth.csv"), 0, "no rows");
  return rec;
}

void LoadScanSpans(LoadedRun& rec, const std::vector<std::pair<double, double>>& spans) {
  if (rec.scans_path.empty() || spans.empty() || rec.points.size() == rec.scan_rows) return;
  std::vector<std::size_t> have;
  have.reserve(rec.points.size());
  for (const PointRecord& p : rec.points) have.push_back(p.line);
  std::sort(have.begin(), have.end());
  constexpr double kSlack = 1e-6;  // wider than PointsIn's 1e-9: a row too many is harmless
  std::size_t rows = 0;
  const std::string kept = KeepScanLines(
      io::ReadFile(rec.scans_path),
      [&](std::size_t line, double t, std::string_view) {
        if (std::binary_search(have.begin(), have.end(), line)) return false;
        for (const auto& [t0, t1] : spans)
          if (t > t0 - kSlack && t <= t1 + kSlack) return true;
        return false;
      },
      rows);
  const std::size_t first_new = rec.points.size();
  AppendScanPoints(rec, io::ParseScansCsv(kept, rec.scans_path));
  for (std::size_t i = first_new; i < rec.points.size(); ++i) {
    PointRecord& p = rec.points[i];
    const auto ego = rec.TruthAt("ego", p.time);
    p.p_world = ego ? ego->world_T_object * p.p_vehicle : p.p_vehicle;
  }
  // The order of a full load: time, then the file's order (a stable sort of the file by time).
  std::sort(rec.points.begin(), rec.points.end(), [](const PointRecord& a, const PointRecord& b) {
    return a.time < b.time || (a.time == b.time && a.line < b.line);
  });
}

double LoadedRun::StartTime() const {
  double t = std::numeric_limits<double>::infinity();
  for (const auto& [id, rows] : truth)
    if (!rows.empty()) t = std::min(t, rows.front().time);
  return std::isfinite(t) ? t : 0.0;
}

double LoadedRun::EndTime() const {
  double t = -std::numeric_limits<double>::infinity();
  for (const auto& [id, rows] : truth)
    if (!rows.empty()) t = std::max(t, rows.back().time);
  return std::isfinite(t) ? t : 0.0;
}

std::optional<TruthRecord> LoadedRun::TruthAt(const std::string& object, double t) const {
  const auto it = truth.find(object);
  if (it == truth.end() || it->second.empty()) return std::nullopt;
  const auto& rows = it->second;
  constexpr double kEps = 1e-9;
  if (t < rows.front().time - kEps || t > rows.back().time + kEps) return std::nullopt;
  auto hi = std::lower_bound(rows.begin(), rows.end(), t, [](const TruthRecord& r, double v) { return r.time < v; });
  if (hi == rows.end()) return rows.back();
  if (hi == rows.begin() || hi->time - t < kEps) return *hi;
  const TruthRecord& a = *(hi - 1);
  const TruthRecord& b = *hi;
  const double s = (t - a.time) / (b.time - a.time);
  TruthRecord r;
  r.time = t;
  r.world_T_object.x = Lerp(a.world_T_object.x, b.world_T_object.x, s);
  r.world_T_object.y = Lerp(a.world_T_object.y, b.world_T_object.y, s);
  r.world_T_object.yaw =
      tracker::WrapAngle(a.world_T_object.yaw + s * tracker::WrapAngle(b.world_T_object.yaw - a.world_T_object.yaw));
  r.velocity = a.velocity + s * (b.velocity - a.velocity);
  r.yaw_rate = Lerp(a.yaw_rate, b.yaw_rate, s);
  r.cog = a.cog + s * (b.cog - a.cog);
  return r;
}

std::vector<const PointRecord*> LoadedRun::PointsIn(double t0, double t1) const {
  auto begin = std::upper_bound(points.begin(), points.end(), t0 + 1e-9,
                                [](double v, const PointRecord& p) { return v < p.time; });
  auto end = std::upper_bound(points.begin(), points.end(), t1 + 1e-9,
                              [](double v, const PointRecord& p) { return v < p.time; });
  std::vector<const PointRecord*> out;
  for (auto it = begin; it < end; ++it) out.push_back(&*it);
  return out;
}

std::vector<const TrackRecord*> LoadedRun::TracksAt(double t, double max_age) const {
  return LatestPerTrack(tracks, t, max_age);
}

std::vector<const GridRecord*> LoadedRun::GridsAt(double t, double max_age) const {
  return LatestPerTrack(grids, t, max_age);
}

std::vector<const WarningRecord*> LoadedRun::WarningsAt(double t, double max_age) const {
  std::map<std::pair<std::string, std::string>, const WarningRecord*> latest;
  auto end = std::upper_bound(warnings.begin(), warnings.end(), t + 1e-9,
                              [](double v, const WarningRecord& r) { return v < r.time; });
  auto begin = std::upper_bound(warnings.begin(), end, t - max_age + 1e-9,
                                [](double v, const WarningRecord& r) { return v < r.time; });
  for (auto it = begin; it != end; ++it) latest[{it->tracker, it->object}] = &*it;
  std::vector<const WarningRecord*> out;
  for (const auto& entry : latest) out.push_back(entry.second);
  return out;
}

std::vector<const GridRecord*> LoadedRun::FinalGrids() const {
  return LatestPerTrack(grids, std::numeric_limits<double>::max() / 4, std::numeric_limits<double>::max() / 2);
}

}  // namespace shapetrack::render
