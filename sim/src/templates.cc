// Shape library: named vehicle and road-user outlines in the object frame (origin at the rear
// axle center, x forward, y left), each part with its own height band.
#include <cmath>
#include <stdexcept>

#include "shapetrack/sim/polygon.h"
#include "shapetrack/sim/scenario.h"

namespace shapetrack::sim {
using tracker::Polygon;
using tracker::Vec2;

namespace {
using tracker::kPi;
ShapeSpec ShapeGeometry(const std::string& name);

Polygon Box(double x_min, double x_max, double y_min, double y_max) {
  return {Vec2(x_min, y_min), Vec2(x_max, y_min), Vec2(x_max, y_max), Vec2(x_min, y_max)};
}

// Rectangle [x_min, x_max] x [-half_width, half_width] with rounded corners (radius r_rear at
// the back, r_front at the front, `n` straight pieces per quarter circle).
Polygon RoundedBox(double x_min, double x_max, double half_width, double r_rear, double r_front, int n) {
  Polygon p;
  auto corner = [&](double cx, double cy, double r, double a0) {
    for (int i = 0; i <= n; ++i) {
      const double a = a0 + (kPi / 2.0) * i / n;
      p.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
    }
  };
  corner(x_min + r_rear, -half_width + r_rear, r_rear, kPi);          // rear right
  corner(x_max - r_front, -half_width + r_front, r_front, 1.5 * kPi);  // front right
  corner(x_max - r_front, half_width - r_front, r_front, 0.0);         // front left
  corner(x_min + r_rear, half_width - r_rear, r_rear, 0.5 * kPi);      // rear left
  return p;
}

// Octagon approximating an ellipse with semi-axes a (x) and b (y) centered at (cx, 0).
Polygon Ellipse(double cx, double a, double b, int n) {
  Polygon p;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * kPi * i / n;
    p.emplace_back(cx + a * std::cos(t), b * std::sin(t));
  }
  return p;
}

ShapeSpec Single(Polygon polygon, double z_min, double z_max) {
  ShapeSpec s;
  s.parts.push_back(ShapePart{std::move(polygon), z_min, z_max, {}, {}});
  return s;
}

Material Mat(const char* name, double remission, double transmission = 0.0, double retro_gain = 1.0) {
  Material m;
  m.name = name;
  m.remission = remission;
  m.transmission = transmission;
  m.retro_gain = retro_gain;
  return m;
}

// Presets (docs/sensor.md, "Materials", gives the source or the assumption of each figure).
const std::vector<Material>& Presets() {
  static const std::vector<Material> presets = {
      Mat("default", 0.5),
      Mat("white_paint", 0.8),
      Mat("silver_paint", 0.5),
      Mat("red_paint", 0.3),
      Mat("black_paint", 0.05),
      Mat("tyre", 0.02),
      Mat("glass", 0.05, 0.7),
      Mat("retro_reflector", 0.8, 0.0, 20.0),
      Mat("rear_lights_plate", 0.5, 0.0, 4.0),
      Mat("clothing", 0.3),
      Mat("asphalt", 0.15),
      Mat("concrete", 0.3),
      Mat("wood", 0.4),
  };
  return presets;
}

SurfaceRule Rule(double z_min, double z_max, Side side, const char* material) {
  SurfaceRule r;
  r.z_min = z_min;
  r.z_max = z_max;
  r.side = side;
  r.material = MaterialPreset(material);
  return r;
}

// A passenger car's skin: paint, windows above the belt line, tail lights and licence plate
// (retro-reflecting) on the rear between 0.5 and 0.9 m.
void CarSkin(ShapePart* p, double belt, const char* paint = "silver_paint") {
  p->material = MaterialPreset(paint);
  p->rules = {Rule(belt, p->z_max, Side::kAny, "glass"), Rule(0.5, 0.9, Side::kRear, "rear_lights_plate")};
}
}  // namespace

std::vector<std::string> MaterialPresetNames() {
  std::vector<std::string> names;
  for (const Material& m : Presets()) names.push_back(m.name);
  return names;
}

