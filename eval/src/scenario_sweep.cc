// Scenario sweeps: a batch per point of a parameter grid (scenario_sweep.h).
#include "shapetrack/eval/scenario_sweep.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "shapetrack/config/yaml_reader.h"
#include "shapetrack/eval/folder_kind.h"
#include "shapetrack/io/files.h"
#include "shapetrack/tracker/core/validation.h"

namespace shapetrack::eval {
namespace fs = std::filesystem;
using nlohmann::ordered_json;

std::vector<std::vector<std::size_t>> SweepSpec::Groups() const {
  std::vector<std::vector<std::size_t>> groups;
  std::map<int, std::size_t> of_group;  // group id -> index in groups
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const int g = zip ? 0 : axes[i].group;
    if (g < 0) {
      groups.push_back({i});
      continue;
    }
    const auto [it, fresh] = of_group.emplace(g, groups.size());
    if (fresh) groups.emplace_back();
    groups[it->second].push_back(i);
  }
  return groups;
}

std::string SweepSpec::Validate() const {
  tracker::OptionErrors e;
  e.Check(!axes.empty(), "sweep", "no parameter to sweep (give --sweep KEY=v1,v2,...)");
  std::set<std::string> keys;
  for (const SweepAxis& a : axes) {
    e.Check(!a.key.empty(), "sweep", "an empty key");
    e.Check(!a.values.empty(), a.key, "no values");
    e.Check(keys.insert(a.key).second, a.key, "swept twice");
  }
  std::size_t points = axes.empty() ? 0 : 1;
  for (const std::vector<std::size_t>& g : Groups()) {
    const SweepAxis& head = axes[g.front()];
    for (std::size_t i : g)
      e.Check(axes[i].values.size() == head.values.size(), axes[i].key,
              "keys swept together (zipped) need the same number of values (" +
                  std::to_string(axes[i].values.size()) + " here, " + std::to_string(head.values.size()) + " for " +
                  head.key + ")");
    points = std::min<std::size_t>(points * std::max<std::size_t>(head.values.size(), 1), kMaxSweepPoints + 1);
  }
  e.Check(points <= static_cast<std::size_t>(kMaxSweepPoints), "sweep",
          "more than " + std::to_string(kMaxSweepPoints) + " points");
  return e.Join();
}

std::string SweepPoint::Folder() const {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "points/p%03d", index);
  return buf;
}

std::string SweepPoint::Label() const {
  std::string out;
  for (const sim::ScenarioOverride& v : values) out += (out.empty() ? "" : ", ") + v.key_path + "=" + v.value;
  return out;
}

std::vector<SweepPoint> SweepPoints(const SweepSpec& spec) {
  std::vector<SweepPoint> out;
  const std::vector<std::vector<std::size_t>> groups = spec.Groups();
  if (groups.empty()) return out;
  std::vector<std::size_t> at(groups.size(), 0);  // an odometer over the groups, the last fastest
  auto steps = [&](std::size_t g) { return spec.axes[groups[g].front()].values.size(); };
  for (std::size_t g = 0; g < groups.size(); ++g)
    if (steps(g) == 0) return out;
  for (;;) {
    SweepPoint p;
    p.index = static_cast<int>(out.size());
    std::vector<sim::ScenarioOverride> values(spec.axes.size());
    for (std::size_t g = 0; g < groups.size(); ++g)
      for (std::size_t i : groups[g])
        values[i] = {spec.axes[i].key, at[g] < spec.axes[i].values.size() ? spec.axes[i].values[at[g]] : ""};
    p.values = values;  // in axis order, whatever the grouping
    out.push_back(p);
    std::size_t g = groups.size();
    while (g > 0 && ++at[g - 1] == steps(g - 1)) at[--g] = 0;
    if (g == 0) return out;
  }
}

