#include "shapetrack/render/run_record.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "shapetrack/io/csv.h"

namespace shapetrack::render {

namespace fs = std::filesystem;
using nlohmann::json;
using io::CsvTable;
using io::InputError;

namespace {

json ParseJson(const std::string& text, const std::string& path, std::size_t line = 0) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // e.what() carries "at line L, column C".
    throw InputError(path, line, std::string("invalid JSON: ") + e.what());
  }
}

double Num(const json& j, const std::string& path, const std::string& key_path) {
  if (!j.is_number()) throw InputError(path, 0, key_path + ": expected a number");
  return j.get<double>();
}

Vec2 Point(const json& j, const std::string& path, const std::string& key_path) {
  if (!j.is_array() || j.size() != 2) throw InputError(path, 0, key_path + ": expected [x, y]");
  return Vec2(Num(j[0], path, key_path + "[0]"), Num(j[1], path, key_path + "[1]"));
}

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

void LoadObjects(RunRecord& rec, const std::string& path) {
  const json j = ParseJson(io::ReadFile(path), path);
  if (!j.is_object()) throw InputError(path, 0, "expected an object keyed by object id");
  for (const auto& [id, o] : j.items()) {
    if (!o.is_object()) throw InputError(path, 0, id + ": expected an object");
    ObjectRecord obj;
    obj.id = id;
    if (!o.contains("polygon") || !o["polygon"].is_array() || o["polygon"].size() < 3)
      throw InputError(path, 0, id + ".polygon: expected an array of at least 3 [x, y]");
    for (std::size_t i = 0; i < o["polygon"].size(); ++i)
      obj.polygon.push_back(Point(o["polygon"][i], path, id + ".polygon[" + std::to_string(i) + "]"));
    if (o.contains("height")) {
      const json& h = o["height"];
      if (!h.is_array() || h.size() != 2) throw InputError(path, 0, id + ".height: expected [zmin, zmax]");
      obj.zmin = Num(h[0], path, id + ".height[0]");
      obj.zmax = Num(h[1], path, id + ".height[1]");
    }
    if (o.contains("kind")) {
      if (!o["kind"].is_string()) throw InputError(path, 0, id + ".kind: expected a string");
      obj.kind = o["kind"].get<std::string>();
    }
    if (id == "ego" && obj.kind.empty()) obj.kind = "ego";
    rec.objects[id] = std::move(obj);
  }
}

void LoadTruth(RunRecord& rec, const std::string& path) {
  const CsvTable t = CsvTable::Read(path, {"time", "object", "x", "y", "yaw", "vx", "vy", "yaw_rate", "cog_x", "cog_y"});
  for (std::size_t r = 0; r < t.rows(); ++r) {
    TruthRecord tr;
    tr.time = t.Number(r, "time");
    tr.world_T_object = Pose2{t.Number(r, "x"), t.Number(r, "y"), t.Number(r, "yaw")};
    tr.velocity = Vec2(t.Number(r, "vx"), t.Number(r, "vy"));
    tr.yaw_rate = t.Number(r, "yaw_rate");
    tr.cog = Vec2(t.Number(r, "cog_x"), t.Number(r, "cog_y"));
    const std::string& id = t.Field(r, "object");
    if (id.empty()) throw InputError(path, t.Line(r), "column 'object' is empty");
    rec.truth[id].push_back(tr);
  }
  for (auto& [id, rows] : rec.truth)
    std::stable_sort(rows.begin(), rows.end(), [](const TruthRecord& a, const TruthRecord& b) { return a.time < b.time; });
}

void LoadScans(RunRecord& rec, const std::string& path) {
  const CsvTable t = CsvTable::Read(path, {"time", "sensor", "layer", "azimuth", "range", "x", "y"});
  const bool has_label = t.HasColumn("label");
  rec.points.reserve(t.rows());
  for (std::size_t r = 0; r < t.rows(); ++r) {
    PointRecord p;
    p.time = t.Number(r, "time");
    p.sensor = static_cast<int>(t.Integer(r, "sensor"));
    p.layer = static_cast<int>(t.Integer(r, "layer"));
    p.azimuth = t.Number(r, "azimuth");
    p.range = t.Number(r, "range");
    p.p_vehicle = Vec2(t.Number(r, "x"), t.Number(r, "y"));
    if (has_label) p.label = t.Field(r, "label");
    rec.points.push_back(std::move(p));
  }
  std::stable_sort(rec.points.begin(), rec.points.end(),
                   [](const PointRecord& a, const PointRecord& b) { return a.time < b.time; });
}

