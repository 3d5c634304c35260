#include "uvs/planning/Polynomial.h"

#include <unsupported/Eigen/Polynomials>

#include <cmath>

namespace uvs::planning::poly {

double evaluate(const Poly& p, double w) {
  double r = 0.0;
  for (Eigen::Index k = p.size() - 1; k >= 0; --k) r = r * w + p(k);
  return r;
}

Poly multiply(const Poly& a, const Poly& b) {
  if (a.size() == 0 || b.size() == 0) return Poly::Zero(1);
  Poly c = Poly::Zero(a.size() + b.size() - 1);
  for (Eigen::Index i = 0; i < a.size(); ++i)
    for (Eigen::Index j = 0; j < b.size(); ++j) c(i + j) += a(i) * b(j);
  return c;
}

Poly add(const Poly& a, const Poly& b) {
  Poly c = Poly::Zero(std::max(a.size(), b.size()));
  c.head(a.size()) += a;
  c.head(b.size()) += b;
  return c;
}

Poly derivative(const Poly& p) {
  if (p.size() <= 1) return Poly::Zero(1);
  Poly d(p.size() - 1);
  for (Eigen::Index k = 1; k < p.size(); ++k) d(k - 1) = static_cast<double>(k) * p(k);
  return d;
}

std::vector<double> realRoots(const Poly& p, double lo, double hi) {
  std::vector<double> roots;
  Eigen::Index deg = p.size() - 1;
  const double scale = p.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return roots;
  while (deg > 0 && std::abs(p(deg)) <= 1e-14 * scale) --deg;
  if (deg < 1) return roots;
  if (deg == 1) {
    const double r = -p(0) / p(1);
    if (r > lo && r < hi) roots.push_back(r);
    return roots;
  }
  Eigen::PolynomialSolver<double, Eigen::Dynamic> solver;
  solver.compute(p.head(deg + 1));
  for (Eigen::Index i = 0; i < solver.roots().size(); ++i) {
    const std::complex<double> z = solver.roots()(i);
    if (std::abs(z.imag()) > 1e-7 * (1.0 + std::abs(z.real()))) continue;
    if (z.real() > lo && z.real() < hi) roots.push_back(z.real());
  }
  return roots;
}

Extremum minimum(const Poly& p, double lo, double hi) {
  Extremum best{lo, evaluate(p, lo)};
  const double vh = evaluate(p, hi);
  if (vh < best.value) best = {hi, vh};
  for (double r : realRoots(derivative(p), lo, hi)) {
    const double v = evaluate(p, r);
    if (v < best.value) best = {r, v};
  }
  return best;
}

Extremum minimumRational(const Poly& n, const Poly& d, double lo, double hi) {
  auto f = [&](double w) { return evaluate(n, w) / evaluate(d, w); };
  Extremum best{lo, f(lo)};
  const double vh = f(hi);
  if (vh < best.value) best = {hi, vh};
  const Poly crit = add(multiply(derivative(n), d), -multiply(n, derivative(d)));
  for (double r : realRoots(crit, lo, hi)) {
    const double v = f(r);
    if (v < best.value) best = {r, v};
  }
  return best;
}

}  // namespace uvs::planning::poly