SweepAxis ParseSweepArgument(const std::string& argument) {
  const std::size_t eq = argument.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == argument.size())
    throw std::invalid_argument("'" + argument + "': expected KEY=v1,v2,... (e.g. objects[0].motion.start.speed=5,10,15)");
  SweepAxis a;
  a.key = argument.substr(0, eq);
  std::string value;
  int depth = 0;
  for (std::size_t i = eq + 1; i <= argument.size(); ++i) {
    const char c = i < argument.size() ? argument[i] : ',';
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') --depth;
    if (depth < 0 || (i == argument.size() && depth != 0))  // found by fuzz_sweep_file: values were lost
      throw std::invalid_argument("'" + argument + "': unbalanced brackets in the values (expected KEY=v1,v2,...)");
    if (c == ',' && depth == 0) {
      const auto b = value.find_first_not_of(' '), e = value.find_last_not_of(' ');
      if (b == std::string::npos)
        throw std::invalid_argument("'" + argument + "': an empty value (expected KEY=v1,v2,...)");
      a.values.push_back(value.substr(b, e - b + 1));
      value.clear();
      continue;
    }
    value += c;
  }
  return a;
}

namespace {

std::string YamlValueText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter out;
  out << YAML::Flow << n;
  return out.c_str();
}

}  // namespace

