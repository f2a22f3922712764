// The physical LD-MRS model (`model: ldmrs`, sim/src/sensors/ldmrs.cc, docs/sensor.md): each
// effect against an expectation computed here by hand from the geometry and the model's
// definition (footprint sampled at the sub-ray centres, energy remission * cos(incidence) /
// range^2, detection Phi(ln(E / E50) / spread), E50 from "90 % at range_10 for 10 %").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <tuple>
#include <map>
#include <set>
#include <string>

#include "shapetrack/sim/recorder.h"
#include "shapetrack/sim/scenario.h"
#include "shapetrack/sim/sensor_model.h"
#include "shapetrack/sim/simulation.h"
#include "ldmrs_by_hand.h"

namespace shapetrack::sim {
namespace {

constexpr double kLdmrsDeg = M_PI / 180.0;
using by_hand::Detect;
using by_hand::E50;
using by_hand::kZ90;
using by_hand::Offsets;
using by_hand::Phi;

// One noise-free sensor at the origin looking along +x, mounted at height z.
std::string Yaml(const std::string& statics, double z, const std::string& model = "ldmrs",
                 double duration = 2.0, const std::string& extra = "") {
  return "duration: " + std::to_string(duration) + (statics.empty() ? "\nstatics: []\n" : "\nstatics:\n" + statics) +
         "sensors:\n  - {x: 0, y: 0, z: " + std::to_string(z) +
         ", yaw_deg: 0, range_sigma: 0, azimuth_jitter_deg: 0, dropout_rate: 0, range_resolution: 0,"
         " incidence_onset_deg: 89.99, incidence_max_deg: 90, ground: false, model: " + model + extra + "}\n";
}

std::string Box(const std::string& id, double x0, double x1, double y0, double y1, double z0, double z1,
                const std::string& material) {
  // Object frame at (x0, 0): vertices stay within the loader's 100 m of the origin.
  auto n = [](double v) { return std::to_string(v); };
  const double l = x1 - x0;
  return "  - id: " + id + "\n    shape: {polygon: [[0, " + n(y0) + "], [" + n(l) + ", " + n(y0) + "], [" + n(l) + ", " +
         n(y1) + "], [0, " + n(y1) + "]], height: [" + n(z0) + ", " + n(z1) + "], material: " + material +
         "}\n    pose: {x: " + n(x0) + ", y: 0, yaw_deg: 0}\n";
}

ScenarioSpec LoadLdmrs(const std::string& yaml) {
  const LoadResult r = LoadScenarioString(yaml, "ldmrs.yaml");
  std::string all;
  for (const auto& e : r.errors) all += e.ToString() + "\n";
  EXPECT_TRUE(r.scenario) << all << yaml;
  return r.scenario ? *r.scenario : ScenarioSpec{};
}

struct Collected {
  std::vector<tracker::ScanPoint> points;
  std::vector<PointTruth> truth;
  int scans = 0;
};
Collected RunSim(const ScenarioSpec& spec, uint64_t seed = 3) {
  Simulation sim(spec, seed);
  Collected c;
  while (!sim.Done()) {
    const SimFrame f = sim.Step();
    ++c.scans;
    for (std::size_t i = 0; i < f.scans[0].points.size(); ++i) {
      c.points.push_back(f.scans[0].points[i]);
      c.truth.push_back(f.point_truth[0][i]);
    }
  }
  return c;
}

// A flat wall of 10 % remission facing the sensor at distance D: the detection fraction of the
// beams within 5 deg of the boresight follows the analytic probability, which is 90 % at 50 m.
TEST(Ldmrs, FlatWallDetectionFractionFollowsRange) {
  const LdmrsPhysics ph;
  const double z = 5.0;  // high mount: no sub-ray meets the ground before the wall
  for (double D : {30.0, 45.0, 50.0, 55.0, 65.0}) {
    const ScenarioSpec spec =
        LoadLdmrs(Yaml(Box("wall", D, D + 0.5, -30, 30, 0, 12, "{remission: 0.1}"), z));
    const auto model = MakeSensorModel(spec.sensors[0], 1);
    double expected = 0.0, var = 0.0;
    int trials_per_scan = 0;
    std::set<std::pair<double, int>> beams;  // (azimuth, layer) in the window
    for (const SweepBeam& b : model->Beams()) {
      if (std::abs(b.azimuth) > 5.0 * kLdmrsDeg) continue;
      for (int l : b.layers) {
        double energy = 0.0;
        for (double dh : Offsets(ph.subrays_h, ph.divergence_h)) {
          for (double dv : Offsets(ph.subrays_v, ph.divergence_v)) {
            const double a = b.azimuth + dh, e = spec.sensors[0].layers[static_cast<std::size_t>(l)].elevation + dv;
            const double r = D / std::cos(a) / std::cos(e);
            energy += 0.1 * std::cos(a) * std::cos(e) / (r * r) / (ph.subrays_h * ph.subrays_v);
          }
        }
        const double p = Detect(ph, energy);
        expected += p;
        var += p * (1 - p);
        ++trials_per_scan;
        beams.insert({b.azimuth, l});
      }
    }
    const Collected c = RunSim(spec);
    int hits = 0;
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const auto& p = c.points[i];
      if (std::abs(p.azimuth) <= 5.0 * kLdmrsDeg && c.truth[i].label == "wall") ++hits;
    }
    const double n = static_cast<double>(trials_per_scan) * c.scans;
    const double fraction = hits / n, p_expected = expected / trials_per_scan;
    const double tol = 4.0 * std::sqrt(var * c.scans) / n + 0.01;
    EXPECT_NEAR(fraction, p_expected, tol) << "wall at " << D << " m";
    if (D == 50.0) EXPECT_NEAR(p_expected, 0.9, 0.02) << "the data-sheet anchor: 10 % remission at 50 m";
    RecordProperty("detect_" + std::to_string(static_cast<int>(D)) + "m", std::to_string(fraction));
  }
}

// A retro-reflector (remission 0.8 x gain 20) at 150 and 250 m, far beyond the 50 m of 10 %
// remission, is detected on every beam; a 10 % wall at 150 m never; nothing beyond max_range.
TEST(Ldmrs, RetroReflectorIsSeenBeyondTheTenPercentRange) {
  const LdmrsPhysics ph;
  for (double D : {150.0, 250.0}) {
    EXPECT_GT(Detect(ph, 16.0 / (D * D) * 0.98), 0.999);  // by hand: full footprint, cos ~ 1
    const Collected retro = RunSim(LoadLdmrs(Yaml(Box("plate", D, D + 0.5, -5, 5, 0, 20, "retro_reflector"), 5.0, "ldmrs", 0.4)));
    const Collected dark = RunSim(LoadLdmrs(Yaml(Box("plate", D, D + 0.5, -5, 5, 0, 20, "{remission: 0.1}"), 5.0, "ldmrs", 0.4)));
    const auto model = MakeSensorModel(LoadLdmrs(Yaml("", 5.0)).sensors[0], 1);
    int trials = 0;
    for (const SweepBeam& b : model->Beams()) {
      if (std::abs(D * std::tan(b.azimuth)) < 4.5) trials += static_cast<int>(b.layers.size());
    }
    int seen = 0;
    for (std::size_t i = 0; i < retro.points.size(); ++i) seen += retro.truth[i].label == "plate" ? 1 : 0;
    EXPECT_GE(seen, trials * retro.scans) << D << " m";
    EXPECT_EQ(dark.points.size(), 0u) << D << " m: " << Detect(ph, 0.1 / (D * D));
  }
  const Collected beyond = RunSim(LoadLdmrs(Yaml(Box("plate", 305, 306, -20, 20, 0, 20, "retro_reflector"), 5.0, "ldmrs", 0.4)));
  EXPECT_EQ(beyond.points.size(), 0u);
}

// A pole whose left half-plane edge lies on the beam at azimuth 0: that beam's two horizontal
// sub-rays split between the pole (20 m) and the wall behind it. With the wall 0.5 m behind
// (closer than echo_separation) the beam returns one mixed echo at the energy-weighted range;
// with the wall 5 m behind, two echoes (pole first, flagged transparent).
TEST(Ldmrs, ThinPoleMakesMixedPixelsAtItsEdge) {
  const LdmrsPhysics ph;
  ASSERT_EQ(ph.subrays_h, 2);
  for (double gap : {0.5, 5.0}) {
    const double rp = 20.0, rw = 20.0 + gap;
    const std::string statics = Box("pole", rp, rp + 0.15, 0.0, 0.15, 0, 12, "{remission: 0.5}") +
                                Box("wall", rw, rw + 0.5, -10, 10, 0, 12, "{remission: 0.5}");
    const Collected c = RunSim(LoadLdmrs(Yaml(statics, 5.0, "ldmrs", 0.4)));
    // By hand: at azimuth 0 one sub-ray column on each surface; elevations as the layer's.
    int mixed = 0, doubles = 0;
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const auto& p = c.points[i];
      const double e = LoadLdmrs(Yaml("", 5.0)).sensors[0].layers[static_cast<std::size_t>(p.layer)].elevation;
      const double slant_p = rp / std::cos(e), slant_w = rw / std::cos(e);
      if (std::abs(p.azimuth) > 1.0 * kLdmrsDeg) continue;
      if (std::abs(p.azimuth) > 1e-9) {
        EXPECT_EQ(p.echo, 0);
        EXPECT_TRUE(std::abs(p.range - slant_p) < 0.01 || std::abs(p.range - slant_w) < 0.01) << p.range;
        continue;
      }
      const double ep = 1.0 / (slant_p * slant_p), ew = 1.0 / (slant_w * slant_w);  // per column
      if (gap < ph.echo_separation) {
        const double r_mix = (ep * slant_p + ew * slant_w) / (ep + ew);
        EXPECT_NEAR(p.range, r_mix, 0.01);
        EXPECT_EQ(c.truth[i].label, "pole");
        EXPECT_NEAR(c.truth[i].share, ep / (ep + ew), 0.01);
        EXPECT_GT(p.echo_width, ph.pulse_width + gap * 0.99);  // the two surfaces widen the echo
        ++mixed;
      } else {
        if (p.echo == 0) {
          EXPECT_NEAR(p.range, slant_p, 0.01);
          EXPECT_EQ(p.flags & kFlagTransparent, kFlagTransparent);
          EXPECT_EQ(c.truth[i].label, "pole");
        } else {
          EXPECT_EQ(p.echo, 1);
          EXPECT_NEAR(p.range, slant_w, 0.01);
          EXPECT_EQ(p.flags & kFlagTransparent, 0);
          EXPECT_EQ(c.truth[i].label, "wall");
          ++doubles;
        }
      }
    }
    // The beam at azimuth 0 fires layer pair {0, 1} (firing 200 of 0.25 deg from +50 deg).
    if (gap < ph.echo_separation) EXPECT_EQ(mixed, 2 * c.scans); else EXPECT_EQ(doubles, 2 * c.scans);
  }
}

