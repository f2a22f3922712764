#include "grid/shared_map.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>

#include "shapetrack/tracker/common/random.h"
#include "shapetrack/tracker/grid/particle_filter.h"
#include "grid/weigh_simd.h"

namespace shapetrack::tracker::grid_impl {

namespace {

/// The weigh memo of one thread (SharedMap::weigh_slot_): entry ((slot * h + cy) * w + cx)
/// * 16 + bin of the update whose stamp's low 32 bits are `stamp`. Stamps come from one process
/// counter, so a table shared by every track a thread weighs never mistakes another update's
/// entry for its own; when the counter's high bits move on, the table is cleared.
struct WeighMemoCell {
  uint32_t stamp;
  float value;
};
struct WeighMemo {
  std::vector<WeighMemoCell> cells;
  uint32_t epoch = 0;
};
std::atomic<uint64_t> g_weigh_stamp{0};
/// Memo tables above this many entries (8 bytes each) are not used: plain sums instead.
constexpr std::size_t kMaxWeighMemo = std::size_t{1} << 22;
/// The weigh window's largest size: 2^22 cells (16 MB of floats); larger maps read tiles.
constexpr std::size_t kMaxWeighWindow = std::size_t{1} << 22;

/// Cell (ix, iy) and sub-cell bin by * 4 + bx of each point (x[k], y[k]) in the map frame of a
/// particle at (ax, ay) with (c, s) = (cos yaw, sin yaw) / cell size: LocateHit of the point's
/// map coordinates, bin = -1 outside |u|, |v| < lim.
inline void LocateHits(const double* x, const double* y, std::size_t n, double ax, double ay, double c,
                       double s, double lim, int32_t* ix, int32_t* iy, int32_t* bin) {
  for (std::size_t k = 0; k < n; ++k) {
    const double dx = x[k] - ax, dy = y[k] - ay;
    const double u = c * dx + s * dy, v = -s * dx + c * dy;
    const bool inside = std::abs(u) < lim && std::abs(v) < lim;
    const CellHit h = LocateHit(inside ? u : 0.0, inside ? v : 0.0);
    ix[k] = h.ix;
    iy[k] = h.iy;
    bin[k] = inside ? h.by * HitKernelBank::kSubcellBins + h.bx : -1;
  }
}

/// Eq. (21) of one hit from the weigh window: its kernel's cells around c (sub-cell bin `bin`),
/// minus the unknown map's value (none with hit counts: unknown cells weigh 0). Inline in the
/// weighing loop and in the memo's miss path.
inline float WindowCoveredOccupancy(const SharedMap::WeighSum& p, const float* c, int bin, bool counts) {
  float o = 0.f;
  for (int j = p.start[bin], j1 = p.start[bin + 1]; j < j1; ++j) o += p.entries[j].weight * c[p.window_offset[j]];
  return o - (counts ? 0.f : p.prior[bin]);
}

}  // namespace

SharedMap::SharedMap(const MapContext& ctx) : ctx_(ctx), opt_(ctx.opt), codes_(ctx.codes) {
  weigh_lut_ = codes_.Probability();
  if (opt_.likelihood_map == GridTrackerOptions::LikelihoodMap::kHitCounts) {
    count_lut_.resize(ShapeMap::kMaxHitCount + 1);
    const double norm = std::log1p(static_cast<double>(ShapeMap::kMaxHitCount));
    for (int n = 0; n <= ShapeMap::kMaxHitCount; ++n)
      count_lut_[n] = static_cast<float>(std::log1p(static_cast<double>(n)) / norm);
    weigh_lut_ = count_lut_.data();
  }
}

void SharedMap::StartTwoStep(ParticleSet& set, const PreparedScan& scan, const Pose2& vehicle_T_anchor) {
  map_ = std::make_unique<ShapeMap>(opt_);
  hist_.assign(static_cast<std::size_t>(opt_.offset_window), Vec2::Zero());
  head_ = count_ = 0;
  map_->Insert(scan.RaysInMap(vehicle_T_anchor));
  UpdateOffset(set);
}

void SharedMap::StartFromMap(ParticleSet& set, std::unique_ptr<ShapeMap> map) {
  map_ = std::move(map);
  hist_.assign(static_cast<std::size_t>(opt_.offset_window), Vec2::Zero());
  head_ = count_ = 0;
  UpdateOffset(set);
}

void SharedMap::UpdateOffset(ParticleSet& set) {
  // Offset C (Sec. IV-B2, Eq. 24) of the shared map: the centre of the bounding box of its cells
  // above offset_threshold, recomputed from the map each time (with free space a cell can fall
  // back below the threshold, so one stray cell does not move the reference point for good).
  int x0, y0, x1, y1;
  if (!CellBoundsAbove(map_->grid(), codes_.offset_raw, &x0, &y0, &x1, &y1)) return;
  const double cs = opt_.cell_size;
  const Vec2 meas(0.5 * (x0 + x1 + 1) * cs, 0.5 * (y0 + y1 + 1) * cs);
  const Vec2 c = PushMovingAverage(hist_.data(), opt_.offset_window, &head_, &count_, meas);
  for (Particle& q : set.all()) {
    q.offset = c;
    q.pivot = PivotOf(opt_, c, x0 * cs, y0 * cs, (x1 + 1) * cs, (y1 + 1) * cs, q.quarter);
  }
}

void SharedMap::BeginScan(const std::vector<ScanPoint>& points, const PreparedScan& scan, const ParticleSet&) {
  scan_ = &scan;
  PrepareFov(points);
  PrepareWeighWindow();
  const LogOddsGrid& m = map_->weigh_grid();
  last_map_bytes_ = static_cast<std::size_t>(m.tiles_x()) * m.tiles_y() * kTileCells * sizeof(int16_t) +
                    weigh_window_.size() * sizeof(float);
}

void SharedMap::Weigh(ParticleSet& set, const PreparedScan&, double* logw) {
  ForEach(ctx_.pool, set.size(), [&](int i) {
    Particle& q = set[i];
    const double ll = MapLogLikelihood(q) + FovLogLikelihood(q);  // Eq. (23)
    q.last_log_likelihood = ll;
    logw[i] = q.log_weight + ll;
  });
}

void SharedMap::Insert(ParticleSet& set, const PreparedScan& scan) {
  // Insert the scan once, at the pose the particles agree on now, and re-measure the offset.
  map_->Insert(scan.RaysInMap(set.MeanAnchorPose()));
  UpdateOffset(set);
}

ShapeSource SharedMap::Shape(const ParticleSet& set, const Vec2& mean_anchor, double map_yaw) const {
  // The map at the mean anchor pose it was updated at.
  return ShapeSource{Pose2{mean_anchor.x(), mean_anchor.y(), map_yaw}, &map_->grid(), &set[0]};
}

// --- the weigh window and its memo ---------------------------------------------------------

int SharedMap::PrepareWeighPoints() {
  const std::vector<PreparedPoint>& prepared = scan_->points();
  const std::vector<int>& kernel_ids = scan_->kernel_ids();
  weigh_slot_.assign(scan_->kernels().NumSets(), -1);
  int slots = 0;
  for (int id : kernel_ids)
    if (weigh_slot_[id] < 0) weigh_slot_[id] = slots++;
  weigh_px_.resize(prepared.size());
  weigh_py_.resize(prepared.size());
  weigh_hot_.resize(prepared.size());
  for (std::size_t k = 0; k < prepared.size(); ++k) {
    const PreparedPoint& pp = prepared[k];
    weigh_px_[k] = pp.x;
    weigh_py_[k] = pp.y;
    weigh_hot_[k] = WeighHot{pp.weight, static_cast<int16_t>(pp.reach),
                             static_cast<int16_t>(std::min(weigh_slot_[kernel_ids[k]], 32767))};
  }
  return slots;
}

void SharedMap::PrepareWeighWindow() {
  weigh_window_.clear();
  weigh_w_ = weigh_h_ = 0;
  weigh_memo_size_ = 0;
  if (scan_->empty()) return;
  const int slots = PrepareWeighPoints();
  int reach = 0;
  for (const PreparedPoint& pp : scan_->points()) reach = std::max(reach, pp.reach);
  const LogOddsGrid& m = map_->weigh_grid();
  const int pad = reach + 1;
  weigh_x0_ = m.tile_x0() * kTileSize - pad;
  weigh_y0_ = m.tile_y0() * kTileSize - pad;
  weigh_w_ = m.tiles_x() * kTileSize + 2 * pad;
  weigh_h_ = m.tiles_y() * kTileSize + 2 * pad;
  if (static_cast<std::size_t>(weigh_w_) * weigh_h_ > kMaxWeighWindow) {  // > 16 MB: tile reads
    weigh_w_ = weigh_h_ = 0;
    return;
  }
  const float* lut = weigh_lut_;
  weigh_window_.assign(static_cast<std::size_t>(weigh_w_) * weigh_h_, lut[0]);
  for (int tj = 0; tj < m.tiles_y(); ++tj)
    for (int ti = 0; ti < m.tiles_x(); ++ti) {
      const GridTile* t = m.TileAt(m.tile_x0() + ti, m.tile_y0() + tj);
      if (!t) continue;
      for (int r = 0; r < kTileSize; ++r) {
        float* row = weigh_window_.data() + static_cast<std::size_t>(pad + tj * kTileSize + r) * weigh_w_ +
                     pad + ti * kTileSize;
        const int16_t* cells = t->cells.data() + r * kTileSize;
        for (int c = 0; c < kTileSize; ++c) row[c] = lut[cells[c]];
      }
    }
  PrepareWeighMemo(slots);
}

void SharedMap::PrepareWeighMemo(int slots) {
  constexpr int kBins = HitKernelBank::kSubcellBins * HitKernelBank::kSubcellBins;
  const HitKernelBank& kernels = scan_->kernels();
  const std::vector<int>& kernel_ids = scan_->kernel_ids();
  const std::size_t n = scan_->size();
  weigh_base_.assign(kernels.NumSets(), -1);
  weigh_offsets_.clear();
  for (int id : kernel_ids) {
    if (weigh_base_[id] >= 0) continue;
    weigh_base_[id] = static_cast<int>(weigh_offsets_.size());
    const KernelEntry* b = kernels.Entries(id);
    const KernelEntry* e = b + kernels.Starts(id)[kBins];
    for (const KernelEntry* k = b; k != e; ++k) weigh_offsets_.push_back(k->dy * weigh_w_ + k->dx);
  }
  weigh_sum_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const PreparedPoint& pp = scan_->points()[k];
    weigh_sum_[k] = WeighSum{pp.entries, pp.start, pp.prior, weigh_offsets_.data() + weigh_base_[kernel_ids[k]]};
  }
  if (slots <= 32767) weigh_memo_size_ = static_cast<std::size_t>(slots) * weigh_w_ * weigh_h_ * kBins;
  if (weigh_memo_size_ > kMaxWeighMemo) weigh_memo_size_ = 0;
  weigh_use_memo_ = weigh_memo_size_ > 0 && MemoEnabled();
  weigh_slot_base_.resize(n);
  weigh_reach_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    weigh_slot_base_[k] =
        weigh_use_memo_ ? static_cast<double>(weigh_hot_[k].slot) * weigh_w_ * weigh_h_ * kBins : 0.0;
    weigh_reach_[k] = weigh_hot_[k].reach;
  }
  // Low 32 bits never 0: a fresh table entry (stamp 0) is never valid.
  do weigh_stamp_ = g_weigh_stamp.fetch_add(1, std::memory_order_relaxed) + 1;
  while (static_cast<uint32_t>(weigh_stamp_) == 0);
}

