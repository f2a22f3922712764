// The grid tracker's one SIMD switch (docs/performance.md). The per-hit step of the shared-map
// weighing has a scalar and a Highway definition with equal results; the switch exists to
// measure one against the other and to test that they agree.
#pragma once

namespace shapetrack::tracker {

/// True if this build has the SIMD definition (Highway was found at configure time).
bool SimdAvailable();
/// Whether the SIMD definition is used: on by default when available, off when the
/// environment variable SHAPETRACK_SIMD is "0" at the first call. Process-wide.
bool SimdEnabled();
/// Turns the SIMD definition on or off (no effect on a build without it). Not for use while
/// trackers update on other threads.
void SetSimdEnabled(bool on);
/// The instruction set the SIMD definition runs with on this machine (for example "AVX2",
/// "AVX3"), or "scalar" when it is off or unavailable.
const char* SimdTarget();

}  // namespace shapetrack::tracker
