#include "uvs/homography/Homography.h"
#include "uvs/common/Skew.h"

#include <opencv2/calib3d.hpp>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace uvs::homography {

namespace {


// Minus the determinant of the 2x2 minor of S obtained by deleting row i and column j.
double oppositeMinor(const Matrix3d& S, int i, int j) {
  const int r0 = i == 0 ? 1 : 0, r1 = i == 2 ? 1 : 2;
  const int c0 = j == 0 ? 1 : 0, c1 = j == 2 ? 1 : 2;
  return S(r0, c1) * S(r1, c0) - S(r0, c0) * S(r1, c1);
}

double sgn(double x) { return x >= 0.0 ? 1.0 : -1.0; }

// A fixed rotation (40 deg about (1, 2, 3)) used to move away from the configuration where
// every diagonal entry of HᵀH - I vanishes.
const Matrix3d& offsetRotation() {
  static const Matrix3d Q = Eigen::AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return Q;
}

std::vector<Solution> decomposeCore(const Matrix3d& H, double tol, bool allow_offset) {
  const Matrix3d S = H.transpose() * H - Matrix3d::Identity();
  const double s_max = S.cwiseAbs().maxCoeff();
  if (!(s_max >= tol)) {
    // Pure rotation: the closest rotation to H.
    Eigen::JacobiSVD<Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Solution s;
    s.R = svd.matrixU() * svd.matrixV().transpose();
    return {s};
  }
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(S(i, i)) > std::abs(S(k, k))) k = i;
  if (allow_offset && std::abs(S(k, k)) < 1e-6 * s_max) {
    // Every diagonal entry vanishes: decompose QᵀHQ = (QᵀRQ) + (Qᵀt)(Qᵀn)ᵀ and rotate back.
    const Matrix3d& Q = offsetRotation();
    std::vector<Solution> out = decomposeCore(Q.transpose() * H * Q, tol, false);
    for (Solution& s : out) {
      s.R = Q * s.R * Q.transpose();
      s.t = Q * s.t;
      s.n = Q * s.n;
    }
    return out;
  }
  // Clamped square roots of the opposite minors (noise can make them slightly negative).
  const double M00 = std::max(0.0, oppositeMinor(S, 0, 0)), M11 = std::max(0.0, oppositeMinor(S, 1, 1)),
               M22 = std::max(0.0, oppositeMinor(S, 2, 2));
  const double r00 = std::sqrt(M00), r11 = std::sqrt(M11), r22 = std::sqrt(M22);
  const double e01 = sgn(oppositeMinor(S, 0, 1)), e02 = sgn(oppositeMinor(S, 0, 2)), e12 = sgn(oppositeMinor(S, 1, 2));
  Vector3d na, nb;
  switch (k) {
    case 0:
      na << S(0, 0), S(0, 1) + r22, S(0, 2) + e12 * r11;
      nb << S(0, 0), S(0, 1) - r22, S(0, 2) - e12 * r11;
      break;
    case 1:
      na << S(0, 1) + r22, S(1, 1), S(1, 2) - e02 * r00;
      nb << S(0, 1) - r22, S(1, 1), S(1, 2) + e02 * r00;
      break;
    default:
      na << S(0, 2) + e01 * r11, S(1, 2) + r00, S(2, 2);
      nb << S(0, 2) - e01 * r11, S(1, 2) - r00, S(2, 2);
      break;
  }
  na.normalize();
  nb.normalize();
  const double trace = S.trace();
  const double nu_ = 2.0 * std::sqrt(std::max(0.0, 1.0 + trace - M00 - M11 - M22));
  const double rho_ = std::sqrt(std::max(0.0, 2.0 + trace + nu_));
  const double tn = std::sqrt(std::max(0.0, 2.0 + trace - nu_));
  const double ek = sgn(S(k, k));
  const Vector3d ta_star = 0.5 * tn * (ek * rho_ * nb - tn * na);
  const Vector3d tb_star = 0.5 * tn * (ek * rho_ * na - tn * nb);
  auto rotation = [&](const Vector3d& t_star, const Vector3d& n) {
    Matrix3d R = H * (Matrix3d::Identity() - (2.0 / nu_) * t_star * n.transpose());
    if (R.determinant() < 0) R = -R;
    return R;
  };
  const Matrix3d Ra = rotation(ta_star, na), Rb = rotation(tb_star, nb);
  const Vector3d ta = Ra * ta_star, tb = Rb * tb_star;
  return {{Ra, ta, na}, {Ra, -ta, -na}, {Rb, tb, nb}, {Rb, -tb, -nb}};
}

}  // namespace

