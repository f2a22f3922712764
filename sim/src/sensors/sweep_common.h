// Private to sim/src/sensors/: the parts the built-in sensor models share, so that a model is its
// own physics and beam layout and nothing else. A sensor whose layers each cover an azimuth
// interval (SensorSpec::layers) has one description for the trackers (LayeredInfo), one field
// of view (InLayers), beams whose layers are those covering their azimuth (LayeredBeams), the
// same uniform clutter (UniformClutter) and, for a thin-ray model, the same measurement of an
// echo (ThinRayModel: noise, quantization, base and grazing-incidence dropouts, ground).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "shapetrack/sim/sensor_model.h"
#include "shapetrack/tracker/common/random.h"

namespace shapetrack::sim::sensors {

/// The mount, FOV (widest over the layers), range, noise and vertical geometry of `s`;
/// `azimuth_sigma` is the model's bearing noise (rad, 1 sigma).
tracker::SensorInfo LayeredInfo(const SensorSpec& s, double azimuth_sigma);
/// Smallest min_azimuth and largest max_azimuth over the layers (rad, sensor frame).
void LayerSpan(const SensorSpec& s, double* lo, double* hi);
/// In [min_range, max_range] and inside some layer's azimuth interval.
bool InLayers(const SensorSpec& s, double azimuth, double range);
/// The beams fired at `azimuths` (firing order), time_offset by SweepTimeOffset from `hi`. With
/// groups > 1 firing k fires only the layer pair k mod groups ({0, 1}, {2, 3}, ...: interlaced).
/// A beam no layer covers is left out.
std::vector<SweepBeam> LayeredBeams(const SensorSpec& s, const std::vector<double>& azimuths, double hi,
                                    std::size_t groups);
/// Poisson(clutter_rate) returns, uniform over the beams, each beam's layers and
/// [min_range, clutter_max_range].
std::vector<ClutterReturn> UniformClutter(const SensorSpec& s, const std::vector<SweepBeam>& beams, tracker::Rng& rng);
/// rad: azimuth_jitter x one Gaussian draw (none drawn without jitter).
double AzimuthJitter(const SensorSpec& s, tracker::Rng& rng);

/// One infinitely thin ray per beam and layer, one echo: the `ideal` and `generic` models, which
/// differ only in their beams. Draws per sweep: per beam the jitter, per echo in range one
/// uniform (dropout) and one Gaussian (range), then the clutter.
class ThinRayModel : public SensorModel {
 public:
  ThinRayModel(const SensorSpec& spec, uint64_t seed, std::vector<SweepBeam> beams);
  tracker::SensorInfo Info() const override { return LayeredInfo(s_, s_.azimuth_jitter); }
  double ScanPeriod() const override { return 1.0 / s_.frequency; }
  const std::vector<SweepBeam>& Beams() const override { return beams_; }
  bool InFov(double azimuth, double range) const override { return InLayers(s_, azimuth, range); }
  double AzimuthNoise() override { return AzimuthJitter(s_, rng_); }
  std::optional<double> Measure(const Echo& echo) override;
  std::vector<ClutterReturn> Clutter() override { return UniformClutter(s_, beams_, rng_); }

 private:
  // p = base rate below incidence_onset, rising quadratically to 1 at incidence_max.
  double DropoutProbability(double incidence) const;

  SensorSpec s_;
  tracker::Rng rng_;  // the portable stream (common/random.h)
  std::vector<SweepBeam> beams_;
};

}  // namespace shapetrack::sim::sensors
