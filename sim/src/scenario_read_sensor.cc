// The scenario reader's sensors (scenario_read_internal.h, ReadSensor): mount, scan frequency and
// resolution (FlexRes sectors), layers, ranges, noise, ground and clutter, the sensor model and
// the LD-MRS physics; each key from the sensor's own mapping, else from `sensor_defaults`.
#include <algorithm>
#include <cmath>

#include "scenario_read_internal.h"
#include "scenario_units.h"
#include "shapetrack/config/yaml_reader.h"
#include "shapetrack/sim/sensor_model.h"

namespace shapetrack::sim::scenario_read {
using config::JoinList;
using internal::kDeg;

namespace {

// A sensor's keys come from its own mapping, else from `sensor_defaults`, else the built-in default.
class Layered {
 public:
  Layered(MapReader* own, MapReader* defaults) : own_(own), defaults_(defaults) {}
  MapReader* own() const { return own_; }
  MapReader* defaults() const { return defaults_; }
  MapReader* For(const std::string& key) {
    if (own_ && own_->Has(key)) {
      if (defaults_) defaults_->Get(key);
      return own_;
    }
    if (defaults_ && defaults_->Has(key)) {
      if (own_) own_->Get(key);
      return defaults_;
    }
    return own_ ? own_ : defaults_;
  }

 private:
  MapReader* own_;
  MapReader* defaults_;
};

// Reads one sensor, step by step in the order of its messages; `ok` is false once any key failed
// (some checks across keys run only while it holds).
class SensorReader {
 public:
  SensorReader(Loader& L, MapReader* own, MapReader* defaults, SensorSpec* s) : L(L), lay(own, defaults), s(s) {}

  bool Read() {
    Model();  // first: it decides which keys apply and their defaults
    const bool generic = s->model == "generic";
    if (generic) ApplyGenericLidarDefaults(s);
    Mount();
    if (generic) {
      GenericFrequency();
      GenericScan();
      for (const char* key : {"flexres", "mirrored", "layers", "physics"}) NotOfThisModel(key, "ldmrs or ideal");
    } else {
      Frequency();
      Flexres();
      Layers();
      for (const char* key : {"fov_deg", "beams", "elevations_deg"}) NotOfThisModel(key, "generic");
    }
    Ranges();
    Noise();
    GroundAndClutter();
    if (!generic) Physics();
    return ok;
  }

 private:
  void Num(const std::string& key, double* out, Bounds b, double scale = 1.0) {
    MapReader* r = lay.For(key);
    if (!r) return;
    ok = Number(L, *r, key, out, b, scale) && ok;
  }

  void Mount() {
    Num("x", &s->mount.x, Between(-50, 50));
    Num("y", &s->mount.y, Between(-50, 50));
    double yaw = s->mount.yaw / kDeg;
    Num("yaw_deg", &yaw, Between(-180, 180));
    s->mount.yaw = yaw * kDeg;
    Num("z", &s->z, Between(0.05, 10));
    Num("pitch_deg", &s->pitch, Between(-10, 10), kDeg);
  }

  // frequency_hz (12.5, 25 or 50; sets the device's angular step), then step_deg.
  void Frequency() {
    if (MapReader* r = lay.For("frequency_hz")) {
      double f = s->frequency;
      if (Number(L, *r, "frequency_hz", &f)) {
        if (f != 12.5 && f != 25.0 && f != 50.0) {
          L.Error(r->Get("frequency_hz"), r->Sub("frequency_hz"), "scan frequency must be 12.5, 25 or 50 Hz");
          ok = false;
        } else {
          s->frequency = f;
          s->angular_step = (f == 12.5 ? 0.125 : f == 25.0 ? 0.25 : 0.5) * kDeg;
        }
      } else {
        ok = false;
      }
    }
    Num("step_deg", &s->angular_step, Between(0.01, 5), kDeg);
  }

  // A key of other models: refused in the sensor's own mapping; from sensor_defaults it is left
  // to the sensors of those models (read, so that it is no unknown key).
  void NotOfThisModel(const std::string& key, const std::string& models) {
    if (MapReader* d = lay.defaults()) d->Get(key);
    MapReader* r = lay.own();
    if (!r) return;
    if (!r->Has(key)) {
      r->Allow(key);
      return;
    }
    L.Error(r->Get(key), r->Sub(key),
            "'" + key + "' applies only with model " + models + " (this sensor's model is " + s->model + ")");
    ok = false;
  }