std::string degeneracy(const Matrix2Xd& m_star, const Matrix2Xd& m) {
  const Eigen::Index n = m_star.cols();
  if (m.cols() != n) return "the two images have different numbers of points";
  if (n < 4) return "needs at least 4 points (got " + std::to_string(n) + ")";
  if (!m_star.allFinite() || !m.allFinite()) return "non-finite image coordinates";
  for (const Matrix2Xd* img : {&m_star, &m}) {
    const double scale = std::max(1e-12, (img->colwise() - img->rowwise().mean()).cwiseAbs().maxCoeff());
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = i + 1; j < n; ++j)
        for (Eigen::Index k = j + 1; k < n; ++k) {
          const Eigen::Vector2d a = img->col(j) - img->col(i), b = img->col(k) - img->col(i);
          if (std::abs(a.x() * b.y() - a.y() * b.x()) < 1e-6 * scale * scale)
            return "points " + std::to_string(i + 1) + ", " + std::to_string(j + 1) + " and " + std::to_string(k + 1) +
                   " are collinear";
        }
  }
  return "";
}

common::Result<Matrix3d> estimateHomography(const Matrix2Xd& m_star, const Matrix2Xd& m) {
  using common::Status;
  using common::StatusCode;
  const Eigen::Index n = m_star.cols();
  if (m.cols() != n || n < 4) return Status::failure(StatusCode::invalid_input, "needs at least 4 point pairs");
  // Hartley normalisation of both sets.
  auto normaliser = [](const Matrix2Xd& p) {
    const Eigen::Vector2d c = p.rowwise().mean();
    const double d = (p.colwise() - c).colwise().norm().mean();
    const double s = d > 0 ? std::sqrt(2.0) / d : 1.0;
    Matrix3d T;
    T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
    return T;
  };
  const Matrix3d Ts = normaliser(m_star), T = normaliser(m);
  // Normal equations AᵀA of the DLT system, accumulated without forming A (9x9, no allocation).
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, 1> r1, r2;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vector3d a = Ts * m_star.col(i).homogeneous();
    const Vector3d b = T * m.col(i).homogeneous();
    r1 << 0, 0, 0, -b.z() * a, b.y() * a;
    r2 << b.z() * a, 0, 0, 0, -b.x() * a;
    // AtA += r1 r1ᵀ + r2 r2ᵀ, its lower triangle (all the eigensolver reads), element by element as Eigen's
    // outer products would give it.
    for (int c = 0; c < 9; ++c)
      for (int r = c; r < 9; ++r) AtA(r, c) += r1(r) * r1(c) + r2(r) * r2(c);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(AtA);
  const auto& ev = eig.eigenvalues();
  if (!(ev(1) > 1e-12 * ev(8)))
    return Status::failure(StatusCode::degenerate, "the homography is not determined (degenerate points)");
  const Eigen::Matrix<double, 9, 1> h = eig.eigenvectors().col(0);
  Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  return Matrix3d(T.inverse() * Hn * Ts);
}

