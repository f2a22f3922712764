// Seeds for independent random streams and the project's own draws. No global RNG anywhere: a
// run seed derives one stream per consumer (sensor, tracker, Monte-Carlo run), so changing one
// consumer never shifts another. Every draw is written out here (no std::*_distribution, whose
// output differs between standard libraries), so a seed gives the same numbers with libstdc++
// and libc++; what remains platform-dependent is libm's exp/log/cos/sqrt/lgamma.
#pragma once

#include <cstdint>
#include <string_view>

namespace shapetrack::tracker {

/// Stateless 64-bit mixer (splitmix64 finalizer).
uint64_t MixSeed(uint64_t x);

/// Seed of the stream `name`/`index` under `parent`, e.g. DeriveSeed(run_seed, "sensor", 1).
uint64_t DeriveSeed(uint64_t parent, std::string_view name, uint64_t index = 0);

/// Small counter-based stream (splitmix64): cheap to create per particle and per step, so the
/// draws of particle i never depend on how the particles are split over threads.
class StreamRng {
 public:
  explicit StreamRng(uint64_t seed) : state_(seed) {}
  uint64_t Next();
  /// Uniform in [0, 1), 53 bits.
  double Uniform();
  /// Uniform in [lo, hi): lo + (hi - lo) * Uniform().
  double Uniform(double lo, double hi);
  /// Uniform integer in [0, n) for n >= 1, unbiased (rejection of the top remainder of 2^64).
  uint64_t Below(uint64_t n);
  /// Standard normal (Box-Muller, both uniforms from this stream; no cached second value).
  double Gaussian();
  /// Poisson count with mean `mean` >= 0 (exact): Knuth's product of uniforms below mean 10,
  /// Hormann's transformed rejection PTRS ("The transformed rejection method for generating
  /// Poisson random variables", Insurance: Mathematics and Economics 12, 1993) from 10 on.
  int Poisson(double mean);

 private:
  uint64_t state_;
};

/// The stream the simulation draws from.
using Rng = StreamRng;

}  // namespace shapetrack::tracker