bool SharedMap::MemoEnabled() {
  static const bool on = [] {
    const char* e = std::getenv("SHAPETRACK_WEIGH_MEMO");
    return !(e && std::strcmp(e, "0") == 0);
  }();
  return on;
}

double SharedMap::WindowLogLikelihood(const Particle& q) const {
  const std::size_t n = scan_->size();
  thread_local std::vector<int32_t> codes;
  if (codes.size() < n) codes.resize(n);
  const double inv_cs = 1.0 / opt_.cell_size;
  internal::LocateParams lp;
  lp.ax = q.s.x;
  lp.ay = q.s.y;
  lp.c = std::cos(q.s.yaw) * inv_cs;
  lp.s = std::sin(q.s.yaw) * inv_cs;
  lp.lim = static_cast<double>(codes_.max_cells);
  lp.x0 = weigh_x0_;
  lp.y0 = weigh_y0_;
  lp.w = weigh_w_;
  lp.h = weigh_h_;
  internal::LocateMemoIndices(weigh_px_.data(), weigh_py_.data(), weigh_slot_base_.data(), weigh_reach_.data(),
                              n, lp, codes.data());
  const int32_t* const code = codes.data();
  const WeighHot* const hots = weigh_hot_.data();
  const bool counts = !count_lut_.empty();  // unknown cells weigh 0, not 0.5
  double sum_o = 0.0;
  if (!weigh_use_memo_) {
    // Codes are (cy * w + cx) * 16 + bin: every sum from the window (L1/L2-resident).
    for (std::size_t i = 0; i < n; ++i) {
      const int32_t k = code[i];
      if (k >= 0) {
        sum_o += hots[i].weight * WindowCoveredOccupancy(weigh_sum_[i], weigh_window_.data() + (k >> 4), k & 15, counts);
      } else if (k == internal::kOutsideWindow) {
        sum_o += hots[i].weight * TileCoveredOccupancy(q, i, lp.c, lp.s);
      }
    }
    return opt_.alpha * sum_o;  // Eq. (18, 19), up to the particle-independent prior
  }
  thread_local WeighMemo t_memo;
  const uint32_t epoch = static_cast<uint32_t>(weigh_stamp_ >> 32);
  if (t_memo.epoch != epoch) {
    t_memo.cells.assign(t_memo.cells.size(), WeighMemoCell{0, 0.f});
    t_memo.epoch = epoch;
  }
  if (t_memo.cells.size() < weigh_memo_size_) t_memo.cells.resize(weigh_memo_size_, WeighMemoCell{0, 0.f});
  WeighMemoCell* const memo = t_memo.cells.data();
  const uint32_t stamp = static_cast<uint32_t>(weigh_stamp_);
  const std::size_t slot_cells = static_cast<std::size_t>(weigh_w_) * weigh_h_ * 16;
  for (std::size_t i = 0; i < n; ++i) {
    const int32_t k = code[i];
    if (k >= 0) {
      WeighMemoCell& mc = memo[k];
      // Misses marked rare: weighed like the hits, they made GCC spill this loop's values on
      // every hit (+7% instructions of an update at 1000 particles, measured with callgrind).
      if (__builtin_expect(mc.stamp != stamp, 0)) {
        // First time this update (and thread): the Eq. (21) sum from the window.
        const std::size_t rest = static_cast<std::size_t>(k) % slot_cells;
        const int bin = static_cast<int>(rest & 15), cell = static_cast<int>(rest >> 4);
        mc = WeighMemoCell{stamp, WindowCoveredOccupancy(weigh_sum_[i], weigh_window_.data() + cell, bin, counts)};
      }
      sum_o += hots[i].weight * mc.value;
    } else if (k == internal::kOutsideWindow) {
      sum_o += hots[i].weight * TileCoveredOccupancy(q, i, lp.c, lp.s);
    }
  }
  return opt_.alpha * sum_o;  // Eq. (18, 19), up to the particle-independent prior
}

