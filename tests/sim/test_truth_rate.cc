// Issue 15, output volume: the truth rate of the frames (and so truth.csv) and the output-size
// estimate of `simulate` (sim/output_estimate.h).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "shapetrack/sim/output_estimate.h"
#include "shapetrack/sim/recorder.h"
#include "shapetrack/sim/scenario.h"
#include "shapetrack/sim/simulation.h"

namespace shapetrack::sim {
namespace {
namespace fs = std::filesystem;

ScenarioSpec Shipped(const std::string& name) {
  const LoadResult r = LoadScenarioFile(SHAPETRACK_SOURCE_DIR "/scenarios/" + name + ".yaml");
  if (!r.scenario) throw std::runtime_error("cannot load " + name);
  return *r.scenario;
}

std::vector<TruthState> AllTruth(const ScenarioSpec& spec, TruthRate rate, std::string* scans = nullptr) {
  Simulation sim(spec, 7, rate);
  SimulationRecorder rec(sim, spec);
  std::vector<TruthState> all;
  while (!sim.Done()) {
    const SimFrame f = sim.Step();
    rec.Add(f);
    all.insert(all.end(), f.truth.begin(), f.truth.end());
  }
  if (scans) *scans = rec.ScansCsv() + rec.EgoCsv() + rec.VisibilityCsv();
  return all;
}

TEST(TruthRate, NamesRoundTrip) {
  EXPECT_EQ(ParseTruthRate("scan"), TruthRate::kScan);
  EXPECT_EQ(ParseTruthRate("physics"), TruthRate::kPhysics);
  EXPECT_FALSE(ParseTruthRate("Scan").has_value());
  EXPECT_FALSE(ParseTruthRate("").has_value());
  EXPECT_STREQ(TruthRateName(TruthRate::kScan), "scan");
  EXPECT_STREQ(TruthRateName(TruthRate::kPhysics), "physics");
}

// By default one row per body at t = k * scan_period, k = 0..frames; with kPhysics every physics
// step. The scan-time rows are exactly the physics rows at those times, and the scans (what the
// trackers get) do not depend on the rate.
TEST(TruthRate, ScanRowsAreThePhysicsRowsAtTheScanTimes) {
  ScenarioSpec spec = Shipped("pedestrian-crossing");
  spec.duration = 1.0;
  std::string scans_scan, scans_physics;
  const std::vector<TruthState> coarse = AllTruth(spec, TruthRate::kScan, &scans_scan);
  const std::vector<TruthState> fine = AllTruth(spec, TruthRate::kPhysics, &scans_physics);
  EXPECT_EQ(scans_scan, scans_physics);
  Simulation sim(spec, 7);
  EXPECT_EQ(sim.GetTruthRate(), TruthRate::kScan);
  const std::size_t bodies = sim.Objects().size() + 1;
  const int frames = sim.NumFrames();
  ASSERT_EQ(frames, 25);
  ASSERT_EQ(coarse.size(), (frames + 1) * bodies);
  const long steps = std::lround(spec.duration / spec.physics_dt);
  ASSERT_EQ(fine.size(), (steps + 1) * bodies);

  std::map<std::pair<long, std::string>, const TruthState*> by_step;
  for (const TruthState& t : fine) by_step[{std::lround(t.time / spec.physics_dt), t.object}] = &t;
  for (std::size_t i = 0; i < coarse.size(); ++i) {
    const TruthState& t = coarse[i];
    const int k = static_cast<int>(i / bodies);
    EXPECT_NEAR(t.time, k * sim.ScanPeriod(), 1e-12);
    const auto it = by_step.find({std::lround(t.time / spec.physics_dt), t.object});
    ASSERT_NE(it, by_step.end()) << t.object << " at " << t.time;
    EXPECT_NEAR(it->second->world_T_object.x, t.world_T_object.x, 1e-9);
    EXPECT_NEAR(it->second->world_T_object.y, t.world_T_object.y, 1e-9);
    EXPECT_NEAR(it->second->world_T_object.yaw, t.world_T_object.yaw, 1e-12);
    EXPECT_NEAR(it->second->velocity.x(), t.velocity.x(), 1e-9);
    EXPECT_NEAR(it->second->cog_world.y(), t.cog_world.y(), 1e-9);
    EXPECT_EQ(it->second->present, t.present);
  }
}

TEST(TruthRate, SkipToChecksItsRange) {
  ScenarioSpec spec = Shipped("pedestrian-crossing");
  spec.duration = 0.2;
  Simulation sim(spec, 1);
  EXPECT_THROW(sim.SkipTo(-1), std::invalid_argument);
  EXPECT_THROW(sim.SkipTo(sim.NumFrames() + 1), std::invalid_argument);
  sim.SkipTo(sim.NumFrames() - 1);
  const SimFrame f = sim.Step();
  EXPECT_NEAR(f.end_time, 0.2, 1e-9);
  EXPECT_TRUE(sim.Done());
}

std::map<std::string, double> FileSizes(const std::string& dir) {
  std::map<std::string, double> sizes;
  for (const auto& e : fs::directory_iterator(dir)) sizes[e.path().filename().string()] = static_cast<double>(e.file_size());
  return sizes;
}

// The estimate is honest: for shipped scenarios within 0.67-1.5x of what `simulate` writes, file by
// file where the file matters, and the truth rows are counted exactly.
TEST(OutputEstimate, WithinAFactorOfWhatSimulateWrites) {
  const std::string root = (fs::temp_directory_path() / ("st-estimate-" + std::to_string(::getpid()))).string();
  for (const std::string name : {"paper-1", "parked-pullout", "crossing-cars", "pedestrian-crossing"}) {
    for (const TruthRate rate : {TruthRate::kScan, TruthRate::kPhysics}) {
      SCOPED_TRACE(name + " " + TruthRateName(rate));
      ScenarioSpec spec = Shipped(name);
      spec.duration = std::min(spec.duration, 6.0);
      const SimulationOutputEstimate e = EstimateSimulationOutput(spec, 3, rate);
      const std::string dir = root + "/" + name + "-" + TruthRateName(rate);
      SimulateToFolder(spec, 3, dir, rate);
      const std::map<std::string, double> sizes = FileSizes(dir);
      double total = 0;
      for (const auto& [file, bytes] : sizes) total += bytes;
      EXPECT_GT(e.Total(), 0.67 * total);
      EXPECT_LT(e.Total(), 1.5 * total);
      EXPECT_GT(e.scans_csv, 0.67 * sizes.at("scans.csv"));
      EXPECT_LT(e.scans_csv, 1.5 * sizes.at("scans.csv"));
      EXPECT_NEAR(e.truth_csv, sizes.at("truth.csv"), 0.1 * sizes.at("truth.csv"));
      EXPECT_DOUBLE_EQ(e.objects_json, sizes.at("objects.json"));
      EXPECT_DOUBLE_EQ(e.scenario_yaml, sizes.at("scenario.yaml"));
      Simulation sim(spec, 3, rate);
      double rows = 0;
      while (!sim.Done())
        for (const TruthState& t : sim.Step().truth) rows += t.present ? 1 : 0;
      EXPECT_DOUBLE_EQ(e.truth_rows, rows);
    }
  }
  fs::remove_all(root);
}

// The truth rows of objects that appear and disappear during the scenario are counted exactly.
TEST(OutputEstimate, CountsTruthRowsOfAppearingObjects) {
  const LoadResult r = LoadScenarioString(
      "duration: 1\nobjects:\n  - {id: c, shape: car, appear: 0.3, disappear: 0.61, motion: {start: {x: 15, y: 0}}}\n"
      "  - {id: d, shape: car, appear: 0.5, motion: {start: {x: 25, y: 0}}}\n",
      "appear.yaml");
  ASSERT_TRUE(r.scenario);
  for (const TruthRate rate : {TruthRate::kScan, TruthRate::kPhysics}) {
    Simulation sim(*r.scenario, 1, rate);
    double rows = 0;
    while (!sim.Done())
      for (const TruthState& t : sim.Step().truth) rows += t.present ? 1 : 0;
    EXPECT_DOUBLE_EQ(EstimateSimulationOutput(*r.scenario, 1, rate).truth_rows, rows) << TruthRateName(rate);
  }
}

}  // namespace
}  // namespace shapetrack::sim
