// Issue 15, "Output volume under control": simulate, run and mc estimate what they will write
// before writing anything and refuse above --max-output-gb (exit 2, the estimate, the limit and
// how to raise it in the message, no output folder made); under the limit they run, and the
// estimate is within a stated factor of the bytes actually written. --truth-rate picks the rows
// of truth.csv.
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

double FolderBytes(const std::string& dir) {
  double total = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) total += static_cast<double>(e.file_size());
  return total;
}

// The byte count of a refusal message ("..., 31736994 bytes, above the limit of ...").
double EstimatedBytes(const std::string& err) {
  std::smatch m;
  if (!std::regex_search(err, m, std::regex(", ([0-9]+) bytes, above the limit of "))) return -1;
  return std::stod(m[1]);
}

long LineCount(const std::string& path) {
  const std::string text = ReadFile(path);
  long n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

TEST(OutputVolumeCli, AboveTheLimitIsRefusedBeforeAnythingIsWritten) {
  const std::string root = FreshDir("volume-refused");
  const std::string scenario = SHAPETRACK_SOURCE_DIR "/scenarios/paper-1.yaml";
  const std::vector<std::vector<std::string>> commands = {
      {"simulate", scenario, "--out", root + "/sim", "--max-output-gb", "0.001"},
      {"run", scenario, "--out", root + "/run", "--trackers", "kf", "--max-output-gb", "0.001"},
      {"mc", scenario, "--out", root + "/mc", "--runs", "2000000", "--trackers", "kf", "--quiet",
       "--max-output-gb", "1"},
  };
  for (const auto& args : commands) {
    const ProcessResult r = RunShapetrack(args);
    EXPECT_EQ(r.exit_code, 2) << r.Describe();
    EXPECT_NE(r.err.find(args[0] + ": the output is estimated at "), std::string::npos) << r.Describe();
    EXPECT_NE(r.err.find("above the limit of " + args.back() + " GB (--max-output-gb); nothing was written"),
              std::string::npos)
        << r.Describe();
    EXPECT_NE(r.err.find("raise the limit, e.g. --max-output-gb "), std::string::npos) << r.Describe();
    EXPECT_GT(EstimatedBytes(r.err), std::stod(args.back()) * 1e9) << r.Describe();
    EXPECT_FALSE(fs::exists(args[3])) << args[0] << " left " << args[3];
  }
  // The largest file is named: for simulate and run the scans.
  const ProcessResult sim = RunShapetrack(commands[0]);
  EXPECT_NE(sim.err.find("(scans.csv "), std::string::npos) << sim.Describe();
  // Raising the limit (or 0 = none) lets the same command run.
  const ProcessResult ok = RunShapetrack({"simulate", scenario, "--out", root + "/sim", "--max-output-gb", "0"});
  EXPECT_EQ(ok.exit_code, 0) << ok.Describe();
  EXPECT_TRUE(fs::exists(root + "/sim/scans.csv"));
  const ProcessResult bad = RunShapetrack({"simulate", scenario, "--out", root + "/x", "--max-output-gb", "-1"});
  EXPECT_EQ(bad.exit_code, 2) << bad.Describe();
  EXPECT_FALSE(fs::exists(root + "/x"));
}

// For shipped scenarios the estimate is within 0.5-2x of what the command then writes (the
// estimate is read from the refusal message at a tiny limit; the same command then runs).
TEST(OutputVolumeCli, TheEstimateIsWithinAFactorOfTwoOfTheBytesWritten) {
  const std::string root = FreshDir("volume-honest");
  struct Case {
    std::string command, scenario;
    std::vector<std::string> extra;
  };
  const std::vector<Case> cases = {
      {"simulate", "paper-2", {}},
      {"simulate", "parked-pullout", {"--truth-rate", "physics"}},
      {"run", "paper-1", {"--trackers", "grid,kf"}},
      {"run", "crossing-cars", {"--trackers", "grid,kf,ekf,box"}},
      {"run", "paper-1", {"--trackers", "grid,box", "--association", "pipeline"}},
      {"mc", "paper-1", {"--runs", "3", "--trackers", "kf", "--quiet"}},
      {"mc", "paper-1", {"--runs", "2", "--trackers", "kf,box", "--quiet", "--sweep", "objects[0].motion.start.speed=6,8"}},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string out = root + "/" + std::to_string(i++) + "-" + c.command + "-" + c.scenario;
    std::vector<std::string> args = {c.command, SHAPETRACK_SOURCE_DIR "/scenarios/" + c.scenario + ".yaml",
                                     "--out", out, "--seed", "3"};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    std::vector<std::string> refused = args;
    refused.insert(refused.end(), {"--max-output-gb", "0.000001"});
    const ProcessResult r = RunShapetrack(refused);
    ASSERT_EQ(r.exit_code, 2) << r.Describe();
    const double estimate = EstimatedBytes(r.err);
    ASSERT_GT(estimate, 0) << r.Describe();
    const ProcessResult ran = RunShapetrack(args);
    ASSERT_EQ(ran.exit_code, 0) << ran.Describe();
    const double written = FolderBytes(out);
    EXPECT_GT(estimate, 0.5 * written) << out << ": estimated " << estimate << ", wrote " << written;
    EXPECT_LT(estimate, 2.0 * written) << out << ": estimated " << estimate << ", wrote " << written;
  }
}

TEST(OutputVolumeCli, TruthRateScanByDefaultPhysicsOnRequest) {
  const std::string root = FreshDir("volume-truth-rate");
  const std::string scenario = root + "/short.yaml";
  WriteFile(scenario, ShortScenarioYaml(1.0));  // 25 scans of 40 ms, physics_dt 1 ms, 3 bodies
  for (const std::string command : {"simulate", "run"}) {
    const std::string coarse = root + "/" + command + "-scan", fine = root + "/" + command + "-physics";
    std::vector<std::string> args = {command, scenario, "--out", coarse};
    if (std::string(command) == "run") args.insert(args.end(), {"--trackers", "kf"});
    const ProcessResult a = RunShapetrack(args);
    ASSERT_EQ(a.exit_code, 0) << a.Describe();
    args[3] = fine;
    args.insert(args.end(), {"--truth-rate", "physics"});
    const ProcessResult b = RunShapetrack(args);
    ASSERT_EQ(b.exit_code, 0) << b.Describe();
    EXPECT_EQ(LineCount(coarse + "/truth.csv"), 1 + 26 * 3);
    EXPECT_EQ(LineCount(fine + "/truth.csv"), 1 + 1001 * 3);
    // Everything else is the same: the rate only thins what truth.csv holds.
    for (const std::string f : {"scans.csv", "ego.csv", "objects.json", "visibility.csv"})
      EXPECT_EQ(ReadFile(coarse + "/" + f), ReadFile(fine + "/" + f)) << command << " " << f;
    if (std::string(command) == "run") {
      for (const std::string f : {"tracks.csv", "shapes.csv", "warnings.csv"})
        EXPECT_EQ(ReadFile(coarse + "/" + f), ReadFile(fine + "/" + f)) << f;
    }
  }
  const ProcessResult bad = RunShapetrack({"simulate", scenario, "--out", root + "/bad", "--truth-rate", "every"});
  EXPECT_EQ(bad.exit_code, 2) << bad.Describe();
  EXPECT_NE(bad.err.find("--truth-rate"), std::string::npos) << bad.Describe();
  EXPECT_FALSE(fs::exists(root + "/bad"));
}

}  // namespace
}  // namespace shapetrack::reliability
