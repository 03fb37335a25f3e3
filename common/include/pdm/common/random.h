#pragma once
// Seeded random draws for designs, plans, synthetic panels and bootstraps. Every draw is built
// from the raw 64-bit outputs of std::mt19937_64 (whose sequence the standard fixes), never from
// std:: distributions (implementation-defined), so outputs are the same with any standard
// library. Streams are decorrelated with the SplitMix64 finaliser.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <string_view>
#include <utility>
#include <vector>

namespace pdm {

/// SplitMix64 finaliser: a bijective mix that decorrelates nearby seeds.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Engine seed for element `index` of numbered stream `stream` under a user seed.
constexpr std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  return mix64(mix64(mix64(seed) ^ stream) ^ index);
}

/// Engine seed for the stream called `name` (FNV-1a of the name) under a user seed, so that each
/// named stream (a scenario, say) keeps its draws when other streams are added.
constexpr std::uint64_t stream_seed(std::uint64_t seed, std::string_view name) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (char c : name)
    h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return mix64(seed ^ mix64(h));
}

/// Uniform in [0, 1) from the top 53 bits of a 64-bit value.
constexpr double unit_interval(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

/// Counter-based draw: uniform in [0, 1), a function of its key (seed, stream, index, draw) only,
/// never of the order in which draws are made; for values that must not depend on the thread
/// count or the evaluation order (crowd placement, per-agent noise).
constexpr double keyed_uniform01(std::uint64_t seed, std::uint64_t stream, std::uint64_t index,
                                 std::uint64_t draw) {
  return unit_interval(mix64(stream_seed(seed, stream, index) ^ draw));
}

/// SplitMix64 as a generator: a Weyl counter passed through mix64. Small state (one word) and
/// cheap to seed per element, for per-pedestrian streams in the runtime.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  /// The next raw 64-bit output.
  std::uint64_t next() {
    const std::uint64_t z = state_;
    state_ += 0x9e3779b97f4a7c15ULL;
    return mix64(z);
  }
  /// Uniform in [0, 1) with 53 random bits (one output).
  double uniform01() { return unit_interval(next()); }
  /// Standard normal by Box-Muller from u1 in (0, 1] and u2 in [0, 1) (two outputs).
  double normal() {
    const double u1 = 1.0 - uniform01();
    const double u2 = uniform01();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }

 private:
  std::uint64_t state_;
};

/// mt19937_64 with the draws pdmkit needs. Each call consumes a documented number of engine
/// outputs, so a sequence of calls is reproducible bit for bit.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// The next raw 64-bit output.
  std::uint64_t next() { return engine_(); }
  /// Uniform in [0, 1) with 53 random bits (one output).
  double uniform01() { return unit_interval(next()); }
  /// Uniform in (0, 1): the midpoints of the 2^53 cells (one output).
  double open_uniform01() { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }
  /// Uniform integer in [0, n), n > 0, without modulo bias (rejection; usually one output).
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    std::uint64_t r;
    do
      r = next();
    while (r >= limit);
    return r % n;
  }
  /// Standard normal by Box-Muller, one value per call (two outputs).
  double normal() {
    const double u1 = open_uniform01(), u2 = uniform01();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  /// Gamma(shape, 1) by Marsaglia-Tsang, with the shape < 1 boost.
  double gamma(double shape) {
    if (shape < 1.0) return gamma(shape + 1.0) * std::pow(open_uniform01(), 1.0 / shape);
    const double d = shape - 1.0 / 3.0, c = 1.0 / std::sqrt(9.0 * d);
    for (;;) {
      double x, v;
      do {
        x = normal();
        v = 1.0 + c * x;
      } while (v <= 0);
      v = v * v * v;
      const double u = open_uniform01();
      if (std::log(u) < 0.5 * x * x + d - d * v + d * std::log(v)) return d * v;
    }
  }
  /// Beta(a, b) from two gammas.
  double beta(double a, double b) {
    const double x = gamma(a), y = gamma(b);
    return x / (x + y);
  }
  /// Fisher-Yates shuffle from the back (one below() per position).
  template <typename T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i)
      std::swap(v[i - 1], v[below(i)]);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace pdm
