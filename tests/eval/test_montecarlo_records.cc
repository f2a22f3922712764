// Monte-Carlo bookkeeping without the simulator: run records, runs.csv, summary.json, merge.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "shapetrack/eval/montecarlo.h"
#include "shapetrack/tracker/io.h"

namespace ev = shapetrack::eval;
namespace fs = std::filesystem;

namespace {
ev::RunRecord Record(int run, double grid_speed, double kf_speed) {
  ev::RunRecord r;
  r.run = run;
  r.seed = ev::MonteCarloRunSeed(7, run);
  r.metrics["grid"]["car"] = {{"speed_rmse", grid_speed}, {"hull_iou", 0.8}};
  r.metrics["kf"]["car"] = {{"speed_rmse", kf_speed},
                            {"hull_iou", std::numeric_limits<double>::quiet_NaN()}};
  return r;
}
ev::BatchInfo Info(int runs) {
  ev::BatchInfo b;
  b.scenario = "unit";
  b.scenario_file = "unit.yaml";
  b.seed = 7;
  b.runs = runs;
  b.trackers = {"grid", "kf"};
  b.association = "oracle";
  return b;
}
std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
fs::path TempDir(const std::string& name) {
  const fs::path p = fs::path(SHAPETRACK_BINARY_DIR) / "test-tmp" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}
void Persist(const fs::path& dir, const ev::BatchInfo& info, const std::vector<ev::RunRecord>& rs) {
  fs::create_directories(dir / "runs");
  shapetrack::tracker::WriteFileAtomic((dir / "mc.json").string(), ev::BatchInfoJson(info));
  for (const auto& r : rs) {
    char name[32];
    std::snprintf(name, sizeof(name), "run-%06d.json", r.run);
    shapetrack::tracker::WriteFileAtomic((dir / "runs" / name).string(), ev::RunRecordJson(r));
  }
}
}  // namespace

TEST(MonteCarloRecords, RunSeedsAreStableAndDistinct) {
  EXPECT_EQ(ev::MonteCarloRunSeed(7, 3), ev::MonteCarloRunSeed(7, 3));
  EXPECT_NE(ev::MonteCarloRunSeed(7, 3), ev::MonteCarloRunSeed(7, 4));
  EXPECT_NE(ev::MonteCarloRunSeed(7, 3), ev::MonteCarloRunSeed(8, 3));
}

TEST(MonteCarloRecords, RecordRoundTripKeepsNanAndBits) {
  ev::RunRecord r = Record(12, 0.1234567890123, 3.5);
  const std::string text = ev::RunRecordJson(r);
  const ev::RunRecord back = ev::ParseRunRecord(text, "x.json");
  EXPECT_EQ(back.run, 12);
  EXPECT_EQ(back.seed, r.seed);
  EXPECT_EQ(back.metrics.at("grid").at("car").at("speed_rmse"), 0.1234567890123);
  EXPECT_TRUE(std::isnan(back.metrics.at("kf").at("car").at("hull_iou")));
  EXPECT_EQ(ev::RunRecordJson(back), text);
}

TEST(MonteCarloRecords, MalformedRecordNamesTheFile) {
  try {
    ev::ParseRunRecord("{\"run\": 1, \"seed\": 2, \"status\": \"maybe\", \"error\": \"\"}", "runs/r.json");
    FAIL();
  } catch (const shapetrack::tracker::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("runs/r.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("status"), std::string::npos);
  }
  EXPECT_THROW(ev::ParseRunRecord("{not json", "bad.json"), shapetrack::tracker::InputError);
}

TEST(MonteCarloRecords, RunsCsvRowsAndFailedRun) {
  ev::RunRecord failed;
  failed.run = 1;
  failed.seed = 99;
  failed.status = "error";
  failed.error = "boom, with a comma";
  failed.metrics["grid"];
  failed.metrics["kf"];
  const std::string csv = ev::RunsCsv({Record(0, 0.1, 2.0), failed});
  std::istringstream in(csv);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "run,seed,tracker,object,status,error,hull_iou,speed_rmse");
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].substr(lines[0].find(",grid")), ",grid,car,ok,,0.800000,0.100000");
  EXPECT_EQ(lines[1].substr(lines[1].find(",kf")), ",kf,car,ok,,nan,2.000000");
  EXPECT_EQ(lines[2], "1,99,grid,,error,\"boom, with a comma\",,");
}

