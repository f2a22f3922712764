// The idealised SICK LD-MRS ("ideal"; defaults: LD-MRS400001): one infinitely thin ray per beam
// and layer, one echo, no remission. A rotating mirror sweeps up to 16 layers from the
// largest azimuth to the smallest; Gaussian range noise, range quantization, azimuth jitter,
// base-rate and grazing-incidence dropouts, patchy ground returns, Poisson clutter (the
// thin-ray measurement shared with `generic`: sweep_common.h).
#include <stdexcept>

#include "shapetrack/sim/sensor_model.h"
#include "sweep_common.h"

namespace shapetrack::sim {

std::unique_ptr<SensorModel> MakeIdealLdmrs(const SensorSpec& spec, uint64_t seed) {
  if (!(spec.frequency > 0.0)) throw std::invalid_argument("sensor needs a frequency > 0");
  if (!(spec.angular_step > 0.0) || spec.layers.empty()) throw std::invalid_argument("sensor needs layers and a step > 0");
  // The mirror turns at 2*pi*f from the largest azimuth to the smallest; every layer at every step.
  double lo = 0.0, hi = 0.0;
  sensors::LayerSpan(spec, &lo, &hi);
  return std::make_unique<sensors::ThinRayModel>(spec, seed, sensors::LayeredBeams(spec, SweepAzimuths(spec, hi, lo), hi, 1));
}

}  // namespace shapetrack::sim