  // generic: frequency_hz in [1, 100] (any spinning or sector-scanning head; step apart).
  void GenericFrequency() { Num("frequency_hz", &s->frequency, Between(1, 100)); }

  // generic: fov_deg [0.1, 360], elevations_deg (the layers, increasing), then beams or step_deg
  // (one of the two: both in one mapping is an error; a sensor's own one beats sensor_defaults').
  void GenericScan() {
    double lo = 0.0, hi = 0.0;
    for (const LayerSpec& l : s->layers) { lo = std::min(lo, l.min_azimuth); hi = std::max(hi, l.max_azimuth); }
    double fov = hi - lo;
    Num("fov_deg", &fov, Between(0.1, 360), kDeg);
    std::vector<double> elevations;
    for (const LayerSpec& l : s->layers) elevations.push_back(l.elevation);
    if (MapReader* r = lay.For("elevations_deg"); r && r->Has("elevations_deg")) {
      const YAML::Node en = r->Get("elevations_deg");
      const std::string path = r->Sub("elevations_deg");
      std::vector<double> read;
      bool eok = en.IsSequence();
      ForEachItem(L, en, path, [&](const YAML::Node& n, const std::string& p, std::size_t) {
        double e = 0.0;
        if (ReadNumber(L, n, p, &e) && CheckBounds(L, n, p, e, Between(-45, 45))) {
          if (eok && !read.empty() && !(e * kDeg > read.back())) {
            L.Error(n, p, "elevations_deg must increase strictly (layer 0 is the lowest)");
            eok = false;
          }
          read.push_back(e * kDeg);
        } else {
          eok = false;
        }
      });
      if (eok && (read.empty() || read.size() > 128)) {
        L.Error(en, path, "a generic lidar needs 1 to 128 elevations (layers)");
        eok = false;
      }
      if (eok) elevations = read; else ok = false;
    } else if (r) {
      r->Allow("elevations_deg");
    }
    s->layers = GenericLayers(fov, elevations);
    // beams or step_deg.
    MapReader* own = lay.own();
    MapReader* defaults = lay.defaults();
    const bool own_beams = own && own->Has("beams"), own_step = own && own->Has("step_deg");
    const bool def_beams = defaults && defaults->Has("beams"), def_step = defaults && defaults->Has("step_deg");
    MapReader* from = nullptr;
    std::string key;
    if (own_beams || own_step) {
      from = own;
      key = own_beams ? "beams" : "step_deg";
      if (own_beams && own_step) Exclusive(*own);
    } else if (def_beams || def_step) {
      from = defaults;
      key = def_beams ? "beams" : "step_deg";
      if (def_beams && def_step) Exclusive(*defaults);
    }
    for (MapReader* m : {own, defaults}) {
      if (!m) continue;
      m->Get("beams");  // read (or ignored where the other mapping's wins)
      m->Get("step_deg");
    }
    if (!from) return;
    if (key == "step_deg") {
      s->beams = 0;
      ok = Number(L, *from, "step_deg", &s->angular_step, Between(0.01, 5), kDeg) && ok;
      return;
    }
    double n = 0.0;
    if (!Number(L, *from, "beams", &n, Between(2, 36000))) { ok = false; return; }
    if (n != std::floor(n)) {
      L.Error(from->Get("beams"), from->Sub("beams"), "must be a whole number");
      ok = false;
      return;
    }
    s->beams = static_cast<int>(n);
    const bool full = fov >= 2.0 * tracker::kPi - 1e-9;
    s->angular_step = full ? fov / s->beams : fov / (s->beams - 1);
  }

  void Exclusive(MapReader& m) {
    L.Error(m.Get("step_deg"), m.Sub("step_deg"), "give either beams or step_deg, not both (they are mutually exclusive)");
    ok = false;
  }

