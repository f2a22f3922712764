// Scenario model of the simulator and its YAML loader (docs/scenarios.md is the format).
//
// A ScenarioSpec is fully resolved: templates are expanded to polygons, every default is filled
// in, so ResolvedYaml(spec) loads back to the same spec and reproduces the run. Frames: world
// frame for poses and motion; object frame for shapes (templates: origin at the rear axle
// center, x forward, y left, as the ego's vehicle frame); sensor mounts in the ego vehicle frame.
// Lengths m, times s, angles rad inside (YAML: degrees under *_deg keys).
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "shapetrack/config/diagnostic.h"
#include "shapetrack/tracker/common/geometry.h"

namespace shapetrack::sim {

/// One validation problem, located in the YAML source (shapetrack::config's, shared with the
/// tracker-config loader).
using Diagnostic = config::Diagnostic;

/// What a surface does to the laser (the `ldmrs` sensor model; `ideal` ignores it).
/// docs/sensor.md lists the presets and where their figures come from.
struct Material {
  std::string name = "default";  ///< preset name, or what the author called it
  double remission = 0.5;        ///< [0, 1]: diffuse reflectance relative to white Lambertian
  double transmission = 0.0;     ///< [0, 1): fraction of the beam that goes on (glass)
  double retro_gain = 1.0;       ///< >= 1: retro-reflector gain over a Lambertian surface
  bool operator==(const Material& o) const {
    return name == o.name && remission == o.remission && transmission == o.transmission && retro_gain == o.retro_gain;
  }
};
/// Named materials (MaterialPreset); throws std::invalid_argument for an unknown name.
std::vector<std::string> MaterialPresetNames();
Material MaterialPreset(const std::string& name);

/// Side of a part, from the outward normal in the object frame (x forward, y left).
enum class Side { kAny, kFront, kRear, kLeft, kRight };

/// A material for a region of a part's skin: a height band and/or one side.
struct SurfaceRule {
  double z_min = 0.0;
  double z_max = 1000.0;  ///< m (the default: above everything)
  Side side = Side::kAny;
  Material material;
};

/// One piece of a shape with its own height band, e.g. a trailer bed 0.5-0.9 m.
struct ShapePart {
  tracker::Polygon polygon;  ///< object frame, CCW, simple (concave allowed)
  double z_min = 0.3;        ///< m above ground
  double z_max = 1.5;
  Material material;               ///< the skin where no rule applies
  std::vector<SurfaceRule> rules;  ///< first match wins (e.g. windows above the belt line)
};

/// A shape: one or more parts whose union (seen from above) is one simple polygon.
struct ShapeSpec {
  std::vector<ShapePart> parts;
};

/// One scripted motion segment: for `duration` s the body accelerates with `acceleration`
/// along its heading and turns with `yaw_rate` (unicycle, integrated in closed form).
/// If `set_speed` is given the speed jumps to it at the start of the segment.
struct MotionSegment {
  double duration = 1.0;                 ///< s, > 0
  std::optional<double> set_speed;       ///< m/s
  double acceleration = 0.0;             ///< m/s^2
  double yaw_rate = 0.0;                 ///< rad/s
};

/// A waypoint of a waypoint path: the body drives straight lines between waypoints, with the
/// corners rounded by circular arcs of radius <= corner_radius, and its speed changes with
/// constant acceleration (in time) between consecutive waypoints.
struct Waypoint {
  tracker::Vec2 position = tracker::Vec2::Zero();  ///< world frame
  double speed = 0.0;                              ///< m/s when passing the waypoint
};

/// Scripted, exact motion of a body (world frame).
struct MotionSpec {
  enum class Kind { kSegments, kWaypoints };
  Kind kind = Kind::kSegments;
  tracker::Pose2 start;                  ///< world_T_object at t = 0 (segments only)
  double start_speed = 0.0;              ///< m/s (segments only)
  std::vector<MotionSegment> segments;   ///< after the last one: constant speed, straight
  std::vector<Waypoint> waypoints;       ///< >= 2; after the last: constant speed, straight
  double corner_radius = 5.0;            ///< m, waypoint paths only; 0 = sharp corners
};

struct ObjectSpec {
  std::string id;
  std::string kind;            ///< "car", "pedestrian", "static", ... (template name by default)
  ShapeSpec shape;
  MotionSpec motion;           ///< statics: a segments motion with no segments and speed 0
  bool is_static = false;
  double appear = 0.0;         ///< s: present in [appear, disappear)
  double disappear = std::numeric_limits<double>::infinity();
};

/// One layer of an LD-MRS: elevation and horizontal FOV (sensor frame, rad).
struct LayerSpec {
  double elevation = 0.0;
  double min_azimuth = 0.0;
  double max_azimuth = 0.0;
};

/// The physics of the `ldmrs` model (docs/sensor.md gives each figure with its source).
struct LdmrsPhysics {
  double divergence_v = 0.8 * tracker::kPi / 180.0;   ///< rad, full vertical beam width
  double divergence_h = 0.08 * tracker::kPi / 180.0;  ///< rad, full horizontal beam width
  int subrays_v = 16;             ///< sub-rays across the vertical width (docs/sensor.md: convergence)
  int subrays_h = 2;              ///< sub-rays across the horizontal width
  double range_10 = 50.0;         ///< m: 90 % detection of 10 % remission at normal incidence
  double detection_spread = 0.3;  ///< sigma of ln(received energy) (speckle, receiver noise)
  double echo_separation = 1.0;   ///< m: closer surfaces merge into one (mixed) echo
  double pulse_width = 0.45;      ///< m: FWHM of the emitted pulse, in range (c tau / 2)
  int max_echoes = 3;             ///< echoes read out per beam, in range order
  double ground_remission = 0.15; ///< the flat ground (asphalt)
  bool interlaced = true;         ///< layer pairs fire alternately, each pair at 2 x step
  bool operator==(const LdmrsPhysics& o) const {
    return divergence_v == o.divergence_v && divergence_h == o.divergence_h && subrays_v == o.subrays_v &&
           subrays_h == o.subrays_h && range_10 == o.range_10 && detection_spread == o.detection_spread &&
           echo_separation == o.echo_separation && pulse_width == o.pulse_width && max_echoes == o.max_echoes &&
           ground_remission == o.ground_remission && interlaced == o.interlaced;
  }
};

/// The weather along the beams (YAML `weather`; the `ldmrs` model reads it, `ideal` ignores it).
/// All off by default. docs/sensor.md, "Weather", gives each figure with its source.
struct Weather {
  /// mm/h. Marshall-Palmer raindrops in the beam: the near ones return echoes (flagged clutter,
  /// label "rain"), and all of them attenuate the beam (extinction of large drops, Q_ext = 2).
  double rain_rate = 0.0;
  /// m, meteorological visibility of fog; 0 = no fog. Attenuation exp(-2 alpha r), alpha from
  /// Koschmieder (3.912 / V at 550 nm) with Kim's wavelength exponent at 905 nm.
  double fog_visibility = 0.0;
  double drop_remission = 0.02; ///< Lambertian-equivalent remission of a raindrop (assumption)
  double beam_aperture = 0.03;  ///< m, beam width at the exit window (assumption)
  bool Active() const { return rain_rate > 0.0 || fog_visibility > 0.0; }
  bool operator==(const Weather& o) const {
    return rain_rate == o.rain_rate && fog_visibility == o.fog_visibility &&
           drop_remission == o.drop_remission && beam_aperture == o.beam_aperture;
  }
};

/// One sector of the LD-MRS's FlexRes angular resolution: from `start` (rad, sensor frame) down
/// to the next sector's start, one firing every `step` (0.125, 0.25, 0.5 or 1 deg).
struct ResolutionSector {
  double start = 0.0;
  double step = 0.25 * tracker::kPi / 180.0;
  bool operator==(const ResolutionSector& o) const { return start == o.start && step == o.step; }
};

/// An LD-MRS scanner (defaults: LD-MRS400001). Layers are ordered lowest (0) to topmost.
struct SensorSpec {
  /// Sensor model (sensor_model.h registry; YAML `model`): "ldmrs", the default (beam footprint,
  /// up to three echoes, remission-limited range: docs/sensor.md), "ideal" (one thin ray per
  /// beam, one echo: for unit tests and the idealised checks) or "generic" (a spinning or
  /// sector-scanning multi-layer lidar of any FOV, step or beam count, layers and frequency; thin
  /// rays as "ideal"; ApplyGenericLidarDefaults).
  std::string model = "ldmrs";
  LdmrsPhysics physics;        ///< used by "ldmrs"
  tracker::Pose2 mount;        ///< vehicle_T_sensor (x, y, yaw)
  double z = 0.5;              ///< m, mount height
  double pitch = 0.0;          ///< rad, positive = nose up
  double frequency = 25.0;     ///< Hz: 12.5, 25 or 50
  double angular_step = 0.25 * tracker::kPi / 180.0;  ///< rad (constant resolution)
  /// FlexRes: 1..8 sectors, starts strictly decreasing; empty = constant `angular_step`. Above
  /// the first start the first sector's step applies.
  std::vector<ResolutionSector> flexres;
  std::vector<LayerSpec> layers;
  /// "generic": firings per layer and sweep, dividing the layers' azimuth span into equal steps
  /// (360 deg: `beams` steps; a sector: beams - 1, both edges fired); 0 = one every angular_step.
  /// The loader sets angular_step to that step too.
  int beams = 0;
  double min_range = 0.5;      ///< m
  double max_range = 300.0;    ///< m
  double range_resolution = 0.04;  ///< m; 0 = no quantization
  double range_sigma = 0.1;    ///< m, Gaussian range noise (1-sigma)
  double azimuth_jitter = 0.04 * tracker::kPi / 180.0;  ///< rad, 1-sigma
  // Dropouts: p = base_rate below incidence_onset, rising quadratically to 1 at incidence_max.
  double dropout_rate = 0.01;
  double incidence_onset = 60.0 * tracker::kPi / 180.0;  ///< rad from the normal
  double incidence_max = 80.0 * tracker::kPi / 180.0;    ///< rad: nothing beyond
  bool ground = true;          ///< beams reaching the flat ground (z = 0) return `ground`
  double ground_dropout_rate = 0.5;  ///< asphalt at grazing incidence returns patchily
  double clutter_rate = 0.0;   ///< expected clutter returns per sensor per scan (Poisson)
  double clutter_max_range = 50.0;  ///< m
  /// The scenario's weather (ScenarioSpec::weather), copied here by the Simulation for its model.
  Weather weather;
};

/// Noise of the ego motion as a localization module reports it (per scan).
struct EgoNoiseSpec {
  double speed_sigma = 0.05;     ///< m/s
  double yaw_rate_sigma = 0.002; ///< rad/s
  double speed_bias = 0.0;       ///< m/s
  double yaw_rate_bias = 0.0;    ///< rad/s
};

/// Monte-Carlo perturbations: ranges [lo, hi] drawn uniformly per run (and per object).
struct Range {
  double lo = 0.0;
  double hi = 0.0;
};
struct PerturbationSpec {
  std::optional<Range> speed_scale;     ///< multiplies every speed/acceleration of moving objects
  std::optional<Range> ego_speed_scale; ///< same for the ego
  std::optional<Range> longitudinal_offset;  ///< m, along each moving object's start heading
  std::optional<Range> lateral_offset;       ///< m, to the left of it
  std::optional<Range> yaw_offset;           ///< rad, added to the start heading (segments)
  std::optional<Range> range_sigma;          ///< m, replaces every sensor's range noise
  bool Empty() const {
    return !speed_scale && !ego_speed_scale && !longitudinal_offset && !lateral_offset &&
           !yaw_offset && !range_sigma;
  }
};

/// Decorative road lane (for rendering; no physics).
struct LaneSpec {
  tracker::Vec2 from = tracker::Vec2::Zero();
  tracker::Vec2 to = tracker::Vec2::Zero();
  double width = 3.5;
};

struct ScenarioSpec {
  std::string name;
  std::string description;
  double duration = 20.0;      ///< s
  double physics_dt = 0.001;   ///< s; beams use the body poses of the nearest physics step
  ObjectSpec ego;              ///< id "ego"
  std::vector<ObjectSpec> objects;  ///< moving objects and statics (is_static)
  std::vector<SensorSpec> sensors;
  Weather weather;             ///< YAML `weather`: rain and fog along every sensor's beams
  EgoNoiseSpec ego_noise;
  PerturbationSpec perturbations;
  std::vector<LaneSpec> lanes;
};

struct LoadResult {
  std::optional<ScenarioSpec> scenario;  ///< set iff errors is empty
  std::vector<Diagnostic> errors;
  std::vector<Diagnostic> warnings;
};

/// Loads and validates a scenario; every problem found is reported (not just the first).
LoadResult LoadScenarioFile(const std::string& path);
/// Same from text; `name` is used as FILE in diagnostics.
LoadResult LoadScenarioString(const std::string& yaml, const std::string& name);

/// One KEY=VALUE of a scenario variant (`mc --sweep`, docs/montecarlo.md "Sweeps"). KEY is a key
/// path as the loader's diagnostics print it (`objects[0].motion.start.speed`); an item of a list
/// may be named by its id (`objects[oncoming]`) and every item by `[*]` (`sensors[*].z`). VALUE
/// is YAML text: a number, a word, a flow list (`[0.3, 1.5]`).
struct ScenarioOverride {
  std::string key_path;
  std::string value;
};

struct OverrideResult {
  std::string yaml;   ///< the scenario text with the overrides applied (empty on error)
  std::string error;  ///< "KEY: what is wrong" (empty on success)
};

/// Applies `overrides` in order to the scenario text `yaml` (the file as written, not resolved,
/// so that keys derived from others, such as the angular step from frequency_hz, follow the new
/// value). Maps missing on the path are created (the loader then judges the key, as in a file);
/// list items must exist. Comments are not kept. The result is meant for LoadScenarioString.
OverrideResult OverrideScenarioText(const std::string& yaml, const std::vector<ScenarioOverride>& overrides);

/// The resolved scenario as YAML, every default filled in; loads back to the same spec.
std::string ResolvedYaml(const ScenarioSpec& spec);

/// Draws the scenario's perturbations from `seed`. Returns the spec unchanged if it has none.
ScenarioSpec ApplyPerturbations(const ScenarioSpec& spec, uint64_t seed);

/// Names of the shape templates (car, estate, van, truck, bus, car_trailer, bicycle,
/// pedestrian, pickup).
std::vector<std::string> ShapeTemplateNames();
/// The template's shape; throws std::invalid_argument for an unknown name.
ShapeSpec ShapeTemplate(const std::string& name);

/// The default sensor set: two LD-MRS at the front corners of the ego (x = 3.6, y = +-0.8,
/// z = 0.5, yaw = +-15 deg), 4 layers over 85 deg, the two lower ones widening to 110 deg
/// (towards the vehicle's center line).
std::vector<SensorSpec> DefaultSensors();
/// LD-MRS400001 layers; `mirrored` flips the azimuths (for a right-hand mount).
std::vector<LayerSpec> DefaultLayers(bool mirrored);
/// The layers of a `generic` lidar: one per elevation (rad, in order), each over the FOV `fov`
/// (rad, (0, 2 pi]) centred on the mount's yaw: azimuths [-fov/2, fov/2].
std::vector<LayerSpec> GenericLayers(double fov, const std::vector<double>& elevations);
/// Makes *s a `generic` lidar with that model's defaults (docs/sensor.md, "generic": a
/// VLP-16-like head: 360 deg, 10 Hz, 0.2 deg, 16 layers -15..+15 deg 2 deg apart, 100 m, range
/// sigma 0.03 m); mount, height, pitch and the other noise keys are kept.
void ApplyGenericLidarDefaults(SensorSpec* s);

}  // namespace shapetrack::sim
