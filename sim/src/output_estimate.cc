#include "shapetrack/sim/output_estimate.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "shapetrack/sim/recorder.h"

namespace shapetrack::sim {
namespace {

// Indices k in [0, last] with appear <= k * h < disappear.
double TimesPresent(double appear, double disappear, double h, long long last) {
  const long long lo = std::max(0LL, static_cast<long long>(std::ceil(appear / h - 1e-9)));
  long long hi = last;
  if (std::isfinite(disappear)) hi = std::min(last, static_cast<long long>(std::ceil(disappear / h - 1e-9)) - 1);
  return hi >= lo ? static_cast<double>(hi - lo + 1) : 0.0;
}

}  // namespace

SimulationOutputEstimate EstimateSimulationOutput(const ScenarioSpec& spec, uint64_t seed, TruthRate rate,
                                                  int probe_scans) {
  Simulation sim(spec, seed, rate);
  SimulationRecorder rec(sim, spec);
  SimulationOutputEstimate e;
  e.frames = sim.NumFrames();
  e.objects_json = static_cast<double>(rec.ObjectsJson().size());
  e.scenario_yaml = static_cast<double>(rec.ScenarioYaml().size());
  for (const ObjectInfo& o : sim.Objects())
    if (!o.is_static) ++e.targets;

  // Truth rows: every present body at every truth time (docs/outputs.md, truth.csv).
  const double h = rate == TruthRate::kPhysics ? sim.PhysicsDt() : sim.ScanPeriod();
  const long long last = rate == TruthRate::kPhysics
                             ? static_cast<long long>(std::floor(e.frames * sim.ScanPeriod() / h + 1e-9))
                             : e.frames;
  e.truth_rows = static_cast<double>(last + 1);  // the ego
  for (const ObjectInfo& o : sim.Objects()) e.truth_rows += TimesPresent(o.appear, o.disappear, h, last);

  // Probe scans spread evenly from the first to the last.
  std::set<int> probes;
  const int n = std::max(1, std::min(probe_scans, e.frames));
  for (int i = 0; i < n && e.frames > 0; ++i)
    probes.insert(n == 1 ? 0 : static_cast<int>(std::lround(static_cast<double>(i) * (e.frames - 1) / (n - 1))));
  double truth_rows = 0, points = 0, seen = 0;
  const std::size_t scans_header = rec.ScansCsv().size(), truth_header = rec.TruthCsv().size();
  const std::size_t ego_header = rec.EgoCsv().size(), vis_header = rec.VisibilityCsv().size();
  SimFrame frame;
  for (int k : probes) {
    sim.SkipTo(k);
    sim.StepInto(&frame);
    rec.Add(frame);
    for (const TruthState& t : frame.truth) truth_rows += t.present ? 1.0 : 0.0;
    std::set<std::string> with_returns;
    for (const ObjectScanStats& st : frame.stats)
      if (st.points > 0) with_returns.insert(st.object);
    for (const ObjectInfo& o : sim.Objects())
      if (!o.is_static && with_returns.count(o.id)) ++seen;
    for (const auto& s : frame.scans) points += static_cast<double>(s.points.size());
  }
  const double scans_bytes = static_cast<double>(rec.ScansCsv().size() - scans_header);
  const double truth_bytes = static_cast<double>(rec.TruthCsv().size() - truth_header);
  const double ego_bytes = static_cast<double>(rec.EgoCsv().size() - ego_header);
  const double vis_bytes = static_cast<double>(rec.VisibilityCsv().size() - vis_header);
  const double probed = static_cast<double>(std::max<std::size_t>(1, probes.size()));
  const double frames = static_cast<double>(e.frames);
  e.points_per_scan = points / probed;
  e.seen_targets_per_scan = seen / probed;
  e.scans_csv = static_cast<double>(scans_header) + scans_bytes / probed * frames;
  e.ego_csv = static_cast<double>(ego_header) + ego_bytes / probed * frames;
  e.visibility_csv = static_cast<double>(vis_header) + vis_bytes / probed * frames;
  // ~95 bytes a row if no probe row was present (larger coordinates take more digits).
  const double per_truth_row = truth_rows > 0 ? truth_bytes / truth_rows : 95.0;
  e.truth_csv = static_cast<double>(truth_header) + per_truth_row * e.truth_rows;
  return e;
}

}  // namespace shapetrack::sim
