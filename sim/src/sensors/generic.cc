// A generic scanning lidar ("generic", docs/sensor.md): a spinning multi-layer lidar (fov 360
// deg) or a sector scanner (a limited fov centred on the mount yaw), every layer fired at every
// azimuth, one thin ray per beam and layer and one echo (the thin-ray measurement of `ideal`,
// sweep_common.h: Gaussian range noise, quantization, jitter, dropouts, ground, clutter).
//
// The head turns at 2*pi*f from the largest azimuth down (clockwise seen from above, as the
// LD-MRS's mirror and a Velodyne's head do), so a point at azimuth az is stamped
// (az_max - az) / (2 pi f) after the sweep start and one revolution spans one period. The
// azimuths: `beams` firings dividing 360 deg into equal steps (the one at -180 deg would repeat
// +180 deg's), or a sector into beams - 1 steps with both edges fired; without `beams`, every
// angular_step from the largest azimuth down (a step that does not divide 360 deg leaves one
// smaller gap at the seam behind the sensor).
#include <cmath>
#include <stdexcept>
#include <string>

#include "shapetrack/sim/sensor_model.h"
#include "sweep_common.h"

namespace shapetrack::sim {
namespace {

constexpr double kGenericTwoPi = 2.0 * tracker::kPi;

// True if the layers' span [lo, hi] is a whole revolution (to rounding of degrees to radians).
bool GenericIsFullRevolution(double lo, double hi) { return hi - lo >= kGenericTwoPi - 1e-9; }

std::vector<double> GenericAzimuths(const SensorSpec& s, double lo, double hi) {
  const bool full = GenericIsFullRevolution(lo, hi);
  const double span = hi - lo;
  std::vector<double> out;
  if (s.beams > 0) {
    const double step = full ? span / s.beams : span / (s.beams - 1);
    for (int k = 0; k < s.beams; ++k) out.push_back(hi - static_cast<double>(k) * step);
    return out;
  }
  for (long k = 0;; ++k) {
    const double az = hi - static_cast<double>(k) * s.angular_step;
    if (full ? az <= lo + 1e-9 : az < lo - 1e-9) break;
    out.push_back(az);
  }
  return out;
}

}  // namespace

std::unique_ptr<SensorModel> MakeGenericLidar(const SensorSpec& spec, uint64_t seed) {
  if (!(spec.frequency > 0.0)) throw std::invalid_argument("generic lidar needs a frequency > 0");
  if (spec.layers.empty()) throw std::invalid_argument("generic lidar needs at least one layer");
  if (spec.beams == 1 || spec.beams < 0) throw std::invalid_argument("generic lidar needs beams >= 2 (or 0: by step)");
  if (spec.beams == 0 && !(spec.angular_step > 0.0)) throw std::invalid_argument("generic lidar needs a step > 0");
  double lo = 0.0, hi = 0.0;
  sensors::LayerSpan(spec, &lo, &hi);
  if (!(hi > lo) || hi - lo > kGenericTwoPi + 1e-9)
    throw std::invalid_argument("generic lidar: the layers' azimuths must span (0, 360] deg, got " +
                                std::to_string((hi - lo) * 180.0 / tracker::kPi));
  return std::make_unique<sensors::ThinRayModel>(spec, seed, sensors::LayeredBeams(spec, GenericAzimuths(spec, lo, hi), hi, 1));
}

}  // namespace shapetrack::sim
