#include "shapetrack/tracker/grid/shape_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "shapetrack/tracker/common/hull.h"

namespace shapetrack::tracker {

HitKernelOptions KernelOptionsOf(const GridTrackerOptions& o) {
  HitKernelOptions k;
  k.cell_size = o.cell_size;
  k.range_sigma = o.range_sigma;
  k.kernel_sigmas = o.kernel_sigmas;
  k.hit_probability = o.hit_probability;
  k.normalize_weights = o.normalize_likelihood;
  k.pass_margin = o.pass_margin;
  k.pass_length = o.pass_length;
  k.pass_weight = o.pass_weight;
  return k;
}

MapShape ExtractShape(const LogOddsGrid& m, double cs, int16_t threshold_raw,
                      const Pose2& frame_T_map) {
  MapShape out;
  out.grid.cell_size = cs;
  int x0 = std::numeric_limits<int>::max(), y0 = x0, x1 = std::numeric_limits<int>::min(), y1 = x1;
  for (int tj = 0; tj < m.tiles_y(); ++tj) {
    for (int ti = 0; ti < m.tiles_x(); ++ti) {
      const int tx = m.tile_x0() + ti, ty = m.tile_y0() + tj;
      const GridTile* t = m.TileAt(tx, ty);
      if (!t || t == LogOddsGrid::ZeroTile().get()) continue;
      for (int k = 0; k < kTileCells; ++k) {
        if (t->cells[k] == 0) continue;
        const int ix = tx * kTileSize + (k & (kTileSize - 1)), iy = ty * kTileSize + (k >> kTileShift);
        x0 = std::min(x0, ix);
        x1 = std::max(x1, ix);
        y0 = std::min(y0, iy);
        y1 = std::max(y1, iy);
      }
    }
  }
  if (x0 > x1) {
    out.grid.vehicle_T_grid = frame_T_map;
    out.box.center = frame_T_map.Translation();
    out.box.yaw = WrapAngle(frame_T_map.yaw);
    return out;
  }
  out.grid.vehicle_T_grid = frame_T_map * Pose2{x0 * cs, y0 * cs, 0.0};
  out.grid.width = x1 - x0 + 1;
  out.grid.height = y1 - y0 + 1;
  out.grid.probability.resize(static_cast<std::size_t>(out.grid.width) * out.grid.height);
  int hx0 = std::numeric_limits<int>::max(), hy0 = hx0, hx1 = std::numeric_limits<int>::min(),
      hy1 = hx1;
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      const int16_t v = m.Get(ix, iy);
      out.grid.probability[static_cast<std::size_t>(iy - y0) * out.grid.width + (ix - x0)] =
          static_cast<float>(ProbabilityFromLogOdds(v / kLogOddsScale));
      if (v < threshold_raw) continue;
      hx0 = std::min(hx0, ix);
      hx1 = std::max(hx1, ix);
      hy0 = std::min(hy0, iy);
      hy1 = std::max(hy1, iy);
    }
  }
  // Convex hull of the cells above the threshold (Sec. V) and their box along the yaw.
  out.hull = HullOfCells(m, threshold_raw, cs, frame_T_map, x0, y0, x1, y1);
  out.box.yaw = WrapAngle(frame_T_map.yaw);
  if (hx0 <= hx1) {
    out.has_cells = true;
    out.box_center_map = Vec2(0.5 * (hx0 + hx1 + 1) * cs, 0.5 * (hy0 + hy1 + 1) * cs);
    out.box.center = frame_T_map * out.box_center_map;
    out.box.length = (hx1 - hx0 + 1) * cs;
    out.box.width = (hy1 - hy0 + 1) * cs;
  } else {
    out.box.center = frame_T_map.Translation();
  }
  return out;
}

GridTrackerOptions MapModelOf(const GridTrackerOptions& o) {
  GridTrackerOptions m = o;
  if (!o.shared_map) {  // per-particle maps: the paper's one ellipse, per ray, no free space
    m.insert_sigmas = o.kernel_sigmas;
    m.per_scan_updates = false;
    m.free_space = false;
    m.likelihood_map = GridTrackerOptions::LikelihoodMap::kOccupancy;
  }
  return m;
}

ShapeMap::ShapeMap(const GridTrackerOptions& options, bool share_tiles)
    : opt_(MapModelOf(options)), grid_(share_tiles), kernels_([&] {
        HitKernelOptions k = KernelOptionsOf(options);
        k.kernel_sigmas = MapModelOf(options).insert_sigmas;
        k.pass_length = 0.0;  // inserting: the map's free space is traced per ray instead  // the cells a hit adds evidence to (Eq. 17)
        return k;
      }()) {
  lo_ = static_cast<int16_t>(std::lround(options.log_odds_min * kLogOddsScale));
  hi_ = static_cast<int16_t>(std::lround(options.log_odds_max * kLogOddsScale));
  free_inc_ = RawLogOdds(options.free_probability);
  if (opt_.likelihood_map == GridTrackerOptions::LikelihoodMap::kHits) weigh_ = &hits_;
  if (opt_.likelihood_map == GridTrackerOptions::LikelihoodMap::kHitCounts) weigh_ = &counts_;
  hull_raw_ = static_cast<int16_t>(std::ceil(LogOdds(options.hull_threshold) * kLogOddsScale));
}

