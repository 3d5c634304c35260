#pragma once
/// \file Robust.h
/// M-estimation of the controllers' robust weighting: Tukey's biweight at 4.685 σ, as vpRobust weighs, with
/// σ estimated from the median of the residuals. The controllers' residuals are 2-D distances (a point from
/// its prediction), not signed scalars: for Gaussian noise of σ per axis their median is σ √(2 ln 2) =
/// 1.1774 σ (the Rayleigh median), so σ = median / 1.1774, where vpRobust's 1.4826 median |r| is for
/// scalars (it would make the threshold 1.75 times looser here).

#include <algorithm>
#include <cmath>

namespace uvs::common {

/// Tukey's biweight threshold c = 4.685 max(min_sigma, median(r[0..n)) / 1.1774) for the n >= 1 2-D
/// distances r (>= 0); the median is the lower one for even n. `scratch` holds n doubles (reordered); it may
/// be r itself, which is otherwise not touched.
inline double tukeyThreshold(const double* r, int n, double min_sigma, double* scratch) {
  if (scratch != r) std::copy(r, r + n, scratch);
  const int mid = (n - 1) / 2;
  std::nth_element(scratch, scratch + mid, scratch + n);
  constexpr double kRayleighMedian = 1.1774100225154747;  // sqrt(2 ln 2)
  return 4.685 * std::max(min_sigma, scratch[mid] / kRayleighMedian);
}

/// Tukey's weight (1 − (r/c)²)² of a distance r >= 0, 0 from c on.
inline double tukeyWeight(double r, double c) {
  if (!(r < c)) return 0.0;
  const double u = r / c;
  return (1.0 - u * u) * (1.0 - u * u);
}

}  // namespace uvs::common
