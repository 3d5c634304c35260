#include "uvs/geometry/TwoView.h"

#include "uvs/geometry/TwoViewBundleAdjustment.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace uvs::geometry {

namespace {

std::vector<cv::Point2d> toCv(const Eigen::Matrix2Xd& m) {
  std::vector<cv::Point2d> v;
  v.reserve(static_cast<std::size_t>(m.cols()));
  for (Eigen::Index i = 0; i < m.cols(); ++i) v.emplace_back(m(0, i), m(1, i));
  return v;
}

Eigen::Matrix3d toEigen(const cv::Mat& M) {
  Eigen::Matrix3d E;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) E(r, c) = M.at<double>(r, c);
  return E;
}

// Smallest singular value ratio of the centred points: ~0 when collinear.
bool collinear(const Eigen::Matrix2Xd& m) {
  const Eigen::Matrix2Xd c = m.colwise() - m.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix2Xd> svd(c);
  const auto s = svd.singularValues();
  return !(s(1) > 1e-9 * std::max(1.0, s(0)));
}

// Points in front of both cameras, for a candidate (R, d) in the paper's convention.
int cheirality(const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1, const Eigen::Matrix3d& R, const Eigen::Vector3d& d) {
  const Eigen::Matrix3Xd b = triangulate(m0, m1, R, d);
  int count = 0;
  for (Eigen::Index i = 0; i < b.cols(); ++i)
    if (b(2, i) > 0 && (R.transpose() * (b.col(i) - d)).z() > 0) ++count;
  return count;
}

double homographyRms(const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1, const cv::Mat& Hcv) {
  const Eigen::Matrix3d H = toEigen(Hcv);
  double sq = 0.0;
  for (Eigen::Index i = 0; i < m0.cols(); ++i) {
    const Eigen::Vector3d q = H * m0.col(i).homogeneous();
    sq += (q.hnormalized() - m1.col(i)).squaredNorm();
  }
  return std::sqrt(sq / m0.cols());
}

// Every decomposition with a baseline of the homography H (rays1 ∝ H rays0; rays: 3 x n homogeneous vectors,
// the virtual plane's (m, 1) or unit bearings), each with its visibility (`inFront(R, d)`: how many points a
// pose puts in front of both cameras) and the transfer error of H as an angle between the rays (the virtual
// plane's coordinates stretch without bound towards 90 deg off the axis, where a wide-angle view's corners are).
template <class InFront>
std::vector<PlaneDecomposition> decompositionsOf(const cv::Mat& H, const Eigen::Matrix3Xd& rays0,
                                                 const Eigen::Matrix3Xd& rays1, const InFront& inFront) {
  const Eigen::Index n = rays0.cols();
  std::vector<cv::Mat> Rs, ts, ns;
  cv::decomposeHomographyMat(H, cv::Mat::eye(3, 3, CV_64F), Rs, ts, ns);
  const Eigen::Matrix3d He = toEigen(H);
  double sq = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d a = (He * rays0.col(i)).normalized(), b = rays1.col(i).normalized();
    sq += std::pow(std::atan2(a.cross(b).norm(), a.dot(b)), 2);
  }
  const double rms = std::sqrt(sq / double(n));
  std::vector<PlaneDecomposition> out;
  for (std::size_t k = 0; k < Rs.size(); ++k) {
    // OpenCV: X1 = R_cv X0 + t, i.e. R = R_cvᵀ, d = -R t; its plane n_cvᵀ X0 = dist.
    const Eigen::Vector3d t(ts[k].at<double>(0), ts[k].at<double>(1), ts[k].at<double>(2));
    if (!(t.norm() > 1e-12)) continue;  // pure rotation: no baseline to reconstruct from
    PlaneDecomposition dk;
    dk.transfer_rms = rms;
    dk.pose.R = toEigen(Rs[k]).transpose();
    dk.pose.d = -(dk.pose.R * t).normalized();
    dk.pose.source = PoseSource::homography;
    dk.normal = Eigen::Vector3d(ns[k].at<double>(0), ns[k].at<double>(1), ns[k].at<double>(2)).normalized();
    dk.in_front = inFront(dk.pose.R, dk.pose.d);
    dk.pose.inliers = dk.in_front;
    out.push_back(dk);
  }
  return out;
}

std::vector<PlaneDecomposition> decompositionsOf(const cv::Mat& H, const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1) {
  return decompositionsOf(H, m0.colwise().homogeneous(), m1.colwise().homogeneous(),
                          [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& d) { return cheirality(m0, m1, R, d); });
}