// A pane of glass (transmission 0.7, remission 0.05) at 10 m before a wall at 20 m: every beam
// through it returns two echoes, the pane's (transparent flag) and the wall's.
TEST(Ldmrs, WindowGivesTwoEchoes) {
  const LdmrsPhysics ph;
  const double e_glass = 0.05 / 100.0, e_wall = 0.7 * 0.5 / 400.0;  // by hand, normal incidence
  EXPECT_GT(Detect(ph, e_glass * 0.99), 0.9999);
  EXPECT_GT(Detect(ph, e_wall * 0.99), 0.9999);
  const std::string statics = Box("pane", 10, 10.02, -2, 2, 0, 12, "glass") + Box("wall", 20, 20.5, -10, 10, 0, 12, "{remission: 0.5}");
  const Collected c = RunSim(LoadLdmrs(Yaml(statics, 5.0, "ldmrs", 0.4)));
  std::map<std::pair<double, int>, std::vector<std::size_t>> by_beam;  // (time, layer)
  for (std::size_t i = 0; i < c.points.size(); ++i) by_beam[{c.points[i].time, c.points[i].layer}].push_back(i);
  int through = 0;
  for (const auto& [key, idx] : by_beam) {
    const auto& first = c.points[idx[0]];
    if (std::abs(10.0 * std::tan(first.azimuth)) > 1.9) continue;  // clear of the pane's edges
    ASSERT_EQ(idx.size(), 2u);
    EXPECT_EQ(c.truth[idx[0]].label, "pane");
    EXPECT_EQ(c.truth[idx[1]].label, "wall");
    EXPECT_EQ(c.points[idx[0]].echo, 0);
    EXPECT_EQ(c.points[idx[1]].echo, 1);
    EXPECT_EQ(c.points[idx[0]].flags, kFlagTransparent);
    EXPECT_EQ(c.points[idx[1]].flags, 0);
    EXPECT_NEAR(c.points[idx[0]].p_vehicle.x(), 10.0, 0.01);
    EXPECT_NEAR(c.points[idx[1]].p_vehicle.x(), 20.0, 0.01);
    ++through;
  }
  EXPECT_GT(through, 20 * c.scans);
}

