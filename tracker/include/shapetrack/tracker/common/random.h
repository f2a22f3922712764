// Seeds for independent random streams. No global RNG anywhere: a run seed derives one stream
// per consumer (sensor, tracker, Monte-Carlo run), so changing one consumer never shifts another.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace shapetrack::tracker {

/// Stateless 64-bit mixer (splitmix64 finalizer).
uint64_t MixSeed(uint64_t x);

/// Seed of the stream `name`/`index` under `parent`, e.g. DeriveSeed(run_seed, "sensor", 1).
uint64_t DeriveSeed(uint64_t parent, std::string_view name, uint64_t index = 0);

using Rng = std::mt19937_64;

}  // namespace shapetrack::tracker
