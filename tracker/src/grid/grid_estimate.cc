#include "grid/grid_estimate.h"

#include <cmath>

#include "shapetrack/tracker/common/hull.h"
#include "shapetrack/tracker/grid/shape_map.h"
#include "shapetrack/tracker/models/ctrv.h"

namespace shapetrack::tracker::grid_impl {

namespace {

/// Heading of a slow object not yet decided between the sides of its rectangle: while the
/// quarters are open (standing: the scans cannot tell), the rectangle's long axis (quarter 0,
/// turned to the side of the small motion at the initialization); once decided, the side most
/// of the weight is on (ties: the first). Never the mean over the four. `heading`: the mean
/// heading; ref_heading[i]: particle i's.
double QuarterHeading(const ParticleSet& set, const std::vector<double>& w, const std::vector<double>& ref_heading,
                      bool quarters_open, double heading) {
  const int n = set.size();
  double qw[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) qw[set[i].quarter & 3] += w[i];
  int best_q = 0;
  if (!quarters_open)
    for (int k = 1; k < 4; ++k)
      if (qw[k] > qw[best_q] + 1e-12) best_q = k;
  if (qw[best_q] <= 0.0)
    for (int k = 1; k < 4; ++k)
      if (qw[k] > qw[best_q]) best_q = k;
  if (!(qw[best_q] < 1.0 - 1e-12)) return heading;
  double bc = 0.0, bs = 0.0;
  for (int i = 0; i < n; ++i)
    if ((set[i].quarter & 3) == best_q) {
      bc += w[i] * std::cos(ref_heading[i]);
      bs += w[i] * std::sin(ref_heading[i]);
    }
  return std::atan2(bs, bc);
}

}  // namespace

ParticleMean MeanOf(const ParticleSet& set, const std::vector<double>& w, bool quarters_open) {
  const int n = set.size();
  ParticleMean m;
  // Weighted means; the yaw by circular statistics.
  double sc = 0.0, ss = 0.0, mc = 0.0, ms = 0.0;
  std::vector<Eigen::Matrix<double, 5, 1>> ref(n);
  std::vector<double> ref_heading(n);
  for (int i = 0; i < n; ++i) {
    const Particle& q = set[i];
    const Vec2 cog = CenterOfGravity(q.s.Position(), q.s.yaw, q.offset);  // Eq. (2)
    const double heading = WrapAngle(q.s.yaw + q.quarter * (0.5 * kPi));
    ref[i] << cog.x(), cog.y(), heading, q.s.speed, q.s.yaw_rate;
    ref_heading[i] = heading;
    m.mean += w[i] * ref[i];
    m.anchor += w[i] * q.s.Position();
    sc += w[i] * std::cos(heading);
    ss += w[i] * std::sin(heading);
    mc += w[i] * std::cos(q.s.yaw);
    ms += w[i] * std::sin(q.s.yaw);
  }
  m.mean(2) = std::atan2(ss, sc);
  m.map_yaw = std::atan2(ms, mc);
  m.mean(2) = QuarterHeading(set, w, ref_heading, quarters_open, m.mean(2));
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, 5, 1> r = ref[i] - m.mean;
    r(2) = WrapAngle(ref[i](2) - m.mean(2));
    m.covariance += w[i] * r * r.transpose();
  }
  return m;
}

void FillEstimate(const ParticleMean& m, const ShapeSource& shape, double cell_size, int16_t hull_raw,
                  TrackEstimate* e) {
  e->initialized = true;
  e->reference = m.mean.head<2>();
  e->anchor = m.anchor;
  e->yaw = m.mean(2);
  e->speed = m.mean(3);
  e->yaw_rate = m.mean(4);
  e->velocity = e->speed * Vec2(std::cos(e->yaw), std::sin(e->yaw));
  e->covariance = m.covariance;
  // The shape (Sec. V): the map at the pose it was built with.
  MapShape s = ExtractShape(*shape.grid, cell_size, hull_raw, shape.vehicle_T_map);
  e->has_grid = true;
  e->grid = std::move(s.grid);
  e->hull = std::move(s.hull);
  e->box = s.box;
  if (!s.has_cells) {
    e->box = OrientedBox{};
    e->box.center = e->reference;
    e->box.yaw = WrapAngle(e->yaw);
  }
  // Velocity of the reference point: the pivot's (v along Psi) plus omega x (reference - pivot).
  const Vec2 lever = Rotate(shape.lead->offset - shape.lead->pivot, m.map_yaw);
  e->velocity += e->yaw_rate * Vec2(-lever.y(), lever.x());
  // One point for every velocity output (docs/outputs.md, tracks.csv `v`): the speed is that same
  // velocity's component along the heading, as eval reads the truth's (the center of gravity's
  // velocity along the true heading). The pivot's own speed along Psi differed from it by the
  // lever's share of omega x lever, so `v` and (vx, vy) described two points.
  e->speed = e->velocity.dot(Vec2(std::cos(e->yaw), std::sin(e->yaw)));
}

void FillEstimateBeforeInit(const Vec2& first_mean, const std::vector<Vec2>& last_points,
                            double init_position_sigma, TrackEstimate* e) {
  e->reference = e->anchor = first_mean;
  e->covariance(0, 0) = e->covariance(1, 1) = init_position_sigma * init_position_sigma;
  e->hull = ConvexHull(last_points);
  e->box = BoundingBoxAlong(last_points, 0.0);
}

}  // namespace shapetrack::tracker::grid_impl
