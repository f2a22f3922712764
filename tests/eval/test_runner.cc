// The harness end to end on a short synthetic scenario: oracle association, world-frame
// outputs, determinism, the run-folder files, the pipeline association, and Monte-Carlo
// batches (thread-count independence, shards, resume, failures, re-running one run alone).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "shapetrack/eval/montecarlo.h"
#include "shapetrack/eval/runner.h"
#include "shapetrack/io/csv.h"
#include "support/test_files.h"

namespace ev = shapetrack::eval;
namespace fs = std::filesystem;

namespace {

using shapetrack::test::Slurp;
using shapetrack::test::TempDir;

// A car crossing 15 m in front of a standing ego, a static post, 2.4 s.
const char* kYaml = R"(name: unit-crossing
description: car crossing in front of the standing ego
duration: 2.4
ego:
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 0}
objects:
  - id: car
    shape: car
    motion:
      start: {x: 18, y: -8, yaw_deg: 90, speed: 6}
statics:
  - id: post
    kind: static
    shape: {box: {length: 0.5, width: 0.5}, height: [0.0, 1.5]}
    pose: {x: 12, y: 6, yaw_deg: 0}
perturbations:
  speed_scale: [0.9, 1.1]
  lateral_offset: [-0.5, 0.5]
)";

std::string ScenarioFile() {
  // Shared by tests that ctest runs in parallel processes: never removed, replaced atomically.
  static const std::string path = [] {
    const fs::path dir = fs::path(SHAPETRACK_BINARY_DIR) / "test-tmp" / "runner-scenario";
    fs::create_directories(dir);
    const std::string p = (dir / "unit.yaml").string();
    shapetrack::io::WriteFileAtomic(p, kYaml);
    return p;
  }();
  return path;
}

ev::RunOptions Options() {
  ev::RunOptions o;
  o.scenario_path = ScenarioFile();
  o.seed = 3;
  o.trackers = {"grid", "kf"};
  o.tracker_options.grid.num_particles = 30;
  o.timing = false;
  return o;
}

}  // namespace

TEST(Runner, OracleTracksOnlyMovingTargetsAndScoresThem) {
  const ev::RunResult r = ev::RunScenario(Options());
  ASSERT_EQ(r.objects.size(), 2u);  // (grid, car), (kf, car): the post and the ego are not targets
  for (const auto& o : r.objects) {
    EXPECT_EQ(o.object, "car");
    EXPECT_GT(o.metrics.at("samples"), 20) << o.tracker;
    // The car passes at 18 m: both trackers follow it within a car length, speed within 1.5 m/s.
    EXPECT_LT(o.metrics.at("position_rmse"), 2.5) << o.tracker;
    EXPECT_LT(o.metrics.at("speed_rmse"), 1.5) << o.tracker;
    EXPECT_EQ(o.metrics.at("track_losses"), 0) << o.tracker;
    EXPECT_EQ(o.metrics.count("update_ms_mean"), 0u);
    ASSERT_FALSE(o.samples.empty());
    for (const auto& s : o.samples) EXPECT_TRUE(s.step.initialized);
  }
  // Only the grid tracker has a grid to score.
  EXPECT_TRUE(std::isfinite(r.Get("grid", "car").metrics.at("cell_recall")));
  EXPECT_TRUE(std::isnan(r.Get("kf", "car").metrics.at("cell_recall")));
  EXPECT_GT(r.Get("grid", "car").metrics.at("hull_iou"), 0.05);
  EXPECT_THROW(r.Get("grid", "post"), std::out_of_range);
}

