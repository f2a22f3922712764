// The sensor-model registry: built-in models plus whatever a program registers.
#include "shapetrack/sim/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>

namespace shapetrack::sim {
namespace {

struct Registry {
  // Built-in models: one line each (the table references their files, so the static library
  // always links them in).
  Registry() : factories{{"generic", MakeGenericLidar}, {"ideal", MakeIdealLdmrs}, {"ldmrs", MakeLdmrs}} {}
  std::mutex mutex;
  std::map<std::string, SensorModelFactory> factories;
};

Registry& Models() {
  static Registry r;
  return r;
}

}  // namespace

SubRay SubRay::Make(double d_azimuth, double elevation) {
  return SubRay{d_azimuth, elevation, std::tan(elevation), std::cos(elevation)};
}

double SweepTimeOffset(const SensorSpec& s, double hi, double az) {
  constexpr double kTwoPi = 2.0 * tracker::kPi;
  return (hi - az) / (kTwoPi * s.frequency);
}

std::vector<double> SweepAzimuths(const SensorSpec& s, double hi, double lo) {
  std::vector<double> out;
  if (s.flexres.empty()) {
    for (long k = 0;; ++k) {
      const double az = hi - static_cast<double>(k) * s.angular_step;
      if (az < lo - 1e-9) break;
      out.push_back(az);
    }
    return out;
  }
  // Sector i fires at start_i - j step_i over (start_{i+1}, start_i]; the first from `hi`.
  const std::size_t n = s.flexres.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double bottom = i + 1 < n ? s.flexres[i + 1].start : -std::numeric_limits<double>::infinity();
    if (bottom >= hi) continue;  // the whole sector lies above the sweep
    const double top = i == 0 ? hi : std::min(hi, s.flexres[i].start);
    for (long k = 0;; ++k) {
      const double az = top - static_cast<double>(k) * s.flexres[i].step;
      if (i + 1 < n && az <= bottom + 1e-12) break;
      if (az < lo - 1e-9) return out;
      out.push_back(az);
    }
  }
  return out;
}

bool RegisterSensorModel(const std::string& name, SensorModelFactory factory) {
  if (name.empty() || !factory) throw std::invalid_argument("a sensor model needs a name and a factory");
  Registry& r = Models();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.factories[name] = std::move(factory);
  return true;
}

std::unique_ptr<SensorModel> MakeSensorModel(const SensorSpec& spec, uint64_t seed) {
  SensorModelFactory factory;
  {
    Registry& r = Models();
    std::lock_guard<std::mutex> lock(r.mutex);
    const auto it = r.factories.find(spec.model);
    if (it != r.factories.end()) factory = it->second;
  }
  if (!factory) {
    std::string known;
    for (const std::string& n : SensorModelNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown sensor model '" + spec.model + "' (known: " + known + ")");
  }
  std::unique_ptr<SensorModel> model = factory(spec, seed);
  if (!model) throw std::invalid_argument("sensor model '" + spec.model + "' made no model");
  return model;
}

std::vector<std::string> SensorModelNames() {
  Registry& r = Models();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, f] : r.factories) names.push_back(name);
  return names;
}

}  // namespace shapetrack::sim