// The car template's skin: seen broadside at window height (sensor at 1.2 m, the side 7.1 m
// away, glass from 0.95 m up, a wall at 15 m behind), every beam on the car returns the
// window's weak echo first (transparent) and the wall through it; the body paint below the belt
// line is opaque (sensor at 0.6 m: one echo, the car's).
TEST(Ldmrs, CarTemplateWindowsShowTheWallBehind) {
  for (double z : {1.2, 0.6}) {
    const std::string statics =
        "  - id: car\n    shape: car\n    pose: {x: 8, y: -1, yaw_deg: 90}\n" +
        Box("wall", 15, 15.5, -10, 10, 0, 12, "{remission: 0.5}");
    const Collected c = RunSim(LoadLdmrs(Yaml(statics, z, "ldmrs", 0.4)));
    std::map<std::pair<double, int>, std::vector<std::size_t>> by_beam;
    for (std::size_t i = 0; i < c.points.size(); ++i) by_beam[{c.points[i].time, c.points[i].layer}].push_back(i);
    int checked = 0;
    for (const auto& [key, idx] : by_beam) {
      const double y = 7.1 * std::tan(c.points[idx[0]].azimuth);
      if (y < -0.5 || y > 2.2) continue;  // clear of the car's ends (x from -1.9 to 2.6 in y)
      if (z > 1.0) {
        ASSERT_EQ(idx.size(), 2u) << "y " << y;
        EXPECT_EQ(c.truth[idx[0]].label, "car");
        EXPECT_EQ(c.points[idx[0]].flags, kFlagTransparent);
        EXPECT_NEAR(c.points[idx[0]].p_vehicle.x(), 7.1, 0.02);
        EXPECT_EQ(c.truth[idx[1]].label, "wall");
        EXPECT_NEAR(c.points[idx[1]].p_vehicle.x(), 15.0, 0.02);
      } else {
        ASSERT_EQ(idx.size(), 1u) << "y " << y;
        EXPECT_EQ(c.truth[idx[0]].label, "car");
        EXPECT_EQ(c.points[idx[0]].flags, 0);
      }
      ++checked;
    }
    EXPECT_GT(checked, 30 * c.scans) << z;
  }
}