// Issue 27, "one velocity": v, yaw and (vx, vy) describe the same point (the reference, the
// center of gravity): v is the velocity's component along yaw, for every tracker, while the
// car turns (the grid's lever arm from pivot to center of gravity made them differ before).
TEST(Runner, SpeedIsTheReferenceVelocityAlongTheHeadingForEveryTracker) {
  ev::RunOptions o = Options();
  o.scenario_path = SHAPETRACK_SOURCE_DIR "/scenarios/paper-1.yaml";  // the estate turns at 30 deg/s
  o.trackers = {"grid", "kf", "ekf", "box"};
  const ev::RunResult r = ev::RunScenario(o);
  ASSERT_EQ(r.objects.size(), 4u);
  for (const auto& obj : r.objects) {
    int turning = 0;
    for (const auto& s : obj.samples) {
      const shapetrack::tracker::Vec2 heading(std::cos(s.step.yaw), std::sin(s.step.yaw));
      EXPECT_NEAR(s.step.speed, s.step.velocity.dot(heading), 1e-9) << obj.tracker << " t=" << s.step.time;
      turning += std::abs(s.step.yaw_rate) > 0.02;
    }
    if (obj.tracker == "grid") EXPECT_GT(turning, 5) << "the check needs estimates of a turn";
  }
}

TEST(Runner, SameSeedSameBytesOtherSeedOtherNumbers) {
  ev::RunOptions a = Options();
  a.out_dir = TempDir("runner-det-a").string();
  ev::RunOptions b = a;
  b.out_dir = TempDir("runner-det-b").string();
  ev::RunScenario(a);
  ev::RunScenario(b);
  for (const char* f : {"tracks.csv", "shapes.csv", "grids.jsonl", "metrics.json", "scans.csv"})
    EXPECT_EQ(Slurp(fs::path(a.out_dir) / f), Slurp(fs::path(b.out_dir) / f)) << f;
  ev::RunOptions c = Options();
  c.seed = 4;
  EXPECT_NE(ev::MetricsJson(ev::RunScenario(c)), ev::MetricsJson(ev::RunScenario(Options())));
}

