#pragma once
/// \file Random.h
/// Reproducible random draws: std::mt19937_64 (its sequence is fixed by the
/// C++ standard) with distributions written here, so that a seed gives the
/// same numbers with every standard library.

#include <cstdint>
#include <random>

namespace uvs::sim {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Standard normal (Box-Muller, one value per call).
  double gaussian();

 private:
  std::mt19937_64 engine_;
};

}  // namespace uvs::sim