SweepFile LoadSweepFile(const std::string& path) {
  std::string text;
  std::vector<config::Diagnostic> errors;
  auto fail = [&]() {
    std::string msg;
    for (const config::Diagnostic& d : errors) msg += (msg.empty() ? "" : "\n") + d.ToString();
    throw io::InputError(path, 0, "not a valid sweep file:\n" + msg);
  };
  if (auto d = config::ReadYamlText(path, 1u << 20, "1 MiB", &text)) {
    errors.push_back(*d);
    fail();
  }
  const config::ParsedYaml parsed = config::ParseYaml(text, path);
  if (parsed.error) {
    errors.push_back(*parsed.error);
    fail();
  }
  if (!parsed.root.IsMap()) {
    errors.push_back(config::At(path, parsed.root.Mark(), "(top level)", "a sweep file is a mapping (scenario, mode, parameters)"));
    fail();
  }
  SweepFile f;
  bool have_scenario = false, have_parameters = false;
  for (const config::YamlEntry& e : config::UniqueEntries(parsed.root, "", path, &errors)) {
    const YAML::Node& v = e.value;
    auto err = [&](const YAML::Node& at, const std::string& key, const std::string& msg) {
      errors.push_back(config::At(path, at.Mark(), key, msg));
    };
    if (e.key == "scenario") {
      if (!v.IsScalar() || v.Scalar().empty()) { err(v, "scenario", "expected the scenario file's path"); continue; }
      const fs::path p(v.Scalar());
      f.scenario = p.is_absolute() ? p.string() : (fs::path(path).parent_path() / p).lexically_normal().string();
      have_scenario = true;
    } else if (e.key == "mode") {
      if (!v.IsScalar() || (v.Scalar() != "grid" && v.Scalar() != "zip")) { err(v, "mode", "expected grid or zip"); continue; }
      f.spec.zip = v.Scalar() == "zip";
    } else if (e.key == "runs" || e.key == "seed") {
      long long n = -1;
      try { n = v.IsScalar() ? std::stoll(v.Scalar()) : -1; } catch (const std::exception&) { n = -1; }
      if (n < (e.key == "runs" ? 1 : 0) || (v.IsScalar() && std::to_string(n) != v.Scalar())) {
        err(v, e.key, e.key == "runs" ? "expected a whole number >= 1" : "expected a whole number >= 0");
        continue;
      }
      if (e.key == "runs") f.runs = static_cast<int>(std::min<long long>(n, 1000000));
      else f.seed = static_cast<uint64_t>(n);
    } else if (e.key == "preset") {
      if (!v.IsScalar()) { err(v, "preset", "expected a preset name"); continue; }
      f.preset = v.Scalar();
    } else if (e.key == "set") {
      if (!v.IsSequence()) { err(v, "set", "expected a list of tracker options key.path=value"); continue; }
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].IsScalar() || v[i].Scalar().find('=') == std::string::npos)
          err(v[i], "set[" + std::to_string(i) + "]", "expected key.path=value (as --set takes it)");
        else
          f.sets.push_back(v[i].Scalar());
      }
    } else if (e.key == "trackers") {
      if (!v.IsSequence() || v.size() == 0) { err(v, "trackers", "expected a list of tracker names"); continue; }
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].IsScalar()) err(v[i], "trackers[" + std::to_string(i) + "]", "expected a tracker name");
        else f.trackers.push_back(v[i].Scalar());
      }
    } else if (e.key == "parameters") {
      have_parameters = true;
      if (!v.IsSequence() || v.size() == 0) { err(v, "parameters", "expected a list of {key, values}"); continue; }
      for (std::size_t i = 0; i < v.size(); ++i) {
        const std::string at = "parameters[" + std::to_string(i) + "]";
        if (!v[i].IsMap()) { err(v[i], at, "expected {key: KEY, values: [v1, v2, ...]}"); continue; }
        // {key: K, values: [v1, ...]}, or {keys: [K1, K2], values: [[v1, w1], ...]}: keys that move together.
        std::vector<std::string> keys;
        YAML::Node values_node;
        bool has_key = false, has_values = false, grouped = false;
        for (const config::YamlEntry& pe : config::UniqueEntries(v[i], at, path, &errors)) {
          if (pe.key == "key" || pe.key == "keys") {
            if (has_key) { err(pe.key_node, at + "." + pe.key, "give key or keys, not both"); continue; }
            grouped = pe.key == "keys";
            if (!grouped) {
              if (!pe.value.IsScalar() || pe.value.Scalar().empty()) { err(pe.value, at + ".key", "expected a key path"); continue; }
              keys.push_back(pe.value.Scalar());
            } else {
              if (!pe.value.IsSequence() || pe.value.size() < 2) { err(pe.value, at + ".keys", "expected a list of at least two key paths"); continue; }
              for (std::size_t k = 0; k < pe.value.size(); ++k) {
                if (!pe.value[k].IsScalar() || pe.value[k].Scalar().empty()) err(pe.value[k], at + ".keys[" + std::to_string(k) + "]", "expected a key path");
                else keys.push_back(pe.value[k].Scalar());
              }
              if (keys.size() != pe.value.size()) continue;
            }
            has_key = true;
          } else if (pe.key == "values") {
            if (!pe.value.IsSequence() || pe.value.size() == 0) { err(pe.value, at + ".values", "expected a non-empty list"); continue; }
            values_node = pe.value;
            has_values = true;
          } else {
            err(pe.key_node, at + "." + pe.key, "unknown key (expected key or keys, and values)");
          }
        }
        if (!has_key) err(v[i], at + ".key", "missing");
        if (!has_values) err(v[i], at + ".values", "missing");
        if (!has_key || !has_values) continue;
        std::vector<SweepAxis> axes(keys.size());
        bool ok = true;
        for (std::size_t k = 0; k < keys.size(); ++k) {
          axes[k].key = keys[k];
          axes[k].group = grouped ? static_cast<int>(i) : -1;
        }
        for (std::size_t n = 0; n < values_node.size(); ++n) {
          const YAML::Node item = values_node[n];
          if (!grouped) {
            axes[0].values.push_back(YamlValueText(item));
            continue;
          }
          if (!item.IsSequence() || item.size() != keys.size()) {
            err(item, at + ".values[" + std::to_string(n) + "]",
                "expected a list of " + std::to_string(keys.size()) + " values, one per key");
            ok = false;
            continue;
          }
          for (std::size_t k = 0; k < keys.size(); ++k) axes[k].values.push_back(YamlValueText(item[k]));
        }
        if (ok) f.spec.axes.insert(f.spec.axes.end(), axes.begin(), axes.end());
      }
    } else {
      errors.push_back(config::At(path, e.key_node.Mark(), e.key,
                                  "unknown key (expected scenario, mode, parameters, runs, seed, trackers, preset, set)"));
    }
  }
  if (!have_scenario) errors.push_back(config::At(path, parsed.root.Mark(), "scenario", "missing"));
  if (!have_parameters) errors.push_back(config::At(path, parsed.root.Mark(), "parameters", "missing"));
  if (errors.empty())
    if (const std::string e = f.spec.Validate(); !e.empty())
      errors.push_back(config::At(path, parsed.root.Mark(), "parameters", e));
  if (!errors.empty()) fail();
  return f;
}