// Per-side materials: a box whose rear is a retro-reflector and whose front is 50 % paint, at
// 180 m, its rear or its front towards the sensor. By hand (whole footprint, normal incidence):
// rear 0.8 x 20 / 180^2 is 23 x E50 (always seen), front 0.5 / 180^2 is 0.57 x E50 (3 %).
TEST(Ldmrs, PerSideMaterialsFollowTheOutwardNormal) {
  const LdmrsPhysics ph;
  const double p_rear = Detect(ph, 16.0 / (180.0 * 180.0)), p_front = Detect(ph, 0.5 / (180.0 * 180.0));
  EXPECT_GT(p_rear, 0.9999);
  EXPECT_LT(p_front, 0.05);
  for (double yaw : {0.0, 180.0}) {  // 0: the rear (x < 0 face) looks at the sensor
    const std::string box =
        "  - id: box\n    shape: {polygon: [[-0.5, -4], [0.5, -4], [0.5, 4], [-0.5, 4]], height: [0, 12],"
        " material: {remission: 0.5}, surfaces: [{side: rear, material: retro_reflector}]}\n"
        "    pose: {x: 180.5, y: 0, yaw_deg: " + std::to_string(yaw) + "}\n";
    const Collected c = RunSim(LoadLdmrs(Yaml(box, 5.0, "ldmrs", 2.0)));
    const auto model = MakeSensorModel(LoadLdmrs(Yaml("", 5.0)).sensors[0], 1);
    int trials = 0;
    for (const SweepBeam& b : model->Beams()) {
      if (std::abs(180.0 * std::tan(b.azimuth)) < 3.5) trials += static_cast<int>(b.layers.size());
    }
    int seen = 0;
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      if (std::abs(180.0 * std::tan(c.points[i].azimuth)) < 3.5 && c.truth[i].label == "box") ++seen;
    }
    const double n = static_cast<double>(trials) * c.scans, p = yaw == 0.0 ? p_rear : p_front;
    EXPECT_NEAR(seen / n, p, 4.0 * std::sqrt(p * (1 - p) / n) + 0.02) << "yaw " << yaw;
  }
}

