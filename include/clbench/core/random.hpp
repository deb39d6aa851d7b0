#pragma once
/// \file Seeded random streams, independent of the standard library's distributions.
///
/// One master seed per episode; every consumer (IMU noise, pixel noise, latency,
/// RANSAC, ...) draws from its own named stream, derived from the master seed and the
/// stream's name. The same seed and name always give the same sequence on every
/// platform: the engine (xoshiro256**) and the samplers are our own code.
#include <array>
#include <cstdint>
#include <string_view>

namespace clb {

/// 64-bit FNV-1a hash of a string; stable across platforms and runs.
std::uint64_t stableHash(std::string_view text);

/// A pseudo-random generator (xoshiro256**) with our own uniform and Gaussian samplers.
/// Satisfies std::uniform_random_bit_generator, so it can drive std algorithms such as
/// std::shuffle where their exact output does not matter.
class Rng {
 public:
  using result_type = std::uint64_t;

  /// Seeds the state with splitmix64 from `seed`.
  explicit Rng(std::uint64_t seed);

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  /// Next 64 random bits.
  result_type operator()();

  /// Uniform in [0, 1), 53 bits of resolution.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n); n > 0. Unbiased (rejection sampling).
  std::uint64_t uniformIndex(std::uint64_t n);
  /// Standard normal N(0, 1) by the Marsaglia polar method.
  double gaussian();
  /// N(mean, sigma^2).
  double gaussian(double mean, double sigma) { return mean + sigma * gaussian(); }

 private:
  std::array<std::uint64_t, 4> s_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Derives named, independent streams from one master seed.
class RandomStreams {
 public:
  explicit RandomStreams(std::uint64_t master_seed) : master_seed_(master_seed) {}
  /// A fresh generator for stream `name`; the same (seed, name) always gives the same one.
  Rng stream(std::string_view name) const;
  std::uint64_t masterSeed() const { return master_seed_; }

 private:
  std::uint64_t master_seed_;
};

}  // namespace clb