Material MaterialPreset(const std::string& name) {
  for (const Material& m : Presets()) {
    if (m.name == name) return m;
  }
  throw std::invalid_argument("unknown material '" + name + "'");
}

std::vector<std::string> ShapeTemplateNames() {
  return {"bicycle", "bus", "car", "car_trailer", "estate", "pedestrian", "pickup", "truck", "van"};
}

ShapeSpec ShapeTemplate(const std::string& name) {
  ShapeSpec s = ShapeGeometry(name);
  // Materials: geometry untouched (the `ideal` sensor sees exactly the shapes it always saw).
  if (name == "car" || name == "estate") {
    CarSkin(&s.parts[0], 0.95);
  } else if (name == "van") {
    CarSkin(&s.parts[0], 1.1, "white_paint");
    s.parts[0].rules[0].side = Side::kFront;  // windscreen; a panel van's sides are closed
  } else if (name == "truck") {
    s.parts[0].material = MaterialPreset("white_paint");
    s.parts[1].material = MaterialPreset("white_paint");
    s.parts[1].rules = {Rule(1.6, 2.6, Side::kFront, "glass"), Rule(1.0, 2.6, Side::kLeft, "glass"),
                        Rule(1.0, 2.6, Side::kRight, "glass")};
  } else if (name == "bus") {
    s.parts[0].material = MaterialPreset("white_paint");
    s.parts[0].rules = {Rule(1.0, 2.9, Side::kAny, "glass"), Rule(0.4, 1.0, Side::kRear, "rear_lights_plate")};
  } else if (name == "car_trailer") {
    CarSkin(&s.parts[0], 0.95);
    s.parts[1].material = MaterialPreset("black_paint");
    s.parts[2].material = MaterialPreset("silver_paint");
    s.parts[2].rules = {Rule(0.5, 0.9, Side::kRear, "retro_reflector")};
  } else if (name == "bicycle") {
    s.parts[0].material = MaterialPreset("black_paint");
    s.parts[0].rules = {Rule(0.0, 0.7, Side::kAny, "tyre")};
    s.parts[1].material = MaterialPreset("clothing");
  } else if (name == "pedestrian") {
    s.parts[0].material = MaterialPreset("clothing");
  } else if (name == "pickup") {
    CarSkin(&s.parts[0], 1.1, "red_paint");
    for (std::size_t i = 1; i < 3; ++i) {
      s.parts[i].material = MaterialPreset("red_paint");
      s.parts[i].rules = {Rule(0.45, 1.05, Side::kRear, "rear_lights_plate")};
    }
  }
  return s;
}