// The layers that see a car body (z 0.3-1.5 m, remission 0.5) from a sensor at 0.5 m, against
// range: `ideal` from each layer's central ray, `ldmrs` from the part of each layer's 0.8 deg
// footprint within the body band (sub-rays stopped by the ground first are lost).
TEST(Ldmrs, LayersHittingACarFollowTheVerticalGeometry) {
  const LdmrsPhysics ph;
  const std::vector<double> elev = {-1.2 * kLdmrsDeg, -0.4 * kLdmrsDeg, 0.4 * kLdmrsDeg, 1.2 * kLdmrsDeg};
  const double h = 0.5, z0 = 0.3, z1 = 1.5, rho = 0.5;
  auto on_car = [&](double e, double D) {
    const double z = h + D * std::tan(e);
    const bool ground_first = e < 0.0 && h / -std::tan(e) < D;
    return z >= z0 && z <= z1 && !ground_first;
  };
  // D -> layers that return points on the car in at least 10 % of their beams (ideal, ldmrs)
  std::map<double, std::pair<int, int>> counts;
  for (double D : {10.0, 30.0, 60.0, 80.0}) {
    std::vector<double> p_ideal(4), p_ldmrs(4);
    for (int l = 0; l < 4; ++l) {
      p_ideal[l] = on_car(elev[l], D) ? 1.0 : 0.0;
      double energy = 0.0;
      for (double dv : Offsets(ph.subrays_v, ph.divergence_v)) {
        const double e = elev[l] + dv;
        if (on_car(e, D)) energy += rho * std::cos(e) * std::pow(std::cos(e) / D, 2) / ph.subrays_v;
      }
      p_ldmrs[l] = Detect(ph, energy);
    }
    for (const std::string model : {"ideal", "ldmrs"}) {
      const std::string car = Box("car", D, D + 4.5, -0.9, 0.9, z0, z1, "{remission: 0.5}");
      const ScenarioSpec spec = LoadLdmrs(Yaml(car, h, model, 2.0));
      const auto sensor = MakeSensorModel(spec.sensors[0], 1);
      std::vector<int> trials(4, 0), seen(4, 0);
      const double window = std::atan(0.6 / D);  // clear of the car's corners
      for (const SweepBeam& b : sensor->Beams()) {
        if (std::abs(b.azimuth) <= window) for (int l : b.layers) ++trials[static_cast<std::size_t>(l)];
      }
      const Collected c = RunSim(spec);
      std::set<std::pair<double, int>> beams_on_car;
      for (std::size_t i = 0; i < c.points.size(); ++i) {
        if (std::abs(c.points[i].azimuth) <= window && c.truth[i].label == "car") {
          beams_on_car.insert({c.points[i].time, c.points[i].layer});
        }
      }
      for (const auto& [t, l] : beams_on_car) ++seen[static_cast<std::size_t>(l)];
      int layers = 0;
      for (int l = 0; l < 4; ++l) {
        const double p = model == "ideal" ? p_ideal[l] : p_ldmrs[l];
        const double n = static_cast<double>(trials[l]) * c.scans;
        ASSERT_GT(n, 0);
        EXPECT_NEAR(seen[l] / n, p, 4.0 * std::sqrt(p * (1 - p) / n) + 0.02) << model << " layer " << l << " at " << D << " m";
        layers += p > 0.1 ? 1 : 0;
      }
      (model == "ideal" ? counts[D].first : counts[D].second) = layers;
    }
  }
  // The example: at 60 m the central rays leave one layer on the car, the footprints three.
  EXPECT_EQ(counts[60.0].first, 1);
  EXPECT_EQ(counts[60.0].second, 3);
  EXPECT_EQ(counts[10.0].first, 3);   // the lowest central ray passes under the body
  EXPECT_EQ(counts[10.0].second, 4);  // the upper part of its footprint does not
}