void LoadTracks(RunRecord& rec, const std::string& path) {
  const CsvTable t = CsvTable::Read(path, {"time", "tracker", "track", "object", "x", "y", "yaw", "v", "yaw_rate",
                                           "vx", "vy", "anchor_x", "anchor_y"});
  for (std::size_t r = 0; r < t.rows(); ++r) {
    TrackRecord tr;
    tr.time = t.Number(r, "time");
    tr.tracker = t.Field(r, "tracker");
    tr.track = static_cast<int>(t.Integer(r, "track"));
    tr.object = t.Field(r, "object");
    tr.reference = Vec2(t.Number(r, "x"), t.Number(r, "y"));
    tr.yaw = t.Number(r, "yaw");
    tr.speed = t.Number(r, "v");
    tr.yaw_rate = t.Number(r, "yaw_rate");
    tr.velocity = Vec2(t.Number(r, "vx"), t.Number(r, "vy"));
    tr.anchor = Vec2(t.Number(r, "anchor_x"), t.Number(r, "anchor_y"));
    rec.tracks.push_back(std::move(tr));
  }
  std::stable_sort(rec.tracks.begin(), rec.tracks.end(),
                   [](const TrackRecord& a, const TrackRecord& b) { return a.time < b.time; });
}

void LoadShapes(RunRecord& rec, const std::string& path) {
  const CsvTable t = CsvTable::Read(path, {"time", "tracker", "track", "vertex", "x", "y"});
  // (time bits, tracker, track) -> vertices ordered by vertex index.
  std::map<std::tuple<double, std::string, int>, std::map<long long, Vec2>> hulls;
  for (std::size_t r = 0; r < t.rows(); ++r)
    hulls[{t.Number(r, "time"), t.Field(r, "tracker"), static_cast<int>(t.Integer(r, "track"))}]
         [t.Integer(r, "vertex")] = Vec2(t.Number(r, "x"), t.Number(r, "y"));
  for (TrackRecord& tr : rec.tracks) {
    auto it = hulls.find({tr.time, tr.tracker, tr.track});
    if (it == hulls.end()) continue;
    for (const auto& [i, v] : it->second) tr.hull.push_back(v);
  }
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void LoadGrids(RunRecord& rec, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot read file");
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const json j = ParseJson(line, path, n);
    auto need = [&](const char* key) -> const json& {
      if (!j.contains(key)) throw InputError(path, n, std::string(key) + ": missing");
      return j[key];
    };
    GridRecord g;
    try {
      g.time = need("time").get<double>();
      g.tracker = need("tracker").get<std::string>();
      g.track = need("track").get<int>();
      g.cell_size = need("cell_size").get<double>();
      g.width = need("width").get<int>();
      g.height = need("height").get<int>();
      const json& pose = need("world_T_grid");
      if (!pose.is_array() || pose.size() != 3) throw InputError(path, n, "world_T_grid: expected [x, y, yaw]");
      g.world_T_grid = Pose2{pose[0].get<double>(), pose[1].get<double>(), pose[2].get<double>()};
    } catch (const json::type_error& e) {
      throw InputError(path, n, std::string("wrong value type: ") + e.what());
    }
    if (g.width <= 0 || g.height <= 0 || !(g.cell_size > 0))
      throw InputError(path, n, "width, height and cell_size must be positive");
    const json& p = need("p");
    if (!p.is_string()) throw InputError(path, n, "p: expected a hex string");
    const std::string& hex = p.get_ref<const std::string&>();
    const std::size_t cells = static_cast<std::size_t>(g.width) * g.height;
    if (hex.size() != 2 * cells)
      throw InputError(path, n, "p: expected " + std::to_string(2 * cells) + " hex digits (width*height*2), got " +
                                    std::to_string(hex.size()));
    g.p.resize(cells);
    for (std::size_t i = 0; i < cells; ++i) {
      const int hi = HexDigit(hex[2 * i]), lo = HexDigit(hex[2 * i + 1]);
      if (hi < 0 || lo < 0) throw InputError(path, n, "p: invalid hex digit at offset " + std::to_string(2 * i));
      g.p[i] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    rec.grids.push_back(std::move(g));
  }
  std::stable_sort(rec.grids.begin(), rec.grids.end(),
                   [](const GridRecord& a, const GridRecord& b) { return a.time < b.time; });
}

void LoadWarnings(RunRecord& rec, const std::string& path) {
  const CsvTable t = CsvTable::Read(path, {"time", "tracker", "track", "object", "warn", "ttc", "reference_warn",
                                           "reference_ttc", "actual_collision", "actual_ttc"});
  for (std::size_t r = 0; r < t.rows(); ++r) {
    auto flag = [&](const char* column) {
      const std::string& f = t.Field(r, column);
      if (f != "0" && f != "1")
        throw InputError(path, t.Line(r), std::string("column '") + column + "': '" + f + "' is not 0 or 1");
      return f == "1";
    };
    WarningRecord w;
    w.time = t.Number(r, "time");
    w.tracker = t.Field(r, "tracker");
    w.track = t.Field(r, "track").empty() ? -1 : static_cast<int>(t.Integer(r, "track"));
    w.object = t.Field(r, "object");
    w.warn = flag("warn");
    w.ttc = t.Number(r, "ttc");
    w.reference_warn = flag("reference_warn");
    w.reference_ttc = t.Number(r, "reference_ttc");
    w.actual = flag("actual_collision");
    w.actual_ttc = t.Number(r, "actual_ttc");
    rec.warnings.push_back(std::move(w));
  }
  std::stable_sort(rec.warnings.begin(), rec.warnings.end(),
                   [](const WarningRecord& a, const WarningRecord& b) { return a.time < b.time; });
}

void LoadRunJson(RunRecord& rec, const std::string& path) {
  rec.run_json = ParseJson(io::ReadFile(path), path);
  const json& j = rec.run_json;
  if (!j.is_object()) throw InputError(path, 0, "expected a JSON object");
  try {
    if (j.contains("scenario") && j["scenario"].is_string()) rec.scenario = j["scenario"].get<std::string>();
    if (j.contains("seed") && j["seed"].is_number()) rec.seed = j["seed"].get<std::uint64_t>();
    if (j.contains("scan_period")) rec.scan_period = Num(j["scan_period"], path, "scan_period");
    if (j.contains("association") && j["association"].is_string())
      rec.association = j["association"].get<std::string>();
    if (j.contains("trackers")) {
      if (!j["trackers"].is_array()) throw InputError(path, 0, "trackers: expected an array of names");
      for (const json& t : j["trackers"]) rec.trackers.push_back(t.get<std::string>());
    }
    if (j.contains("sensors")) {
      if (!j["sensors"].is_array()) throw InputError(path, 0, "sensors: expected an array");
      for (std::size_t i = 0; i < j["sensors"].size(); ++i) {
        const json& s = j["sensors"][i];
        const std::string kp = "sensors[" + std::to_string(i) + "]";
        SensorRecord sr;
        auto get = [&](const char* key, double fallback) {
          return s.contains(key) ? Num(s[key], path, kp + "." + key) : fallback;
        };
        sr.id = static_cast<int>(get("id", static_cast<double>(i)));
        sr.vehicle_T_sensor = Pose2{get("x", 0), get("y", 0), get("yaw", 0)};
        sr.z = get("z", 0);
        sr.pitch = get("pitch", 0);
        sr.min_azimuth = get("min_azimuth", sr.min_azimuth);
        sr.max_azimuth = get("max_azimuth", sr.max_azimuth);
        sr.max_range = get("max_range", sr.max_range);
        rec.sensors.push_back(sr);
      }
    }
    if (j.contains("lanes")) {
      if (!j["lanes"].is_array()) throw InputError(path, 0, "lanes: expected an array");
      for (std::size_t i = 0; i < j["lanes"].size(); ++i) {
        const json& l = j["lanes"][i];
        const std::string kp = "lanes[" + std::to_string(i) + "]";
        if (!l.is_object() || !l.contains("from") || !l.contains("to"))
          throw InputError(path, 0, kp + ": expected {\"from\": [x, y], \"to\": [x, y], \"width\": w}");
        LaneRecord lr;
        lr.from = Point(l["from"], path, kp + ".from");
        lr.to = Point(l["to"], path, kp + ".to");
        if (l.contains("width")) lr.width = Num(l["width"], path, kp + ".width");
        rec.lanes.push_back(lr);
      }
    }
  } catch (const json::exception& e) {
    throw InputError(path, 0, std::string("wrong value type: ") + e.what());
  }
}

}  // namespace