TEST(MonteCarloRecords, SummaryStatsAndPairedDifference) {
  const std::vector<ev::RunRecord> rs{Record(0, 0.1, 2.1), Record(1, 0.3, 2.3), Record(2, 0.2, 4.2)};
  const auto j = nlohmann::json::parse(ev::SummaryJson(Info(3), rs));
  EXPECT_EQ(j["runs"], 3);
  EXPECT_EQ(j["completed"], 3);
  EXPECT_NEAR(j["trackers"]["grid"]["speed_rmse"]["mean"].get<double>(), 0.2, 1e-12);
  EXPECT_NEAR(j["trackers"]["grid"]["speed_rmse"]["median"].get<double>(), 0.2, 1e-12);
  EXPECT_EQ(j["trackers"]["grid"]["speed_rmse"]["n"], 3);
  EXPECT_NEAR(j["trackers"]["kf"]["speed_rmse"]["mean"].get<double>(), 2.866666666666667, 1e-12);
  // grid - kf per run: -2, -2, -4.
  const auto& d = j["paired"]["grid-kf"]["speed_rmse"];
  EXPECT_NEAR(d["mean"].get<double>(), -8.0 / 3.0, 1e-12);
  EXPECT_EQ(d["n"], 3);
  EXPECT_LT(d["ci95_high"].get<double>(), 0.0 + 1.0);
  EXPECT_LT(d["ci95_low"].get<double>(), d["mean"].get<double>());
  // hull_iou of kf is NaN everywhere: n = 0, nulls; the pair has no finite difference.
  EXPECT_EQ(j["trackers"]["kf"]["hull_iou"]["n"], 0);
  EXPECT_TRUE(j["trackers"]["kf"]["hull_iou"]["mean"].is_null());
  EXPECT_EQ(j["paired"]["grid-kf"]["hull_iou"]["n"], 0);
  EXPECT_TRUE(j["objects"]["grid"]["car"].contains("speed_rmse"));
}

TEST(MonteCarloRecords, ShardsMergeToTheUnshardedBytes) {
  std::vector<ev::RunRecord> all;
  for (int i = 0; i < 5; ++i) all.push_back(Record(i, 0.1 * i, 1.0 + i));
  const fs::path whole = TempDir("mc-whole");
  Persist(whole, Info(5), all);
  ev::WriteBatchOutputs(whole.string(), Info(5), ev::ReadRunRecords(whole.string()));

  ev::BatchInfo s0 = Info(5), s1 = Info(5);
  s0.shard_count = s1.shard_count = 2;
  s1.shard_index = 1;
  const fs::path a = TempDir("mc-shard0"), b = TempDir("mc-shard1"), out = TempDir("mc-merged");
  Persist(a, s0, {all[0], all[2], all[4]});
  Persist(b, s1, {all[1], all[3]});
  ev::MergeMonteCarlo({a.string(), b.string()}, out.string());
  EXPECT_EQ(Slurp((out / "runs.csv").string()), Slurp((whole / "runs.csv").string()));
  EXPECT_EQ(Slurp((out / "summary.json").string()), Slurp((whole / "summary.json").string()));
  EXPECT_EQ(ev::ReadRunRecords(out.string()).size(), 5u);
}

TEST(MonteCarloRecords, MergeRejectsMissingConflictingAndForeignShards) {
  const fs::path a = TempDir("mc-m-a"), b = TempDir("mc-m-b"), out = TempDir("mc-m-out");
  Persist(a, Info(3), {Record(0, 0.1, 1), Record(1, 0.2, 1)});
  EXPECT_THROW(ev::MergeMonteCarlo({a.string()}, out.string()), shapetrack::tracker::InputError);
  EXPECT_NO_THROW(ev::MergeMonteCarlo({a.string()}, out.string(), /*allow_partial=*/true));
  Persist(b, Info(3), {Record(1, 0.25, 1), Record(2, 0.3, 1)});  // run 1 disagrees
  EXPECT_THROW(ev::MergeMonteCarlo({a.string(), b.string()}, out.string()),
               shapetrack::tracker::InputError);
  ev::BatchInfo other = Info(3);
  other.seed = 8;
  const fs::path c = TempDir("mc-m-c");
  Persist(c, other, {Record(2, 0.3, 1)});
  EXPECT_THROW(ev::MergeMonteCarlo({a.string(), c.string()}, out.string()),
               shapetrack::tracker::InputError);
}

TEST(MonteCarloRecords, ReadIgnoresTemporariesOfAnInterruptedWrite) {
  const fs::path d = TempDir("mc-tmpfiles");
  Persist(d, Info(2), {Record(0, 0.1, 1)});
  std::ofstream(d / "runs" / "run-000001.json.tmp.123") << "{half";
  const auto rs = ev::ReadRunRecords(d.string());
  ASSERT_EQ(rs.size(), 1u);
  EXPECT_EQ(rs[0].run, 0);
}