// Interlacing: each layer pair is sampled every two steps, the pairs one step apart (where all
// four layers see: +50 .. -35 deg; below, only the lower pair's firings remain).
TEST(Ldmrs, LayerPairsAlternate) {
  const ScenarioSpec spec = LoadLdmrs(Yaml("", 0.5));
  const auto model = MakeSensorModel(spec.sensors[0], 1);
  const auto& beams = model->Beams();
  ASSERT_GT(beams.size(), 10u);
  for (std::size_t k = 0; k + 1 < beams.size(); ++k) {
    if (beams[k + 1].azimuth < -35.0 * kLdmrsDeg + 1e-9) {
      EXPECT_EQ(beams[k + 1].layers, (std::vector<int>{0, 1}));
      continue;
    }
    EXPECT_NEAR(beams[k].azimuth - beams[k + 1].azimuth, spec.sensors[0].angular_step, 1e-12);
    for (int l : beams[k].layers) {
      for (int m : beams[k + 1].layers) EXPECT_NE(l / 2, m / 2);
    }
  }
}

// FlexRes (the LD-MRS's flexible angular resolution): 0.5 deg from +50 down to +10, 0.125 deg
// down to -10, 0.5 deg below; both models fire by the sectors, and the resolved scenario keeps them.
TEST(Ldmrs, FlexResSectorsSetTheFiringSteps) {
  const std::string flex = ", flexres: [{start_deg: 50, step_deg: 0.5}, {start_deg: 10, step_deg: 0.125}, {start_deg: -10, step_deg: 0.5}]";
  for (const std::string model : {"ideal", "ldmrs"}) {
    const ScenarioSpec spec = LoadLdmrs(Yaml("", 0.5, model, 0.2, flex));
    ASSERT_EQ(spec.sensors[0].flexres.size(), 3u);
    const auto sensor = MakeSensorModel(spec.sensors[0], 1);
    const auto& beams = sensor->Beams();
    int fine = 0;
    for (std::size_t k = 0; k + 1 < beams.size(); ++k) {
      const double a = beams[k].azimuth / kLdmrsDeg, step = (beams[k].azimuth - beams[k + 1].azimuth) / kLdmrsDeg;
      if (beams[k + 1].azimuth < -35.0 * kLdmrsDeg) break;  // below: only the lower pair fires (ldmrs)
      const double want = a > 10.0 + 1e-9 ? 0.5 : a > -10.0 + 1e-9 ? 0.125 : 0.5;
      EXPECT_NEAR(step, want, 1e-9) << model << " at " << a;
      fine += want == 0.125 ? 1 : 0;
    }
    EXPECT_EQ(fine, 160) << model;  // 20 deg at 0.125
    const LoadResult back = LoadScenarioString(ResolvedYaml(spec), "resolved.yaml");
    ASSERT_TRUE(back.scenario);
    EXPECT_EQ(back.scenario->sensors[0].flexres, spec.sensors[0].flexres);
  }
  const LoadResult bad = LoadScenarioString(
      Yaml("", 0.5, "ldmrs", 0.2, ", flexres: [{start_deg: 10, step_deg: 0.3}, {start_deg: 20, step_deg: 0.25}]"), "flex.yaml");
  std::string all;
  for (const auto& e : bad.errors) all += e.ToString() + "\n";
  EXPECT_NE(all.find("sensors[0].flexres[0].step_deg: a FlexRes step must be 0.125, 0.25, 0.5 or 1 deg"), std::string::npos) << all;
}

