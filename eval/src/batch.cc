// Batch bookkeeping without the simulator: run records, runs.csv, summary.json, merge.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "batch_files.h"
#include "shapetrack/eval/montecarlo.h"
#include "shapetrack/eval/statistics.h"
#include "shapetrack/eval/writers.h"
#include "shapetrack/tracker/io.h"
#include "shapetrack/tracker/random.h"

namespace shapetrack::eval {
namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace internal {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw tracker::InputError(path, 0, "cannot read file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string RunFileName(int run) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "run-%06d.json", run);
  return buf;
}

}  // namespace internal

using internal::ReadFile;
using internal::RunFileName;

uint64_t MonteCarloRunSeed(uint64_t batch_seed, int index) {
  return tracker::DeriveSeed(batch_seed, "mc-run", static_cast<uint64_t>(index));
}

namespace {

const char* kSceneObject = "_scene";

bool IsTimingMetric(const std::string& name) { return name.rfind("update_ms", 0) == 0; }

json ParseJson(const std::string& text, const std::string& path) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw tracker::InputError(path, 0, std::string("invalid JSON: ") + e.what());
  }
}

template <typename T>
T Get(const json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) throw tracker::InputError(path, 0, std::string("missing key '") + key + "'");
  try {
    return j.at(key).get<T>();
  } catch (const json::exception& e) {
    throw tracker::InputError(path, 0, std::string("key '") + key + "': " + e.what());
  }
}

ordered_json SummaryToJson(const Summary& s) {
  auto num = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  ordered_json j;
  j["mean"] = num(s.mean);
  j["std"] = num(s.std);
  j["median"] = num(s.median);
  j["p5"] = num(s.p5);
  j["p95"] = num(s.p95);
  j["ci95_low"] = num(s.ci95_low);
  j["ci95_high"] = num(s.ci95_high);
  j["n"] = s.n;
  return j;
}

}  // namespace

std::string RunRecordJson(const RunRecord& r) {
  ordered_json j;
  j["run"] = r.run;
  j["seed"] = r.seed;
  j["status"] = r.status;
  j["error"] = r.error;
  ordered_json m = ordered_json::object();
  for (const auto& [tracker, objects] : r.metrics) {
    ordered_json o = ordered_json::object();
    for (const auto& [object, metrics] : objects) o[object] = MetricsToJson(metrics);
    m[tracker] = o;
  }
  j["metrics"] = m;
  return j.dump(1) + "\n";
}

RunRecord ParseRunRecord(const std::string& text, const std::string& path) {
  const json j = ParseJson(text, path);
  if (!j.is_object()) throw tracker::InputError(path, 0, "expected a JSON object");
  RunRecord r;
  r.run = Get<int>(j, "run", path);
  r.seed = Get<uint64_t>(j, "seed", path);
  r.status = Get<std::string>(j, "status", path);
  if (r.status != "ok" && r.status != "error")
    throw tracker::InputError(path, 0, "status: '" + r.status + "' is not ok or error");
  r.error = Get<std::string>(j, "error", path);
  const json& m = j.contains("metrics") ? j.at("metrics") : json::object();
  if (!m.is_object()) throw tracker::InputError(path, 0, "metrics: expected an object");
  for (auto t = m.begin(); t != m.end(); ++t) {
    if (!t->is_object())
      throw tracker::InputError(path, 0, "metrics." + t.key() + ": expected an object");
    auto& objects = r.metrics[t.key()];
    for (auto o = t->begin(); o != t->end(); ++o) {
      try {
        objects[o.key()] = MetricsFromJson(*o);
      } catch (const std::invalid_argument& e) {
        throw tracker::InputError(path, 0, "metrics." + t.key() + "." + o.key() + ": " + e.what());
      }
    }
  }
  return r;
}

RunRecord MakeRunRecord(int run, uint64_t seed, const RunResult& result) {
  RunRecord r;
  r.run = run;
  r.seed = seed;
  for (const std::string& t : result.trackers) r.metrics[t];
  for (const ObjectResult& o : result.objects) {
    MetricMap m;
    for (const auto& [name, v] : o.metrics)
      if (!IsTimingMetric(name)) m[name] = v;
    r.metrics[o.tracker][o.object] = m;
  }
  for (const auto& [t, scene] : result.scene) {
    MetricMap m;
    for (const auto& [name, v] : scene)
      if (!IsTimingMetric(name)) m[name] = v;
    r.metrics[t][kSceneObject] = m;
  }
  return r;
}