float SharedMap::TileCoveredOccupancy(const Particle& q, std::size_t i, double c, double s) const {
  const PreparedPoint& pp = scan_->points()[i];
  int32_t ix, iy, bin;
  LocateHits(&pp.x, &pp.y, 1, q.s.x, q.s.y, c, s, static_cast<double>(codes_.max_cells), &ix, &iy, &bin);
  const LogOddsGrid& m = map_->weigh_grid();
  float o = 0.f;
  for (int j = pp.start[bin], j1 = pp.start[bin + 1]; j < j1; ++j) {
    const KernelEntry& k = pp.entries[j];
    o += k.weight * weigh_lut_[m.Get(ix + k.dx, iy + k.dy)];  // Eq. (21)
  }
  return o - (count_lut_.empty() ? pp.prior[bin] : 0.f);
}

double SharedMap::MapLogLikelihood(const Particle& q) const {
  const std::size_t n = scan_->size();
  if (n == 0) return 0.0;
  if (!weigh_window_.empty()) return WindowLogLikelihood(q);
  // No window (the map's table is too large for one): every sum by tile reads.
  const double inv_cs = 1.0 / opt_.cell_size;
  const double c = std::cos(q.s.yaw) * inv_cs, s = std::sin(q.s.yaw) * inv_cs;
  const double lim = static_cast<double>(codes_.max_cells);
  double sum_o = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = weigh_px_[i] - q.s.x, dy = weigh_py_[i] - q.s.y;
    const double u = c * dx + s * dy, v = -s * dx + c * dy;
    if (!(std::abs(u) < lim && std::abs(v) < lim)) continue;  // outside the map (LocateHits' bin -1)
    sum_o += weigh_hot_[i].weight * TileCoveredOccupancy(q, i, c, s);
  }
  return opt_.alpha * sum_o;  // Eq. (18, 19), up to the particle-independent prior
}