common::Status invalid(const std::string& reason) { return common::Status::failure(common::StatusCode::invalid_input, reason); }
common::Status fail(const std::string& reason) { return common::Status::failure(common::StatusCode::degenerate, reason); }

// Of a homography's decompositions (not empty), the one with the most points in front; on a tie, the normal
// nearest the prior.
const PlaneDecomposition* mostInFront(const std::vector<PlaneDecomposition>& all, const Eigen::Vector3d& normal_prior) {
  const PlaneDecomposition* best = &all.front();
  const Eigen::Vector3d prior = normal_prior.normalized();
  for (const auto& dk : all)
    if (dk.in_front > best->in_front || (dk.in_front == best->in_front && dk.normal.dot(prior) > best->normal.dot(prior)))
      best = &dk;
  return best;
}

// Points in front of both cameras along their bearings (s0 from camera 0, s1 from camera 1 at (R, d)).
int bearingCheirality(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1, const Eigen::Matrix3d& R,
                      const Eigen::Vector3d& d) {
  int count = 0;
  for (Eigen::Index i = 0; i < s0.cols(); ++i) count += triangulateBearings(s0.col(i), s1.col(i), R, d).ok() ? 1 : 0;
  return count;
}

// The unit bearings' validity: sizes, finite, unit (within 1e-6), or the reason they are not.
std::string bearingsProblem(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1) {
  if (s1.cols() != s0.cols()) return "the two views have different numbers of points";
  if (!s0.allFinite() || !s1.allFinite()) return "non-finite bearings";
  for (Eigen::Index i = 0; i < s0.cols(); ++i)
    if (std::abs(s0.col(i).norm() - 1.0) > 1e-6 || std::abs(s1.col(i).norm() - 1.0) > 1e-6)
      return "bearing " + std::to_string(i + 1) + " is not a unit vector";
  return {};
}

// The homography of the plane through the points from their bearings (s1 ∝ H s0, the sign with s1ᵀ H s0 > 0,
// scaled to a unit middle singular value, as Malis-Vargas decompose it): the DLT of s1 × H s0 = 0, all three
// rows of each point (one is dependent; none can be dropped for every direction). Empty if the points do not
// fix it (fewer than 4, or the rays degenerate).
cv::Mat homographyFromBearings(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1) {
  const Eigen::Index n = s0.cols();
  if (n < 4) return {};
  Eigen::MatrixXd A(3 * n, 9);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::Matrix3d B;  // [s1]×
    B << 0, -s1(2, i), s1(1, i), s1(2, i), 0, -s1(0, i), -s1(1, i), s1(0, i), 0;
    for (int k = 0; k < 3; ++k)
      for (int r = 0; r < 3; ++r) A.block<1, 3>(3 * i + k, 3 * r) = B(k, r) * s0.col(i).transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  if (!(sv(7) > 1e-12 * sv(0))) return {};  // a null space of more than one dimension
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d H;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  const Eigen::Vector3d w = Eigen::JacobiSVD<Eigen::Matrix3d>(H).singularValues();
  if (!(w(1) > 0)) return {};
  H /= w(1);
  if ((s1.transpose() * H * s0).trace() < 0) H = -H;
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = H(r, c);
  return out;
}

