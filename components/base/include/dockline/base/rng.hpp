#pragma once
// Deterministic, platform-independent random numbers: splitmix64 (Steele, Lea & Flood
// 2014) as a sequential generator and as a counter-based hash, so a simulated sensor
// renders the same noise for the same (seed, frame, pixel) on every machine.
#include <cstdint>

namespace dockline {

inline constexpr uint64_t kGolden = 0x9E3779B97F4A7C15ull;

// The splitmix64 finaliser: a good 64-bit mixer.
constexpr uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
constexpr uint64_t hash64(uint64_t a, uint64_t b) { return mix64(a ^ mix64(b + kGolden)); }
constexpr uint64_t hash64(uint64_t a, uint64_t b, uint64_t c) { return hash64(hash64(a, b), c); }
constexpr uint64_t hash64(uint64_t a, uint64_t b, uint64_t c, uint64_t d) { return hash64(hash64(a, b, c), d); }
// [0, 1) from the top 53 bits.
constexpr double unit_double(uint64_t x) { return static_cast<double>(x >> 11) * 0x1.0p-53; }

struct Rng {
  uint64_t state = 0;

  Rng() = default;
  explicit constexpr Rng(uint64_t s) : state(s) {}
  // A stream keyed by three numbers (e.g. seed, frame, salt), advanced once.
  static constexpr Rng keyed(uint64_t a, uint64_t b, uint64_t c) {
    Rng r((a * kGolden) ^ (b + 0x632BE59BD9B4E019ull));
    r.state ^= c * 0xD1B54A32D192ED03ull;
    r.next();
    return r;
  }
  constexpr uint64_t next() { return mix64(state += kGolden); }
  constexpr double uniform() { return unit_double(next()); }  // [0, 1)
  constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  constexpr uint64_t below(uint64_t n) { return next() % n; }
};

}  // namespace dockline
