// The parts the built-in sensor models share (sweep_common.h).
#include "sweep_common.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace shapetrack::sim::sensors {

void LayerSpan(const SensorSpec& s, double* lo, double* hi) {
  *lo = std::numeric_limits<double>::infinity();
  *hi = -std::numeric_limits<double>::infinity();
  for (const LayerSpec& l : s.layers) {
    *lo = std::min(*lo, l.min_azimuth);
    *hi = std::max(*hi, l.max_azimuth);
  }
}

tracker::SensorInfo LayeredInfo(const SensorSpec& s, double azimuth_sigma) {
  tracker::SensorInfo info;
  info.vehicle_T_sensor = s.mount;
  LayerSpan(s, &info.min_azimuth, &info.max_azimuth);
  info.max_range = s.max_range;
  info.range_sigma = std::hypot(s.range_sigma, s.range_resolution / std::sqrt(12.0));
  info.azimuth_sigma = azimuth_sigma;
  // Vertical geometry, so the pipeline's ground removal matches this mount (layer l of a
  // ScanPoint indexes s.layers).
  info.mount_height = s.z;
  info.pitch = s.pitch;
  info.layer_elevation.clear();
  for (const LayerSpec& l : s.layers) info.layer_elevation.push_back(l.elevation);
  return info;
}

bool InLayers(const SensorSpec& s, double az, double range) {
  if (range < s.min_range || range > s.max_range) return false;
  for (const LayerSpec& l : s.layers) {
    if (az >= l.min_azimuth && az <= l.max_azimuth) return true;
  }
  return false;
}

std::vector<SweepBeam> LayeredBeams(const SensorSpec& s, const std::vector<double>& azimuths, double hi,
                                    std::size_t groups) {
  std::vector<SweepBeam> beams;
  for (std::size_t k = 0; k < azimuths.size(); ++k) {
    const double az = azimuths[k];
    SweepBeam b;
    b.azimuth = az;
    b.time_offset = SweepTimeOffset(s, hi, az);
    const std::size_t group = k % groups;
    for (std::size_t i = 0; i < s.layers.size(); ++i) {
      if (groups > 1 && i / 2 != group) continue;
      if (az >= s.layers[i].min_azimuth - 1e-9 && az <= s.layers[i].max_azimuth + 1e-9) {
        b.layers.push_back(static_cast<int>(i));
      }
    }
    if (!b.layers.empty()) beams.push_back(std::move(b));
  }
  return beams;
}

std::vector<ClutterReturn> UniformClutter(const SensorSpec& s, const std::vector<SweepBeam>& beams, tracker::Rng& rng) {
  std::vector<ClutterReturn> out;
  if (!(s.clutter_rate > 0.0) || beams.empty()) return out;
  const int n = rng.Poisson(s.clutter_rate);
  for (int k = 0; k < n; ++k) {
    ClutterReturn c;
    c.beam = static_cast<std::size_t>(rng.Below(beams.size()));
    const SweepBeam& beam = beams[c.beam];
    c.layer = beam.layers[static_cast<std::size_t>(rng.Below(beam.layers.size()))];
    c.range = s.min_range + rng.Uniform() * (std::max(s.min_range, s.clutter_max_range) - s.min_range);
    out.push_back(c);
  }
  return out;
}

double AzimuthJitter(const SensorSpec& s, tracker::Rng& rng) {
  return s.azimuth_jitter > 0.0 ? s.azimuth_jitter * rng.Gaussian() : 0.0;
}

ThinRayModel::ThinRayModel(const SensorSpec& spec, uint64_t seed, std::vector<SweepBeam> beams)
    : s_(spec), rng_(seed), beams_(std::move(beams)) {}

std::optional<double> ThinRayModel::Measure(const Echo& e) {
  if (e.ground && !s_.ground) return std::nullopt;
  if (e.slant_range > s_.max_range || e.slant_range < s_.min_range) return std::nullopt;
  const double p_drop = e.ground ? s_.ground_dropout_rate : DropoutProbability(e.incidence);
  if (rng_.Uniform() < p_drop) return std::nullopt;
  double r = e.slant_range + (s_.range_sigma > 0.0 ? s_.range_sigma * rng_.Gaussian() : 0.0);
  if (s_.range_resolution > 0.0) r = std::round(r / s_.range_resolution) * s_.range_resolution;
  return std::max(0.0, r);
}

double ThinRayModel::DropoutProbability(double incidence) const {
  if (incidence <= s_.incidence_onset) return s_.dropout_rate;
  if (incidence >= s_.incidence_max) return 1.0;
  const double u = (incidence - s_.incidence_onset) / (s_.incidence_max - s_.incidence_onset);
  return s_.dropout_rate + (1.0 - s_.dropout_rate) * u * u;
}

}  // namespace shapetrack::sim::sensors