// The linear 8-point essential matrix of bearings, s0ᵀ E s1 = 0 with E = [d]× R (the paper's convention: a
// point b = λ0 s0 = d + λ1 R s1), projected onto the essential manifold; every one of its four (R, d) with its
// visibility, most points in front first.
std::vector<std::pair<RelativePose, int>> essentialFromBearings(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1) {
  const Eigen::Index n = s0.cols();
  Eigen::MatrixXd A(n, 9);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A(i, 3 * r + c) = s0(r, i) * s1(c, i);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd e = svd.matrixV().col(8);
  Eigen::Matrix3d E;
  E << e(0), e(1), e(2), e(3), e(4), e(5), e(6), e(7), e(8);
  const Eigen::JacobiSVD<Eigen::Matrix3d> s2(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = s2.matrixU(), V = s2.matrixV();
  if (U.determinant() < 0) U.col(2) *= -1.0;  // E = U diag(1, 1, 0) Vᵀ holds whatever the sign of the third columns
  if (V.determinant() < 0) V.col(2) *= -1.0;
  Eigen::Matrix3d W;
  W << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  std::vector<std::pair<RelativePose, int>> out;
  for (const Eigen::Matrix3d& R : {Eigen::Matrix3d(U * W * V.transpose()), Eigen::Matrix3d(U * W.transpose() * V.transpose())})
    for (double sign : {1.0, -1.0}) {
      RelativePose pose;
      pose.R = R;
      pose.d = sign * U.col(2);
      pose.source = PoseSource::essential;
      pose.inliers = bearingCheirality(s0, s1, pose.R, pose.d);
      out.emplace_back(pose, pose.inliers);
    }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  return out;
}

// Linear 8-point estimate of E (x1ᵀ E x0 = 0) on normalised coordinates, by the
// SVD of the design matrix (Hartley scaling), projected onto the essential manifold.
Eigen::Matrix3d eightPointEssential(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b) {
  auto normaliser = [](const std::vector<cv::Point2d>& p) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& q : p) c += Eigen::Vector2d(q.x, q.y);
    c /= static_cast<double>(p.size());
    double r = 0.0;
    for (const auto& q : p) r += (Eigen::Vector2d(q.x, q.y) - c).norm();
    const double s = std::sqrt(2.0) * static_cast<double>(p.size()) / r;
    Eigen::Matrix3d T;
    T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
    return T;
  };
  const Eigen::Matrix3d Ta = normaliser(a), Tb = normaliser(b);
  Eigen::MatrixXd A(static_cast<Eigen::Index>(a.size()), 9);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d x = Ta * Eigen::Vector3d(a[i].x, a[i].y, 1.0), y = Tb * Eigen::Vector3d(b[i].x, b[i].y, 1.0);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A(static_cast<Eigen::Index>(i), 3 * r + c) = y(r) * x(c);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd e = svd.matrixV().col(8);
  Eigen::Matrix3d F;
  F << e(0), e(1), e(2), e(3), e(4), e(5), e(6), e(7), e(8);
  const Eigen::Matrix3d E = Tb.transpose() * F * Ta;
  const Eigen::JacobiSVD<Eigen::Matrix3d> s2(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return s2.matrixU() * Eigen::Vector3d(1, 1, 0).asDiagonal() * s2.matrixV().transpose();
}

}  // namespace

Eigen::Matrix3Xd triangulate(const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1, const Eigen::Matrix3d& R,
                             const Eigen::Vector3d& d) {
  Eigen::Matrix3Xd b(3, m0.cols());
  const Eigen::Matrix3d Rt = R.transpose();
  for (Eigen::Index i = 0; i < m0.cols(); ++i) {
    // x × (A b + c) = 0 gives rows [x_y A_3 - A_2; A_1 - x_x A_3] per view; view 0: A = I, c = 0;
    // view 1: A = Rᵀ, c = -Rᵀ d.
    Eigen::Matrix<double, 4, 3> A;
    Eigen::Vector4d rhs;
    const double x0 = m0(0, i), y0 = m0(1, i), x1 = m1(0, i), y1 = m1(1, i);
    A.row(0) << 1.0, 0.0, -x0;
    A.row(1) << 0.0, 1.0, -y0;
    rhs(0) = rhs(1) = 0.0;
    const Eigen::Vector3d c = -Rt * d;
    A.row(2) = Rt.row(0) - x1 * Rt.row(2);
    A.row(3) = Rt.row(1) - y1 * Rt.row(2);
    rhs(2) = -(c(0) - x1 * c(2));
    rhs(3) = -(c(1) - y1 * c(2));
    b.col(i) = A.colPivHouseholderQr().solve(rhs);
  }
  return b;
}

