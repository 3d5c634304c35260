#pragma once
/// \file Robust.h
/// M-estimation of the controllers' robust weighting: Tukey's biweight with the MAD scale, as vpRobust
/// computes it (its threshold 4.685 σ, σ = 1.4826 median |r| for residuals of zero median).

#include <algorithm>
#include <cmath>

namespace uvs::common {

/// Tukey's biweight threshold c = 4.685 max(min_sigma, 1.4826 median(r[0..n))) for the n >= 1 distances r
/// (>= 0). `scratch` holds n doubles (reordered); it may be r itself, which is otherwise not touched.
inline double tukeyThreshold(const double* r, int n, double min_sigma, double* scratch) {
  if (scratch != r) std::copy(r, r + n, scratch);
  std::nth_element(scratch, scratch + n / 2, scratch + n);
  return 4.685 * std::max(min_sigma, 1.4826 * scratch[n / 2]);
}

/// Tukey's weight (1 − (r/c)²)² of a distance r >= 0, 0 from c on.
inline double tukeyWeight(double r, double c) {
  if (!(r < c)) return 0.0;
  const double u = r / c;
  return (1.0 - u * u) * (1.0 - u * u);
}

}  // namespace uvs::common
