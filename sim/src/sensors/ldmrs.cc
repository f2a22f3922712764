// The physical SICK LD-MRS ("ldmrs"; defaults: LD-MRS400001), as its operating instructions
// describe it (docs/sensor.md gives every figure with its source):
// - each beam is a cone of divergence_v x divergence_h, sampled by subrays_v x subrays_h
//   sub-rays of equal weight (top-hat profile); the world answers each (BeamProbe);
// - every surface a sub-ray meets returns energy w * T * remission * retro_gain * cos(incidence)
//   / range^2 (T: what earlier glass let through); contributions closer than echo_separation
//   merge into one echo at their energy-weighted range (mixed pixels at edges);
// - an echo is detected with probability Phi(ln(E / E50) / detection_spread), E50 calibrated so
//   that 10 % remission at normal incidence over the whole footprint is seen 90 % of the time
//   at range_10; nothing beyond max_range (the range gate);
// - up to max_echoes echoes per beam in range order, each with its width above the threshold
//   (a Gaussian pulse of FWHM pulse_width: width = spread + FWHM sqrt(ln(E/E50) / ln 2)),
//   transparent flag on all but the last, ground flag on ground echoes;
// - the two scan planes of a pair are measured at once, the pairs alternate (interlaced): the
//   angular step between pair firings is angular_step, each layer is sampled every 2 steps.
// - weather (Weather, all off by default): fog and rain attenuate every contribution by
//   exp(-2 alpha r); Marshall-Palmer raindrops in the beam near the sensor return echoes of
//   their own (flagged clutter, source kSourceRain).
// Range noise, quantization, azimuth jitter, base dropouts and Poisson clutter as the ideal
// model's. Draws, in order per sweep: per beam AzimuthNoise; per layer per candidate echo one
// uniform (detection; none where the energy is 6 sigma from the threshold either way), then per
// detected echo one uniform (dropout) and one Gaussian (range). With rain, per layer first one
// Poisson draw (the raindrops that could be detected) and two uniforms per drop (range, size).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "shapetrack/sim/sensor_model.h"
#include "shapetrack/tracker/common/random.h"
#include "sweep_common.h"

namespace shapetrack::sim {
namespace {
constexpr double kZ90 = 1.2815515655446004;  // standard normal quantile of 0.9

double Phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// Weather physics (docs/sensor.md, "Weather").
constexpr double kWavelengthNm = 905.0;        // LD-MRS laser wavelength
constexpr double kMarshallPalmerN0 = 8000.0;   // m^-3 mm^-1
constexpr double kMaxDropDiameter = 6.0;       // mm; larger drops break up

// Two-way attenuation coefficient alpha (1/m; energy x exp(-2 alpha r)) of fog of visibility V.
double FogAlpha(double visibility_m) {
  if (!(visibility_m > 0.0)) return 0.0;
  const double v_km = visibility_m / 1000.0;  // Kim et al. (2001): the wavelength exponent q
  const double q = v_km > 50.0 ? 1.6 : v_km > 6.0 ? 1.3 : v_km > 1.0 ? 0.16 * v_km + 0.34 : v_km > 0.5 ? v_km - 0.5 : 0.0;
  return 3.912 / visibility_m * std::pow(kWavelengthNm / 550.0, -q);
}

// Marshall-Palmer slope (1/mm) at rain rate R (mm/h).
double RainSlope(double rain_rate) { return 4.1 * std::pow(rain_rate, -0.21); }

// Extinction (1/m) of Marshall-Palmer rain, geometric optics (Q_ext = 2):
// integral of 2 (pi D^2 / 4) N0 exp(-Lambda D) dD = pi N0 / Lambda^3 (mm^2 m^-3 = 1e-6 / m).
double RainAlpha(double rain_rate) {
  if (!(rain_rate > 0.0)) return 0.0;
  const double lambda = RainSlope(rain_rate);
  return tracker::kPi * kMarshallPalmerN0 / (lambda * lambda * lambda) * 1e-6;
}

struct Contribution {
  double range;
  double energy;
  int source;
  bool ground;
};

class Ldmrs : public SensorModel {
 public:
  Ldmrs(const SensorSpec& spec, uint64_t seed) : s_(spec), p_(spec.physics), rng_(seed) {
    if (!(s_.frequency > 0.0)) throw std::invalid_argument("sensor needs a frequency > 0");
    if (!(s_.angular_step > 0.0) || s_.layers.empty()) throw std::invalid_argument("sensor needs layers and a step > 0");
    if (p_.subrays_v < 1 || p_.subrays_h < 1 || p_.max_echoes < 1 || !(p_.range_10 > 0.0) ||
        !(p_.detection_spread > 0.0) || !(p_.divergence_v >= 0.0) || !(p_.divergence_h >= 0.0))
      throw std::invalid_argument("ldmrs physics out of range");
    for (int i = 0; i < p_.subrays_v; ++i) dv_.push_back(((i + 0.5) / p_.subrays_v - 0.5) * p_.divergence_v);
    for (int j = 0; j < p_.subrays_h; ++j) dh_.push_back(((j + 0.5) / p_.subrays_h - 0.5) * p_.divergence_h);
    weight_ = 1.0 / (static_cast<double>(p_.subrays_v) * p_.subrays_h);
    for (const LayerSpec& l : s_.layers) {
      std::vector<SubRay> rays;
      for (double dh : dh_) {
        for (double dv : dv_) rays.push_back(SubRay::Make(dh, s_.pitch + l.elevation + dv));
      }
      subrays_.push_back(std::move(rays));
    }
    e50_ = DetectionEnergy50(p_);
    // Beyond 6 sigma the outcome is certain to 1e-9: no draw, no log (most candidate echoes, e.g.
    // the grazing ground, are far below the threshold).
    e_never_ = e50_ * std::exp(-6.0 * p_.detection_spread);
    e_always_ = e50_ * std::exp(6.0 * p_.detection_spread);
    BuildBeams();
    if (s_.weather.Active()) BuildWeather();
  }

