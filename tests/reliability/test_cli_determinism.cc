// Issue 8, determinism: the same seed gives byte-identical output files — across repeated runs,
// across the grid tracker's thread count and across Monte-Carlo worker counts (--jobs). The
// trees are compared by FNV-1a hashes of every file. The only exception is wall-clock timing
// (metrics.json's update_ms_* and the report that shows them), which is compared with those
// values removed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "cli.h"
#include "scenario_fixture.h"

namespace shapetrack::reliability {
namespace {
namespace fs = std::filesystem;

// Two output folders with the same base name (file contents may mention it).
struct Pair {
  std::string scenario, a, b;
};
Pair MakePair(const std::string& name, double duration) {
  Pair p;
  const std::string root = FreshDir("determinism/" + name);
  p.scenario = root + "/short.yaml";
  WriteFile(p.scenario, ShortScenarioYaml(duration));
  fs::create_directories(root + "/a");
  fs::create_directories(root + "/b");
  p.a = root + "/a/out";
  p.b = root + "/b/out";
  return p;
}

void ExpectOk(const ProcessResult& r) {
  ASSERT_EQ(r.signal, 0) << r.Describe();
  ASSERT_EQ(r.exit_code, 0) << r.Describe();
}

// metrics.json without the wall-clock timing entries.
nlohmann::json WithoutTiming(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key().rfind("update_ms", 0) == 0) continue;
      out[it.key()] = WithoutTiming(it.value());
    }
    return out;
  }
  if (j.is_array()) {
    for (auto& v : j) v = WithoutTiming(v);
  }
  return j;
}

// Every file byte-identical, except the timing of a `run` folder.
void ExpectSameRunFolders(const std::string& a, const std::string& b) {
  auto ha = HashTree(a), hb = HashTree(b);
  ASSERT_FALSE(ha.empty()) << a << " is empty";
  for (const char* timed : {"metrics.json", "report.html"}) {
    ASSERT_EQ(ha.count(timed), hb.count(timed)) << timed;
    ha.erase(timed);
    hb.erase(timed);
  }
  EXPECT_EQ(DiffTrees(ha, hb), "");
  if (fs::exists(a + "/metrics.json")) {
    const auto ja = WithoutTiming(nlohmann::json::parse(ReadFile(a + "/metrics.json")));
    const auto jb = WithoutTiming(nlohmann::json::parse(ReadFile(b + "/metrics.json")));
    EXPECT_EQ(ja.dump(), jb.dump()) << "metrics.json differs beyond update_ms_*";
  }
}

TEST(Determinism, SimulateSameSeedSameBytes) {
  const Pair p = MakePair("simulate", 2.0);
  ExpectOk(RunShapetrack({"simulate", p.scenario, "--out", p.a, "--seed", "7"}));
  ExpectOk(RunShapetrack({"simulate", p.scenario, "--out", p.b, "--seed", "7"}));
  const auto ha = HashTree(p.a);
  EXPECT_GE(ha.size(), 4u);
  EXPECT_EQ(DiffTrees(ha, HashTree(p.b)), "");
  // The comparison can fail: another seed changes the sensor noise.
  const std::string c = fs::path(p.a).parent_path().parent_path().string() + "/c/out";
  fs::create_directories(fs::path(c).parent_path());
  ExpectOk(RunShapetrack({"simulate", p.scenario, "--out", c, "--seed", "8"}));
  EXPECT_NE(HashTree(c).at("scans.csv"), ha.at("scans.csv"));
  EXPECT_EQ(HashTree(c).at("truth.csv"), ha.at("truth.csv")) << "truth must not depend on the noise seed";
}

TEST(Determinism, RunSameSeedSameBytes) {
  const Pair p = MakePair("run", 2.0);
  for (const std::string& out : {p.a, p.b})
    ExpectOk(RunShapetrack({"run", p.scenario, "--out", out, "--seed", "3", "--trackers", "grid,kf,box",
                            "--particles", "40"}));
  ExpectSameRunFolders(p.a, p.b);
}

TEST(Determinism, GridTrackerThreadCountDoesNotChangeBytes) {
  const Pair p = MakePair("grid-threads", 2.0);
  ExpectOk(RunShapetrack({"run", p.scenario, "--out", p.a, "--seed", "5", "--trackers", "grid",
                          "--particles", "60", "--grid-threads", "1"}));
  ExpectOk(RunShapetrack({"run", p.scenario, "--out", p.b, "--seed", "5", "--trackers", "grid",
                          "--particles", "60", "--grid-threads", "3"}));
  ExpectSameRunFolders(p.a, p.b);
}

TEST(Determinism, PipelineAssociationSameSeedSameBytes) {
  const Pair p = MakePair("pipeline", 2.0);
  for (const std::string& out : {p.a, p.b})
    ExpectOk(RunShapetrack({"run", p.scenario, "--out", out, "--seed", "9", "--association", "pipeline",
                            "--trackers", "grid,kf", "--particles", "40", "--grid-threads",
                            out == p.a ? "1" : "2"}));
  ExpectSameRunFolders(p.a, p.b);
}

TEST(Determinism, MonteCarloJobsDoNotChangeBytes) {
  const Pair p = MakePair("mc-jobs", 1.5);
  ExpectOk(RunShapetrack({"mc", p.scenario, "--out", p.a, "--runs", "4", "--jobs", "1", "--seed", "11",
                          "--trackers", "kf,box", "--quiet"}));
  ExpectOk(RunShapetrack({"mc", p.scenario, "--out", p.b, "--runs", "4", "--jobs", "2", "--seed", "11",
                          "--trackers", "kf,box", "--quiet"}));
  const auto ha = HashTree(p.a);
  EXPECT_TRUE(ha.count("runs.csv")) << "no runs.csv";
  EXPECT_TRUE(ha.count("summary.json"));
  EXPECT_EQ(DiffTrees(ha, HashTree(p.b)), "");
}

}  // namespace
}  // namespace shapetrack::reliability