TEST(Runner, RunFolderFilesFollowTheContract) {
  ev::RunOptions o = Options();
  o.out_dir = TempDir("runner-files").string();
  o.timing = true;
  const ev::RunResult r = ev::RunScenario(o);
  const fs::path d = o.out_dir;
  for (const char* f : {"scans.csv", "truth.csv", "objects.json", "ego.csv", "scenario.yaml",
                        "run.json", "tracks.csv", "shapes.csv", "grids.jsonl", "metrics.json"})
    EXPECT_TRUE(fs::exists(d / f)) << f;

  const auto run = nlohmann::json::parse(Slurp(d / "run.json"));
  EXPECT_EQ(run["scenario"], "unit-crossing");
  EXPECT_EQ(run["seed"], 3);
  EXPECT_EQ(run["association"], "oracle");
  ASSERT_EQ(run["sensors"].size(), 2u);
  for (const char* k : {"id", "x", "y", "z", "yaw", "pitch", "min_azimuth", "max_azimuth", "max_range"})
    EXPECT_TRUE(run["sensors"][0].contains(k)) << k;
  EXPECT_EQ(run["statics"][0], "post");
  EXPECT_EQ(run["collision"]["horizon"], 2.0);  // the warn_* metrics depend on these
  EXPECT_EQ(run["collision"]["step"], 0.05);
  EXPECT_EQ(run["collision"]["margin"], 0.2);

  // tracks.csv rows are world frame: close to the truth cog at the same time (kf, mean point).
  const auto tracks = shapetrack::io::CsvTable::Read(
      (d / "tracks.csv").string(),
      {"time", "tracker", "track", "object", "x", "y", "yaw", "v", "yaw_rate", "vx", "vy", "anchor_x",
       "anchor_y", "ess", "resampled", "confirmed", "moving", "coasting", "scored"});
  EXPECT_EQ(tracks.header().size(), 19u);
  // Oracle tracks: all confirmed and moving (every one is a scene-GOSPA estimate), every row
  // scored while the car is present.
  for (std::size_t i = 0; i < tracks.rows(); ++i) {
    EXPECT_EQ(tracks.Field(i, "confirmed"), "1");
    EXPECT_EQ(tracks.Field(i, "moving"), "1");
    EXPECT_EQ(tracks.Field(i, "scored"), "1");
  }
  ASSERT_GT(tracks.rows(), 40u);
  std::set<std::string> objects;
  for (std::size_t i = 0; i < tracks.rows(); ++i) objects.insert(tracks.Field(i, "object"));
  EXPECT_EQ(objects, std::set<std::string>{"car"});
  const auto& kf = r.Get("kf", "car").samples.back().step;
  bool found = false;
  for (std::size_t i = 0; i < tracks.rows(); ++i)
    if (tracks.Field(i, "tracker") == "kf" && std::abs(tracks.Number(i, "time") - kf.time) < 1e-6) {
      EXPECT_NEAR(tracks.Number(i, "x"), kf.reference.x(), 1e-3);
      EXPECT_NEAR(tracks.Number(i, "y"), kf.reference.y(), 1e-3);
      EXPECT_LT(std::hypot(tracks.Number(i, "x") - kf.true_cog.x(), tracks.Number(i, "y") - kf.true_cog.y()), 2.0);
      found = true;
    }
  EXPECT_TRUE(found);

  // grids.jsonl: two hex digits per cell.
  std::ifstream grids(d / "grids.jsonl");
  std::string line;
  int lines = 0;
  while (std::getline(grids, line)) {
    const auto g = nlohmann::json::parse(line);
    EXPECT_EQ(g["tracker"], "grid");
    EXPECT_EQ(g["p"].get<std::string>().size(), 2u * g["width"].get<int>() * g["height"].get<int>());
    EXPECT_EQ(g["world_T_grid"].size(), 3u);
    ++lines;
  }
  EXPECT_GT(lines, 20);

  const auto m = nlohmann::json::parse(Slurp(d / "metrics.json"));
  EXPECT_EQ(m["scenario"], "unit-crossing");
  for (const char* k : {"position_rmse", "velocity_rmse", "speed_rmse", "heading_rmse", "yaw_rate_rmse",
                        "lateral_velocity_mean", "lateral_velocity_max", "anchor_drift_std",
                        "anchor_drift_max", "hull_iou", "hull_coverage", "hull_excess_area",
                        "cell_precision", "cell_recall", "track_losses", "update_ms_mean", "update_ms_p99"})
    EXPECT_TRUE(m["trackers"]["grid"]["objects"]["car"].contains(k)) << k;
}

TEST(Runner, BadInputIsReported) {
  ev::RunOptions o = Options();
  ASSERT_EQ(o.Validate(), "");
  o.trackers = {"grid", "nosuch", "grid"};
  EXPECT_EQ(o.Validate().rfind("trackers: unknown tracker 'nosuch' (known: ", 0), 0u) << o.Validate();
  EXPECT_NE(o.Validate().find("; trackers: 'grid' given twice"), std::string::npos) << o.Validate();
  o = Options();
  o.association = "magic";
  EXPECT_EQ(o.Validate(), "association: 'magic' is not oracle or pipeline");
  o = Options();
  o.tracker_options.kalman.max_gap = 0;
  EXPECT_EQ(o.Validate(), "tracker_options.kalman.max_gap: must be a finite number > 0");
  try {
    ev::RunScenario(o);
    ADD_FAILURE() << "invalid options ran";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "run options: tracker_options.kalman.max_gap: must be a finite number > 0");
  }
  const fs::path dir = TempDir("runner-bad");
  std::ofstream(dir / "bad.yaml") << "name: x\nduration: -1\nnope: 3\n";
  o = Options();
  o.scenario_path = (dir / "bad.yaml").string();
  try {
    ev::RunScenario(o);
    FAIL();
  } catch (const shapetrack::io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos) << e.what();
  }
}