common::Result<RelativePose> estimateRelativePose(const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1,
                                                  const TwoViewOptions& o) {
  o.validate();
  const Eigen::Index n = m0.cols();
  if (m1.cols() != n) return invalid("the two views have different numbers of points");
  if (!m0.allFinite() || !m1.allFinite()) return invalid("non-finite image coordinates");
  if (n < 4) return invalid("needs at least 4 points (got " + std::to_string(n) + ")");
  if (collinear(m0) || collinear(m1)) return fail("the points are collinear in an image");

  const std::vector<cv::Point2d> p0 = toCv(m0), p1 = toCv(m1);
  const cv::Mat H = cv::findHomography(p0, p1, 0);
  if (H.empty()) return fail("no homography fits the points");
  const double h_rms_px = homographyRms(m0, m1, H) * o.focal_px;
  const bool planar = o.method == PoseMethod::homography ||
                      (o.method == PoseMethod::automatic && h_rms_px < o.planar_threshold_px);

  RelativePose pose;
  pose.homography_rms_px = h_rms_px;
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  if (planar) {
    // Of the decompositions, the one with the most points in front; on a tie, the normal nearest the prior.
    const std::vector<PlaneDecomposition> all = decompositionsOf(H, m0, m1);
    if (all.empty()) return fail("the homography is a pure rotation: no baseline to reconstruct from");
    const PlaneDecomposition* best = mostInFront(all, o.plane_normal_prior);
    if (best->in_front < n) return fail("no homography decomposition puts every point in front of both cameras");
    pose.R = best->pose.R;
    pose.d = best->pose.d;
    pose.source = PoseSource::homography;
    pose.inliers = best->in_front;
    return pose;
  }

  if (n < 5) return invalid("the essential matrix needs at least 5 points (got " + std::to_string(n) + ")");
  cv::Mat mask;
  const cv::Mat E0 = cv::findEssentialMat(p0, p1, K, cv::RANSAC, 0.999, o.ransac_threshold_px / o.focal_px, mask);
  if (E0.empty()) return fail("no essential matrix fits the points");
  // Least-squares refit on the inliers (8-point on normalised coordinates), projected onto the essential manifold.
  std::vector<cv::Point2d> q0, q1;
  for (int i = 0; i < static_cast<int>(n); ++i)
    if (mask.at<unsigned char>(i)) {
      q0.push_back(p0[static_cast<std::size_t>(i)]);
      q1.push_back(p1[static_cast<std::size_t>(i)]);
    }
  cv::Mat E = E0.rowRange(0, 3).clone();
  if (q0.size() >= 8) {
    const Eigen::Matrix3d Ep = eightPointEssential(q0, q1);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) E.at<double>(r, c) = Ep(r, c);
  }
  cv::Mat Rcv, tcv, pose_mask = mask.clone();
  const int good = cv::recoverPose(E, p0, p1, K, Rcv, tcv, pose_mask);
  if (good < 5) return fail("no essential-matrix solution puts the points in front of both cameras");
  pose.R = toEigen(Rcv).transpose();
  pose.d = -(pose.R * Eigen::Vector3d(tcv.at<double>(0), tcv.at<double>(1), tcv.at<double>(2))).normalized();
  pose.source = PoseSource::essential;
  pose.inliers = good;
  return pose;
}

std::vector<PlaneDecomposition> homographyDecompositions(const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1) {
  const Eigen::Index n = m0.cols();
  if (n < 4 || m1.cols() != n || !m0.allFinite() || !m1.allFinite()) return {};
  const cv::Mat H = cv::findHomography(toCv(m0), toCv(m1), 0);
  if (H.empty()) return {};
  return decompositionsOf(H, m0, m1);
}

std::vector<RelativePose> essentialCandidates(const Eigen::Matrix2Xd& m0, const Eigen::Matrix2Xd& m1,
                                              const TwoViewOptions& o) {
  o.validate();
  std::vector<RelativePose> out;
  const Eigen::Index n = m0.cols();
  if (n < 5 || m1.cols() != n || !m0.allFinite() || !m1.allFinite()) return out;
  const std::vector<cv::Point2d> p0 = toCv(m0), p1 = toCv(m1);
  const cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  cv::Mat mask;
  const cv::Mat Es = cv::findEssentialMat(p0, p1, K, cv::RANSAC, 0.999, o.ransac_threshold_px / o.focal_px, mask);
  std::vector<cv::Mat> candidates;
  for (int k = 0; k + 3 <= Es.rows; k += 3) candidates.push_back(Es.rowRange(k, k + 3).clone());
  std::vector<cv::Point2d> q0, q1;
  for (int i = 0; !mask.empty() && i < static_cast<int>(n); ++i)
    if (mask.at<unsigned char>(i)) {
      q0.push_back(p0[static_cast<std::size_t>(i)]);
      q1.push_back(p1[static_cast<std::size_t>(i)]);
    }
  if (q0.size() >= 8) {
    const Eigen::Matrix3d Ep = eightPointEssential(q0, q1);
    cv::Mat E(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) E.at<double>(r, c) = Ep(r, c);
    candidates.push_back(E);
  }
  for (const cv::Mat& E : candidates) {
    cv::Mat Rcv, tcv, pose_mask = mask.clone();
    const int good = cv::recoverPose(E, p0, p1, K, Rcv, tcv, pose_mask);
    if (good < 5) continue;
    RelativePose pose;
    pose.R = toEigen(Rcv).transpose();
    pose.d = -(pose.R * Eigen::Vector3d(tcv.at<double>(0), tcv.at<double>(1), tcv.at<double>(2))).normalized();
    pose.source = PoseSource::essential;
    pose.inliers = good;
    out.push_back(pose);
  }
  return out;
}

