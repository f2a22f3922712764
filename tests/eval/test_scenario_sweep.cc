// Scenario sweeps (eval/scenario_sweep.h): points, arguments, sweep files, and a sweep run end to
// end with a fake run function, so that what reaches each run is checked, not the trackers.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "shapetrack/eval/scenario_sweep.h"
#include "shapetrack/io/files.h"

namespace shapetrack::eval {
namespace {
namespace fs = std::filesystem;

const char* kSweepBase = R"(name: sweep-base
duration: 1
objects:
  - id: lead
    shape: car
    motion: {start: {x: 20, y: 0, yaw_deg: 180, speed: 7}}
)";

fs::path SweepTempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("shapetrack-sweep-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Run i of a point reports the speed its scenario gave the lead car, plus i/100: the value the
// sweep set must arrive in the run, and the CI must come from the runs.
RunResult SweepFakeRun(const sim::ScenarioSpec& s, const RunOptions& o, int run) {
  RunResult r;
  r.scenario = s.name;
  r.seed = o.seed;
  r.trackers = o.trackers;
  for (const std::string& t : o.trackers) {
    ObjectResult obj;
    obj.tracker = t;
    obj.object = "lead";
    obj.metrics["position_rmse"] = s.objects.at(0).motion.start_speed + run / 100.0;
    r.objects.push_back(obj);
  }
  return r;
}

TEST(ScenarioSweep, GridPointsVaryTheLastAxisFastestAndZipPairsThem) {
  SweepSpec spec;
  spec.axes = {{"a", {"1", "2"}}, {"b", {"x", "y", "z"}}};
  const std::vector<SweepPoint> grid = SweepPoints(spec);
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_EQ(grid[1].Label(), "a=1, b=y");
  EXPECT_EQ(grid[3].Label(), "a=2, b=x");
  EXPECT_EQ(grid[5].Folder(), "points/p005");
  EXPECT_EQ(spec.Validate(), "");
  spec.zip = true;
  EXPECT_NE(spec.Validate().find("same number of values"), std::string::npos);
  spec.axes[1].values.pop_back();
  EXPECT_EQ(spec.Validate(), "");
  const std::vector<SweepPoint> zip = SweepPoints(spec);
  ASSERT_EQ(zip.size(), 2u);
  EXPECT_EQ(zip[1].Label(), "a=2, b=y");
  spec.axes[1].key = "a";
  EXPECT_NE(spec.Validate().find("swept twice"), std::string::npos);
  EXPECT_NE(SweepSpec{}.Validate().find("no parameter"), std::string::npos);
  SweepSpec huge;
  huge.axes = {{"a", std::vector<std::string>(200, "1")}, {"b", std::vector<std::string>(200, "1")}};
  EXPECT_NE(huge.Validate().find("more than 10000 points"), std::string::npos);
}

TEST(ScenarioSweep, KeysOfOneGroupMoveTogetherAndGroupsFormTheGrid) {
  SweepSpec spec;
  spec.axes = {{"a", {"1", "2"}, 0}, {"b", {"x", "y", "z"}}, {"c", {"10", "20"}, 0}};
  ASSERT_EQ(spec.Groups(), (std::vector<std::vector<std::size_t>>{{0, 2}, {1}}));
  const std::vector<SweepPoint> p = SweepPoints(spec);
  ASSERT_EQ(p.size(), 6u);
  EXPECT_EQ(p[0].Label(), "a=1, b=x, c=10");
  EXPECT_EQ(p[4].Label(), "a=2, b=y, c=20");  // a and c together, keys in their order
  spec.axes[2].values.push_back("30");
  EXPECT_NE(spec.Validate().find("c: keys swept together (zipped) need the same number of values (3 here, 2 for a)"),
            std::string::npos)
      << spec.Validate();
}

TEST(ScenarioSweep, ArgumentsSplitOnCommasOutsideBrackets) {
  const SweepAxis a = ParseSweepArgument("objects[0].shape.height=[0, 1.5], [0.3,2] ,7");
  EXPECT_EQ(a.key, "objects[0].shape.height");
  ASSERT_EQ(a.values.size(), 3u);
  EXPECT_EQ(a.values[0], "[0, 1.5]");
  EXPECT_EQ(a.values[1], "[0.3,2]");
  EXPECT_EQ(a.values[2], "7");
  EXPECT_THROW(ParseSweepArgument("speed"), std::invalid_argument);
  EXPECT_THROW(ParseSweepArgument("=1,2"), std::invalid_argument);
  EXPECT_THROW(ParseSweepArgument("speed="), std::invalid_argument);
  EXPECT_THROW(ParseSweepArgument("speed=1,,2"), std::invalid_argument);
  EXPECT_THROW(ParseSweepArgument("a={b:1,2"), std::invalid_argument);  // unbalanced: fuzz_sweep_file
  EXPECT_THROW(ParseSweepArgument("a=1],2"), std::invalid_argument);
}

TEST(ScenarioSweep, SweepFilesAreReadWithLocatedErrors) {
  const fs::path d = SweepTempDir("file");
  std::ofstream(d / "ok.yaml") << "scenario: base.yaml\nmode: zip\nruns: 20\nseed: 3\ntrackers: [grid, box]\n"
                                  "parameters:\n  - {key: a.b, values: [1, 2.5]}\n  - {key: c, values: [x, [1, 2]]}\n";
  const SweepFile f = LoadSweepFile((d / "ok.yaml").string());
  EXPECT_EQ(f.scenario, (d / "base.yaml").string());
  EXPECT_TRUE(f.spec.zip);
  EXPECT_EQ(f.runs, 20);
  EXPECT_EQ(f.seed, 3u);
  EXPECT_EQ(f.trackers, (std::vector<std::string>{"grid", "box"}));
  ASSERT_EQ(f.spec.axes.size(), 2u);
  EXPECT_EQ(f.spec.axes[1].values[1], "[1, 2]");
  std::ofstream(d / "keys.yaml") << "scenario: base.yaml\nparameters:\n  - {keys: [a, b], values: [[1, 2], [3, 4]]}\n"
                                    "  - {key: c, values: [5, 6, 7]}\n";
  const SweepFile g = LoadSweepFile((d / "keys.yaml").string());
  ASSERT_EQ(g.spec.axes.size(), 3u);
  EXPECT_EQ(g.spec.axes[1].values, (std::vector<std::string>{"2", "4"}));
  EXPECT_EQ(SweepPoints(g.spec).size(), 6u);
  std::ofstream(d / "badkeys.yaml") << "scenario: base.yaml\nparameters:\n  - {keys: [a, b], values: [[1, 2], [3]]}\n";
  try {
    LoadSweepFile((d / "badkeys.yaml").string());
    FAIL() << "a step with one value for two keys was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("badkeys.yaml:3:37: parameters[0].values[1]: expected a list of 2 values, one per key"),
              std::string::npos)
        << e.what();
  }
  std::ofstream(d / "bad.yaml") << "scenario: base.yaml\nmode: spiral\nruns: 0\nparameters:\n  - {key: a, valeus: [1]}\n";
  try {
    LoadSweepFile((d / "bad.yaml").string());
    FAIL() << "a bad sweep file was accepted";
  } catch (const io::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.yaml:2:7: mode: expected grid or zip"), std::string::npos) << m;
    EXPECT_NE(m.find("bad.yaml:3:7: runs: expected a whole number >= 1"), std::string::npos) << m;
    EXPECT_NE(m.find("parameters[0].valeus: unknown key"), std::string::npos) << m;
    EXPECT_NE(m.find("parameters[0].values: missing"), std::string::npos) << m;
  }
  fs::remove_all(d);
}

TEST(ScenarioSweep, RunsEveryPointAsABatchResumesAndRefusesAnotherSweep) {
  const fs::path d = SweepTempDir("run");
  std::ofstream(d / "base.yaml") << kSweepBase;
  SweepOptions o;
  o.mc.run.scenario_path = (d / "base.yaml").string();
  o.mc.run.trackers = {"kf", "box"};
  o.mc.runs = 3;
  o.mc.jobs = 1;
  o.mc.progress = false;
  o.mc.out_dir = (d / "out").string();
  o.spec.axes = {{"objects[lead].motion.start.speed", {"5", "9"}}};
  int told = 0;
  const SweepSummary s = RunSweep(o, SweepFakeRun, [&](const SweepPoint&, int n) { told += n; });
  EXPECT_EQ(s.points, 2);
  EXPECT_EQ(told, 4);
  EXPECT_EQ(s.total.ran, 6);
  for (const char* f : {"sweep.json", "sweep.csv", "points/p000/mc.json", "points/p001/summary.json",
                        "points/p001/scenario.yaml"})
    EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  // The value reached the runs: the mean over runs 0..2 is speed + 0.01.
  const std::string csv = io::ReadFile((d / "out/sweep.csv").string());
  EXPECT_NE(csv.find("1,9,box,lead,position_rmse,9.01,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("0,5,kf,lead,position_rmse,5.01,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("0,5,kf-box,lead,position_rmse,0,"), std::string::npos) << csv;  // paired difference
  // A second call resumes: nothing runs again, and the same bytes come out.
  const SweepSummary again = RunSweep(o, SweepFakeRun);
  EXPECT_EQ(again.total.ran, 0);
  EXPECT_EQ(again.total.skipped, 6);
  EXPECT_EQ(io::ReadFile((d / "out/sweep.csv").string()), csv);
  // Other values in the same folder: refused, naming what differs.
  SweepOptions other = o;
  other.spec.axes[0].values = {"5", "10"};
  try {
    RunSweep(other, SweepFakeRun);
    FAIL() << "another sweep was run into the folder";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("holds a different sweep: parameters"), std::string::npos) << e.what();
  }
  // A point the loader refuses stops the sweep before anything is written.
  SweepOptions bad = o;
  bad.mc.out_dir = (d / "bad").string();
  bad.spec.axes = {{"objects[lead].motion.start.speed", {"5", "-3"}}};
  try {
    RunSweep(bad, SweepFakeRun);
    FAIL() << "a negative speed was swept";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep point 1 (objects[lead].motion.start.speed=-3): "
                                         "objects[0].motion.start.speed"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(d / "bad"));
  fs::remove_all(d);
}

TEST(ScenarioSweep, ShardsMergeIntoTheUnshardedSweep) {
  const fs::path d = SweepTempDir("merge");
  std::ofstream(d / "base.yaml") << kSweepBase;
  SweepOptions o;
  o.mc.run.scenario_path = (d / "base.yaml").string();
  o.mc.run.trackers = {"kf"};
  o.mc.runs = 4;
  o.mc.jobs = 1;
  o.mc.progress = false;
  o.spec.axes = {{"objects[0].motion.start.speed", {"4", "6"}}, {"duration", {"1", "2"}}};
  o.mc.out_dir = (d / "whole").string();
  RunSweep(o, SweepFakeRun);
  std::vector<std::string> shards;
  for (int i = 0; i < 2; ++i) {
    SweepOptions s = o;
    s.mc.shard_index = i;
    s.mc.shard_count = 2;
    s.mc.out_dir = (d / ("shard" + std::to_string(i))).string();
    RunSweep(s, SweepFakeRun);
    shards.push_back(s.mc.out_dir);
  }
  MergeSweep(shards, (d / "merged").string());
  EXPECT_EQ(io::ReadFile((d / "merged/sweep.csv").string()), io::ReadFile((d / "whole/sweep.csv").string()));
  EXPECT_EQ(io::ReadFile((d / "merged/points/p003/runs.csv").string()),
            io::ReadFile((d / "whole/points/p003/runs.csv").string()));
  EXPECT_THROW(MergeSweep({shards[0]}, (d / "partial").string()), io::InputError);  // runs missing
  fs::remove_all(d);
}

}  // namespace
}  // namespace shapetrack::eval
