#include "uvs/projective/MetricUpgrade.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace uvs::projective {

namespace {

constexpr int kMaxNormalisations = 30;

// The 10 independent entries of a symmetric 4 x 4 matrix, row by row of the upper triangle.
constexpr int kIndex[10][2] = {{0, 0}, {0, 1}, {0, 2}, {0, 3}, {1, 1}, {1, 2}, {1, 3}, {2, 2}, {2, 3}, {3, 3}};

// The weight of entry k in |Q|_F: 1 on the diagonal, sqrt 2 off it (counted twice). Weighting the
// unknowns and the equations by it makes |q| = |Q|_F and the residual's norm its Frobenius norm, both
// unchanged by an orthogonal change of frame (the solve then does not depend on E's orientation).
double entryWeight(int k) { return kIndex[k][0] == kIndex[k][1] ? 1.0 : std::sqrt(2.0); }

// Q from its weighted entries q_k = w_k Q_ij.
Eigen::Matrix4d symmetricOf(const Eigen::Matrix<double, 10, 1>& q) {
  Eigen::Matrix4d Q;
  for (int k = 0; k < 10; ++k) Q(kIndex[k][0], kIndex[k][1]) = Q(kIndex[k][1], kIndex[k][0]) = q(k) / entryWeight(k);
  return Q;
}

JointAxis axisOf(const Eigen::Matrix4d& T) {
  const Eigen::Matrix3d A = 0.5 * (T.topLeftCorner<3, 3>() - T.topLeftCorner<3, 3>().transpose());
  JointAxis a;
  const Eigen::Vector3d w(A(2, 1), A(0, 2), A(1, 0));
  const double s = w.norm();
  a.direction = w / s;
  const Eigen::Vector3d v = T.block<3, 1>(0, 3) / s;
  a.point = a.direction.cross(v);
  return a;
}

}  // namespace

AxisInvariants axisInvariants(const std::vector<JointAxis>& axes) {
  AxisInvariants inv;
  for (std::size_t i = 0; i + 1 < axes.size(); ++i) {
    const JointAxis &a = axes[i], &b = axes[i + 1];
    inv.angle_deg.push_back(std::acos(std::clamp(a.direction.dot(b.direction), -1.0, 1.0)) * 180.0 / EIGEN_PI);
    // The common normal's length; for (nearly) parallel axes, within 5 deg, where the common normal is
    // ill-conditioned (its foot points run off to infinity as the angle vanishes), the distance between the
    // lines across their mean direction.
    const Eigen::Vector3d n = a.direction.cross(b.direction), dp = b.point - a.point;
    const Eigen::Vector3d mean = (a.direction + (a.direction.dot(b.direction) < 0 ? -b.direction : b.direction)).normalized();
    const double d = n.norm() > std::sin(5.0 * EIGEN_PI / 180) ? std::abs(dp.dot(n)) / n.norm()
                                                                : (dp - dp.dot(mean) * mean).norm();
    inv.distance.push_back(d);
  }
  const double largest = inv.distance.empty() ? 0.0 : *std::max_element(inv.distance.begin(), inv.distance.end());
  for (double d : inv.distance) inv.distance_ratio.push_back(largest > 0 ? d / largest : 0.0);
  return inv;
}

std::vector<JointAxis> axesOfTwists(const std::vector<Eigen::Matrix4d>& twists) {
  std::vector<JointAxis> axes;
  for (const auto& T : twists) axes.push_back(axisOf(T));
  return axes;
}

void MetricUpgradeOptions::validate() const {
  if (!(null_floor > 0 && null_floor < 1)) throw std::invalid_argument("MetricUpgradeOptions::null_floor: must be in (0, 1)");
  if (!(min_gap > 1)) throw std::invalid_argument("MetricUpgradeOptions::min_gap: must be > 1");
}

