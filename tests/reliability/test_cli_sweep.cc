// `shapetrack mc --sweep` end to end through the binary (docs/montecarlo.md "Sweeps"): the
// folder a sweep writes, resume, the same bytes whatever --jobs, shards merged by mc-merge, a
// sweep file, and every bad argument refused with exit 2 before anything is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "cli.h"
#include "scenario_fixture.h"

namespace shapetrack::reliability {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> SweepArgs(const std::string& scenario, const std::string& out,
                                   const std::vector<std::string>& extra) {
  std::vector<std::string> a = {"mc",      scenario, "--out",      out,     "--runs",
                                "2",       "--seed", "4",          "--trackers", "kf,box",
                                "--quiet", "--sweep", "objects[oncoming].motion.start.speed=6,10",
                                "--sweep", "sensor_defaults.frequency_hz=12.5,25"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

int CountOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(CliSweep, WritesABatchPerPointResumesAndIsTheSameWhateverTheJobs) {
  const std::string root = FreshDir("cli-sweep");
  const std::string scenario = root + "/short.yaml";
  WriteFile(scenario, ShortScenarioYaml(2.0));
  const ProcessResult r = RunShapetrack(SweepArgs(scenario, root + "/a", {"--jobs", "1"}));
  ASSERT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_NE(r.err.find("mc: sweep of 4 points, shard 0/1: 8 runs (0 resumed, 8 run now, 0 failed)"), std::string::npos)
      << r.err;
  for (const char* f : {"sweep.json", "sweep.csv", "report.html", "points/p000/scenario.yaml", "points/p003/report.html",
                        "points/p003/runs.csv"})
    EXPECT_TRUE(fs::exists(root + "/a/" + f)) << f;
  EXPECT_EQ(ReadFile(root + "/a/.shapetrack-folder"), "sweep\n");
  // Point 2 is speed 10 at 12.5 Hz: its scenario says so, and the step follows the frequency.
  const std::string p2 = ReadFile(root + "/a/points/p002/scenario.yaml");
  EXPECT_NE(p2.find("speed: 10"), std::string::npos) << p2;
  EXPECT_NE(p2.find("frequency_hz: 12.5"), std::string::npos) << p2;
  const std::string report = ReadFile(root + "/a/report.html");
  EXPECT_GE(CountOf(report, "<img"), 2);
  EXPECT_NE(report.find("points/p003/report.html"), std::string::npos);

  const ProcessResult again = RunShapetrack(SweepArgs(scenario, root + "/a", {"--jobs", "1"}));
  ASSERT_EQ(again.exit_code, 0) << again.Describe();
  EXPECT_NE(again.err.find("8 runs (8 resumed, 0 run now, 0 failed)"), std::string::npos) << again.err;

  const ProcessResult two = RunShapetrack(SweepArgs(scenario, root + "/b", {"--jobs", "2"}));
  ASSERT_EQ(two.exit_code, 0) << two.Describe();
  EXPECT_EQ(DiffTrees(HashTree(root + "/a"), HashTree(root + "/b")), "");

  // Shards, merged, are the unsharded sweep.
  for (const std::string s : {"0", "1"}) {
    const ProcessResult sh = RunShapetrack(SweepArgs(scenario, root + "/shard" + s, {"--shard", s + "/2"}));
    ASSERT_EQ(sh.exit_code, 0) << sh.Describe();
    EXPECT_FALSE(fs::exists(root + "/shard" + s + "/report.html"));
  }
  const ProcessResult m = RunShapetrack({"mc-merge", root + "/shard0", root + "/shard1", "--out", root + "/merged"});
  ASSERT_EQ(m.exit_code, 0) << m.Describe();
  EXPECT_EQ(ReadFile(root + "/merged/sweep.csv"), ReadFile(root + "/a/sweep.csv"));
  EXPECT_EQ(ReadFile(root + "/merged/points/p001/runs.csv"), ReadFile(root + "/a/points/p001/runs.csv"));
  EXPECT_TRUE(fs::exists(root + "/merged/report.html"));
}

TEST(CliSweep, ASweepFileReproducesItsBatchAndTheCommandLineWins) {
  const std::string root = FreshDir("cli-sweep-file");
  WriteFile(root + "/short.yaml", ShortScenarioYaml(2.0));
  WriteFile(root + "/family.yaml",
            "scenario: short.yaml\nmode: zip\nruns: 3\nseed: 9\ntrackers: [kf]\nset: [kalman.accel_sigma=1.5]\nparameters:\n"
            "  - {key: 'objects[0].motion.start.speed', values: [5, 7]}\n"
            "  - {key: 'objects[crossing].motion.start.speed', values: [1, 2]}\n");
  const ProcessResult r = RunShapetrack({"mc", "--sweep-file", root + "/family.yaml", "--out", root + "/f", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_NE(r.err.find("sweep of 2 points, shard 0/1: 6 runs"), std::string::npos) << r.err;
  const std::string mc = ReadFile(root + "/f/points/p001/mc.json");
  EXPECT_NE(mc.find("\"seed\": 9"), std::string::npos) << mc;
  EXPECT_NE(mc.find("\"accel_sigma\": 1.5"), std::string::npos) << mc;  // the file's `set`
  const ProcessResult o =
      RunShapetrack({"mc", "--sweep-file", root + "/family.yaml", "--out", root + "/g", "--quiet", "--runs", "1"});
  ASSERT_EQ(o.exit_code, 0) << o.Describe();
  EXPECT_NE(o.err.find("sweep of 2 points, shard 0/1: 2 runs"), std::string::npos) << o.err;
  WriteFile(root + "/broken.yaml", "scenario: short.yaml\nparameters:\n  - {key: a}\n");
  const ProcessResult b = RunShapetrack({"mc", "--sweep-file", root + "/broken.yaml", "--out", root + "/h"});
  EXPECT_EQ(b.exit_code, 2) << b.Describe();
  EXPECT_NE(b.err.find("broken.yaml:3:5: parameters[0].values: missing"), std::string::npos) << b.err;
  EXPECT_FALSE(fs::exists(root + "/h"));
}

TEST(CliSweep, BadSweepsAreRefusedWithExit2AndNothingWritten) {
  const std::string root = FreshDir("cli-sweep-bad");
  const std::string scenario = root + "/short.yaml";
  WriteFile(scenario, ShortScenarioYaml(2.0));
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--sweep", "speed"}, "expected KEY=v1,v2"},
      {{"--sweep", "objects[0].motion.start.sped=3"}, "unknown key 'sped'"},
      {{"--sweep", "objects[bus].motion.start.speed=3"}, "objects has no item with id 'bus' (ids: oncoming, crossing)"},
      {{"--sweep", "objects[0].motion.start.speed=3,-1"}, "sweep point 1 (objects[0].motion.start.speed=-1)"},
      {{"--sweep", "duration=1,2", "--sweep", "objects[0].motion.start.speed=3", "--zip"}, "same number of values"},
      {{"--zip"}, "--zip needs --sweep"},
      {{"--sweep", "duration=1", "--sweep", "duration=2"}, "swept twice"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string out = root + "/out" + std::to_string(k++);
    std::vector<std::string> a = {"mc", scenario, "--out", out, "--runs", "1", "--quiet"};
    a.insert(a.end(), c.args.begin(), c.args.end());
    const ProcessResult r = RunShapetrack(a);
    EXPECT_EQ(r.exit_code, 2) << r.Describe();
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << out;
  }
  // Folder kinds: a sweep into a batch folder, and a batch into a sweep folder.
  ASSERT_EQ(RunShapetrack({"mc", scenario, "--out", root + "/batch", "--runs", "1", "--quiet", "--trackers", "kf"}).exit_code, 0);
  const ProcessResult into_mc = RunShapetrack(
      {"mc", scenario, "--out", root + "/batch", "--runs", "1", "--quiet", "--sweep", "duration=1,2"});
  EXPECT_EQ(into_mc.exit_code, 2) << into_mc.Describe();
  EXPECT_NE(into_mc.err.find("is a Monte-Carlo (mc) folder, and mc writes a sweep (mc --sweep) folder"), std::string::npos)
      << into_mc.err;
  ASSERT_EQ(RunShapetrack({"mc", scenario, "--out", root + "/sw", "--runs", "1", "--quiet", "--trackers", "kf", "--sweep",
                           "duration=1,2"}).exit_code, 0);
  const ProcessResult into_sweep = RunShapetrack({"mc", scenario, "--out", root + "/sw", "--runs", "1", "--quiet"});
  EXPECT_EQ(into_sweep.exit_code, 2) << into_sweep.Describe();
  EXPECT_NE(into_sweep.err.find("is a sweep (mc --sweep) folder"), std::string::npos) << into_sweep.err;
  // Another sweep into the same folder.
  const ProcessResult other = RunShapetrack({"mc", scenario, "--out", root + "/sw", "--runs", "1", "--quiet",
                                             "--trackers", "kf", "--sweep", "duration=1,3"});
  EXPECT_EQ(other.exit_code, 2) << other.Describe();
  EXPECT_NE(other.err.find("holds a different sweep: parameters"), std::string::npos) << other.err;
}

// Every shipped sweep file makes valid scenarios at every point: run as an empty shard (runs 1,
// shard 1/2 has no run), which checks every point's scenario and writes the folders, nothing more.
TEST(CliSweep, EveryShippedSweepFileIsValidAtEveryPoint) {
  const std::string root = FreshDir("cli-sweep-shipped");
  int files = 0;
  for (const auto& e : fs::directory_iterator(fs::path(SHAPETRACK_SOURCE_DIR) / "scenarios" / "sweeps")) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    const std::string out = root + "/" + e.path().stem().string();
    const ProcessResult r =
        RunShapetrack({"mc", "--sweep-file", e.path().string(), "--out", out, "--runs", "1", "--shard", "1/2", "--quiet"});
    EXPECT_EQ(r.exit_code, 0) << e.path() << "\n" << r.Describe();
    EXPECT_NE(r.err.find("0 runs (0 resumed, 0 run now, 0 failed)"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(out + "/points/p000/scenario.yaml")) << out;
  }
  EXPECT_GE(files, 2);
}

}  // namespace
}  // namespace shapetrack::reliability