bool BatchInfo::SameBatch(const BatchInfo& o) const {
  return scenario == o.scenario && seed == o.seed && runs == o.runs && trackers == o.trackers &&
         association == o.association;
}

std::string BatchInfoJson(const BatchInfo& info) {
  ordered_json j;
  j["scenario"] = info.scenario;
  j["scenario_file"] = info.scenario_file;
  j["seed"] = info.seed;
  j["runs"] = info.runs;
  j["trackers"] = info.trackers;
  j["association"] = info.association;
  j["shard_index"] = info.shard_index;
  j["shard_count"] = info.shard_count;
  return j.dump(2) + "\n";
}

BatchInfo ParseBatchInfo(const std::string& text, const std::string& path) {
  const json j = ParseJson(text, path);
  if (!j.is_object()) throw tracker::InputError(path, 0, "expected a JSON object");
  BatchInfo b;
  b.scenario = Get<std::string>(j, "scenario", path);
  b.scenario_file = Get<std::string>(j, "scenario_file", path);
  b.seed = Get<uint64_t>(j, "seed", path);
  b.runs = Get<int>(j, "runs", path);
  b.trackers = Get<std::vector<std::string>>(j, "trackers", path);
  b.association = Get<std::string>(j, "association", path);
  b.shard_index = Get<int>(j, "shard_index", path);
  b.shard_count = Get<int>(j, "shard_count", path);
  return b;
}

std::string RunsCsv(const std::vector<RunRecord>& records) {
  std::set<std::string> names;
  for (const RunRecord& r : records)
    for (const auto& [t, objects] : r.metrics)
      for (const auto& [o, m] : objects)
        for (const auto& [name, v] : m) names.insert(name);
  std::string out = "run,seed,tracker,object,status,error";
  for (const std::string& n : names) out += "," + n;
  out += "\n";
  auto row = [&](const RunRecord& r, const std::string& t, const std::string& o, const MetricMap* m) {
    out += std::to_string(r.run) + "," + std::to_string(r.seed) + "," + tracker::CsvEscape(t) + "," +
           tracker::CsvEscape(o) + "," + r.status + "," + tracker::CsvEscape(r.error);
    for (const std::string& n : names) {
      out += ",";
      if (m && m->count(n)) out += tracker::FormatFixed(m->at(n), 6);
    }
    out += "\n";
  };
  for (const RunRecord& r : records) {
    if (r.metrics.empty()) row(r, "", "", nullptr);
    for (const auto& [t, objects] : r.metrics) {
      if (objects.empty()) row(r, t, "", nullptr);
      for (const auto& [o, m] : objects) row(r, t, o, &m);
    }
  }
  return out;
}

std::string SummaryJson(const BatchInfo& info, const std::vector<RunRecord>& records) {
  int ok = 0, failed = 0;
  for (const RunRecord& r : records) (r.status == "ok" ? ok : failed)++;
  ordered_json j;
  j["scenario"] = info.scenario;
  j["runs"] = info.runs;
  j["completed"] = ok;
  j["failed"] = failed;
  j["seed"] = info.seed;
  j["association"] = info.association;
  ordered_json trackers = ordered_json::object();
  ordered_json by_object = ordered_json::object();
  for (const std::string& t : info.trackers) {
    std::map<std::string, std::vector<double>> pooled;
    std::map<std::string, std::map<std::string, std::vector<double>>> per_object;
    for (const RunRecord& r : records) {
      if (r.status != "ok" || !r.metrics.count(t)) continue;
      for (const auto& [o, m] : r.metrics.at(t))
        for (const auto& [name, v] : m) {
          pooled[name].push_back(v);
          per_object[o][name].push_back(v);
        }
    }
    ordered_json jt = ordered_json::object();
    for (const auto& [name, v] : pooled) jt[name] = SummaryToJson(Summarize(v));
    trackers[t] = jt;
    ordered_json jo = ordered_json::object();
    for (const auto& [o, metrics] : per_object) {
      ordered_json jm = ordered_json::object();
      for (const auto& [name, v] : metrics) jm[name] = SummaryToJson(Summarize(v));
      jo[o] = jm;
    }
    by_object[t] = jo;
  }
  j["trackers"] = trackers;
  // Paired differences a - b over the same (run, object), for every pair in tracker order.
  ordered_json paired = ordered_json::object();
  for (std::size_t a = 0; a < info.trackers.size(); ++a)
    for (std::size_t b = a + 1; b < info.trackers.size(); ++b) {
      const std::string& ta = info.trackers[a];
      const std::string& tb = info.trackers[b];
      std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> values;
      for (const RunRecord& r : records) {
        if (r.status != "ok" || !r.metrics.count(ta) || !r.metrics.count(tb)) continue;
        const auto& ma = r.metrics.at(ta);
        const auto& mb = r.metrics.at(tb);
        for (const auto& [o, m] : ma) {
          if (!mb.count(o)) continue;
          for (const auto& [name, v] : m)
            if (mb.at(o).count(name)) {
              values[name].first.push_back(v);
              values[name].second.push_back(mb.at(o).at(name));
            }
        }
      }
      ordered_json jp = ordered_json::object();
      for (const auto& [name, ab] : values)
        jp[name] = SummaryToJson(Summarize(PairedDifferences(ab.first, ab.second)));
      paired[ta + "-" + tb] = jp;
    }
  j["paired"] = paired;
  j["objects"] = by_object;
  return j.dump(2) + "\n";
}