namespace {

struct QuadricSolve {
  common::Status status;      // the rank-3 form
  common::Status null_space;  // the refusal test: is the null space one-dimensional?
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();  // X_frame = H X_E
  double gap = 0, residual = 0;
};

// One solve of Ĥ Q + Q Ĥᵀ = 0 (10 equations per joint, linear in the 10 entries of Q; each joint's rows
// divided by its operator's norm), the rank-3 form imposed, and H with H Ω* Hᵀ = Q.
QuadricSolve solveQuadric(const std::vector<Eigen::Matrix4d>& operators, const MetricUpgradeOptions& o) {
  QuadricSolve out;
  const int n = static_cast<int>(operators.size());
  Eigen::MatrixXd A(10 * n, 10);
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix4d Hh = operators[static_cast<std::size_t>(i)] / operators[static_cast<std::size_t>(i)].norm();
    for (int k = 0; k < 10; ++k) {
      Eigen::Matrix<double, 10, 1> e = Eigen::Matrix<double, 10, 1>::Zero();
      e(k) = 1;
      const Eigen::Matrix4d E = symmetricOf(e), M = Hh * E + E * Hh.transpose();
      for (int r = 0; r < 10; ++r) A(10 * i + r, k) = entryWeight(r) * M(kIndex[r][0], kIndex[r][1]);
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  out.gap = sv(8) / std::max(sv(9), 1e-300 * sv(0));
  out.residual = sv(9) / std::sqrt(10.0 * n);
  if (!(sv(8) > o.null_floor * sv(0)) || !(out.gap >= o.min_gap)) {
    char b[300];
    std::snprintf(b, sizeof b,
                  "the joint operators leave more than one invariant quadric (the two smallest singular values %.3g "
                  "and %.3g of the largest, gap %.3g; needed: above %.3g and a gap of %.3g): the trial motions do "
                  "not determine the upgrade (one joint, parallel or intersecting axes only?)",
                  sv(8) / sv(0), sv(9) / sv(0), out.gap, o.null_floor, o.min_gap);
    out.null_space = common::Status::failure(common::StatusCode::degenerate, b);
  }
  const Eigen::Matrix4d Q = symmetricOf(svd.matrixV().col(9));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(Q);
  Eigen::Vector4d lambda = es.eigenvalues();  // ascending
  const Eigen::Matrix4d V = es.eigenvectors();
  // Three eigenvalues share a sign and the fourth is the zero: of the choices that leave three of one sign,
  // the smallest in magnitude. (Magnitudes are the frame's, not Q's: in a frame far from metric a true
  // eigenvalue can be as small as the noise's, so the smallest alone may be the wrong one; the passes in the
  // normalised frame then see (1, 1, 1, 0).)
  int zero = -1;
  double sign = 0;
  for (int k = 0; k < 4; ++k) {
    double s = 0;
    for (int l = 0; l < 4; ++l)
      if (l != k) s += lambda(l) > 0 ? 1 : -1;
    if (std::abs(s) == 3 && (zero < 0 || std::abs(lambda(k)) < std::abs(lambda(zero)))) {
      zero = k;
      sign = s;
    }
  }
  if (zero < 0) {
    out.status = common::Status::failure(
        common::StatusCode::degenerate,
        "the invariant quadric is not of rank 3 with one sign (eigenvalues " + std::to_string(lambda(0)) + ", " +
            std::to_string(lambda(1)) + ", " + std::to_string(lambda(2)) + ", " + std::to_string(lambda(3)) +
            "): the operators do not determine the upgrade (parallel axes only?) or are not those of Euclidean "
            "rotations");
    return out;
  }
  if (sign < 0) lambda = -lambda;
  for (int k = 0, c = 0; k < 4; ++k) {
    if (k == zero) continue;
    out.H.col(c++) = std::sqrt(lambda(k)) * V.col(k);
  }
  out.H.col(3) = V.col(zero);
  out.status = common::Status::success();
  return out;
}

}  // namespace

namespace {

// The similarity X_E = S X_N that puts the origin of N at the point nearest every axis (least squares) and
// scales it by the RMS distance of the axes from that point; the identity's part that the axes leave
// undetermined (all parallel: the centre along them; all through one point: the scale) is left as it is.
Eigen::Matrix4d normalisingSimilarity(const std::vector<JointAxis>& axes) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const JointAxis& a : axes) {
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - a.direction * a.direction.transpose();
    A += P;
    b += P * a.point;
  }
  const Eigen::Vector3d c = A.completeOrthogonalDecomposition().solve(b);  // minimum norm when A is singular
  double d2 = 0;
  for (const JointAxis& a : axes) {
    const Eigen::Vector3d r = a.point - c;
    d2 += (r - r.dot(a.direction) * a.direction).squaredNorm();
  }
  const double scale = std::sqrt(d2 / double(axes.size()));
  Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
  if (scale > 1e-9 * std::max(1.0, c.norm())) S.topLeftCorner<3, 3>() *= scale;
  S.block<3, 1>(0, 3) = c;
  return S;
}