  /// Energy detected half of the time (see the file comment).
  static double DetectionEnergy50(const LdmrsPhysics& p) {
    return 0.1 / (p.range_10 * p.range_10) / std::exp(kZ90 * p.detection_spread);
  }

  tracker::SensorInfo Info() const override {
    return sensors::LayeredInfo(s_, std::hypot(s_.azimuth_jitter, p_.divergence_h / std::sqrt(12.0)));
  }

  double ScanPeriod() const override { return 1.0 / s_.frequency; }
  const std::vector<SweepBeam>& Beams() const override { return beams_; }

  bool InFov(double az, double range) const override { return sensors::InLayers(s_, az, range); }

  double AzimuthNoise() override { return sensors::AzimuthJitter(s_, rng_); }
  std::optional<double> Measure(const Echo&) override { return std::nullopt; }  // MeasureBeam instead
  bool FormsEchoes() const override { return true; }

  void MeasureBeam(int layer, BeamProbe& probe, std::vector<BeamEcho>* out) override {
    out->clear();
    contributions_.clear();
    for (const SubRay& ray : subrays_[static_cast<std::size_t>(layer)]) {
      probe.Cast(ray, &hits_);
      double through = 1.0;
      for (const SurfaceHit& h : hits_) {
        const double r = std::max(h.slant_range, 1e-3);
        const double rho = h.ground ? p_.ground_remission : h.material->remission * h.material->retro_gain;
        double e = weight_ * through * rho * std::max(0.0, h.cos_incidence) / (r * r);
        if (alpha_ > 0.0) e *= std::exp(-2.0 * alpha_ * r);
        if (e > 0.0) contributions_.push_back(Contribution{h.slant_range, e, h.source, h.ground});
        through *= h.ground ? 0.0 : h.material->transmission;
        if (!(through > 0.0)) break;
      }
    }
    if (rain_count_ > 0.0) AddRaindrops();
    if (contributions_.empty()) return;
    std::sort(contributions_.begin(), contributions_.end(), [](const Contribution& a, const Contribution& b) {
      return a.range != b.range ? a.range < b.range : a.source < b.source;
    });
    // Echoes: runs of contributions with gaps below echo_separation.
    std::size_t begin = 0;
    while (begin < contributions_.size() && static_cast<int>(out->size()) < p_.max_echoes) {
      std::size_t end = begin + 1;
      while (end < contributions_.size() && contributions_[end].range - contributions_[end - 1].range < p_.echo_separation) ++end;
      ReadOut(begin, end, out);
      begin = end;
    }
    for (std::size_t k = 0; k + 1 < out->size(); ++k) (*out)[k].flags |= kFlagTransparent;
  }

