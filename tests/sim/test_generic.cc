// The generic scanning lidar (`model: generic`, sim/src/sensors/generic.cc, docs/sensor.md):
// its field of view, beam count, timing and noise against what its keys say, computed here by
// hand, and the loader's located errors for its keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "shapetrack/sim/scenario.h"
#include "shapetrack/sim/sensor_model.h"
#include "shapetrack/sim/simulation.h"

namespace shapetrack::sim {
namespace {

constexpr double kGenericDeg = M_PI / 180.0;

// Four walls 1 m thick around the sensor at the origin, inner faces at +-29.5 m (height 0..5 m);
// `open_front` leaves out the wall at x = +30.
std::string GenericWalls(bool open_front) {
  std::string s = "statics:\n";
  auto wall = [&](const std::string& id, double x, double y, double len_x, double len_y) {
    s += "  - {id: " + id + ", shape: {box: {length: " + std::to_string(len_x) + ", width: " + std::to_string(len_y) +
         "}, height: [0, 5]}, pose: {x: " + std::to_string(x) + ", y: " + std::to_string(y) + "}}\n";
  };
  if (!open_front) wall("front", 30, 0, 1, 62);
  wall("back", -30, 0, 1, 62);
  wall("left", 0, 30, 62, 1);
  wall("right", 0, -30, 62, 1);
  return s;
}

// One generic sensor at the origin (z = 1 m), noise-free unless `extra` says otherwise.
std::string GenericScenario(const std::string& statics, const std::string& sensor_keys, double duration = 0.3) {
  std::string keys = "x: 0, y: 0, z: 1.0, model: generic";
  for (const char* k : {"range_sigma: 0", "range_resolution: 0", "azimuth_jitter_deg: 0", "dropout_rate: 0",
                        "incidence_onset_deg: 89.99", "incidence_max_deg: 90", "ground: false"}) {
    const std::string key = std::string(k).substr(0, std::string(k).find(':') + 1);
    if (sensor_keys.find(key) == std::string::npos) keys += std::string(", ") + k;
  }
  return "duration: " + std::to_string(duration) + "\n" + statics + "sensors:\n  - {" + keys +
         (sensor_keys.empty() ? "" : ", " + sensor_keys) + "}\n";
}

ScenarioSpec GenericLoad(const std::string& yaml) {
  const LoadResult r = LoadScenarioString(yaml, "generic.yaml");
  std::string all;
  for (const auto& e : r.errors) all += e.ToString() + "\n";
  EXPECT_TRUE(r.scenario) << all << yaml;
  return r.scenario ? *r.scenario : ScenarioSpec{};
}

// Every error of loading `yaml` as "FILE:LINE:COL: key: message" lines.
std::string GenericErrors(const std::string& yaml) {
  const LoadResult r = LoadScenarioString(yaml, "bad.yaml");
  EXPECT_FALSE(r.scenario) << yaml;
  std::string all;
  for (const auto& e : r.errors) all += e.ToString() + "\n";
  return all;
}

// The points of every sweep, per sweep.
std::vector<std::vector<tracker::ScanPoint>> GenericSweeps(const ScenarioSpec& spec, std::vector<std::vector<PointTruth>>* truth = nullptr,
                                                           uint64_t seed = 5) {
  Simulation sim(spec, seed);
  std::vector<std::vector<tracker::ScanPoint>> out;
  while (!sim.Done()) {
    const SimFrame f = sim.Step();
    out.push_back(f.scans[0].points);
    if (truth) truth->push_back(f.point_truth[0]);
  }
  return out;
}

TEST(GenericLidar, FullRevolutionSeesBehindTheSensorALimitedFovDoesNot) {
  const std::string statics =
      "statics:\n"
      "  - {id: ahead, shape: {box: {length: 2, width: 4}, height: [0, 3]}, pose: {x: 40, y: 0}}\n"
      "  - {id: behind, shape: {box: {length: 2, width: 4}, height: [0, 3]}, pose: {x: -40, y: 0}}\n"
      "  - {id: left, shape: {box: {length: 4, width: 2}, height: [0, 3]}, pose: {x: 0, y: 40}}\n";
  auto labels = [&](const std::string& keys) {
    std::vector<std::vector<PointTruth>> truth;
    GenericSweeps(GenericLoad(GenericScenario(statics, keys, 0.1)), &truth);
    std::map<std::string, int> n;
    for (const auto& t : truth[0]) ++n[t.label];
    return n;
  };
  const auto full = labels("fov_deg: 360, step_deg: 0.25, elevations_deg: [0]");
  EXPECT_GT(full.count("ahead") ? full.at("ahead") : 0, 0);
  EXPECT_GT(full.count("behind") ? full.at("behind") : 0, 0) << "360 deg: the target behind the sensor";
  EXPECT_GT(full.count("left") ? full.at("left") : 0, 0);
  // 120 deg centred on the mount yaw (0): only the one ahead.
  const auto sector = labels("fov_deg: 120, step_deg: 0.25, elevations_deg: [0]");
  EXPECT_GT(sector.count("ahead") ? sector.at("ahead") : 0, 0);
  EXPECT_EQ(sector.count("behind"), 0u);
  EXPECT_EQ(sector.count("left"), 0u);
  // The FOV turns with the mount: yaw 90 deg looks at the left target only.
  const auto turned = labels("fov_deg: 120, step_deg: 0.25, elevations_deg: [0], yaw_deg: 90");
  EXPECT_EQ(turned.count("ahead"), 0u);
  EXPECT_GT(turned.count("left") ? turned.at("left") : 0, 0);
  // What the trackers are told: the whole circle, or the sector.
  EXPECT_NEAR(MakeSensorModel(GenericLoad(GenericScenario(statics, "fov_deg: 120")).sensors[0], 1)->Info().max_azimuth,
              60 * kGenericDeg, 1e-12);
  const auto info = MakeSensorModel(GenericLoad(GenericScenario(statics, "")).sensors[0], 1)->Info();
  EXPECT_NEAR(info.min_azimuth, -M_PI, 1e-12);
  EXPECT_NEAR(info.max_azimuth, M_PI, 1e-12);
}

TEST(GenericLidar, BeamsPerRevolutionAndPointsAreBeamsTimesLayersMinusMisses) {
  // beams: exactly that many firings over 360 deg, every layer at each, equal steps.
  const ScenarioSpec closed = GenericLoad(GenericScenario(GenericWalls(false), "beams: 1000, elevations_deg: [-1, 0, 1.5]"));
  const auto model = MakeSensorModel(closed.sensors[0], 1);
  ASSERT_EQ(model->Beams().size(), 1000u);
  for (std::size_t k = 0; k < 1000; ++k) {
    EXPECT_NEAR(model->Beams()[k].azimuth, M_PI - k * 2 * M_PI / 1000, 1e-9) << k;
    ASSERT_EQ(model->Beams()[k].layers.size(), 3u);
  }
  // Walled in, nothing is missed: beams x layers points per revolution.
  for (const auto& sweep : GenericSweeps(closed)) EXPECT_EQ(sweep.size(), 3000u);
  // Without the front wall the beams with tan|az| < 29.5 / 31 (past the side walls' ends) miss.
  int misses = 0;
  for (const SweepBeam& b : model->Beams()) {
    if (std::cos(b.azimuth) > 0 && std::abs(std::tan(b.azimuth)) < 29.5 / 31.0) misses += 3;
  }
  ASSERT_GT(misses, 300);
  for (const auto& sweep : GenericSweeps(GenericLoad(GenericScenario(GenericWalls(true), "beams: 1000, elevations_deg: [-1, 0, 1.5]")))) {
    EXPECT_EQ(static_cast<int>(sweep.size()), 3000 - misses);
  }
  // step_deg over 360: ceil(360 / step) firings (the seam at +-180 fired once); a sector:
  // both edges fired, floor(fov / step) + 1; beams over a sector: both edges, beams - 1 steps.
  EXPECT_EQ(MakeSensorModel(GenericLoad(GenericScenario("", "step_deg: 0.35")).sensors[0], 1)->Beams().size(), 1029u);
  EXPECT_EQ(MakeSensorModel(GenericLoad(GenericScenario("", "step_deg: 0.25")).sensors[0], 1)->Beams().size(), 1440u);
  EXPECT_EQ(MakeSensorModel(GenericLoad(GenericScenario("", "fov_deg: 90, step_deg: 0.25")).sensors[0], 1)->Beams().size(), 361u);
  const auto sector = MakeSensorModel(GenericLoad(GenericScenario("", "fov_deg: 90, beams: 10")).sensors[0], 1);
  ASSERT_EQ(sector->Beams().size(), 10u);
  EXPECT_NEAR(sector->Beams().front().azimuth, 45 * kGenericDeg, 1e-12);
  EXPECT_NEAR(sector->Beams().back().azimuth, -45 * kGenericDeg, 1e-12);
  // The defaults: a VLP-16-like head, 1800 firings of 16 layers at 10 Hz.
  const ScenarioSpec d = GenericLoad("duration: 1\nsensors:\n  - {x: 0, y: 0, model: generic}\n");
  const auto vlp = MakeSensorModel(d.sensors[0], 1);
  EXPECT_EQ(vlp->Beams().size(), 1800u);
  EXPECT_EQ(vlp->Info().layer_elevation.size(), 16u);
  EXPECT_NEAR(vlp->Info().layer_elevation.front(), -15 * kGenericDeg, 1e-12);
  EXPECT_DOUBLE_EQ(vlp->ScanPeriod(), 0.1);
}

TEST(GenericLidar, TimestampsIncreaseOverTheSweepAndSpanOnePeriod) {
  const double f = 10.0, T = 1.0 / f;
  const auto sweeps = GenericSweeps(GenericLoad(GenericScenario(GenericWalls(false), "frequency_hz: 10, step_deg: 0.5, elevations_deg: [0, 1]", 0.5)));
  ASSERT_EQ(sweeps.size(), 5u);
  for (std::size_t k = 0; k < sweeps.size(); ++k) {
    const auto& pts = sweeps[k];
    ASSERT_EQ(pts.size(), 2 * 720u);
    for (std::size_t i = 1; i < pts.size(); ++i) {
      ASSERT_GE(pts[i].time, pts[i - 1].time) << "sweep " << k << " point " << i;
      if (pts[i].layer == pts[i - 1].layer) {
        EXPECT_GT(pts[i].time, pts[i - 1].time);
      }
    }
    // The head turns from +180 deg down at 2 pi f: the first firing at the sweep start, the
    // last one step before the next sweep, each point at (180 deg - az) / (360 deg f).
    EXPECT_NEAR(pts.front().time, k * T, 1e-9);
    EXPECT_NEAR(pts.back().time - pts.front().time, T * (1.0 - 1.0 / 720), 1e-9);
    EXPECT_LT(pts.back().time, (k + 1) * T);
    for (const auto& p : pts) EXPECT_NEAR(p.time, k * T + (M_PI - p.azimuth) / (2 * M_PI * f), 1e-9);
  }
  // A sector scanner spends the FOV's share of the period on it.
  const auto sector = GenericSweeps(GenericLoad(GenericScenario(GenericWalls(false), "frequency_hz: 20, fov_deg: 90, step_deg: 0.5, elevations_deg: [0]", 0.05)));
  ASSERT_EQ(sector.size(), 1u);
  EXPECT_NEAR(sector[0].back().time - sector[0].front().time, 0.05 * 90.0 / 360.0, 1e-9);
}

TEST(GenericLidar, RangeNoiseStdMatchesTheConfiguredOne) {
  for (const double sigma : {0.02, 0.1}) {
    const ScenarioSpec spec = GenericLoad(GenericScenario(
        GenericWalls(false), "beams: 720, elevations_deg: [-0.5, 0.5], range_sigma: " + std::to_string(sigma), 1.0));
    std::vector<std::vector<PointTruth>> truth;
    const auto sweeps = GenericSweeps(spec, &truth, 11);
    double sum = 0.0, sq = 0.0;
    long n = 0;
    for (std::size_t k = 0; k < sweeps.size(); ++k) {
      for (std::size_t i = 0; i < sweeps[k].size(); ++i) {
        const auto& p = sweeps[k][i];
        const double e = spec.sensors[0].layers[static_cast<std::size_t>(p.layer)].elevation;
        const double true_slant = truth[k][i].true_world.norm() / std::cos(e);  // sensor at the origin
        const double err = p.range - true_slant;
        sum += err;
        sq += err * err;
        ++n;
      }
    }
    ASSERT_EQ(n, 10 * 720 * 2);
    const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
    // 14400 Gaussian draws: the sample std is within 3 % (5 sigma of its 0.6 %), the mean within 5 sigma.
    EXPECT_NEAR(sd, sigma, 0.03 * sigma) << sigma;
    EXPECT_NEAR(mean, 0.0, 5 * sigma / std::sqrt(static_cast<double>(n))) << sigma;
  }
}

TEST(GenericLidar, DropoutsRemoveTheirShareOfThePoints) {
  const ScenarioSpec spec = GenericLoad(GenericScenario(GenericWalls(false), "beams: 1000, elevations_deg: [0], dropout_rate: 0.2", 1.0));
  long n = 0;
  for (const auto& s : GenericSweeps(spec)) n += static_cast<long>(s.size());
  const double trials = 10 * 1000;
  EXPECT_NEAR(n / trials, 0.8, 5 * std::sqrt(0.2 * 0.8 / trials));
}

TEST(GenericLidar, ResolvedYamlLoadsBackToTheSameSweep) {
  for (const std::string keys : {"beams: 777, fov_deg: 360, elevations_deg: [-2.5, 0.1, 3]",
                                 "step_deg: 0.35, fov_deg: 123.4, elevations_deg: [0.3]", ""}) {
    const ScenarioSpec a = GenericLoad(GenericScenario("", keys));
    const std::string text = ResolvedYaml(a);
    const ScenarioSpec b = GenericLoad(text);
    EXPECT_EQ(ResolvedYaml(b), text) << keys;
    const auto ma = MakeSensorModel(a.sensors[0], 1), mb = MakeSensorModel(b.sensors[0], 1);
    ASSERT_EQ(ma->Beams().size(), mb->Beams().size()) << keys;
    for (std::size_t i = 0; i < ma->Beams().size(); ++i) {
      EXPECT_EQ(ma->Beams()[i].azimuth, mb->Beams()[i].azimuth);
      EXPECT_EQ(ma->Beams()[i].time_offset, mb->Beams()[i].time_offset);
    }
    EXPECT_EQ(text.find("layers:"), std::string::npos) << "no ldmrs key in a generic sensor's resolved YAML";
    EXPECT_EQ(text.find("physics:"), std::string::npos);
  }
}

TEST(GenericLidar, KeysAreCheckedWithLocatedErrors) {
  const std::string head = "duration: 1\nsensors:\n  - ";
  // beams and step_deg: one or the other.
  EXPECT_NE(GenericErrors(head + "{model: generic, beams: 100, step_deg: 0.2}\n")
                .find("bad.yaml:3:44: sensors[0].step_deg: give either beams or step_deg, not both"),
            std::string::npos);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{model: generic, fov_deg: 0.09}", "bad.yaml:3:31: sensors[0].fov_deg: value 0.09 out of range: must be in [0.1, 360]"},
      {"{model: generic, fov_deg: 361}", "bad.yaml:3:31: sensors[0].fov_deg: value 361 out of range"},
      {"{model: generic, beams: 1}", "bad.yaml:3:29: sensors[0].beams: value 1 out of range"},
      {"{model: generic, beams: 10.5}", "bad.yaml:3:29: sensors[0].beams: must be a whole number"},
      {"{model: generic, frequency_hz: 0.5}", "bad.yaml:3:36: sensors[0].frequency_hz: value 0.5 out of range"},
      {"{model: generic, elevations_deg: [1, 1]}", "bad.yaml:3:42: sensors[0].elevations_deg[1]: elevations_deg must increase strictly"},
      {"{model: generic, elevations_deg: [0, 50]}", "bad.yaml:3:42: sensors[0].elevations_deg[1]: value 50 out of range"},
      {"{model: generic, elevations_deg: []}", "sensors[0].elevations_deg: a generic lidar needs 1 to 128 elevations"},
      {"{model: generic, elevations_deg: 3}", "sensors[0].elevations_deg: expected a list"},
      {"{model: generic, step_deg: 0}", "bad.yaml:3:32: sensors[0].step_deg: value 0 out of range"},
      {"{model: generic, flexres: [{start_deg: 0, step_deg: 0.25}]}",
       "bad.yaml:3:31: sensors[0].flexres: 'flexres' applies only with model ldmrs or ideal (this sensor's model is generic)"},
      {"{model: generic, physics: {}}", "sensors[0].physics: 'physics' applies only with model ldmrs or ideal"},
      {"{model: generic, layers: []}", "sensors[0].layers: 'layers' applies only with model ldmrs or ideal"},
      {"{model: generic, mirrored: true}", "sensors[0].mirrored: 'mirrored' applies only with model ldmrs or ideal"},
      {"{model: ideal, fov_deg: 90}", "bad.yaml:3:29: sensors[0].fov_deg: 'fov_deg' applies only with model generic (this sensor's model is ideal)"},
      {"{beams: 90}", "sensors[0].beams: 'beams' applies only with model generic (this sensor's model is ldmrs)"},
      {"{model: ldmrs, elevations_deg: [0]}", "sensors[0].elevations_deg: 'elevations_deg' applies only with model generic"},
      {"{model: generic, frequency_hz: 10}\n  - {model: ldmrs}", "sensors[1].frequency_hz: all sensors must share one scan frequency"},
  };
  for (const auto& [sensor, expected] : cases) {
    const std::string errors = GenericErrors(head + sensor + "\n");
    EXPECT_NE(errors.find(expected), std::string::npos) << sensor << "\n got: " << errors;
  }
  // sensor_defaults: each sensor reads the keys of its own model; its own beams/step_deg beats
  // the defaults' other one.
  const ScenarioSpec mixed = GenericLoad(
      "duration: 1\nsensor_defaults: {frequency_hz: 12.5, beams: 900, physics: {max_echoes: 1}}\n"
      "sensors:\n  - {model: generic, step_deg: 0.5}\n  - {model: generic}\n  - {model: ldmrs, step_deg: 0.25}\n");
  ASSERT_EQ(mixed.sensors.size(), 3u);
  EXPECT_EQ(mixed.sensors[0].beams, 0);
  EXPECT_DOUBLE_EQ(mixed.sensors[0].angular_step, 0.5 * kGenericDeg);
  EXPECT_EQ(mixed.sensors[1].beams, 900);
  EXPECT_EQ(mixed.sensors[2].physics.max_echoes, 1);
  EXPECT_EQ(mixed.sensors[2].beams, 0);
  // A defaults key no sensor's model reads: valid, with a located warning.
  const LoadResult lone = LoadScenarioString(
      "duration: 1\nsensor_defaults: {model: generic, physics: {max_echoes: 1}}\nsensors:\n  - {x: 0}\n", "warn.yaml");
  ASSERT_TRUE(lone.scenario);
  std::string warnings;
  for (const auto& w : lone.warnings) warnings += w.ToString() + "\n";
  EXPECT_NE(warnings.find("warn.yaml:2:44: sensor_defaults.physics: applies only with model ldmrs or ideal, and no sensor has it"),
            std::string::npos)
      << warnings;
}

}  // namespace
}  // namespace shapetrack::sim
