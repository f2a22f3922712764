#include "shapetrack/tracker/common/random.h"

namespace shapetrack::tracker {

uint64_t MixSeed(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

uint64_t DeriveSeed(uint64_t parent, std::string_view name, uint64_t index) {
  // FNV-1a over the stream name, then mixed with the parent seed and the index.
  uint64_t h = 0xcbf29ce484222325ULL;
  for (char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return MixSeed(MixSeed(parent ^ h) + MixSeed(index + 0x632be59bd9b4e019ULL));
}

}  // namespace shapetrack::tracker