  std::vector<ClutterReturn> Clutter() override { return sensors::UniformClutter(s_, beams_, rng_); }

 private:
  // One echo from contributions_[begin, end): detection, then range noise.
  void ReadOut(std::size_t begin, std::size_t end, std::vector<BeamEcho>* out) {
    double energy = 0.0, moment = 0.0;
    for (std::size_t i = begin; i < end; ++i) {
      energy += contributions_[i].energy;
      moment += contributions_[i].energy * contributions_[i].range;
    }
    if (energy < e_never_) return;
    if (energy <= e_always_ && !(rng_.Uniform() < Phi(std::log(energy / e50_) / p_.detection_spread))) return;
    // The dominant source: the largest summed energy (ties: the nearer one, as sorted).
    int best = contributions_[begin].source;
    bool best_ground = contributions_[begin].ground;
    double best_energy = -1.0, best_moment = 0.0;
    for (std::size_t i = begin; i < end; ++i) {
      const int src = contributions_[i].source;
      bool seen = false;
      for (std::size_t k = begin; k < i; ++k) seen = seen || contributions_[k].source == src;
      if (seen) continue;
      double e = 0.0, m = 0.0;
      for (std::size_t k = i; k < end; ++k) {
        if (contributions_[k].source != src) continue;
        e += contributions_[k].energy;
        m += contributions_[k].energy * contributions_[k].range;
      }
      if (e > best_energy) {
        best_energy = e;
        best_moment = m;
        best = src;
        best_ground = contributions_[i].ground;
      }
    }
    const double drop = rng_.Uniform();
    const double noise = s_.range_sigma > 0.0 ? s_.range_sigma * rng_.Gaussian() : 0.0;
    if (best_ground && !s_.ground) return;
    if (drop < s_.dropout_rate) return;
    const double mean = moment / energy;
    if (mean > s_.max_range || mean < s_.min_range) return;
    double r = mean + noise;
    if (s_.range_resolution > 0.0) r = std::round(r / s_.range_resolution) * s_.range_resolution;
    BeamEcho e;
    e.range = std::max(0.0, r);
    const double spread = contributions_[end - 1].range - contributions_[begin].range;
    e.echo_width = spread + p_.pulse_width * std::sqrt(std::max(0.0, std::log(energy / e50_)) / std::log(2.0));
    e.flags = best_ground ? kFlagGround : 0;
    if (best == kSourceRain) e.flags |= kFlagClutter;  // the device's rain verdict, known here
    e.source = best;
    e.share = best_energy / energy;
    e.true_range = best_moment / best_energy;
    out->push_back(e);
  }

  // The mirror turns at 2*pi*f from the largest azimuth to the smallest. Interlaced: firing k
  // measures the layer pair k mod 2 (layers {0, 1}, then {2, 3}, ...), so each layer is sampled
  // every two steps and the pairs are offset by one step.
  void BuildBeams() {
    double lo = 0.0, hi = 0.0;
    sensors::LayerSpan(s_, &lo, &hi);
    const std::size_t groups = p_.interlaced ? (s_.layers.size() + 1) / 2 : 1;
    beams_ = sensors::LayeredBeams(s_, SweepAzimuths(s_, hi, lo), hi, groups);
  }

  // Raindrop echoes: a drop of diameter D (mm) at slant range r intercepts the share
  // pi (D/1000)^2 / 4 / A(r) of a footprint of area A(r) = (a + r dv)(a + r dh) and returns
  // share * drop_remission / r^2 (the energy unit of MeasureBeam), attenuated. Only drops above
  // D_min(r), the size whose energy is e_never_, can be detected: their expected number per m of
  // range is A(r) N0 / Lambda (exp(-Lambda D_min) - exp(-Lambda D_max)), tabulated once.
  double FootprintArea(double r) const {
    const Weather& w = s_.weather;
    return (w.beam_aperture + r * p_.divergence_v) * (w.beam_aperture + r * p_.divergence_h);
  }
  double DropEnergy(double d_mm, double r) const {
    const double share = std::min(1.0, tracker::kPi * d_mm * d_mm * 1e-6 / 4.0 / FootprintArea(r));
    return share * s_.weather.drop_remission / (r * r) * std::exp(-2.0 * alpha_ * r);
  }
  double MinDetectableDrop(double r) const {  // mm, DropEnergy(D, r) = e_never_ (share < 1)
    return std::sqrt(4.0 * FootprintArea(r) * r * r * e_never_ * std::exp(2.0 * alpha_ * r) /
                     (tracker::kPi * s_.weather.drop_remission)) * 1e3;
  }

