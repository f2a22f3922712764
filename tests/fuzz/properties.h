// Properties the fuzz targets check on every input, shared with the unit test that replays the
// checked-in corpora (tests/reliability/test_fuzz_corpus.cc), so a fuzz finding turned into a
// corpus file is a regression test in every build, not only in the clang fuzz build.
//
// Each function returns "" if the input is handled correctly, else what went wrong. A crash,
// an abort (Box2D assert) or a sanitizer report is of course a failure too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "shapetrack/sim/scenario.h"
#include "shapetrack/sim/simulation.h"
#include "shapetrack/io/csv.h"

namespace shapetrack::fuzz {

// Beams per scan period over all sensors and layers: the cost of one Simulation::Step().
inline double BeamsPerScan(const sim::ScenarioSpec& spec) {
  double beams = 0.0;
  for (const auto& s : spec.sensors) {
    for (const auto& l : s.layers) beams += (l.max_azimuth - l.min_azimuth) / s.angular_step;
    beams += s.clutter_rate;
  }
  return beams;
}

/// The YAML scenario loader (sim::LoadScenarioString):
///  - a scenario comes back iff there are no errors; every error names the file, has a
///    non-negative location and a non-empty message;
///  - a valid scenario round-trips: ResolvedYaml(spec) loads again without errors and resolves
///    to the same text (scenario.h's contract);
///  - nothing the loader accepts trips Box2D: the world is built and, when the sensors are
///    small enough to keep the fuzzer fast, one scan period is simulated.
inline std::string CheckScenarioText(const std::string& text) {
  const sim::LoadResult r = sim::LoadScenarioString(text, "fuzz.yaml");
  auto with_errors = [](std::string what, const sim::LoadResult& res) {
    for (const auto& d : res.errors) what += "\n  " + d.ToString();
    return what;
  };
  if (r.scenario.has_value() != r.errors.empty()) return with_errors("scenario set iff no errors: violated", r);
  for (const auto& d : r.errors) {
    if (d.file != "fuzz.yaml" || d.message.empty()) return with_errors("error without file or message", r);
    if (d.line < 0 || d.column < 0) return with_errors("negative line/column", r);
  }
  for (const auto& d : r.warnings) {
    if (d.file != "fuzz.yaml" || d.message.empty()) return "warning without file or message: " + d.ToString();
  }
  if (!r.scenario) return "";

  const std::string resolved = sim::ResolvedYaml(*r.scenario);
  const sim::LoadResult again = sim::LoadScenarioString(resolved, "resolved.yaml");
  if (!again.scenario)
    return with_errors("resolved YAML of a valid scenario does not load:\n" + resolved, again);
  if (sim::ResolvedYaml(*again.scenario) != resolved) return "resolved YAML is not a fixed point";

  try {
    sim::Simulation simulation(*r.scenario, 1);
    if (BeamsPerScan(*r.scenario) < 20000.0 && !simulation.Done()) simulation.Step();
  } catch (const std::exception& e) {
    return std::string("a validated scenario fails to simulate: ") + e.what();
  }
  return "";
}

/// The recorded-scans CSV reader behind `shapetrack track` (io::CsvTable with the
/// scans.csv / ego.csv columns of docs/outputs.md). The first byte picks the file kind (even:
/// scans.csv, odd: ego.csv), the rest is the text. Every rejection must be a
/// io::InputError starting "FILE:" (with the row's line for a bad field); a field that
/// parses reads back the same.
inline std::string CheckCsvBytes(const uint8_t* data, std::size_t size) {
  if (size == 0) return "";
  const bool ego = (data[0] & 1) != 0;
  const std::string name = ego ? "ego.csv" : "scans.csv";
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  static const std::vector<std::string> kScan = {"time", "sensor", "layer", "azimuth", "range", "x", "y"};
  static const std::vector<std::string> kEgo = {"time", "speed", "yaw_rate"};
  const auto& columns = ego ? kEgo : kScan;
  auto bad_message = [&](const std::string& msg) {
    return msg.rfind(name + ":", 0) != 0 || msg.size() <= name.size() + 2;
  };
  io::CsvTable table;
  try {
    table = io::CsvTable::Parse(text, name, columns);
  } catch (const io::InputError& e) {
    return bad_message(e.what()) ? std::string("badly located error: ") + e.what() : "";
  }
  for (const auto& c : columns)
    if (!table.HasColumn(c)) return "required column '" + c + "' missing after a successful parse";
  for (std::size_t row = 0; row < table.rows(); ++row) {
    if (table.Line(row) == 0 || (row > 0 && table.Line(row) <= table.Line(row - 1)))
      return "row line numbers not increasing at row " + std::to_string(row);
    for (const auto& c : columns) {
      const bool integer = !ego && (c == "sensor" || c == "layer");
      try {
        if (integer) {
          if (table.Integer(row, c) != table.Integer(row, c)) return "integer reads back differently";
        } else {
          const double a = table.Number(row, c), b = table.Number(row, c);
          if (!(a == b) && !(a != a && b != b)) return "number reads back differently";
        }
      } catch (const io::InputError& e) {
        const std::string loc = name + ":" + std::to_string(table.Line(row)) + ":";
        if (std::string(e.what()).rfind(loc, 0) != 0) return std::string("field error without its line: ") + e.what();
      }
    }
  }
  return "";
}

}  // namespace shapetrack::fuzz