// Same seed, same bytes; the scans.csv of a multi-echo run carries the echo columns and reads
// back; a single-echo run keeps the original header.
TEST(Ldmrs, DeterministicAndRecordedWithEchoColumns) {
  const std::string statics = Box("pane", 10, 10.02, -2, 2, 0, 12, "glass") + Box("wall", 20, 20.5, -10, 10, 0, 12, "concrete");
  ScenarioSpec spec = LoadLdmrs(Yaml(statics, 0.5, "ldmrs", 0.3, ", clutter_rate: 2"));
  spec.sensors[0].range_sigma = 0.05;
  auto record = [&](const ScenarioSpec& s) {
    Simulation sim(s, 11);
    SimulationRecorder rec(sim, s);
    while (!sim.Done()) rec.Add(sim.Step());
    return rec.ScansCsv();
  };
  const std::string a = record(spec), b = record(spec);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.substr(0, a.find('\n') + 1), "time,sensor,layer,azimuth,range,x,y,label,true_x,true_y,echo,echo_width,flags,share\n");
  EXPECT_NE(a.find(",1,"), std::string::npos);
  ScenarioSpec ideal = spec;
  ideal.sensors[0].model = "ideal";
  const std::string c = record(ideal);
  EXPECT_EQ(c.substr(0, c.find('\n') + 1), "time,sensor,layer,azimuth,range,x,y,label,true_x,true_y\n");
  // The resolved scenario reads back to the same physics and materials.
  const LoadResult back = LoadScenarioString(ResolvedYaml(spec), "resolved.yaml");
  ASSERT_TRUE(back.scenario);
  EXPECT_EQ(back.scenario->sensors[0].model, "ldmrs");
  EXPECT_TRUE(back.scenario->sensors[0].physics == spec.sensors[0].physics);
  EXPECT_TRUE(back.scenario->objects[0].shape.parts[0].material == MaterialPreset("glass"));
  EXPECT_EQ(ResolvedYaml(*back.scenario), ResolvedYaml(spec));
}

