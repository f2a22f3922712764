// The pre-crash evaluation on simulated truth and through the runner: the reference warning
// equals the actual collision when the true motion has constant speed and turn rate (and not
// when the ego brakes); the shipped pre-crash scenarios have the geometry their comments state
// in every perturbed run of the documented 30-run batch; a run writes warnings.csv and the warn_*
// metrics, reproducibly, and the sweep at the trackers' own settings gives their own warnings.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "shapetrack/eval/collision_evaluator.h"
#include "shapetrack/eval/montecarlo.h"
#include "shapetrack/eval/runner.h"
#include "shapetrack/eval/warnings.h"
#include "shapetrack/sim/scenario.h"
#include "shapetrack/tracker/common/random.h"
#include "support/test_files.h"

namespace ev = shapetrack::eval;
namespace sim = shapetrack::sim;
namespace fs = std::filesystem;

namespace {

using shapetrack::test::Slurp;
using shapetrack::test::TempDir;

// The ego drives straight at 15 m/s; the car turns left at a constant 15 deg/s and 7 m/s (a
// 26.7 m circle about (13.3, -14)) across the ego's path; they overlap for t in [2.06, 2.4] s.
const char* kConstantTurn = R"(name: constant-turn
duration: 5
ego:
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 15}
objects:
  - id: turner
    shape: car
    motion:
      start: {x: 40, y: -14, yaw_deg: 90, speed: 7}
      segments:
        - {duration: 30, yaw_rate_deg: 15}
)";

sim::ScenarioSpec Load(const std::string& yaml) {
  const sim::LoadResult r = sim::LoadScenarioString(yaml, "inline.yaml");
  if (!r.scenario) {
    std::string e;
    for (const auto& d : r.errors) e += d.ToString() + "\n";
    throw std::runtime_error(e);
  }
  return *r.scenario;
}

// Sweeps without estimates: every sample holds the reference and the actual collision.
std::vector<ev::WarningSample> TruthTimeline(const sim::ScenarioSpec& spec, const std::string& object, double margin) {
  const sim::Simulation s(spec, 1);
  ev::CollisionOptions o;
  o.margin = margin;
  ev::CollisionEvaluator e(s, {"kf"}, {object}, o);
  const double p = s.ScanPeriod();
  for (int i = 0; (i + 1) * p <= s.Duration() + 1e-9; ++i) {
    sim::SimFrame f;
    f.start_time = i * p;
    f.end_time = (i + 1) * p;
    e.EndFrame(f);
  }
  return e.Samples(0, 0);
}

}  // namespace

TEST(CollisionReference, EqualsTheActualCollisionUnderConstantTurnRate) {
  const auto samples = TruthTimeline(Load(kConstantTurn), "turner", 0.0);
  ASSERT_GT(samples.size(), 100u);
  int both = 0;
  for (const ev::WarningSample& s : samples) {
    EXPECT_EQ(s.reference_warn, s.actual) << "t = " << s.time;
    if (s.reference_warn && s.actual) {
      EXPECT_NEAR(s.reference_ttc, s.actual_ttc, 2e-3) << "t = " << s.time;
      ++both;
    }
  }
  // Not vacuous: the warning starts one horizon before the overlap and lasts through it.
  EXPECT_GT(both, 40);
  EXPECT_LT(both, static_cast<int>(samples.size()) - 20);
  const ev::MetricMap m = ev::WarningMetrics(samples, 0.04);
  EXPECT_EQ(m.at("warn_actual_events"), 1);
  EXPECT_NEAR(m.at("warn_reference_lead_time"), 2.0, 0.05);  // a full horizon ahead
}

TEST(CollisionReference, DiffersFromTheActualCollisionWhenTheEgoBrakes) {
  std::string yaml = kConstantTurn;
  const std::string from = "    start: {x: 0, y: 0, yaw_deg: 0, speed: 15}\n";
  yaml.replace(yaml.find(from), from.size(), from + "    segments:\n      - {duration: 1}\n      - {duration: 4, acceleration: -3}\n");
  const auto samples = TruthTimeline(Load(yaml), "turner", 0.0);
  int differ = 0;
  for (const ev::WarningSample& s : samples) differ += s.reference_warn != s.actual;
  EXPECT_GT(differ, 0);  // constant-speed prediction of a braking ego: the reference overrates
}