std::vector<JointAxis> axesIn(const Eigen::Matrix4d& C, const std::vector<Eigen::Matrix4d>& operators) {
  const Eigen::Matrix4d Cinv = C.inverse();
  std::vector<JointAxis> axes;
  for (const auto& Hh : operators) axes.push_back(axisOf(Cinv * Hh * C));
  return axes;
}

}  // namespace

MetricUpgrade metricUpgrade(const std::vector<Eigen::Matrix4d>& operators, const MetricUpgradeOptions& options) {
  options.validate();
  MetricUpgrade up;
  const int n = static_cast<int>(operators.size());
  if (n < 2) {
    up.status = common::Status::failure(common::StatusCode::invalid_input,
                                        "needs the operators of at least 2 joints (got " + std::to_string(n) + ")");
    return up;
  }
  // The solve in the given frame, then again in the metric frame it gives, normalised (the origin nearest
  // the axes, their RMS distance as unit), until that frame no longer moves: the answer and its refusal are
  // then those of a frame the operators define, whatever frame they came in.
  Eigen::Matrix4d C = Eigen::Matrix4d::Identity();  // X_P = C X_N
  std::vector<Eigen::Matrix4d> in_frame(operators.size());
  AxisInvariants previous;
  for (int pass = 0; pass < kMaxNormalisations; ++pass) {
    const Eigen::Matrix4d Cinv = C.inverse();
    for (std::size_t i = 0; i < operators.size(); ++i) in_frame[i] = Cinv * operators[i] * C;
    const QuadricSolve q = solveQuadric(in_frame, options);
    up.null_space_gap = q.gap;
    up.conic_residual = q.residual;
    up.normalisation_passes = pass + 1;
    // Refused at any pass whose null space is not one-dimensional (the first, in the operators' own frame,
    // included: for an undetermined set the passes drift to frames as arbitrary as the quadric they pick).
    if (!q.null_space.ok() || !q.status.ok()) {
      up.status = q.null_space.ok() ? q.status : q.null_space;
      return up;
    }
    C = C * q.H;
    C = C * normalisingSimilarity(axesIn(C, operators));
    const AxisInvariants now = axisInvariants(axesIn(C, operators));
    double change = pass == 0 ? std::numeric_limits<double>::infinity() : 0.0;
    for (std::size_t i = 0; pass > 0 && i < now.angle_deg.size(); ++i)
      change = std::max({change, std::abs(now.angle_deg[i] - previous.angle_deg[i]) * double(EIGEN_PI / 180.0),
                         std::abs(now.distance_ratio[i] - previous.distance_ratio[i])});
    previous = now;
    if (change < 1e-10 || !options.normalise_frame) break;
  }
  up.H = C;
  const Eigen::Matrix4d Hinv = C.inverse();
  for (const auto& Hh : operators) {
    const Eigen::Matrix4d T = Hinv * Hh * C;
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    up.non_euclidean.push_back(std::sqrt((R + R.transpose()).squaredNorm() / 4 + T.block<1, 4>(3, 0).squaredNorm()) /
                               std::max(1e-300, R.norm()));
    up.axes.push_back(axisOf(T));
  }
  up.invariants = axisInvariants(up.axes);
  up.status = common::Status::success();
  return up;
}

}  // namespace uvs::projective