// The sub-ray count, by measured convergence: paper-2 from 12 to 16 s (the oncoming car from
// 150 m until it leaves the field of view, the occluder, the ground) with a near-deterministic
// receiver (detection_spread 0.01, no noise), each count against a 32 x 8 reference. Measured:
// the change of the returned points per scan, and the mean |range change| of the beams that
// return a first echo in both. docs/sensor.md has the table this prints; the defaults (16 x 2)
// must be within 2 % of the reference's points and 3 cm of its ranges (a third of the noise).
TEST(Ldmrs, SubRayCountConvergesOnPaper2) {
  const LoadResult r = LoadScenarioFile(SHAPETRACK_SOURCE_DIR "/scenarios/paper-2.yaml");
  ASSERT_TRUE(r.scenario);
  ScenarioSpec base = *r.scenario;
  base.duration = 16.0;
  base.perturbations = PerturbationSpec{};
  for (auto& s : base.sensors) {
    s.model = "ldmrs";
    s.range_sigma = 0.0;
    s.range_resolution = 0.0;
    s.azimuth_jitter = 0.0;
    s.dropout_rate = 0.0;
    s.clutter_rate = 0.0;
    s.physics.detection_spread = 0.01;
  }
  using Key = std::tuple<double, int, int>;  // time, sensor, layer
  auto run = [&](int nv, int nh, double* points_per_scan) {
    ScenarioSpec spec = base;
    for (auto& s : spec.sensors) s.physics.subrays_v = nv, s.physics.subrays_h = nh;
    Simulation sim(spec, 5);
    sim.SkipTo(300);  // t = 12 s: the bodies are exact at any time, the noise is off
    std::map<Key, double> first;
    long points = 0;
    int scans = 0;
    while (!sim.Done()) {
      const SimFrame f = sim.Step();
      ++scans;
      for (const auto& scan : f.scans) {
        points += static_cast<long>(scan.points.size());
        for (const auto& p : scan.points) {
          if (p.echo == 0) first[{p.time, p.sensor, p.layer}] = p.range;
        }
      }
    }
    *points_per_scan = static_cast<double>(points) / scans;
    return first;
  };
  double ref_points = 0.0;
  const auto ref = run(32, 8, &ref_points);
  std::string table = "subrays_v x subrays_h | points/scan | change | mean |d range| (m)\n";
  double default_change = 0.0, default_range = 0.0;
  for (const auto& [nv, nh] : std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {4, 1}, {4, 2}, {8, 1}, {8, 2}, {8, 4}, {16, 1}, {16, 2}, {16, 4}, {32, 2}, {32, 4}}) {
    double pts = 0.0;
    const auto got = run(nv, nh, &pts);
    double sum = 0.0;
    long n = 0;
    for (const auto& [k, range] : got) {
      const auto it = ref.find(k);
      if (it == ref.end()) continue;
      sum += std::abs(range - it->second);
      ++n;
    }
    const double change = (pts - ref_points) / ref_points, mean = n ? sum / n : 0.0;
    char line[160];
    std::snprintf(line, sizeof line, "%2d x %d | %.1f | %+.2f %% | %.4f\n", nv, nh, pts, 100.0 * change, mean);
    table += line;
    if (nv == LdmrsPhysics{}.subrays_v && nh == LdmrsPhysics{}.subrays_h) default_change = change, default_range = mean;
  }
  std::printf("reference 32 x 8: %.1f points/scan\n%s", ref_points, table.c_str());
  EXPECT_LT(std::abs(default_change), 0.02);
  EXPECT_LT(default_range, 0.03);
}

// Bad input: every problem at once, each at FILE:LINE:COL.
TEST(Ldmrs, BadModelMaterialAndPhysicsAreRefusedWithTheirPlaces) {
  const std::string yaml =
      "duration: 1\n"
      "statics:\n"
      "  - id: a\n"
      "    shape: {box: {length: 1, width: 1}, material: {remission: 1.5, transmission: 1.2}}\n"
      "    pose: {x: 10, y: 0, yaw_deg: 0}\n"
      "  - id: b\n"
      "    shape: {box: {length: 1, width: 1}, material: chrome, surfaces: [{side: top, material: glass}]}\n"
      "    pose: {x: 10, y: 5, yaw_deg: 0}\n"
      "sensors:\n"
      "  - {x: 0, y: 0, model: lidar9000, physics: {subrays_v: 0, max_echoes: 4, colour: red}}\n";
  const LoadResult r = LoadScenarioString(yaml, "bad.yaml");
  EXPECT_FALSE(r.scenario);
  std::string all;
  for (const auto& e : r.errors) all += e.ToString() + "\n";
  for (const std::string& want :
       {std::string("bad.yaml:4:63: statics[0].shape.material.remission: value 1.5 out of range: must be in [0, 1]"),
        std::string("bad.yaml:4:82: statics[0].shape.material.transmission: value 1.2 out of range: must be in [0, 1]"),
        std::string("bad.yaml:7:51: statics[1].shape.material: unknown material 'chrome' (expected one of: default,"),
        std::string("bad.yaml:7:77: statics[1].shape.surfaces[0].side: unknown side 'top'"),
        std::string("bad.yaml:10:25: sensors[0].model: unknown sensor model 'lidar9000' (expected one of: generic, ideal, ldmrs"),
        std::string("bad.yaml:10:57: sensors[0].physics.subrays_v: value 0 out of range: must be in [1, 64]"),
        std::string("bad.yaml:10:72: sensors[0].physics.max_echoes: value 4 out of range: must be in [1, 3]"),
        std::string("bad.yaml:10:75: sensors[0].physics.colour: unknown key 'colour'")}) {
    EXPECT_NE(all.find(want), std::string::npos) << "missing: " << want << "\nin:\n" << all;
  }
}

}  // namespace
}  // namespace shapetrack::sim
