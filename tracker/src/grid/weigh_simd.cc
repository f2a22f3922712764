// The SIMD definition of LocateMemoIndices (weigh_simd.h) with Highway's dynamic dispatch:
// this file is compiled once per target by hwy/foreach_target.h. Built with
// -ffp-contract=off (tracker/CMakeLists.txt): a fused multiply-add would round differently
// from the scalar definition.
#include <atomic>
#include <cstdlib>
#include <cstring>

#include "grid/weigh_simd.h"
#include "shapetrack/tracker/grid/simd.h"

#ifdef SHAPETRACK_HAVE_HWY
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "grid/weigh_simd.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace shapetrack::tracker::internal {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void LocateMemoIndicesSimd(const double* HWY_RESTRICT x, const double* HWY_RESTRICT y,
                           const double* HWY_RESTRICT slot_base, const double* HWY_RESTRICT reach,
                           std::size_t n, const LocateParams& p, int32_t* HWY_RESTRICT code) {
  const hn::ScalableTag<double> d;
  const hn::Rebind<int32_t, decltype(d)> di;
  const std::size_t N = hn::Lanes(d);
  const auto ax = hn::Set(d, p.ax), ay = hn::Set(d, p.ay);
  const auto c = hn::Set(d, p.c), s = hn::Set(d, p.s), ns = hn::Set(d, -p.s);
  const auto lim = hn::Set(d, p.lim);
  const auto x0 = hn::Set(d, p.x0), y0 = hn::Set(d, p.y0), w = hn::Set(d, p.w), h = hn::Set(d, p.h);
  const auto four = hn::Set(d, 4.0), three = hn::Set(d, 3.0), sixteen = hn::Set(d, 16.0);
  const auto outside_map = hn::Set(d, static_cast<double>(kOutsideMap));
  const auto outside_window = hn::Set(d, static_cast<double>(kOutsideWindow));
  std::size_t k = 0;
  for (; k + N <= n; k += N) {
    const auto dx = hn::Sub(hn::LoadU(d, x + k), ax), dy = hn::Sub(hn::LoadU(d, y + k), ay);
    const auto u = hn::Add(hn::Mul(c, dx), hn::Mul(s, dy));
    const auto v = hn::Add(hn::Mul(ns, dx), hn::Mul(c, dy));
    const auto inside = hn::And(hn::Lt(hn::Abs(u), lim), hn::Lt(hn::Abs(v), lim));
    const auto fx = hn::Floor(u), fy = hn::Floor(v);
    const auto bx = hn::Min(hn::Floor(hn::Mul(hn::Sub(u, fx), four)), three);
    const auto by = hn::Min(hn::Floor(hn::Mul(hn::Sub(v, fy), four)), three);
    const auto cx = hn::Sub(fx, x0), cy = hn::Sub(fy, y0);
    const auto r = hn::LoadU(d, reach + k);
    const auto in_window = hn::And(hn::And(hn::Ge(cx, r), hn::Ge(cy, r)),
                                   hn::And(hn::Lt(cx, hn::Sub(w, r)), hn::Lt(cy, hn::Sub(h, r))));
    const auto idx = hn::Add(hn::LoadU(d, slot_base + k),
                             hn::Add(hn::Mul(hn::Add(hn::Mul(cy, w), cx), sixteen),
                                     hn::Add(hn::Mul(by, four), bx)));
    const auto coded = hn::IfThenElse(inside, hn::IfThenElse(in_window, idx, outside_window), outside_map);
    hn::StoreU(hn::DemoteTo(di, coded), di, code + k);
  }
  for (; k < n; ++k) code[k] = LocateMemoIndex(x[k], y[k], slot_base[k], reach[k], p);
}

}  // namespace HWY_NAMESPACE
}  // namespace shapetrack::tracker::internal
HWY_AFTER_NAMESPACE();
#endif  // SHAPETRACK_HAVE_HWY

#if !defined(SHAPETRACK_HAVE_HWY) || HWY_ONCE
namespace shapetrack::tracker {
namespace internal {
#ifdef SHAPETRACK_HAVE_HWY
HWY_EXPORT(LocateMemoIndicesSimd);
#endif

namespace {
std::atomic<int> g_simd{-1};  // -1: not decided yet
}  // namespace

void LocateMemoIndices(const double* x, const double* y, const double* slot_base, const double* reach,
                       std::size_t n, const LocateParams& p, int32_t* code) {
#ifdef SHAPETRACK_HAVE_HWY
  if (SimdEnabled()) {
    HWY_DYNAMIC_DISPATCH(LocateMemoIndicesSimd)(x, y, slot_base, reach, n, p, code);
    return;
  }
#endif
  for (std::size_t k = 0; k < n; ++k) code[k] = LocateMemoIndex(x[k], y[k], slot_base[k], reach[k], p);
}
}  // namespace internal

bool SimdAvailable() {
#ifdef SHAPETRACK_HAVE_HWY
  return true;
#else
  return false;
#endif
}

bool SimdEnabled() {
  int v = internal::g_simd.load(std::memory_order_relaxed);
  if (v < 0) {
    const char* env = std::getenv("SHAPETRACK_SIMD");
    v = SimdAvailable() && !(env && std::strcmp(env, "0") == 0) ? 1 : 0;
    internal::g_simd.store(v, std::memory_order_relaxed);
  }
  return v == 1;
}

void SetSimdEnabled(bool on) { internal::g_simd.store(on && SimdAvailable() ? 1 : 0, std::memory_order_relaxed); }

const char* SimdTarget() {
#ifdef SHAPETRACK_HAVE_HWY
  if (SimdEnabled()) {
    // Highway's target bits: the lower the bit, the better the target; dispatch takes the best.
    const int64_t targets = hwy::SupportedTargets() & HWY_TARGETS;
    return hwy::TargetName(targets & -targets);
  }
#endif
  return "scalar";
}

}  // namespace shapetrack::tracker
#endif