namespace {
ShapeSpec ShapeGeometry(const std::string& name) {
  if (name == "car") return Single(Box(-0.9, 3.6, -0.9, 0.9), 0.3, 1.5);  // 4.5 x 1.8 m
  if (name == "estate") {
    // Mercedes-Benz C-Class Estate (S204) like: 4.73 x 1.80 m, rounded front, 1.0 m overhang.
    return Single(RoundedBox(-1.0, 3.73, 0.9, 0.2, 0.6, 4), 0.3, 1.5);
  }
  if (name == "van") return Single(RoundedBox(-1.1, 3.9, 1.0, 0.1, 0.3, 2), 0.3, 2.5);
  if (name == "truck") {
    // Rigid truck: cab slightly narrower than the 2.5 m box body.
    ShapeSpec s;
    s.parts.push_back(ShapePart{Box(-3.0, 5.6, -1.25, 1.25), 0.9, 3.8, {}, {}});   // box body
    s.parts.push_back(ShapePart{RoundedBox(5.5, 7.6, 1.2, 0.05, 0.25, 2), 0.5, 3.0, {}, {}});  // cab
    return s;
  }
  if (name == "bus") return Single(RoundedBox(-3.2, 8.8, 1.275, 0.2, 0.3, 2), 0.3, 3.2);
  if (name == "car_trailer") {
    ShapeSpec s;
    s.parts.push_back(ShapePart{Box(-0.9, 3.6, -0.9, 0.9), 0.3, 1.5, {}, {}});   // car
    s.parts.push_back(ShapePart{Box(-2.05, -0.8, -0.05, 0.05), 0.4, 0.55, {}, {}});  // drawbar
    s.parts.push_back(ShapePart{Box(-4.6, -1.95, -0.8, 0.8), 0.5, 0.9, {}, {}});  // trailer bed
    return s;
  }
  if (name == "bicycle") {
    ShapeSpec s;
    s.parts.push_back(ShapePart{Box(-0.35, 1.45, -0.12, 0.12), 0.0, 1.1, {}, {}});  // wheels + frame
    s.parts.push_back(ShapePart{Ellipse(0.35, 0.22, 0.25, 8), 0.9, 1.8, {}, {}});    // rider
    return s;
  }
  if (name == "pedestrian") return Single(Ellipse(0.0, 0.18, 0.27, 8), 0.0, 1.8);
  if (name == "pickup") {
    // Open bed without tailgate: U-shaped from above, the bed open to the rear (concave).
    ShapeSpec s;
    s.parts.push_back(ShapePart{RoundedBox(0.6, 4.1, 0.95, 0.05, 0.3, 2), 0.3, 1.8, {}, {}});  // cab + hood
    s.parts.push_back(ShapePart{Box(-1.2, 0.7, 0.83, 0.95), 0.45, 1.05, {}, {}});    // left bed wall
    s.parts.push_back(ShapePart{Box(-1.2, 0.7, -0.95, -0.83), 0.45, 1.05, {}, {}});  // right bed wall
    return s;
  }
  throw std::invalid_argument("unknown shape template '" + name + "'");
}
}  // namespace

std::vector<LayerSpec> DefaultLayers(bool mirrored) {
  // LD-MRS400001: +50 .. -35 deg for all 4 layers, the two lower layers down to -60 deg.
  const double d = kPi / 180.0;
  const double elev[4] = {-1.2, -0.4, 0.4, 1.2};
  std::vector<LayerSpec> layers;
  for (int i = 0; i < 4; ++i) {
    LayerSpec l;
    l.elevation = elev[i] * d;
    l.max_azimuth = 50.0 * d;
    l.min_azimuth = (i < 2 ? -60.0 : -35.0) * d;
    if (mirrored) {
      const double lo = -l.max_azimuth, hi = -l.min_azimuth;
      l.min_azimuth = lo;
      l.max_azimuth = hi;
    }
    layers.push_back(l);
  }
  return layers;
}

std::vector<LayerSpec> GenericLayers(double fov, const std::vector<double>& elevations) {
  std::vector<LayerSpec> layers;
  for (const double e : elevations) {
    LayerSpec l;
    l.elevation = e;
    l.min_azimuth = -0.5 * fov;
    l.max_azimuth = 0.5 * fov;
    layers.push_back(l);
  }
  return layers;
}

void ApplyGenericLidarDefaults(SensorSpec* s) {
  // docs/sensor.md, "generic": the VLP-16's geometry at its 600 RPM default.
  const double d = kPi / 180.0;
  s->model = "generic";
  s->frequency = 10.0;
  s->angular_step = 0.2 * d;
  s->beams = 0;
  s->flexres.clear();
  std::vector<double> elevations;
  for (int i = 0; i < 16; ++i) elevations.push_back((-15.0 + 2.0 * i) * d);
  s->layers = GenericLayers(2.0 * kPi, elevations);
  s->max_range = 100.0;
  s->range_sigma = 0.03;
}

std::vector<SensorSpec> DefaultSensors() {
  const double d = kPi / 180.0;
  std::vector<SensorSpec> out;
  for (int side : {1, -1}) {
    SensorSpec s;
    s.mount = tracker::Pose2{3.6, 0.8 * side, 15.0 * d * side};
    s.layers = DefaultLayers(side < 0);
    out.push_back(s);
  }
  return out;
}

}  // namespace shapetrack::sim
