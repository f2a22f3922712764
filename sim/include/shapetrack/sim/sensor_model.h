// The seam between the simulated world and a sensor model.
//
// The simulation owns the world (Box2D bodies, height bands, flat ground) and casts the rays; a
// SensorModel says which rays a sweep fires and when, what a tracker is told about the sensor,
// and turns each echo the world returns into a measured range (or a dropout), with its own
// random stream. One model per sensor of the scenario; SensorSpec::model names it.
//
// Adding a model = one new file that implements SensorModel plus one registration: a line in
// the built-in table of sensor_model.cc, or RegisterSensorModel() from the program that uses it
// (tests/sim/test_sensor_model.cc adds a toy model that way).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "shapetrack/sim/scenario.h"
#include "shapetrack/tracker/core/scan.h"

namespace shapetrack::sim {

/// One firing direction of a sweep.
struct SweepBeam {
  double azimuth = 0.0;      ///< nominal, sensor frame, rad (reported with the point)
  double time_offset = 0.0;  ///< s after the sweep start
  std::vector<int> layers;   ///< layers fired at this azimuth (indices of Info().layer_elevation)
};

/// What the world returned for one beam of one layer, before the sensor's noise.
struct Echo {
  double slant_range = 0.0;  ///< m, true distance along the (elevated) beam
  bool ground = false;       ///< the flat ground (z = 0) stopped the beam
  double incidence = 0.0;    ///< rad between the beam and the surface normal (objects only)
};

/// A spurious return: fired at Beams()[beam], layer `layer`, reported at slant `range`.
struct ClutterReturn {
  std::size_t beam = 0;
  int layer = 0;
  double range = 0.0;
};

class SensorModel {
 public:
  virtual ~SensorModel() = default;

  /// What a tracker is told about this sensor: mount, FOV, range, noise, vertical geometry.
  /// The simulation sets `id`. The ray cast uses vehicle_T_sensor, mount_height, pitch,
  /// layer_elevation and max_range from here.
  virtual tracker::SensorInfo Info() const = 0;
  /// s between sweep starts (all sensors of a scenario share one period).
  virtual double ScanPeriod() const = 0;
  /// The beams of one sweep in firing order, with their timing. Fixed for the model's life.
  virtual const std::vector<SweepBeam>& Beams() const = 0;
  /// True if a target at sensor-frame azimuth `azimuth` and slant `range` is in the field of
  /// view of some layer (visibility statistics).
  virtual bool InFov(double azimuth, double range) const = 0;

  // The random part, drawn from the model's own stream, in this order within a sweep:
  // BeginSweep; per beam AzimuthNoise, then Measure per layer that the world answered; Clutter.
  /// Called before each sweep.
  virtual void BeginSweep() {}
  /// rad added to a beam's nominal azimuth for the ray cast.
  virtual double AzimuthNoise() = 0;
  /// The measured slant range of an echo, or nullopt if the sensor reports nothing.
  virtual std::optional<double> Measure(const Echo& echo) = 0;
  /// Spurious returns of this sweep.
  virtual std::vector<ClutterReturn> Clutter() = 0;
};

/// Makes the model for `spec`; `seed` seeds the model's own random stream.
using SensorModelFactory = std::function<std::unique_ptr<SensorModel>(const SensorSpec& spec, uint64_t seed)>;

/// Adds (or replaces) the model `name`. Returns true, so a file can register at static init:
/// `const bool kRegistered = RegisterSensorModel("toy", MakeToy);`.
bool RegisterSensorModel(const std::string& name, SensorModelFactory factory);
/// The model spec.model. Throws std::invalid_argument for an unknown name (listing the known
/// ones) or for a spec the model cannot simulate.
std::unique_ptr<SensorModel> MakeSensorModel(const SensorSpec& spec, uint64_t seed);
/// Registered names, sorted.
std::vector<std::string> SensorModelNames();

/// The built-in SICK LD-MRS (sim/src/sensors/ldmrs.cc), registered as "ldmrs".
std::unique_ptr<SensorModel> MakeLdmrs(const SensorSpec& spec, uint64_t seed);

}  // namespace shapetrack::sim
