// The seam between the simulated world and a sensor model.
//
// The simulation owns the world (Box2D bodies, height bands, materials, flat ground) and casts
// the rays; a SensorModel says which rays a sweep fires and when, what a tracker is told about
// the sensor, and turns what the world returns into measured echoes, with its own random
// stream. A simple model gets one Echo per beam and layer (Measure); a physical model asks the
// world for sub-rays across its beam footprint (FormsEchoes, MeasureBeam, BeamProbe) and reads
// out several echoes. One model per sensor of the scenario; SensorSpec::model names it.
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

/// One surface a sub-ray of a beam meets (physical models, BeamProbe).
struct SurfaceHit {
  double slant_range = 0.0;    ///< m along the sub-ray
  double cos_incidence = 1.0;  ///< between the sub-ray and the surface normal
  const Material* material = nullptr;  ///< the surface's (the world's, valid during the beam); null for the ground
  bool ground = false;
  int source = -1;             ///< who made it: an id the simulation maps back to a label
};

/// The world as a physical model sees it while one beam fires: it answers sub-rays. Every
/// sub-ray with the same d_azimuth shares one 2-D ray cast, so vertical sub-rays are cheap.
/// One sub-ray of a beam: its offset from the beam's direction and its total elevation (pitch
/// included), with the elevation's tangent and cosine (a model computes them once, not per beam).
struct SubRay {
  double d_azimuth = 0.0;      ///< rad
  double elevation = 0.0;      ///< rad
  double tan_elevation = 0.0;
  double cos_elevation = 1.0;
  static SubRay Make(double d_azimuth, double elevation);
};

class BeamProbe {
 public:
  virtual ~BeamProbe() = default;
  /// The surfaces along `ray`, nearest first, ending with the first opaque one (transmission
  /// 0) or the ground; at most max_range (SensorInfo) horizontally.
  virtual void Cast(const SubRay& ray, std::vector<SurfaceHit>* out) = 0;
};

/// Point flags as the device (and the SICK ROS driver's point type) sets them.
enum EchoFlag : int {
  kFlagTransparent = 0x01,  ///< another echo of the same beam follows
  kFlagClutter = 0x02,      ///< atmospheric noise (rain, dust) or spurious
  kFlagGround = 0x04,       ///< the ground
  kFlagDirt = 0x08,         ///< dirt on the front screen (not simulated)
};

/// BeamEcho::source of an echo that a raindrop dominates (Weather; label "rain").
constexpr int kSourceRain = -2;

/// One echo of one beam and layer, as a physical model reads it out.
struct BeamEcho {
  double range = 0.0;       ///< m, measured slant range (noise included)
  double echo_width = 0.0;  ///< m, pulse width above the threshold
  int flags = 0;            ///< EchoFlag bits
  int source = -1;          ///< SurfaceHit::source of the dominant surface, or kSourceRain
  double share = 1.0;       ///< its share of the echo's energy
  double true_range = 0.0;  ///< m, noise-free slant range of the dominant surface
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

  /// True for a model that forms its echoes from the beam footprint: the simulation then calls
  /// MeasureBeam (per beam, after AzimuthNoise, per layer) instead of Measure.
  virtual bool FormsEchoes() const { return false; }
  /// The echoes of layer `layer` of the current beam, in range order (echo index = position),
  /// asking the world through `probe`; noise from the model's own stream.
  virtual void MeasureBeam(int /*layer*/, BeamProbe& /*probe*/, std::vector<BeamEcho>* out) { out->clear(); }
};

/// The firing azimuths of a sweep from `hi` down to `lo` (rad): every angular_step (exactly
/// hi - k step), or by the FlexRes sectors of spec.flexres.
std::vector<double> SweepAzimuths(const SensorSpec& spec, double hi, double lo);
/// Seconds after the sweep start at which the mirror, turning at 2*pi*frequency from azimuth `hi`
/// down, points at azimuth `az`.
double SweepTimeOffset(const SensorSpec& spec, double hi, double az);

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

/// The built-in idealised LD-MRS (sim/src/sensors/ideal.cc: one thin ray per beam and layer,
/// one echo), registered as "ideal".
std::unique_ptr<SensorModel> MakeIdealLdmrs(const SensorSpec& spec, uint64_t seed);
/// The physical LD-MRS (sim/src/sensors/ldmrs.cc: beam footprint, echoes, remission-limited
/// range; docs/sensor.md), registered as "ldmrs".
std::unique_ptr<SensorModel> MakeLdmrs(const SensorSpec& spec, uint64_t seed);
/// A generic scanning lidar (sim/src/sensors/generic.cc: a spinning or sector-scanning
/// multi-layer head, thin rays as "ideal"; docs/sensor.md), registered as "generic".
std::unique_ptr<SensorModel> MakeGenericLidar(const SensorSpec& spec, uint64_t seed);
/// The `ldmrs` model's probability of detecting an echo of received energy `energy`
/// (remission x retro gain x cos(incidence) x footprint fraction / slant range^2, in 1/m^2).
double LdmrsDetectionProbability(const LdmrsPhysics& physics, double energy);

}  // namespace shapetrack::sim