namespace {

// Distance of m from the image of m_star by H (normalised units); infinite behind the plane at infinity.
double transferError(const Matrix3d& H, const Eigen::Vector2d& m_star, const Eigen::Vector2d& m) {
  const Vector3d p = H * m_star.homogeneous();
  if (!(std::abs(p.z()) > 1e-12)) return std::numeric_limits<double>::infinity();
  return (p.head<2>() / p.z() - m).norm();
}

// The points of a bit mask, and their DLT.
common::Result<Matrix3d> fitMask(const Matrix2Xd& m_star, const Matrix2Xd& m, unsigned mask, Matrix2Xd& a, Matrix2Xd& b) {
  const int k = __builtin_popcount(mask);
  a.resize(2, k);
  b.resize(2, k);
  for (int i = 0, j = 0; i < m_star.cols(); ++i)
    if (mask >> i & 1u) {
      a.col(j) = m_star.col(i);
      b.col(j++) = m.col(i);
    }
  return estimateHomography(a, b);
}

// The points H transfers within the threshold, as a bit mask; `sq` (optional) sums their squared errors.
unsigned consensusOf(const Matrix3d& H, const Matrix2Xd& m_star, const Matrix2Xd& m, double threshold, double* sq = nullptr) {
  unsigned mask = 0;
  for (int q = 0; q < m_star.cols(); ++q) {
    const double e = transferError(H, m_star.col(q), m.col(q));
    if (e < threshold) {
      mask |= 1u << q;
      if (sq) *sq += e * e;
    }
  }
  return mask;
}

// The homography of four correspondences, h33 = 1 (8 x 8 solve, no allocation); false when they are
// degenerate (three collinear) or h33 is near 0.
bool fourPointHomography(const Matrix2Xd& m_star, const Matrix2Xd& m, const int (&idx)[4], Matrix3d& H) {
  Eigen::Matrix<double, 8, 8> A;
  Eigen::Matrix<double, 8, 1> r;
  for (int c = 0; c < 4; ++c) {
    const double x = m_star(0, idx[c]), y = m_star(1, idx[c]), u = m(0, idx[c]), v = m(1, idx[c]);
    A.row(2 * c) << x, y, 1, 0, 0, 0, -u * x, -u * y;
    A.row(2 * c + 1) << 0, 0, 0, x, y, 1, -v * x, -v * y;
    r(2 * c) = u;
    r(2 * c + 1) = v;
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(A);
  if (!lu.isInvertible() || !(std::abs(lu.determinant()) > 1e-14)) return false;
  const Eigen::Matrix<double, 8, 1> h = lu.solve(r);
  if (!h.allFinite()) return false;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  return true;
}

// Exhaustive locally optimised RANSAC (n <= 10 points): the model of every four-point subset and its
// consensus; a minimal model extrapolates its noise, so that consensus is taken at twice the threshold, and
// the least squares on it, refined once more, decide at the threshold. The largest final consensus is kept;
// of equal sizes the one whose own least-squares fit has the smaller squared error. A consensus already
// refined is not refined again. Four points fit any homography: a consensus needs 5.
std::vector<bool> exhaustiveConsensus(const Matrix2Xd& m_star, const Matrix2Xd& m, double threshold) {
  const int n = static_cast<int>(m_star.cols());
  std::vector<char> seen(std::size_t{1} << n, 0);
  unsigned best = 0;
  int best_count = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  Matrix2Xd a, b;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k)
        for (int l = k + 1; l < n; ++l) {
          const int idx[4] = {i, j, k, l};
          Matrix3d H4;
          if (!fourPointHomography(m_star, m, idx, H4)) continue;
          const unsigned loose = consensusOf(H4, m_star, m, 2.0 * threshold);
          if (__builtin_popcount(loose) < 5 || seen[loose]) continue;
          seen[loose] = 1;
          unsigned mask = loose;
          for (int round = 0; round < 2; ++round) {  // the local optimisation
            const common::Result<Matrix3d> H = fitMask(m_star, m, mask, a, b);
            if (!H) break;
            const unsigned next = consensusOf(*H, m_star, m, threshold);
            if (__builtin_popcount(next) < 5 || next == mask) {
              if (round == 0) mask = next;
              break;
            }
            mask = next;
          }
          const int count = __builtin_popcount(mask);
          if (count < 5 || count < best_count) continue;
          const common::Result<Matrix3d> H = fitMask(m_star, m, mask, a, b);
          if (!H) continue;
          double cost = 0;
          if (consensusOf(*H, m_star, m, threshold, &cost) != mask) continue;  // its own fit must keep it
          if (count > best_count || cost < best_cost) {
            best_count = count;
            best_cost = cost;
            best = mask;
          }
        }
  std::vector<bool> out(static_cast<std::size_t>(n));
  for (int q = 0; q < n; ++q) out[static_cast<std::size_t>(q)] = best >> q & 1u;
  return out;
}

}  // namespace

