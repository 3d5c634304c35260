#pragma once
/// \file Random.h
/// Reproducible random draws: std::mt19937_64 (its sequence is fixed by the
/// C++ standard) with distributions written here, so that a seed gives the
/// same numbers with every standard library.

#include <Eigen/Core>

#include <cmath>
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

/// The pixel noise of a simulated measurement: each coordinate uniform in [-amplitude, amplitude] or Gaussian
/// with standard deviation amplitude. Amplitude 0 draws nothing.
struct PixelNoise {
  enum class Model { uniform, gaussian };
  Model model = Model::uniform;
  double amplitude_px = 0.0;
  double draw(Random& rng) const {
    if (amplitude_px == 0.0) return 0.0;
    return model == Model::gaussian ? amplitude_px * rng.gaussian() : rng.uniform(-amplitude_px, amplitude_px);
  }
  /// A 2D pixel offset: two draws.
  Eigen::Vector2d draw2(Random& rng) const { return Eigen::Vector2d(draw(rng), draw(rng)); }
  /// Standard deviation of one coordinate: amplitude / sqrt(3) (uniform) or amplitude (Gaussian).
  double standardDeviation() const { return model == Model::gaussian ? amplitude_px : amplitude_px / std::sqrt(3.0); }
  /// RMS of a point's 2D noise: amplitude sqrt(2/3) (uniform) or amplitude sqrt(2) (Gaussian).
  double pointRms() const;
};

}  // namespace uvs::sim