namespace {

constexpr const char* kSweepJson = "sweep.json";

// The identity of a sweep: what its points are. The batch settings are each point's mc.json.
ordered_json SweepIdentity(const std::string& scenario_sha, const SweepSpec& spec, int shard_index, int shard_count) {
  ordered_json j;
  j["scenario_sha256"] = scenario_sha;
  j["mode"] = spec.zip ? "zip" : "grid";
  ordered_json params = ordered_json::array();
  // The group of each key: the index of its group in SweepSpec::Groups() (keys of one group move together).
  const std::vector<std::vector<std::size_t>> groups = spec.Groups();
  std::vector<int> group_of(spec.axes.size(), 0);
  for (std::size_t g = 0; g < groups.size(); ++g)
    for (std::size_t i : groups[g]) group_of[i] = static_cast<int>(g);
  for (std::size_t i = 0; i < spec.axes.size(); ++i)
    params.push_back({{"key", spec.axes[i].key}, {"values", spec.axes[i].values}, {"group", group_of[i]}});
  j["parameters"] = params;
  j["shard"] = std::to_string(shard_index) + "/" + std::to_string(shard_count);
  return j;
}

std::string SweepJson(const std::string& scenario_name, const std::string& scenario_file, const ordered_json& identity,
                      const std::vector<SweepPoint>& points, const MonteCarloOptions& mc) {
  ordered_json j;
  j["kind"] = "shapetrack sweep";
  j["scenario"] = scenario_name;
  j["scenario_file"] = scenario_file;
  for (auto it = identity.begin(); it != identity.end(); ++it) j[it.key()] = it.value();
  j["runs"] = mc.runs;
  j["seed"] = mc.seed;
  j["trackers"] = mc.run.trackers;
  ordered_json pts = ordered_json::array();
  for (const SweepPoint& p : points) {
    ordered_json values = ordered_json::object();
    for (const sim::ScenarioOverride& v : p.values) values[v.key_path] = v.value;
    pts.push_back({{"index", p.index}, {"folder", p.Folder()}, {"values", values}});
  }
  j["points"] = pts;
  return j.dump(2) + "\n";
}

ordered_json ReadSweepJson(const std::string& dir) {
  const std::string path = (fs::path(dir) / kSweepJson).string();
  try {
    return ordered_json::parse(io::ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw io::InputError(path, 0, std::string("not a sweep record: ") + e.what());
  }
}

ordered_json IdentityOf(const ordered_json& sweep, const std::string& path) {
  ordered_json id;
  for (const char* k : {"scenario_sha256", "mode", "parameters", "shard"}) {
    if (!sweep.contains(k)) throw io::InputError(path, 0, std::string("not a sweep record: no '") + k + "'");
    id[k] = sweep[k];
  }
  return id;
}

std::string DescribeIdentityDifference(const ordered_json& a, const ordered_json& b) {
  std::string out;
  for (auto it = a.begin(); it != a.end(); ++it)
    if (!b.contains(it.key()) || b[it.key()] != it.value()) {
      std::string va = it.value().dump(), vb = b.contains(it.key()) ? b[it.key()].dump() : "absent";
      if (it.key() == "scenario_sha256") va = va.substr(0, 13) + "...\"", vb = vb.substr(0, 13) + "...\" (the scenario file was edited)";
      out += (out.empty() ? "" : "; ") + it.key() + ": " + va + " in the folder, " + vb + " in this command";
    }
  return out;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string CsvNumber(const ordered_json& v) {
  if (!v.is_number()) return "";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.9g", v.get<double>());
  return buf;
}

}  // namespace

bool IsSweepFolder(const std::string& dir) {
  std::error_code ec;
  return fs::exists(fs::path(dir) / kSweepJson, ec);
}

std::vector<std::string> SweepPointFolders(const std::string& dir) {
  std::vector<std::string> out;
  const ordered_json sweep = ReadSweepJson(dir);
  try {
    for (const auto& p : sweep.at("points")) out.push_back(p.at("folder").get<std::string>());
  } catch (const nlohmann::json::exception& e) {
    throw io::InputError((fs::path(dir) / kSweepJson).string(), 0, std::string("not a sweep record: ") + e.what());
  }
  return out;
}

void WriteSweepCsv(const std::string& dir) {
  const ordered_json sweep = ReadSweepJson(dir);
  std::vector<std::string> keys;
  for (const auto& p : sweep.at("parameters")) keys.push_back(p.at("key").get<std::string>());
  std::string csv = "point";
  for (const std::string& k : keys) csv += "," + CsvField(k);
  csv += ",tracker,object,metric,mean,ci95_low,ci95_high,n\n";
  for (const auto& p : sweep.at("points")) {
    const fs::path summary = fs::path(dir) / p.at("folder").get<std::string>() / "summary.json";
    std::error_code ec;
    if (!fs::exists(summary, ec)) continue;  // not run yet (a shard, or an interrupted sweep)
    ordered_json s;
    try {
      s = ordered_json::parse(io::ReadFile(summary.string()));
    } catch (const nlohmann::json::exception& e) {
      throw io::InputError(summary.string(), 0, std::string("not a summary: ") + e.what());
    }
    std::string prefix = std::to_string(p.at("index").get<int>());
    for (const std::string& k : keys) prefix += "," + CsvField(p.at("values").value(k, ""));
    // Per tracker and object (summary.json "objects"), then the paired differences a-b
    // ("paired_objects", tracker column "a-b"): both one value per run.
    for (const char* section : {"objects", "paired_objects"}) {
      if (!s.contains(section)) continue;
      for (auto t = s[section].begin(); t != s[section].end(); ++t)
        for (auto o = t->begin(); o != t->end(); ++o)
          for (auto m = o->begin(); m != o->end(); ++m)
            csv += prefix + "," + CsvField(t.key()) + "," + CsvField(o.key()) + "," + CsvField(m.key()) + "," +
                   CsvNumber(m->value("mean", ordered_json())) + "," + CsvNumber(m->value("ci95_low", ordered_json())) +
                   "," + CsvNumber(m->value("ci95_high", ordered_json())) + "," +
                   std::to_string(m->value("n", 0)) + "\n";
    }
  }
  io::WriteFileAtomic((fs::path(dir) / "sweep.csv").string(), csv);
}

SweepSummary RunSweep(const SweepOptions& options, RunFunction run_fn,
                      const std::function<void(const SweepPoint&, int count)>& on_point) {
  tracker::ThrowIfInvalid("sweep", options.spec.Validate());
  tracker::ThrowIfInvalid("mc options", options.mc.Validate());
  const std::string& base = options.mc.run.scenario_path;
  const sim::ScenarioSpec base_spec = LoadScenarioOrThrow(base);
  const std::string base_text = io::ReadFile(base);
  const std::vector<SweepPoint> points = SweepPoints(options.spec);

  // Every point's scenario, checked before anything is written.
  std::vector<std::string> texts;
  std::string problems;
  for (const SweepPoint& p : points) {
    const sim::OverrideResult r = sim::OverrideScenarioText(base_text, p.values);
    if (!r.error.empty()) {
      problems += (problems.empty() ? "" : "\n") + std::string("sweep point ") + std::to_string(p.index) + " (" +
                  p.Label() + "): " + r.error;
      texts.emplace_back();
      continue;
    }
    std::string text = "# Sweep point " + std::to_string(p.index) + ": " + base + " with " + p.Label() + "\n" + r.yaml;
    if (!YAML::Load(r.yaml)["name"]) text += "name: " + base_spec.name + "\n";  // the base's name, not the file's
    const sim::LoadResult loaded = sim::LoadScenarioString(text, base + " with " + p.Label());
    for (const config::Diagnostic& d : loaded.errors)
      problems += (problems.empty() ? "" : "\n") + std::string("sweep point ") + std::to_string(p.index) + " (" +
                  p.Label() + "): " + d.key_path + ": " + d.message;
    texts.push_back(text);
  }
  if (!problems.empty()) throw io::InputError(base, 0, "the sweep makes scenarios that are not valid:\n" + problems);

  const std::string& dir = options.mc.out_dir;
  const ordered_json identity = SweepIdentity(Sha256Hex(base_text), options.spec, options.mc.shard_index,
                                              options.mc.shard_count);
  fs::create_directories(dir);
  const std::string sweep_path = (fs::path(dir) / kSweepJson).string();
  if (IsSweepFolder(dir)) {
    const ordered_json old = IdentityOf(ReadSweepJson(dir), sweep_path);
    if (old != identity)
      throw io::InputError(sweep_path, 0,
                           "the folder holds a different sweep: " + DescribeIdentityDifference(old, identity) +
                               "; use a new --out folder, or the folder's own settings to resume it");
  }
  io::WriteFileAtomic(sweep_path, SweepJson(base_spec.name, base, identity, points, options.mc));

  SweepSummary summary;
  summary.points = static_cast<int>(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SweepPoint& p = points[i];
    if (on_point) on_point(p, summary.points);
    const fs::path folder = fs::path(dir) / p.Folder();
    fs::create_directories(folder);
    const std::string scenario_file = (folder / "scenario.yaml").string();
    std::error_code ec;
    if (!fs::exists(scenario_file, ec) || io::ReadFile(scenario_file) != texts[i])
      io::WriteFileAtomic(scenario_file, texts[i]);  // the point's batch identity hashes these bytes
    TakeFolderKind(folder.string(), "mc", "mc --sweep");
    MonteCarloOptions mc = options.mc;
    mc.run.scenario_path = scenario_file;
    mc.out_dir = folder.string();
    const MonteCarloSummary s = RunMonteCarlo(mc, run_fn);
    summary.total.planned += s.planned;
    summary.total.skipped += s.skipped;
    summary.total.ran += s.ran;
    summary.total.failed += s.failed;
    summary.total.wall_seconds += s.wall_seconds;
  }
  WriteSweepCsv(dir);
  return summary;
}

void MergeSweep(const std::vector<std::string>& dirs, const std::string& out_dir, bool allow_partial) {
  if (dirs.empty()) throw std::invalid_argument("mc-merge: no sweep folders");
  const ordered_json first = ReadSweepJson(dirs.front());
  const std::string first_path = (fs::path(dirs.front()) / kSweepJson).string();
  ordered_json first_id = IdentityOf(first, first_path);
  first_id.erase("shard");
  for (const std::string& d : dirs) {
    const std::string path = (fs::path(d) / kSweepJson).string();
    if (!IsSweepFolder(d)) throw io::InputError(d, 0, "not a sweep folder (no sweep.json), but " + dirs.front() + " is");
    ordered_json id = IdentityOf(ReadSweepJson(d), path);
    id.erase("shard");
    if (id != first_id)
      throw io::InputError(path, 0, "not a shard of the same sweep as " + dirs.front() + ": " +
                                        DescribeIdentityDifference(first_id, id));
  }
  fs::create_directories(out_dir);
  for (const auto& p : first.at("points")) {
    const std::string folder = p.at("folder").get<std::string>();
    std::vector<std::string> shards;
    for (const std::string& d : dirs) shards.push_back((fs::path(d) / folder).string());
    const fs::path out = fs::path(out_dir) / folder;
    fs::create_directories(out);
    io::WriteFileAtomic((out / "scenario.yaml").string(), io::ReadFile(shards.front() + "/scenario.yaml"));
    TakeFolderKind(out.string(), "mc", "mc-merge");
    MergeMonteCarlo(shards, out.string(), allow_partial);
  }
  ordered_json merged = first;
  merged["shard"] = "0/1";
  io::WriteFileAtomic((fs::path(out_dir) / kSweepJson).string(), merged.dump(2) + "\n");
  WriteSweepCsv(out_dir);
}

}  // namespace shapetrack::eval
