#include "shapetrack/tracker/dbscan.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

namespace shapetrack::tracker {
namespace {

const SensorInfo* FindSensor(const std::vector<SensorInfo>& sensors, int id) {
  for (const SensorInfo& s : sensors)
    if (s.id == id) return &s;
  return nullptr;
}

Vec2 SensorOrigin(const std::vector<SensorInfo>& sensors, int id) {
  const SensorInfo* s = FindSensor(sensors, id);
  return s ? s->vehicle_T_sensor.Translation() : Vec2::Zero();
}

// The neighbourhood ellipse, in the frame of scanner origin `o`, at the range of the nearer point.
bool Neighbours(const Vec2& a, const Vec2& b, const Vec2& o, const DbscanOptions& opt) {
  const Vec2 mid = 0.5 * (a + b);
  Vec2 los = mid - o;
  const double los_norm = los.norm();
  if (los_norm < 1e-9) {
    los = Vec2(1.0, 0.0);
  } else {
    los /= los_norm;
  }
  const Vec2 d = b - a;
  const double radial = d.dot(los);
  const double tangential = los.x() * d.y() - los.y() * d.x();
  const double range = std::min((a - o).norm(), (b - o).norm());
  const double ra = opt.RadialEps(range);
  const double ta = opt.TangentialEps(range);
  const double q = (radial / ra) * (radial / ra) + (tangential / ta) * (tangential / ta);
  return q <= 1.0;
}

}  // namespace

double DbscanOptions::TangentialEps(double range) const {
  return std::max(tangential_eps, range * tangential_eps_rad);
}

std::string DbscanOptions::Validate() const {
  std::ostringstream e;
  auto positive = [&](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) e << name << ": must be a positive number; ";
  };
  auto non_negative = [&](const char* name, double v) {
    if (!(v >= 0.0) || !std::isfinite(v)) e << name << ": must be >= 0; ";
  };
  positive("radial_eps", radial_eps);
  non_negative("radial_eps_per_m", radial_eps_per_m);
  positive("tangential_eps", tangential_eps);
  non_negative("tangential_eps_rad", tangential_eps_rad);
  if (min_points < 1) e << "min_points: must be >= 1; ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

bool PolarNeighbours(const ScanPoint& a, const ScanPoint& b, const std::vector<SensorInfo>& sensors,
                     const DbscanOptions& options) {
  const int sensor = std::min(a.sensor, b.sensor);
  return Neighbours(a.p_vehicle, b.p_vehicle, SensorOrigin(sensors, sensor), options);
}

std::vector<int> PolarDbscan(const std::vector<ScanPoint>& points,
                             const std::vector<SensorInfo>& sensors, const DbscanOptions& options) {
  const int n = static_cast<int>(points.size());
  std::vector<int> labels(n, -1);
  if (n == 0) return labels;

  // Origins of every scanner the points refer to, for a conservative search radius per point:
  // a neighbour of p is never farther than the largest semi-axis at p's range from any origin.
  std::vector<Vec2> origins;
  for (const SensorInfo& s : sensors) origins.push_back(s.vehicle_T_sensor.Translation());
  origins.push_back(Vec2::Zero());
  std::vector<double> radius(n);
  double min_radius = 1e300;
  for (int i = 0; i < n; ++i) {
    double r = 0.0;
    for (const Vec2& o : origins) {
      const double range = (points[i].p_vehicle - o).norm();
      r = std::max({r, options.RadialEps(range), options.TangentialEps(range)});
    }
    radius[i] = r;
    min_radius = std::min(min_radius, r);
  }
  const double cell = std::max(min_radius, 0.05);
  auto cell_of = [&](double v) { return static_cast<int64_t>(std::floor(v / cell)); };
  // Points sorted by (cell x, cell y): one binary search per column of the search window.
  struct Entry {
    int64_t cx, cy;
    int index;
  };
  std::vector<Entry> grid(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    grid[static_cast<std::size_t>(i)] = {cell_of(points[i].p_vehicle.x()), cell_of(points[i].p_vehicle.y()), i};
  auto less = [](const Entry& a, const Entry& b) {
    return a.cx != b.cx ? a.cx < b.cx : (a.cy != b.cy ? a.cy < b.cy : a.index < b.index);
  };
  std::sort(grid.begin(), grid.end(), less);

  auto neighbours = [&](int i, std::vector<int>& out) {
    out.clear();
    const Vec2& p = points[i].p_vehicle;
    const int64_t reach = static_cast<int64_t>(std::ceil(radius[i] / cell));
    const int64_t cx = cell_of(p.x()), cy = cell_of(p.y());
    for (int64_t x = cx - reach; x <= cx + reach; ++x) {
      auto it = std::lower_bound(grid.begin(), grid.end(), Entry{x, cy - reach, -1}, less);
      for (; it != grid.end() && it->cx == x && it->cy <= cy + reach; ++it) {
        const int j = it->index;
        if (j == i || PolarNeighbours(points[i], points[j], sensors, options)) out.push_back(j);
      }
    }
    std::sort(out.begin(), out.end());  // deterministic expansion order
  };

  std::vector<char> visited(n, 0);
  std::vector<int> nb, nb2, queue;
  int cluster = 0;
  for (int i = 0; i < n; ++i) {
    if (visited[i]) continue;
    visited[i] = 1;
    neighbours(i, nb);
    if (static_cast<int>(nb.size()) < options.min_points) continue;  // noise (may become border)
    labels[i] = cluster;
    queue.assign(nb.begin(), nb.end());
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int j = queue[q];
      if (labels[j] < 0) labels[j] = cluster;
      if (visited[j]) continue;
      visited[j] = 1;
      neighbours(j, nb2);
      if (static_cast<int>(nb2.size()) >= options.min_points)
        for (int k : nb2)
          if (!visited[k] || labels[k] < 0) queue.push_back(k);
    }
    ++cluster;
  }
  return labels;
}

}  // namespace shapetrack::tracker
