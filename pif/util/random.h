#pragma once
// Seeded random generators for tests, benchmarks and the synthetic camera: the same seed gives the
// same sequence on every platform (std::mt19937_64 is specified bit for bit; the distributions used
// here are implemented locally because std:: distributions are not portable across libraries).

#include <cmath>
#include <cstdint>
#include <random>

namespace pif {

// A reproducible generator: uniform and normal variates from a 64-bit Mersenne twister.
class Rng {
 public:
  // Seeds the generator; equal seeds give equal sequences.
  explicit Rng(uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  // Standard normal by the Box–Muller transform (both variates used).
  double Normal();

  // Normal with mean and standard deviation sigma.
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

  // Poisson variate with mean lambda >= 0 (Knuth for small means, normal approximation above 64).
  int64_t Poisson(double lambda);

  // Raw 64-bit output.
  uint64_t Next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace pif