#if __has_include("shapetrack/eval/recorded.h")
#include <cmath>
#include <cstdio>
#include <unistd.h>

#include "shapetrack/eval/recorded.h"

namespace shapetrack::fuzz {

/// eval::ReadRecordedLog, the reader `shapetrack track` uses, on a scans.csv and an ego.csv
/// written to temporary files: the input is "SCANS\x1eEGO" (no \x1e: the whole input is
/// scans.csv with a fixed valid ego.csv). Either a log comes back — sweeps in increasing time,
/// every point with a finite time, inside its sweep and counted — or a io::InputError whose message
/// starts with one of the two file names. Anything else (another exception, a crash) fails.
inline std::string CheckRecordedLogBytes(const uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t sep = input.find('\x1e');
  const std::string scans = input.substr(0, sep);
  const std::string ego = sep == std::string::npos ? "time,speed,yaw_rate\n0.04,5,0\n0.08,5,0.01\n0.12,5,0\n"
                                                   : input.substr(sep + 1);
  const std::string stem = "/tmp/shapetrack-fuzz-" + std::to_string(::getpid());
  const std::string scans_path = stem + "-scans.csv", ego_path = stem + "-ego.csv";
  for (const auto& [path, text] : {std::pair{scans_path, scans}, std::pair{ego_path, ego}}) {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return "";  // cannot test without a scratch file; not the reader's fault
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  std::string problem;
  try {
    const eval::RecordedLog log = eval::ReadRecordedLog(scans_path, ego_path);
    int points = 0;
    double last_end = -INFINITY;
    for (const auto& sweep : log.sweeps) {
      if (!(sweep.end_time > sweep.start_time) || sweep.start_time < last_end - 1e-9) problem = "sweeps not in time order";
      last_end = sweep.end_time;
      for (const auto& scan : sweep.scans)
        for (const auto& p : scan.points) {
          ++points;
          // Non-finite coordinates pass on: the Pipeline drops and counts them
          // (dropped_invalid_points). A non-finite time cannot be placed in a sweep.
          if (!std::isfinite(p.time)) problem = "non-finite time in a sweep";
          if (p.time < sweep.start_time || p.time >= sweep.end_time) problem = "point outside its sweep";
        }
    }
    // log.points counts every row read, dropped_points those outside every sweep.
    if (points != log.points - log.dropped_points || log.dropped_points < 0)
      problem = "point count " + std::to_string(log.points) + " - " + std::to_string(log.dropped_points) +
                " dropped != " + std::to_string(points) + " in sweeps";
  } catch (const io::InputError& e) {
    const std::string msg = e.what();
    if (msg.rfind(scans_path + ":", 0) != 0 && msg.rfind(ego_path + ":", 0) != 0)
      problem = "error without its file: " + msg;
  } catch (const std::exception& e) {
    problem = std::string("not an InputError: ") + e.what();
  }
  std::remove(scans_path.c_str());
  std::remove(ego_path.c_str());
  return problem;
}

}  // namespace shapetrack::fuzz

// ---- run-folder readers (fuzz_run_folder) ----

#include <sys/mman.h>

#include <exception>

#include "shapetrack/eval/montecarlo.h"
#include "shapetrack/io/run_folder.h"

namespace shapetrack::fuzz {

/// The bytes as a file: /proc/self/fd/N of one memfd of the process, rewritten per call ("" if
/// the memfd cannot be made).
inline std::string AsMemFile(const uint8_t* data, std::size_t size) {
  static const int fd = memfd_create("shapetrack_fuzz", 0);
  if (fd < 0 || ftruncate(fd, 0) != 0 || lseek(fd, 0, SEEK_SET) != 0) return "";
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = write(fd, data + done, size - done);
    if (n <= 0) return "";
    done += static_cast<std::size_t>(n);
  }
  return "/proc/self/fd/" + std::to_string(fd);
}

/// Every reader of a run folder that report, video, mc-merge and the Python bindings use. The
/// first byte picks one of 13 (tracks, shapes, warnings, visibility, truth, ego, grids.jsonl,
/// ceiling.jsonl, objects.json, run.json, metrics.json, the sensors file, a Monte-Carlo run
/// file); the rest is the file. It returns, or throws io::InputError whose message starts with
/// the file's name; any other exception fails.
inline std::string CheckRunFolderBytes(const uint8_t* data, std::size_t size) {
  if (size == 0) return "";
  const int kind = data[0] % 13;
  const std::string path = AsMemFile(data + 1, size - 1);
  if (path.empty()) return "cannot make a memfd";
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    switch (kind) {
      case 0: io::ReadTracksCsv(path); break;
      case 1: io::ReadShapesCsv(path); break;
      case 2: io::ReadWarningsCsv(path); break;
      case 3: io::ReadVisibilityCsv(path); break;
      case 4: io::ReadTruthCsv(path); break;
      case 5: io::ReadEgoCsv(path); break;
      case 6: io::ReadGridsJsonl(path); break;
      case 7: io::ReadCeilingJsonl(path); break;
      case 8: io::ReadObjectsJson(path); break;
      case 9: io::ReadRunJson(path); break;
      case 10: io::ReadMetricsJson(path); break;
      case 11: io::ReadSensorsFile(path); break;
      default: eval::ParseMcRunFile(text, path); break;
    }
  } catch (const io::InputError& e) {
    const std::string msg = e.what();
    if (msg.rfind(path, 0) != 0) return "reader " + std::to_string(kind) + ": error without the file's name: " + msg;
  } catch (const std::exception& e) {
    return "reader " + std::to_string(kind) + " threw " + e.what() + ", not io::InputError";
  }
  return "";
}