// --- the field of view ----------------------------------------------------------------------

void SharedMap::PrepareFov(const std::vector<ScanPoint>& points) {
  fov_checks_.clear();
  fov_cells_.clear();
  if (!(opt_.fov_extent_weight > 0.0)) return;
  std::map<int, std::pair<double, double>> span;  // sensor -> azimuth min, max of the returns
  for (const ScanPoint& sp : points) {
    if (!std::isfinite(sp.azimuth) || !sp.p_vehicle.allFinite()) continue;
    auto [it, fresh] = span.emplace(sp.sensor, std::make_pair(sp.azimuth, sp.azimuth));
    if (!fresh) {
      it->second.first = std::min(it->second.first, sp.azimuth);
      it->second.second = std::max(it->second.second, sp.azimuth);
    }
  }
  for (const auto& [id, s] : span) {
    const auto info = ctx_.sensors.info.find(id);
    if (info == ctx_.sensors.info.end() || info->second.FullCircle()) continue;  // no border to cut by
    const bool cut_min = s.first <= info->second.min_azimuth + opt_.fov_border_margin;
    const bool cut_max = s.second >= info->second.max_azimuth - opt_.fov_border_margin;
    if (cut_min == cut_max) continue;  // not cut, or cut on both sides: no real end known
    FovCheck c;
    c.sensor_T_vehicle = info->second.vehicle_T_sensor.Inverse();
    c.max_side = cut_min;  // cut at the small azimuths: the large ones end at the object's end
    c.limit = cut_min ? s.second : s.first;
    c.max_range = info->second.max_range;
    fov_checks_.push_back(c);
  }
  if (fov_checks_.empty()) return;
  const LogOddsGrid& m = map_->grid();
  const double cs = opt_.cell_size;
  for (int tj = 0; tj < m.tiles_y(); ++tj)
    for (int ti = 0; ti < m.tiles_x(); ++ti) {
      const int tx = m.tile_x0() + ti, ty = m.tile_y0() + tj;
      const GridTile* t = m.TileAt(tx, ty);
      if (!t || t == LogOddsGrid::ZeroTile().get()) continue;
      for (int k = 0; k < kTileCells; ++k)
        if (t->cells[k] >= codes_.hull_raw)
          fov_cells_.emplace_back((tx * kTileSize + (k & (kTileSize - 1)) + 0.5) * cs,
                                  (ty * kTileSize + (k >> kTileShift) + 0.5) * cs);
    }
}

