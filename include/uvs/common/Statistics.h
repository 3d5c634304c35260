#pragma once
/// \file Statistics.h
/// The statistics every layer states its numbers with, in one place: the normal and chi-square quantiles of
/// a confidence region (the planner's certificate), the Wilson score interval of a rate (the studies), the
/// median of a sample.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace uvs::common {

/// P(|X| <= sigmas) for X ~ N(0, 1): the confidence of a "sigmas"-sigma bound (0.9973 for 3).
inline double confidenceLevel(double sigmas) { return std::erf(sigmas / std::sqrt(2.0)); }

/// Φ⁻¹(p) by bisection on erfc (p in (0, 1)): exact to 1e-12, no table.
inline double normalQuantile(double p) {
  double lo = -40, hi = 40;
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// χ²_k(p), the p-quantile of the chi-square distribution with k degrees of freedom, by the Wilson-Hilferty
/// cube (0.1-0.4 % above the exact quantile for k = 5-16 at p = 0.9973, conservative).
/// \throws std::invalid_argument unless k >= 1 and p in (0, 1).
inline double chiSquareQuantile(int k, double p) {
  if (!(k >= 1 && p > 0 && p < 1)) throw std::invalid_argument("chiSquareQuantile: needs k >= 1 and p in (0, 1)");
  const double z = normalQuantile(p), a = 2.0 / (9.0 * k);
  return k * std::pow(std::max(0.0, 1 - a + z * std::sqrt(a)), 3);
}

/// A rate with its Wilson score interval: k successes in n trials.
struct Rate {
  int k = 0, n = 0;
  double rate = 0, lo = 0, hi = 0;
};

/// The Wilson score interval of k successes in n trials (95 % by default; z the normal quantile).
inline Rate wilson(int k, int n, double z = 1.959963984540054) {
  Rate r;
  r.k = k;
  r.n = n;
  if (n <= 0) return r;
  const double p = double(k) / n, z2 = z * z, denom = 1 + z2 / n;
  const double centre = (p + z2 / (2 * n)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / denom;
  r.rate = p;
  r.lo = std::max(0.0, centre - half);
  r.hi = std::min(1.0, centre + half);
  return r;
}

/// The median of the values that are not NaN (the mean of the two middle ones for an even
/// count); NaN for none.
inline double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace uvs::common