  // One FlexRes sector {start_deg, step_deg}; false (reported) if it cannot be read.
  bool FlexresSector(const YAML::Node& n, const std::string& p, ResolutionSector* sec) {
    MapReader sr(L, n, p);
    if (!sr.ok()) return false;
    double start = 0.0, step = 0.0;
    bool sok = Number(L, sr, "start_deg", &start, Between(-180, 180), 1.0, true);
    if (Number(L, sr, "step_deg", &step, Any(), 1.0, true)) {
      if (step != 0.125 && step != 0.25 && step != 0.5 && step != 1.0) {
        L.Error(sr.Get("step_deg"), sr.Sub("step_deg"), "a FlexRes step must be 0.125, 0.25, 0.5 or 1 deg");
        sok = false;
      }
    } else {
      sok = false;
    }
    sr.Finish();
    sec->start = start * kDeg;
    sec->step = step * kDeg;
    return sok;
  }

  // FlexRes sectors (the LD-MRS's flexible resolution: up to 8, each 0.125/0.25/0.5/1 deg), in
  // decreasing start_deg.
  void Flexres() {
    MapReader* r = lay.For("flexres");
    if (!(r && r->Has("flexres"))) {
      if (r) r->Allow("flexres");
      return;
    }
    const YAML::Node fn = r->Get("flexres");
    std::vector<ResolutionSector> sectors;
    bool fok = true;
    ForEachItem(L, fn, r->Sub("flexres"), [&](const YAML::Node& n, const std::string& p, std::size_t i) {
      ResolutionSector sec;
      if (!FlexresSector(n, p, &sec)) { fok = false; return; }
      if (i > 0 && fok && !sectors.empty() && !(sectors.back().start > sec.start)) {
        L.Error(n, p + ".start_deg", "the previous sector's start_deg must be larger than this one's");
        fok = false;
      }
      sectors.push_back(sec);
    });
    if (fok && fn.IsSequence() && (sectors.empty() || sectors.size() > 8)) {
      L.Error(fn, r->Sub("flexres"), "FlexRes needs 1 to 8 sectors");
      fok = false;
    }
    if (fok && fn.IsSequence()) s->flexres = sectors;
    ok = ok && fok && fn.IsSequence();
  }

  // mirrored (default: mounted on the right), then layers (default: the LD-MRS's four).
  void Layers() {
    bool mirrored = s->mount.y < 0.0;
    if (MapReader* r = lay.For("mirrored")) ok = Bool(L, *r, "mirrored", &mirrored) && ok;
    MapReader* r = lay.For("layers");
    if (!(r && r->Has("layers"))) {
      s->layers = DefaultLayers(mirrored);
      return;
    }
    s->layers.clear();
    const YAML::Node ln = r->Get("layers");
    ForEachItem(L, ln, r->Sub("layers"), [&](const YAML::Node& n, const std::string& p, std::size_t) {
      MapReader lr(L, n, p);
      if (!lr.ok()) { ok = false; return; }
      LayerSpec l;
      bool lok = Number(L, lr, "elevation_deg", &l.elevation, Between(-30, 30), kDeg, true);
      lok = Number(L, lr, "min_azimuth_deg", &l.min_azimuth, Between(-180, 180), kDeg, true) && lok;
      lok = Number(L, lr, "max_azimuth_deg", &l.max_azimuth, Between(-180, 180), kDeg, true) && lok;
      lr.Finish();
      if (lok && !(l.max_azimuth > l.min_azimuth)) {
        L.Error(n, p, "max_azimuth_deg must be larger than min_azimuth_deg");
        lok = false;
      }
      if (lok) s->layers.push_back(l); else ok = false;
    });
    if (ok && (s->layers.empty() || s->layers.size() > 16)) {
      L.Error(ln, r->Sub("layers"), "a sensor needs 1 to 16 layers");
      ok = false;
    }
  }

  // `later` must exceed `earlier` (checked while everything read so far is fine).
  void CheckOrder(const std::string& later, double later_value, double earlier_value, const std::string& message) {
    if (ok && !(later_value > earlier_value)) {
      MapReader* r = lay.For(later);
      L.Error(r ? r->node() : YAML::Node(), r ? r->Sub(later) : "sensors", message);
      ok = false;
    }
  }