common::Result<Matrix3d> estimateHomographyRobust(const Matrix2Xd& m_star, const Matrix2Xd& m, double threshold,
                                                  std::vector<bool>* inliers) {
  using common::Status;
  using common::StatusCode;
  const Eigen::Index n = m_star.cols();
  if (m.cols() != n || n < 4) return Status::failure(StatusCode::invalid_input, "needs at least 4 point pairs");
  std::vector<bool> mask(static_cast<std::size_t>(n), false);
  if (n <= 10) {
    mask = exhaustiveConsensus(m_star, m, threshold);
  } else {
    std::vector<cv::Point2d> a, b;
    for (Eigen::Index i = 0; i < n; ++i) {
      a.emplace_back(m_star(0, i), m_star(1, i));
      b.emplace_back(m(0, i), m(1, i));
    }
    cv::Mat cv_mask;
    const cv::Mat H = cv::findHomography(a, b, cv::RANSAC, threshold, cv_mask, 2000, 0.999);
    if (H.empty()) return Status::failure(StatusCode::degenerate, "RANSAC found no homography");
    for (Eigen::Index i = 0; i < n; ++i) mask[static_cast<std::size_t>(i)] = cv_mask.at<unsigned char>(static_cast<int>(i)) != 0;
  }
  const Eigen::Index k = std::count(mask.begin(), mask.end(), true);
  if (inliers) *inliers = mask;
  if (k < 5)
    return Status::failure(StatusCode::degenerate, "no consensus: the largest set of points one homography fits within "
                                                   "the threshold has " + std::to_string(k) + " of " + std::to_string(n) +
                                                   " (it needs 5: four fit any homography)");
  Matrix2Xd ia(2, k), ib(2, k);
  for (Eigen::Index i = 0, j = 0; i < n; ++i)
    if (mask[static_cast<std::size_t>(i)]) {
      ia.col(j) = m_star.col(i);
      ib.col(j++) = m.col(i);
    }
  return estimateHomography(ia, ib);
}

Matrix3d normalise(const Matrix3d& H) {
  const Eigen::JacobiSVD<Matrix3d> svd(H);
  Matrix3d G = H / svd.singularValues()(1);
  if (G.determinant() < 0) G = -G;
  return G;
}

std::vector<Solution> decompose(const Matrix3d& H, double tol) {
  std::vector<Solution> all = decomposeCore(H, tol, true);
  // An H that is not normalised (a DLT's arbitrary scale or sign) gives non-finite solutions: none returned.
  all.erase(std::remove_if(all.begin(), all.end(),
                           [](const Solution& s) { return !s.R.allFinite() || !s.t.allFinite() || !s.n.allFinite(); }),
            all.end());
  return all;
}

bool isVisible(const Solution& s, const Matrix2Xd& m_star, const Matrix2Xd& m) {
  const Vector3d Rn = s.R * s.n;
  for (Eigen::Index j = 0; j < m_star.cols(); ++j) {
    if (!(s.n.dot(m_star.col(j).homogeneous()) > 0.0)) return false;
    if (!(Rn.dot(m.col(j).homogeneous()) > 0.0)) return false;
  }
  return true;
}