// `--warn-horizon 3 --warn-step 0.025 --warn-margin 0.5` changes the warnings, so run.json too.
TEST(Runner, RunJsonRecordsTheWarningSettings) {
  ev::RunOptions o = Options();
  o.trackers = {"kf"};
  o.write_grids = false;
  o.collision.horizon = 3.0;
  o.collision.step = 0.025;
  o.collision.margin = 0.5;
  o.out_dir = TempDir("runner-warn-settings").string();
  ev::RunScenario(o);
  const auto run = nlohmann::json::parse(Slurp(fs::path(o.out_dir) / "run.json"));
  EXPECT_EQ(run["collision"]["horizon"], 3.0);
  EXPECT_EQ(run["collision"]["step"], 0.025);
  EXPECT_EQ(run["collision"]["margin"], 0.5);
}

TEST(Runner, OracleAssociationHasSceneGospaWithoutFalseTracks) {
  ev::RunOptions o = Options();
  o.trackers = {"kf"};
  const ev::RunResult r = ev::RunScenario(o);
  ASSERT_TRUE(r.scene.count("kf"));
  const auto& scene = r.scene.at("kf");
  EXPECT_FALSE(scene.count("id_switches_total"));  // pipeline only
  // One oracle track per target: it is never a false track far from its object, and the car
  // is missed only in its first sweeps (two-step initialization).
  EXPECT_LT(scene.at("false_tracks_mean"), 0.05);
  EXPECT_LT(scene.at("missed_objects_mean"), 0.3);
  EXPECT_GT(scene.at("gospa_localization_mean"), 0.0);
  EXPECT_LT(scene.at("gospa_localization_mean"), 2.0);
  EXPECT_GT(scene.at("gospa_mean"), 0.0);
}

TEST(Runner, PipelineAssociationScoresMatchedTracks) {
  ev::RunOptions o = Options();
  o.association = "pipeline";
  o.trackers = {"kf"};
  const ev::RunResult r = ev::RunScenario(o);
  ASSERT_TRUE(r.scene.count("kf"));
  const auto& scene = r.scene.at("kf");
  for (const char* k : {"gospa_mean", "gospa_localization_mean", "false_tracks_mean", "missed_objects_mean",
                        "id_switches_total"})
    EXPECT_TRUE(scene.count(k)) << k;
  EXPECT_TRUE(std::isfinite(scene.at("gospa_mean")));
  // The car is tracked: its localization part is far below the cut-off c = 3 m.
  EXPECT_LT(scene.at("gospa_localization_mean"), 2.0);
  EXPECT_GT(scene.at("gospa_localization_mean"), 0.0);
  const auto& car = r.Get("kf", "car");
  EXPECT_GT(car.metrics.at("samples"), 10);
  EXPECT_LT(car.metrics.at("position_rmse"), 2.5);
}

namespace {
ev::MonteCarloOptions Mc(const std::string& dir, int jobs) {
  ev::MonteCarloOptions m;
  m.run = Options();
  m.run.trackers = {"grid", "kf"};
  m.seed = 11;
  m.runs = 4;
  m.jobs = jobs;
  m.out_dir = dir;
  m.progress = false;
  return m;
}
}  // namespace