double SharedMap::FovLogLikelihood(const Particle& q) const {
  if (fov_checks_.empty() || fov_cells_.empty()) return 0.0;
  const Pose2 vehicle_T_map{q.s.x, q.s.y, q.s.yaw};
  double ll = 0.0;
  for (const FovCheck& c : fov_checks_) {
    const Pose2 sensor_T_map = c.sensor_T_vehicle * vehicle_T_map;
    double ext = c.max_side ? -INFINITY : INFINITY;
    const double half = 0.71 * opt_.cell_size;  // a cell reaches this far from its centre
    for (const Vec2& cell : fov_cells_) {
      const Vec2 p = sensor_T_map * cell;
      const double r2 = p.squaredNorm();
      if (r2 > c.max_range * c.max_range || !(r2 > half * half)) continue;
      // The cell's near edge in azimuth: a surface anywhere in it may end there.
      const double az = std::atan2(p.y(), p.x()) + (c.max_side ? -1.0 : 1.0) * std::asin(half / std::sqrt(r2));
      ext = c.max_side ? std::max(ext, az) : std::min(ext, az);
    }
    if (!std::isfinite(ext)) continue;
    // The map reaching past the last return on the side where the object really ends.
    const double excess = (c.max_side ? ext - c.limit : c.limit - ext) - opt_.fov_extent_tolerance;
    if (excess > 0.0) ll -= opt_.fov_extent_weight * excess / opt_.fov_step;
  }
  return ll;
}