std::vector<Solution> visibleSolutions(const std::vector<Solution>& all, const Matrix2Xd& m_star, const Matrix2Xd& m) {
  std::vector<Solution> out;
  for (const Solution& s : all)
    if (isVisible(s, m_star, m)) out.push_back(s);
  return out;
}

double rho(const Solution& s) { return (2.0 * s.n + s.R.transpose() * s.t).norm(); }
double nu(const Solution& s) { return 2.0 * (s.n.dot(s.R.transpose() * s.t) + 1.0); }

Solution otherSolution(const Solution& a) {
  const double ta = a.t.norm(), r = rho(a);
  Solution b;
  b.t = (ta / r) * a.R * (2.0 * a.n + a.R.transpose() * a.t);            // eq. 9
  b.n = (ta * a.n + (2.0 / ta) * a.R.transpose() * a.t) / r;              // eq. 10, read as in docs/notes.md §3
  b.R = a.R + a.t * a.n.transpose() - b.t * b.n.transpose();              // the same H = R_b + t_b n_bᵀ
  return b;
}

Vector3d gibbs(const Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  return q.vec() / q.w();
}

Matrix3d fromGibbs(const Vector3d& r) {
  const Matrix3d S = common::skew(r);
  return Matrix3d::Identity() + 2.0 / (1.0 + r.squaredNorm()) * (S + S * S);  // eq. 3
}

Matrix3d geodesic(const Matrix3d& Ra, const Matrix3d& Rb, double alpha) {
  const Eigen::AngleAxisd d(Matrix3d(Ra.transpose() * Rb));
  return Ra * Eigen::AngleAxisd(alpha * d.angle(), d.axis()).toRotationMatrix();
}

Vector3d meanRotationClosedForm(const Solution& a) {
  const Vector3d ts = a.R.transpose() * a.t;
  const Vector3d c = a.n.cross(ts);
  const double c2 = c.squaredNorm();
  const Vector3d ra = gibbs(a.R);
  if (!(c2 > 1e-300)) return ra;  // R_b = R_a (e.g. on the plane normal): the mean is R_a
  const Vector3d rh = (rho(a) - (2.0 + a.n.dot(ts))) / c2 * c;           // eq. 15
  return (ra + rh + ra.cross(rh)) / (1.0 - ra.dot(rh));                   // eq. 14
}

common::Vector6d task(const Solution& a, const Solution& b, double alpha_b) {
  const double alpha_a = 2.0 - alpha_b;
  common::Vector6d e;
  e.head<3>() = 0.5 * (alpha_a * a.t + alpha_b * b.t);
  e.tail<3>() = gibbs(geodesic(a.R, b.R, 0.5 * alpha_b));
  return e;
}

Matrix3d L11(const Solution& a) {
  const double ta = a.t.norm(), r = rho(a);
  const Vector3d np = a.R * a.n;
  const double mu2 = ta / (r * r * r), mu1 = 1.0 / (r * ta) - mu2, mu3 = ta / r + 1.0;
  return 0.5 * (2.0 * mu1 * np * a.t.transpose() + mu1 * a.t * a.t.transpose() - 4.0 * mu2 * np * np.transpose() -
                2.0 * mu2 * a.t * np.transpose() + mu3 * Matrix3d::Identity());
}

Matrix3d L12(const common::Vector6d& e) { return -common::skew(e.head<3>()); }

Matrix3d L22(const common::Vector6d& e) {
  const Vector3d rm = e.tail<3>();
  return (1.0 + rm.squaredNorm()) / 4.0 * (Matrix3d::Identity() + fromGibbs(rm).transpose());
}

Vector3d S11EigenvaluesClosedForm(const Solution& a) {
  const double ta = a.t.norm(), r = rho(a);
  const double c = a.t.dot(a.R * a.n) / (2.0 * r * ta);
  return {(r + ta) / (2.0 * r), (ta + 1.0) / (2.0 * r) + 0.5 + c, (ta - 1.0) / (2.0 * r) + 0.5 + c};
}

}  // namespace uvs::homography
