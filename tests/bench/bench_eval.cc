// Monte-Carlo throughput of the harness: whole paper-2 runs (simulate + oracle association +
// grid and kf trackers + scoring, no files written) per minute on one thread, and the
// shape scores alone.
#include <benchmark/benchmark.h>

#include <cmath>

#include "shapetrack/eval/montecarlo.h"
#include "shapetrack/eval/runner.h"
#include "shapetrack/eval/shape_metrics.h"

namespace ev = shapetrack::eval;

static void BM_PaperTwoMonteCarloRun(benchmark::State& state) {
  const auto spec = ev::LoadScenarioOrThrow(SHAPETRACK_SOURCE_DIR "/scenarios/paper-2.yaml");
  ev::RunOptions o;
  o.scenario_path = SHAPETRACK_SOURCE_DIR "/scenarios/paper-2.yaml";
  o.trackers = {"grid", "kf"};
  o.timing = false;
  o.keep_samples = false;
  int i = 0;
  for (auto _ : state) {
    o.seed = ev::MonteCarloRunSeed(1, i++);
    benchmark::DoNotOptimize(ev::RunScenarioSpec(spec, o));
  }
  // kIsRate divides by the elapsed seconds: 60 x runs / s = runs per minute (shown with "/s").
  state.counters["runs_per_minute"] =
      benchmark::Counter(60.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PaperTwoMonteCarloRun)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_HullScore(benchmark::State& state) {
  shapetrack::tracker::Polygon truth, hull;
  for (int k = 0; k < 24; ++k) {
    const double a = 2 * M_PI * k / 24;
    truth.emplace_back(2.4 * std::cos(a), 0.9 * std::sin(a));
    hull.emplace_back(0.2 + 2.3 * std::cos(a), 0.1 + 0.95 * std::sin(a));
  }
  for (auto _ : state) benchmark::DoNotOptimize(ev::ScoreHull(truth, hull));
}
BENCHMARK(BM_HullScore);

static void BM_GridCellScore(benchmark::State& state) {
  // A 0.05 m grid of 120 x 60 cells around a 4.8 x 1.8 m car outline.
  shapetrack::tracker::GridShape g;
  g.cell_size = 0.05;
  g.width = 120;
  g.height = 60;
  g.probability.assign(static_cast<std::size_t>(g.width) * g.height, 0.5f);
  for (int ix = 12; ix < 108; ++ix) g.probability[12 * g.width + ix] = 0.9f;
  const shapetrack::tracker::Polygon truth{{0.6, 0.6}, {5.4, 0.6}, {5.4, 2.4}, {0.6, 2.4}};
  for (auto _ : state)
    benchmark::DoNotOptimize(ev::ScoreGridCells(g, shapetrack::tracker::Pose2{}, truth));
}
BENCHMARK(BM_GridCellScore);