std::vector<RunRecord> ReadRunRecords(const std::string& dir) {
  std::vector<RunRecord> records;
  const fs::path runs = fs::path(dir) / "runs";
  if (!fs::is_directory(runs)) return records;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(runs)) {
    const std::string name = e.path().filename().string();
    // run-NNNNNN.json exactly; temporaries of an interrupted write are ignored.
    if (name.size() == 15 && name.rfind("run-", 0) == 0 && name.substr(10) == ".json")
      files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    RunRecord r = ParseRunRecord(ReadFile(f), f);
    if (fs::path(f).filename().string() != RunFileName(r.run))
      throw tracker::InputError(f, 0, "holds run " + std::to_string(r.run));
    records.push_back(std::move(r));
  }
  return records;
}

void WriteBatchOutputs(const std::string& dir, const BatchInfo& info,
                       const std::vector<RunRecord>& records) {
  tracker::WriteFileAtomic(dir + "/runs.csv", RunsCsv(records));
  tracker::WriteFileAtomic(dir + "/summary.json", SummaryJson(info, records));
}

void MergeMonteCarlo(const std::vector<std::string>& dirs, const std::string& out_dir,
                     bool allow_partial) {
  if (dirs.empty()) throw tracker::InputError("mc-merge", 0, "no shard folders given");
  std::optional<BatchInfo> info;
  std::map<int, std::string> texts;  // run -> canonical JSON
  std::map<int, RunRecord> records;
  for (const std::string& d : dirs) {
    const std::string path = d + "/mc.json";
    if (!fs::exists(path))
      throw tracker::InputError(path, 0, "not a Monte-Carlo folder (no mc.json)");
    const BatchInfo b = ParseBatchInfo(ReadFile(path), path);
    if (info && !info->SameBatch(b))
      throw tracker::InputError(path, 0, "not a shard of the same batch as " + dirs.front());
    if (!info) info = b;
    for (RunRecord& r : ReadRunRecords(d)) {
      const std::string text = RunRecordJson(r);
      if (texts.count(r.run) && texts.at(r.run) != text)
        throw tracker::InputError(d + "/runs/" + RunFileName(r.run), 0,
                                  "differs from the same run in another folder");
      texts[r.run] = text;
      records[r.run] = std::move(r);
    }
  }
  std::vector<int> missing;
  for (int i = 0; i < info->runs; ++i)
    if (!records.count(i)) missing.push_back(i);
  if (!missing.empty() && !allow_partial) {
    std::string list;
    for (std::size_t k = 0; k < missing.size() && k < 10; ++k)
      list += (k ? ", " : "") + std::to_string(missing[k]);
    if (missing.size() > 10) list += ", ...";
    throw tracker::InputError("mc-merge", 0,
                              std::to_string(missing.size()) + " of " + std::to_string(info->runs) +
                                  " runs missing (" + list + "); pass --partial to merge anyway");
  }
  fs::create_directories(fs::path(out_dir) / "runs");
  for (const auto& [run, text] : texts)
    tracker::WriteFileAtomic(out_dir + "/runs/" + RunFileName(run), text);
  BatchInfo merged = *info;
  merged.shard_index = 0;
  merged.shard_count = 1;
  tracker::WriteFileAtomic(out_dir + "/mc.json", BatchInfoJson(merged));
  std::vector<RunRecord> sorted;
  for (auto& [run, r] : records) sorted.push_back(std::move(r));
  WriteBatchOutputs(out_dir, merged, sorted);
}

}  // namespace shapetrack::eval
