// The paper's Scenario 1 (Sec. VI-A, Fig. 6) on scenarios/paper-1.yaml at 0.05 m cells with 100
// particles, fixed seeds, oracle association: once the turning car has been seen from several
// sides (front, right side, back) its extracted convex hull overlaps the truth outline, and the
// fixed anchor stays on the same spot of the car. Measured values: docs/accuracy.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "shapetrack/eval/runner.h"
#include "shapetrack/eval/statistics.h"

namespace ev = shapetrack::eval;

TEST(AccuracyPaper1, HullOverlapsTruthAndAnchorStaysPut) {
  std::vector<double> iou, coverage, drift, drift_kf, recall;
  for (int seed : {1, 2, 3, 4}) {
    ev::RunOptions o;
    o.scenario_path = SHAPETRACK_SOURCE_DIR "/scenarios/paper-1.yaml";
    o.seed = seed;
    o.trackers = {"grid", "kf"};
    o.tracker_options.grid.cell_size = 0.05;
    o.tracker_options.grid.num_particles = 100;
    o.timing = false;
    const ev::RunResult r = ev::RunScenario(o);
    const ev::MetricMap& g = r.Get("grid", "estate").metrics;
    const ev::MetricMap& k = r.Get("kf", "estate").metrics;
    std::printf("paper-1 seed %d: grid hull_iou %.3f coverage %.3f excess %.2f m2 cell precision %.3f "
                "recall %.3f anchor_drift_std %.3f max %.3f track_losses %.0f; kf anchor_drift_std %.3f\n",
                seed, g.at("hull_iou"), g.at("hull_coverage"), g.at("hull_excess_area"),
                g.at("cell_precision"), g.at("cell_recall"), g.at("anchor_drift_std"),
                g.at("anchor_drift_max"), g.at("track_losses"), k.at("anchor_drift_std"));
    // Final shape: after the turn the front, right side and back have been seen.
    EXPECT_GT(g.at("hull_iou"), 0.25) << "seed " << seed;
    EXPECT_GT(g.at("hull_coverage"), 0.5) << "seed " << seed;
    // The anchor is fixed on the car: far less drift than the mean point of the Kalman filter.
    EXPECT_LT(g.at("anchor_drift_std"), 1.2) << "seed " << seed;
    EXPECT_LT(g.at("anchor_drift_std"), 0.7 * k.at("anchor_drift_std")) << "seed " << seed;
    EXPECT_EQ(g.at("track_losses"), 0) << "seed " << seed;
    iou.push_back(g.at("hull_iou"));
    coverage.push_back(g.at("hull_coverage"));
    drift.push_back(g.at("anchor_drift_std"));
    drift_kf.push_back(k.at("anchor_drift_std"));
    recall.push_back(g.at("cell_recall"));
  }
  const ev::Summary si = ev::Summarize(iou), sd = ev::Summarize(drift), sk = ev::Summarize(drift_kf),
                    sc = ev::Summarize(coverage), sr = ev::Summarize(recall);
  std::printf("paper-1 over %d seeds: hull_iou %.3f +- %.3f (min %.3f), coverage %.3f, cell_recall %.3f, "
              "anchor_drift_std grid %.3f +- %.3f, kf %.3f +- %.3f\n",
              si.n, si.mean, si.std, si.p5, sc.mean, sr.mean, sd.mean, sd.std, sk.mean, sk.std);
  EXPECT_GT(si.mean, 0.35);
  EXPECT_LT(sd.mean, 0.9);
}