namespace {
inline int64_t CellKey(int ix, int iy) {
  // Unsigned shift: shifting a negative signed value is undefined (UBSan flags it).
  return static_cast<int64_t>((static_cast<uint64_t>(static_cast<uint32_t>(iy)) << 32) |
                              static_cast<uint64_t>(static_cast<uint32_t>(ix)));
}
inline bool FiniteRay(const MapRay& r) {
  return r.hit.allFinite() && r.origin.allFinite() && std::isfinite(r.range);
}
}  // namespace

void ShapeMap::Insert(const std::vector<MapRay>& rays) {
  const double cs = opt_.cell_size;
  // Kernel increments of every hit, summed per cell (the clamp then applies once per cell:
  // the order-independent reading of Eq. (17), as the grid tracker's aggregated update).
  std::unordered_map<int64_t, int32_t> hit_sum;
  std::unordered_map<int64_t, int32_t> hit_count;  // hits whose own cell this is (kHitCounts)
  std::vector<std::pair<int, int>> hit_cells;  // first-touch order, for deterministic writes
  for (const MapRay& r : rays) {
    if (!FiniteRay(r)) continue;
    const Vec2 ray = r.hit - r.origin;
    const double range = r.range > 0.0 ? r.range : ray.norm();
    const int id = kernels_.Lookup(std::atan2(ray.y(), ray.x()), range * opt_.bearing_sigma);
    const CellHit h = LocateHit(r.hit.x() / cs, r.hit.y() / cs);
    ++hit_count[CellKey(h.ix, h.iy)];
    for (const KernelEntry* k = kernels_.Begin(id, h.bx, h.by); k != kernels_.End(id, h.bx, h.by); ++k) {
      const int cx = h.ix + k->dx, cy = h.iy + k->dy;
      auto [it, fresh] = hit_sum.emplace(CellKey(cx, cy), 0);
      if (fresh) hit_cells.emplace_back(cx, cy);
      if (opt_.per_scan_updates)
        it->second = std::max<int32_t>(it->second, k->increment);
      else
        it->second += k->increment;
    }
  }
  // Misses: the cells each ray crossed from free_margin before its hit back over free_length.
  std::unordered_map<int64_t, int32_t> misses;  // rays that crossed the cell
  std::vector<std::pair<int, int>> free_cells;  // first-touch order
  if (opt_.free_space && opt_.free_length > 0.0) {
    std::vector<std::pair<int, int>> trace;
    for (const MapRay& r : rays) {
      if (!FiniteRay(r)) continue;
      const Vec2 ray = r.hit - r.origin;
      const double len = ray.norm();
      if (!(len > opt_.free_margin)) continue;
      const Vec2 u = ray / len;
      const double back = std::min(len, opt_.free_margin + opt_.free_length);
      trace.clear();
      TraceCells((r.hit - opt_.free_margin * u) / cs, (r.hit - back * u) / cs, &trace);
      for (const auto& c : trace) {
        const int64_t key = CellKey(c.first, c.second);
        // Per scan: a cell one of this scan's hits covers is not missed, and once is enough.
        if (opt_.per_scan_updates && hit_sum.count(key)) continue;
        auto [it, fresh] = misses.emplace(key, 0);
        if (fresh) free_cells.push_back(c);
        if (!opt_.per_scan_updates || fresh) ++it->second;
      }
    }
  }
  // Write each cell once: its hits and misses of this scan together, then the clamp.
  for (const auto& c : hit_cells) {
    const int64_t key = CellKey(c.first, c.second);
    const auto m = misses.find(key);
    const int32_t miss = m == misses.end() ? 0 : m->second;
    grid_.Add(c.first, c.second, hit_sum.at(key) + miss * free_inc_, lo_, hi_);
    if (weigh_ == &hits_) hits_.Add(c.first, c.second, hit_sum.at(key), lo_, hi_);
    if (weigh_ == &counts_) {
      const auto n = hit_count.find(key);
      if (n != hit_count.end()) counts_.Add(c.first, c.second, n->second, 0, kMaxHitCount);
    }
  }
  for (const auto& c : free_cells) {
    const int64_t key = CellKey(c.first, c.second);
    if (hit_sum.count(key)) continue;  // written with its hits above
    grid_.Add(c.first, c.second, misses.at(key) * free_inc_, lo_, hi_);
  }
  ++scans_;
}

MapShape ShapeMap::Extract(const Pose2& frame_T_map) const {
  return ExtractShape(grid_, opt_.cell_size, hull_raw_, frame_T_map);
}

}  // namespace shapetrack::tracker