TEST(MonteCarlo, BytesDoNotDependOnJobsOrShards) {
  const fs::path one = TempDir("mc-j1"), three = TempDir("mc-j3");
  ev::RunMonteCarlo(Mc(one.string(), 1));
  ev::RunMonteCarlo(Mc(three.string(), 3));
  EXPECT_EQ(Slurp(one / "runs.csv"), Slurp(three / "runs.csv"));
  EXPECT_EQ(Slurp(one / "summary.json"), Slurp(three / "summary.json"));
  // 4 runs x 2 trackers x (1 object + the scene row) + header.
  const std::string csv = Slurp(one / "runs.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 17);

  const fs::path s0 = TempDir("mc-s0"), s1 = TempDir("mc-s1"), merged = TempDir("mc-merged-real");
  ev::MonteCarloOptions a = Mc(s0.string(), 2), b = Mc(s1.string(), 2);
  a.shard_count = b.shard_count = 2;
  b.shard_index = 1;
  EXPECT_EQ(ev::RunMonteCarlo(a).planned, 2);
  ev::RunMonteCarlo(b);
  ev::MergeMonteCarlo({s0.string(), s1.string()}, merged.string());
  EXPECT_EQ(Slurp(merged / "runs.csv"), Slurp(one / "runs.csv"));
  EXPECT_EQ(Slurp(merged / "summary.json"), Slurp(one / "summary.json"));
}

TEST(MonteCarlo, OneRunReRunAloneGivesTheSameNumbers) {
  const fs::path dir = TempDir("mc-rerun");
  ev::RunMonteCarlo(Mc(dir.string(), 2));
  const auto records = ev::ReadMcRunFiles(dir.string());
  ASSERT_EQ(records.size(), 4u);
  ev::RunOptions o = Options();
  o.seed = records[2].seed;
  o.perturb = true;
  ev::McRunFile alone = ev::MakeMcRunFile(2, o.seed, ev::RunScenario(o));
  EXPECT_EQ(records[2].batch.size(), 64u);
  alone.batch = records[2].batch;  // the batch id is the folder's, not the run's
  EXPECT_EQ(ev::McRunFileJson(alone), ev::McRunFileJson(records[2]));
  // Perturbations differ between runs: so do the numbers.
  EXPECT_NE(records[1].metrics.at("kf").at("car").at("speed_rmse"),
            records[2].metrics.at("kf").at("car").at("speed_rmse"));
}

// A resume skips the finished runs and runs the failed ones again (issue 26: a tracker process that
// died may succeed the next time); a failure that is deterministic is recorded again, the same.
TEST(MonteCarlo, ResumeSkipsFinishedRunsAndRetriesFailedOnes) {
  const fs::path dir = TempDir("mc-resume");
  std::atomic<int> calls{0};
  auto flaky = [&](const shapetrack::sim::ScenarioSpec& s, const ev::RunOptions& o, int run) {
    ++calls;
    if (run == 2) throw std::runtime_error("injected failure in run 2");
    return ev::RunScenarioSpec(s, o);
  };
  ev::MonteCarloSummary first = ev::RunMonteCarlo(Mc(dir.string(), 2), flaky);
  EXPECT_EQ(calls.load(), 4);
  EXPECT_EQ(first.failed, 1);
  const std::string csv = Slurp(dir / "runs.csv");
  EXPECT_NE(csv.find("error,injected failure in run 2"), std::string::npos);
  const std::string summary_before = Slurp(dir / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(summary_before)["failed"], 1);

  // "Kill" the batch after 3 runs: remove one finished run and resume: run 1 and the failed run 2
  // run again, run 2 fails again with the same record.
  fs::remove(dir / "runs" / "run-000001.json");
  calls = 0;
  const ev::MonteCarloSummary second = ev::RunMonteCarlo(Mc(dir.string(), 2), flaky);
  EXPECT_EQ(calls.load(), 2);
  EXPECT_EQ(second.skipped, 2);
  EXPECT_EQ(second.ran, 2);
  EXPECT_EQ(second.failed, 1);
  EXPECT_EQ(Slurp(dir / "runs.csv"), csv);
  EXPECT_EQ(Slurp(dir / "summary.json"), summary_before);

  // A different batch in the same folder is refused.
  ev::MonteCarloOptions other = Mc(dir.string(), 1);
  other.seed = 12;
  EXPECT_THROW(ev::RunMonteCarlo(other), shapetrack::io::InputError);
  // So is the same batch with other tracker options, naming the option; threads are not identity.
  ev::MonteCarloOptions particles = Mc(dir.string(), 1);
  particles.run.tracker_options.grid.num_particles = 7;
  try {
    ev::RunMonteCarlo(particles, flaky);
    ADD_FAILURE() << "a batch with other options resumed";
  } catch (const shapetrack::io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tracker_options.grid.num_particles: "), std::string::npos) << e.what();
  }
  ev::MonteCarloOptions threads = Mc(dir.string(), 1);
  threads.run.tracker_options.grid.num_threads = 2;
  calls = 0;
  EXPECT_EQ(ev::RunMonteCarlo(threads, flaky).skipped, 3);
  EXPECT_EQ(calls.load(), 1);  // only the failed run 2

  // A failure that goes away: the retried run replaces its error record.
  auto healed = [&](const shapetrack::sim::ScenarioSpec& s, const ev::RunOptions& o, int) {
    ++calls;
    return ev::RunScenarioSpec(s, o);
  };
  calls = 0;
  const ev::MonteCarloSummary third = ev::RunMonteCarlo(Mc(dir.string(), 2), healed);
  EXPECT_EQ(calls.load(), 1);
  EXPECT_EQ(third.failed, 0);
  EXPECT_EQ(Slurp(dir / "runs.csv").find("injected failure"), std::string::npos);
}

// Named instances (issue 26, A/B in one batch): "kf@same" with the run's own options runs
// exactly as "kf" (the kf draws no random numbers); "kf@noisy" with its own runs otherwise; run.json
// holds each instance's options.
TEST(Runner, TrackerInstancesRunWithTheirOwnOptions) {
  ev::RunOptions o = Options();
  o.trackers = {"kf", "kf@same", "kf@noisy"};
  o.instance_options["kf@same"] = ev::InstanceOptions{o.tracker_options, o.pipeline_options};
  ev::InstanceOptions noisy{o.tracker_options, o.pipeline_options};
  noisy.tracker.kalman.measurement_sigma = 2.0;
  noisy.tracker.kalman.accel_sigma = 0.2;
  o.instance_options["kf@noisy"] = noisy;
  ASSERT_EQ(o.Validate(), "");
  const fs::path dir = TempDir("runner-instances");
  o.out_dir = dir.string();
  const ev::RunResult r = ev::RunScenario(o);
  const auto& kf = r.Get("kf", "car").metrics;
  const auto& same = r.Get("kf@same", "car").metrics;
  const auto& noisy_m = r.Get("kf@noisy", "car").metrics;
  for (const char* k : {"position_rmse", "speed_rmse", "heading_rmse"}) {
    EXPECT_EQ(kf.at(k), same.at(k)) << k;
    EXPECT_NE(kf.at(k), noisy_m.at(k)) << k;
  }
  const auto run = nlohmann::json::parse(Slurp(dir / "run.json"));
  const auto& inst = run["tracker_options"]["instances"];
  ASSERT_TRUE(inst.is_object()) << run["tracker_options"].dump();
  EXPECT_EQ(inst.size(), 2u);
  EXPECT_EQ(inst["kf@noisy"]["kalman"]["measurement_sigma"], 2.0);
  EXPECT_EQ(inst["kf@same"]["kalman"]["measurement_sigma"], run["tracker_options"]["kalman"]["measurement_sigma"]);
  const auto m = nlohmann::json::parse(Slurp(dir / "metrics.json"));
  EXPECT_TRUE(m["trackers"].contains("kf@noisy"));
}

TEST(Runner, InstanceOptionsMustNameAListedInstance) {
  ev::RunOptions o = Options();
  o.instance_options["grid@fine"] = ev::InstanceOptions{o.tracker_options, o.pipeline_options};
  EXPECT_NE(o.Validate().find("instances.grid@fine: options for an instance that is not among the trackers (grid,kf)"),
            std::string::npos)
      << o.Validate();
  o.trackers = {"grid", "grid@fine"};
  o.instance_options["grid@fine"].tracker.grid.num_particles = 0;
  EXPECT_NE(o.Validate().find("instances.grid@fine.tracker_options.grid.num_particles"), std::string::npos)
      << o.Validate();
  o.instance_options.clear();
  o.instance_options["grid"] = ev::InstanceOptions{o.tracker_options, o.pipeline_options};
  EXPECT_NE(o.Validate().find("instances.grid: not a tracker instance"), std::string::npos) << o.Validate();
}