// --- the scan-matched shift proposal --------------------------------------------------------

Vec2 SharedMap::BestShift(const Particle& b, bool* found) const {
  const double heading = b.s.yaw + b.quarter * (0.5 * kPi);
  const Vec2 along(std::cos(heading), std::sin(heading)), across(-along.y(), along.x());
  auto ll_at = [&](const Vec2& d) {
    Particle q = b;
    q.s.x += d.x();
    q.s.y += d.y();
    // The map term only: the FOV term penalizes every particle alike while an object leaves the
    // field of view, and a shift that escapes it is no evidence of a better pose.
    return MapLogLikelihood(q);
  };
  const double base = ll_at(Vec2::Zero());
  const double step = 0.5 * opt_.cell_size;
  const int k = std::max(1, static_cast<int>(std::floor(opt_.shift_max / step)));
  // Two line searches: along the heading, then across it from the best along.
  double best_ll = base, best_a = 0.0, best_c = 0.0;
  for (int j = -k; j <= k; ++j) {
    if (j == 0) continue;
    const double ll = ll_at(along * (j * step));
    if (ll > best_ll) best_ll = ll, best_a = j * step;
  }
  for (int j = -k / 2; j <= k / 2; ++j) {
    if (j == 0) continue;
    const double ll = ll_at(along * best_a + across * (j * step));
    if (ll > best_ll) best_ll = ll, best_c = j * step;
  }
  *found = best_ll - base >= opt_.shift_gain;
  return along * best_a + across * best_c;
}

void SharedMap::Propose(ParticleSet& set, const PreparedScan& scan) {
  if (!(opt_.shift_fraction > 0.0)) return;
  const int n = set.size();
  const int m = static_cast<int>(std::floor(opt_.shift_fraction * n));
  if (m < 1 || scan.empty()) return;
  int best = 0;
  for (int i = 1; i < n; ++i)
    if (set[i].log_weight > set[best].log_weight) best = i;
  bool found = false;
  const Vec2 shift = BestShift(set[best], &found);
  if (!found) return;
  const double step = 0.5 * opt_.cell_size;
  // The m lowest-weight particles become shifted copies of particles drawn by weight
  // (systematically), with the mean weight: they are weighed with the others below.
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int c) { return set[a].log_weight < set[c].log_weight; });
  const std::vector<double> w = set.Weights();
  const uint64_t s0 = DeriveSeed(ctx_.seed, "grid-shift");
  // The streams' step index is the half-cell step converted to an integer (0 for cells under
  // 2 m), not the update's step: kept so that estimates stay as they were (a fix changes them).
  const uint64_t stream_step = static_cast<uint64_t>(step);
  StreamRng pick(StreamSeed(s0, stream_step, static_cast<uint64_t>(n)));
  const std::vector<int> parents = SystematicResample(w, pick.Uniform());
  const double mean_log_w = -std::log(static_cast<double>(n));
  const double speed_sigma = shift.norm() / 0.25;
  const std::vector<Particle> before = set.all();
  for (int r = 0; r < m; ++r) {
    const int dst = order[r];
    const int src = parents[(static_cast<std::size_t>(r) * n) / m];
    StreamRng rng(StreamSeed(s0, stream_step, static_cast<uint64_t>(r)));
    Particle q = before[src];
    q.s.x += shift.x() + 0.25 * step * rng.Gaussian();
    q.s.y += shift.y() + 0.25 * step * rng.Gaussian();
    q.s.speed += speed_sigma * rng.Gaussian();
    q.log_weight = mean_log_w;
    set[dst] = std::move(q);
    set.CopyHist(src, dst);
  }
  // Renormalize: the copies took the place of the lightest particles.
  const std::vector<double> w2 = set.Weights();
  for (int i = 0; i < n; ++i) set[i].log_weight = std::log(std::max(w2[i], 1e-300));
}

}  // namespace shapetrack::tracker::grid_impl