// ---- sweeps (fuzz_sweep_file): the sweep file, --sweep arguments, key-path overrides ----

}  // namespace shapetrack::fuzz

#include "shapetrack/eval/scenario_sweep.h"

namespace shapetrack::fuzz {

/// The first byte picks what the rest is: 0 a sweep file (LoadSweepFile: a SweepFile whose spec
/// validates, with at most kMaxSweepPoints points, or io::InputError naming the file), 1 a
/// `--sweep` argument (ParseSweepArgument: values, or std::invalid_argument), 2 a key path and a
/// value split at the first newline, applied to a small scenario (OverrideScenarioText never
/// throws; what it returns loads or is refused with diagnostics, never an exception).
inline std::string CheckSweepBytes(const uint8_t* data, std::size_t size) {
  if (size == 0) return "";
  const int kind = data[0] % 3;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    if (kind == 0) {
      const std::string path = AsMemFile(data + 1, size - 1);
      if (path.empty()) return "cannot make a memfd";
      try {
        const eval::SweepFile f = eval::LoadSweepFile(path);
        if (!f.spec.Validate().empty()) return "a sweep file was accepted with an invalid sweep: " + f.spec.Validate();
        if (eval::SweepPoints(f.spec).size() > static_cast<std::size_t>(eval::kMaxSweepPoints))
          return "a sweep file was accepted with too many points";
      } catch (const io::InputError& e) {
        if (std::string(e.what()).rfind(path, 0) != 0) return std::string("error without the file's name: ") + e.what();
      }
    } else if (kind == 1) {
      try {
        const eval::SweepAxis a = eval::ParseSweepArgument(text);
        if (a.key.empty() || a.values.empty()) return "an argument parsed to an empty key or no values";
      } catch (const std::invalid_argument&) {
      }
    } else {
      const std::size_t nl = text.find('\n');
      const sim::ScenarioOverride o{text.substr(0, nl), nl == std::string::npos ? "1" : text.substr(nl + 1)};
      const sim::OverrideResult r = sim::OverrideScenarioText(
          "name: f\nduration: 1\nobjects:\n  - id: a\n    shape: car\n    motion: {start: {x: 9, y: 0, speed: 3}}\n", {o});
      if (r.error.empty() == r.yaml.empty()) return "an override gave both or neither of a text and an error";
      if (!r.yaml.empty()) (void)sim::LoadScenarioString(r.yaml, "variant");
    }
  } catch (const std::exception& e) {
    return std::string("threw ") + e.what();
  }
  return "";
}

}  // namespace shapetrack::fuzz
#endif

// ---- the tracker config file (fuzz_tracker_config) ----
#include <exception>

#include "shapetrack/config/tracker_config.h"

namespace shapetrack::fuzz {

/// config::LoadTrackerConfigString: never throws; every error names the file with a line and
/// column >= 0 and a message; an accepted file's validation runs without throwing.
inline std::string CheckTrackerConfigText(const std::string& yaml) {
  const std::string name = "config.yaml";
  config::TrackerConfigLoad load;
  try {
    load = config::LoadTrackerConfigString(yaml, name);
  } catch (const std::exception& e) {
    return std::string("loader threw: ") + e.what();
  }
  for (const auto& d : load.errors)
    if (d.file != name || d.line < 0 || d.column < 0 || d.message.empty()) return "badly located error: " + d.ToString();
  if (load.errors.empty()) {
    try {
      (void)config::ValidateTrackerConfig(load.config);
    } catch (const std::exception& e) {
      return std::string("validation threw: ") + e.what();
    }
  }
  return "";
}

}  // namespace shapetrack::fuzz