// The geometry stated in scenarios/{crash,cut-in,near-miss}.yaml, for the unperturbed scenario
// and for each of the 30 perturbed runs of `shapetrack mc SCENARIO --runs 30` (seed 1).
TEST(PreCrashScenarios, GeometryHoldsInEveryPerturbedRunOfTheBatch) {
  struct Case {
    const char* file;
    const char* object;
    double gap_lo, gap_hi;           // min gap range (0, 0 = must overlap)
    double overlap_lo, overlap_hi;   // first overlap time range (crash only)
  };
  const Case cases[] = {{"crash", "turning", 0.0, 0.0, 2.6, 3.4},
                        {"cut-in", "cutter", 0.33, 0.67, 0, 0},
                        {"near-miss", "oncoming", 0.24, 0.36, 0, 0}};
  for (const Case& c : cases) {
    const sim::ScenarioSpec base =
        ev::LoadScenarioOrThrow(std::string(SHAPETRACK_SOURCE_DIR) + "/scenarios/" + c.file + ".yaml");
    ASSERT_FALSE(base.perturbations.Empty()) << c.file;
    for (int run = -1; run < 30; ++run) {
      const uint64_t seed = run < 0 ? 1 : ev::MonteCarloRunSeed(1, run);
      const sim::ScenarioSpec spec =
          run < 0 ? base : sim::ApplyPerturbations(base, shapetrack::tracker::DeriveSeed(seed, "perturbation"));
      const sim::Simulation s(spec, 1);
      const ev::TrueGap g = ev::TrueMinimumGap(s, c.object, 0.0, s.Duration(), 0.005);
      const std::string where = std::string(c.file) + " run " + std::to_string(run);
      if (c.gap_hi == 0.0) {
        EXPECT_EQ(g.min_gap, 0.0) << where;
        EXPECT_GE(g.first_overlap, c.overlap_lo) << where;
        EXPECT_LE(g.first_overlap, c.overlap_hi) << where;
      } else {
        EXPECT_TRUE(std::isnan(g.first_overlap)) << where;
        EXPECT_GE(g.min_gap, c.gap_lo) << where;
        EXPECT_LE(g.min_gap, c.gap_hi) << where;
      }
    }
  }
}

TEST(PreCrashRun, WritesWarningsAndMetricsReproducibly) {
  ev::RunOptions o;
  o.scenario_path = std::string(SHAPETRACK_SOURCE_DIR) + "/scenarios/crash.yaml";
  o.seed = 2;
  o.trackers = {"grid", "kf", "box"};
  o.tracker_options.grid.num_particles = 40;
  o.timing = false;
  o.write_grids = false;
  o.out_dir = TempDir("precrash-run-a").string();
  const ev::RunResult r = ev::RunScenario(o);
  ev::RunOptions b = o;
  b.out_dir = TempDir("precrash-run-b").string();
  b.tracker_options.grid.num_threads = 2;
  ev::RunScenario(b);
  const std::string csv = Slurp(fs::path(o.out_dir) / "warnings.csv");
  EXPECT_EQ(csv, Slurp(fs::path(b.out_dir) / "warnings.csv"));  // same seed, other thread count
  EXPECT_EQ(csv.rfind(ev::kWarningsHeader, 0), 0u);

  for (const char* t : {"grid", "kf", "box"}) {
    const ev::MetricMap& m = r.Get(t, "turning").metrics;
    // The crash is in the truth: one actual collision, foreseen by the reference a horizon ahead.
    EXPECT_EQ(m.at("warn_actual_events"), 1) << t;
    EXPECT_GT(m.at("warn_reference_lead_time"), 1.0) << t;
    EXPECT_TRUE(std::isfinite(m.at("warn_lead_time"))) << t;
    EXPECT_EQ(m.count("warn_missed@box0") == 1, std::string(t) == "box") << t;
    EXPECT_EQ(m.count("warn_missed@hull0.8") == 1, std::string(t) == "grid") << t;
  }
  // The sweep at each tracker's own setting gives its own warnings: the box tracker's hull is its
  // box, and the grid tracker's hull threshold is 0.8.
  ASSERT_EQ(o.tracker_options.grid.hull_threshold, 0.8);
  const std::pair<std::string, std::string> own[] = {{"box", "@box0"}, {"grid", "@hull0.8"}};
  for (const auto& [t, suffix] : own) {
    const ev::MetricMap& m = r.Get(t, "turning").metrics;
    for (const char* name : {"warn_false_per_min", "warn_missed_actual", "warn_lead_time"})
      EXPECT_NEAR(m.at(name + suffix), m.at(name), 1e-9) << t << " " << name;
  }
  // metrics.json agrees with the metrics recomputed from the run folder's warnings.csv.
  const auto json = nlohmann::json::parse(Slurp(fs::path(o.out_dir) / "metrics.json"));
  const auto again = ev::WarningMetricsFromRunFolder(o.out_dir);
  for (const char* t : {"grid", "kf", "box"}) {
    const auto& stored = json["trackers"][t]["objects"]["turning"];
    for (const auto& [name, value] : again.at({t, "turning"})) {
      ASSERT_TRUE(stored.contains(name)) << name;
      if (stored[name].is_null())
        EXPECT_TRUE(std::isnan(value)) << t << " " << name;
      else
        EXPECT_NEAR(stored[name].get<double>(), value, 2e-3) << t << " " << name;  // csv: 4-6 decimals
    }
  }
}