  void Ranges() {
    Num("min_range", &s->min_range, Between(0.01, 100));
    Num("max_range", &s->max_range, Between(0.1, 2000));
    CheckOrder("max_range", s->max_range, s->min_range, "max_range must exceed min_range");
  }

  void Noise() {
    Num("range_resolution", &s->range_resolution, Between(0, 1));
    Num("range_sigma", &s->range_sigma, Between(0, 10));
    Num("azimuth_jitter_deg", &s->azimuth_jitter, Between(0, 5), kDeg);
    Num("dropout_rate", &s->dropout_rate, Between(0, 1));
    Num("incidence_onset_deg", &s->incidence_onset, Between(0, 90), kDeg);
    Num("incidence_max_deg", &s->incidence_max, Between(0, 90), kDeg);
    CheckOrder("incidence_max_deg", s->incidence_max, s->incidence_onset,
               "incidence_max_deg must exceed incidence_onset_deg");
  }

  void GroundAndClutter() {
    if (MapReader* r = lay.For("ground")) ok = Bool(L, *r, "ground", &s->ground) && ok;
    Num("ground_dropout_rate", &s->ground_dropout_rate, Between(0, 1));
    Num("clutter_rate", &s->clutter_rate, Between(0, 10000));
    Num("clutter_max_range", &s->clutter_max_range, Between(0.1, 2000));
  }

  // model: one of the registered sensor models (sensor_model.h).
  void Model() {
    MapReader* r = lay.For("model");
    if (!(r && r->Has("model"))) {
      if (r) r->Allow("model");
      return;
    }
    std::string model;
    if (!String(L, *r, "model", &model)) {
      ok = false;
      return;
    }
    const auto names = SensorModelNames();
    if (std::find(names.begin(), names.end(), model) == names.end()) {
      L.Error(r->Get("model"), r->Sub("model"), "unknown sensor model '" + model + "' (expected one of: " + JoinList(names) + ")");
      ok = false;
    } else {
      s->model = model;
    }
  }

  // A whole number in [lo, hi] of the physics mapping.
  void Count(MapReader& p, const std::string& key, int* out, int lo, int hi) {
    double v = *out;
    if (!Number(L, p, key, &v, Between(lo, hi))) { ok = false; return; }
    if (v != std::floor(v)) {
      L.Error(p.Get(key), p.Sub(key), "must be a whole number");
      ok = false;
      return;
    }
    *out = static_cast<int>(v);
  }

  // physics: the LD-MRS footprint, echoes and detection (docs/sensor.md).
  void Physics() {
    MapReader* r = lay.For("physics");
    if (!(r && r->Has("physics"))) {
      if (r) r->Allow("physics");
      return;
    }
    MapReader p(L, r->Get("physics"), r->Sub("physics"));
    if (!p.ok()) {
      ok = false;
      return;
    }
    LdmrsPhysics& ph = s->physics;
    ok = Number(L, p, "divergence_v_deg", &ph.divergence_v, Between(0, 5), kDeg) && ok;
    ok = Number(L, p, "divergence_h_deg", &ph.divergence_h, Between(0, 1), kDeg) && ok;
    Count(p, "subrays_v", &ph.subrays_v, 1, 64);
    Count(p, "subrays_h", &ph.subrays_h, 1, 16);
    ok = Number(L, p, "range_10pct", &ph.range_10, Between(1, 1000)) && ok;
    ok = Number(L, p, "detection_spread", &ph.detection_spread, Between(0.01, 3)) && ok;
    ok = Number(L, p, "echo_separation", &ph.echo_separation, Between(0.01, 50)) && ok;
    ok = Number(L, p, "pulse_width", &ph.pulse_width, Between(0, 10)) && ok;
    Count(p, "max_echoes", &ph.max_echoes, 1, 3);
    ok = Number(L, p, "ground_remission", &ph.ground_remission, Between(0, 1)) && ok;
    ok = Bool(L, p, "interlaced", &ph.interlaced) && ok;
    p.Finish();
  }

  Loader& L;
  Layered lay;
  SensorSpec* s;
  bool ok = true;
};

}  // namespace

bool ReadSensor(Loader& L, MapReader* own, MapReader* defaults, SensorSpec* s) {
  return SensorReader(L, own, defaults, s).Read();
}

}  // namespace shapetrack::sim::scenario_read