RunRecord LoadRunRecord(const std::string& dir) {
  RunRecord rec;
  rec.dir = dir;
  if (!fs::is_directory(dir)) throw InputError(dir, 0, "not a run folder (no such directory)");
  auto file = [&](const char* name) { return (fs::path(dir) / name).string(); };
  auto exists = [&](const char* name) { return fs::exists(fs::path(dir) / name); };
  rec.scenario = fs::path(dir).lexically_normal().filename().string();
  if (rec.scenario.empty()) rec.scenario = fs::path(dir).lexically_normal().parent_path().filename().string();
  if (!exists("truth.csv")) throw InputError(file("truth.csv"), 0, "missing: not a run folder");
  if (!exists("objects.json")) throw InputError(file("objects.json"), 0, "missing: not a run folder");
  if (exists("run.json")) LoadRunJson(rec, file("run.json"));
  LoadObjects(rec, file("objects.json"));
  LoadTruth(rec, file("truth.csv"));
  if (exists("scans.csv")) LoadScans(rec, file("scans.csv"));
  if (exists("ego.csv")) {
    const CsvTable t = CsvTable::Read(file("ego.csv"), {"time", "speed", "yaw_rate"});
    for (std::size_t r = 0; r < t.rows(); ++r)
      rec.ego.push_back({t.Number(r, "time"), t.Number(r, "speed"), t.Number(r, "yaw_rate")});
  }
  if (exists("tracks.csv")) LoadTracks(rec, file("tracks.csv"));
  if (exists("shapes.csv")) LoadShapes(rec, file("shapes.csv"));
  if (exists("grids.jsonl")) LoadGrids(rec, file("grids.jsonl"));
  if (exists("warnings.csv")) LoadWarnings(rec, file("warnings.csv"));
  if (exists("metrics.json")) rec.metrics_json = ParseJson(io::ReadFile(file("metrics.json")), file("metrics.json"));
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
  if (!rec.run_json.is_object() || !rec.run_json.contains("scan_period")) {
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

double RunRecord::StartTime() const {
  double t = std::numeric_limits<double>::infinity();
  for (const auto& [id, rows] : truth)
    if (!rows.empty()) t = std::min(t, rows.front().time);
  return std::isfinite(t) ? t : 0.0;
}

double RunRecord::EndTime() const {
  double t = -std::numeric_limits<double>::infinity();
  for (const auto& [id, rows] : truth)
    if (!rows.empty()) t = std::max(t, rows.back().time);
  return std::isfinite(t) ? t : 0.0;
}

std::optional<TruthRecord> RunRecord::TruthAt(const std::string& object, double t) const {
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

std::vector<const PointRecord*> RunRecord::PointsIn(double t0, double t1) const {
  auto begin = std::upper_bound(points.begin(), points.end(), t0 + 1e-9,
                                [](double v, const PointRecord& p) { return v < p.time; });
  auto end = std::upper_bound(points.begin(), points.end(), t1 + 1e-9,
                              [](double v, const PointRecord& p) { return v < p.time; });
  std::vector<const PointRecord*> out;
  for (auto it = begin; it < end; ++it) out.push_back(&*it);
  return out;
}

std::vector<const TrackRecord*> RunRecord::TracksAt(double t, double max_age) const {
  return LatestPerTrack(tracks, t, max_age);
}

std::vector<const GridRecord*> RunRecord::GridsAt(double t, double max_age) const {
  return LatestPerTrack(grids, t, max_age);
}

std::vector<const WarningRecord*> RunRecord::WarningsAt(double t, double max_age) const {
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

std::vector<const GridRecord*> RunRecord::FinalGrids() const {
  return LatestPerTrack(grids, std::numeric_limits<double>::max() / 4, std::numeric_limits<double>::max() / 2);
}

}  // namespace shapetrack::render