  void BuildWeather() {
    const Weather& w = s_.weather;
    alpha_ = FogAlpha(w.fog_visibility) + RainAlpha(w.rain_rate);
    if (!(w.rain_rate > 0.0) || !(w.drop_remission > 0.0)) return;
    rain_slope_ = RainSlope(w.rain_rate);
    const double step = 0.01;  // m
    rain_r_.push_back(std::max(s_.min_range, step));
    rain_cum_.push_back(0.0);
    auto density = [&](double r) {
      const double dmin = MinDetectableDrop(r);
      if (dmin >= kMaxDropDiameter) return 0.0;
      return FootprintArea(r) * kMarshallPalmerN0 / rain_slope_ *
             (std::exp(-rain_slope_ * dmin) - std::exp(-rain_slope_ * kMaxDropDiameter));
    };
    while (rain_r_.back() < s_.max_range && MinDetectableDrop(rain_r_.back()) < kMaxDropDiameter) {
      const double r0 = rain_r_.back(), r1 = r0 + step;
      rain_cum_.push_back(rain_cum_.back() + 0.5 * step * (density(r0) + density(r1)));
      rain_r_.push_back(r1);
    }
    rain_count_ = rain_cum_.back();
  }

  // The raindrops of one beam and layer that could be detected, as contributions of their own.
  void AddRaindrops() {
    const int n = rng_.Poisson(rain_count_);
    for (int k = 0; k < n; ++k) {
      const double u = rng_.Uniform() * rain_count_;
      const std::size_t i = static_cast<std::size_t>(
          std::upper_bound(rain_cum_.begin(), rain_cum_.end(), u) - rain_cum_.begin());
      const std::size_t hi = std::min(std::max<std::size_t>(i, 1), rain_cum_.size() - 1);
      const double span = rain_cum_[hi] - rain_cum_[hi - 1];
      const double f = span > 0.0 ? (u - rain_cum_[hi - 1]) / span : 0.0;
      const double r = rain_r_[hi - 1] + f * (rain_r_[hi] - rain_r_[hi - 1]);
      // The size: exponential (Marshall-Palmer) truncated to [D_min(r), D_max].
      const double dmin = std::min(MinDetectableDrop(r), kMaxDropDiameter);
      const double tail = 1.0 - std::exp(-rain_slope_ * (kMaxDropDiameter - dmin));
      const double d = dmin - std::log(1.0 - rng_.Uniform() * tail) / rain_slope_;
      contributions_.push_back(Contribution{r, DropEnergy(d, r), kSourceRain, false});
    }
  }

  SensorSpec s_;
  LdmrsPhysics p_;
  tracker::Rng rng_;
  std::vector<SweepBeam> beams_;
  std::vector<double> dv_, dh_;
  std::vector<std::vector<SubRay>> subrays_;  // per layer: subrays_h columns of subrays_v
  double weight_ = 1.0;
  double e50_ = 0.0, e_never_ = 0.0, e_always_ = 0.0;
  double alpha_ = 0.0;          ///< 1/m, fog + rain attenuation (Weather)
  double rain_slope_ = 0.0;     ///< 1/mm, Marshall-Palmer Lambda
  double rain_count_ = 0.0;     ///< expected detectable raindrops per beam and layer
  std::vector<double> rain_r_, rain_cum_;  ///< their cumulative count against slant range
  std::vector<SurfaceHit> hits_;
  std::vector<Contribution> contributions_;
};

}  // namespace

std::unique_ptr<SensorModel> MakeLdmrs(const SensorSpec& spec, uint64_t seed) {
  return std::make_unique<Ldmrs>(spec, seed);
}

double LdmrsDetectionProbability(const LdmrsPhysics& p, double energy) {
  return Phi(std::log(energy / Ldmrs::DetectionEnergy50(p)) / p.detection_spread);
}

}  // namespace shapetrack::sim
