#pragma once
/// \file Polynomial.h
/// Real polynomials as coefficient vectors in ascending powers,
/// p(w) = c(0) + c(1) w + ... + c(n) w^n, and their exact minimum on an interval.

#include <Eigen/Core>

#include <vector>

namespace uvs::planning::poly {

using Poly = Eigen::VectorXd;

double evaluate(const Poly& p, double w);
/// Product (coefficient convolution; the seed's "[H]⊘" sums).
Poly multiply(const Poly& a, const Poly& b);
/// Sum of polynomials of any degrees.
Poly add(const Poly& a, const Poly& b);
Poly derivative(const Poly& p);
/// Real roots in the open interval (lo, hi), by the eigenvalues of the
/// companion matrix (Eigen's PolynomialSolver); leading zeros are trimmed.
std::vector<double> realRoots(const Poly& p, double lo, double hi);

/// Exact minimum of p on [lo, hi]: at an end point or a real root of p'.
struct Extremum {
  double w;
  double value;
};
Extremum minimum(const Poly& p, double lo = 0.0, double hi = 1.0);
/// Exact minimum of the rational function n/d on [lo, hi], where d > 0 there:
/// at an end point or a root of n'd - nd'.
Extremum minimumRational(const Poly& n, const Poly& d, double lo = 0.0, double hi = 1.0);

}  // namespace uvs::planning::poly