common::Result<RelativePose> estimateRelativePoseFromBearings(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1,
                                                              const TwoViewOptions& o) {
  o.validate();
  const Eigen::Index n = s0.cols();
  if (const std::string why = bearingsProblem(s0, s1); !why.empty()) return invalid(why);
  if (n < 4) return invalid("needs at least 4 points (got " + std::to_string(n) + ")");
  // Collinear in an image: every ray in one plane through the centre.
  for (const Eigen::Matrix3Xd* s : {&s0, &s1}) {
    const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3Xd>(*s).singularValues();
    if (!(sv(2) > 1e-9 * sv(0))) return fail("the points are collinear in an image (their rays lie in one plane)");
  }
  const cv::Mat H = homographyFromBearings(s0, s1);
  if (H.empty()) return fail("no homography fits the points");
  const std::vector<PlaneDecomposition> all =
      decompositionsOf(H, s0, s1, [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& d) { return bearingCheirality(s0, s1, R, d); });
  const double h_rms_px = all.empty() ? 0.0 : all.front().transfer_rms * o.focal_px;  // rad x px/rad
  const bool planar = o.method == PoseMethod::homography ||
                      (o.method == PoseMethod::automatic && !all.empty() && h_rms_px < o.planar_threshold_px);
  if (planar) {
    if (all.empty()) return fail("the homography is a pure rotation: no baseline to reconstruct from");
    const PlaneDecomposition* best = mostInFront(all, o.plane_normal_prior);
    if (best->in_front < n) return fail("no homography decomposition puts every point in front of both cameras");
    RelativePose pose = best->pose;
    pose.homography_rms_px = h_rms_px;
    return pose;
  }
  if (n < 8) return fail("the essential matrix from bearings needs at least 8 points (got " + std::to_string(n) + ")");
  const auto candidates = essentialFromBearings(s0, s1);
  if (candidates.front().second < 5) return fail("no essential-matrix solution puts the points in front of both cameras");
  RelativePose pose = candidates.front().first;
  pose.homography_rms_px = h_rms_px;
  return pose;
}

std::vector<PlaneDecomposition> homographyDecompositionsFromBearings(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1) {
  if (s0.cols() < 4 || !bearingsProblem(s0, s1).empty()) return {};
  const cv::Mat H = homographyFromBearings(s0, s1);
  if (H.empty()) return {};
  return decompositionsOf(H, s0, s1, [&](const Eigen::Matrix3d& R, const Eigen::Vector3d& d) { return bearingCheirality(s0, s1, R, d); });
}

std::vector<RelativePose> essentialCandidatesFromBearings(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1) {
  std::vector<RelativePose> out;
  if (s0.cols() < 8 || !bearingsProblem(s0, s1).empty()) return out;
  for (const auto& [pose, in_front] : essentialFromBearings(s0, s1))
    if (in_front >= 5) out.push_back(pose);
  return out;
}

const char* toString(PoseMethod method) {
  switch (method) {
    case PoseMethod::automatic: return "automatic";
    case PoseMethod::essential: return "essential";
    case PoseMethod::homography: return "homography";
  }
  return "unknown";
}

const char* toString(PoseSource source) {
  switch (source) {
    case PoseSource::essential: return "essential";
    case PoseSource::homography: return "homography";
    case PoseSource::rotation_search: return "rotation search";
  }
  return "unknown";
}

void TwoViewOptions::validate() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(std::isfinite(planar_threshold_px) && planar_threshold_px >= 0, "TwoViewOptions::planar_threshold_px: must be >= 0");
  require(std::isfinite(focal_px) && focal_px > 0, "TwoViewOptions::focal_px: must be > 0");
  require(std::isfinite(ransac_threshold_px) && ransac_threshold_px > 0, "TwoViewOptions::ransac_threshold_px: must be > 0");
  require(plane_normal_prior.allFinite() && plane_normal_prior.norm() > 0,
          "TwoViewOptions::plane_normal_prior: must be a finite non-zero vector");
}

}  // namespace uvs::geometry
