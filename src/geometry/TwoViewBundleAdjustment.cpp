#include "uvs/geometry/TwoViewBundleAdjustment.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace uvs::geometry {

namespace {

using Matrix32 = Eigen::Matrix<double, 3, 2>;

// The pose as corrections of a fixed linearisation point: R = exp([δθ]×) R̂, d = normalise(d̂ + B δd).
struct PoseLinearisation {
  Eigen::Matrix3d R_hat;
  Eigen::Vector3d d_hat;
  Matrix32 B;
};

template <typename T>
void poseOf(const PoseLinearisation& L, const T* dtheta, const T* dd, Eigen::Matrix<T, 3, 3>& R, Eigen::Matrix<T, 3, 1>& d) {
  T dR[9];
  ceres::AngleAxisToRotationMatrix(dtheta, dR);  // column-major
  const Eigen::Map<const Eigen::Matrix<T, 3, 3>> E(dR);
  R = E * L.R_hat.cast<T>();
  d = L.d_hat.cast<T>() + L.B.cast<T>() * Eigen::Matrix<T, 2, 1>(dd[0], dd[1]);
  d /= d.norm();
}

// r = W Bᵀ X/|X| for the bearing s observed of the point X (camera frame).
template <typename T>
void tangentResidual(const Matrix32& Bs, const Eigen::Matrix2d& W, const Eigen::Matrix<T, 3, 1>& X, T* r) {
  const Eigen::Matrix<T, 3, 1> u = X / X.norm();
  const Eigen::Matrix<T, 2, 1> e = W.cast<T>() * (Bs.transpose().cast<T>() * u);
  r[0] = e(0);
  r[1] = e(1);
}

struct ViewZeroResidual {
  ViewZeroResidual(const Eigen::Vector3d& s, const Eigen::Matrix2d& sqrt_info) : B(common::tangentBasis(s)), W(sqrt_info) {}
  template <typename T>
  bool operator()(const T* b, T* r) const {
    tangentResidual(B, W, Eigen::Matrix<T, 3, 1>(b[0], b[1], b[2]), r);
    return true;
  }
  const Matrix32 B;
  const Eigen::Matrix2d W;
};

struct ViewOneResidual {
  ViewOneResidual(const Eigen::Vector3d& s, const Eigen::Matrix2d& sqrt_info, const PoseLinearisation& lin)
      : B(common::tangentBasis(s)), W(sqrt_info), L(lin) {}
  template <typename T>
  bool operator()(const T* dtheta, const T* dd, const T* b, T* r) const {
    Eigen::Matrix<T, 3, 3> R;
    Eigen::Matrix<T, 3, 1> d;
    poseOf(L, dtheta, dd, R, d);
    tangentResidual(B, W, Eigen::Matrix<T, 3, 1>(R.transpose() * (Eigen::Matrix<T, 3, 1>(b[0], b[1], b[2]) - d)), r);
    return true;
  }
  const Matrix32 B;
  const Eigen::Matrix2d W;
  const PoseLinearisation L;
};

// View 1 with the pose constrained to δ = t v + V a (a: the four other dofs), about a fixed linearisation.
struct ViewOneProfileResidual {
  ViewOneProfileResidual(const Eigen::Vector3d& s, const Eigen::Matrix2d& sqrt_info, const PoseLinearisation& lin,
                         const Eigen::Matrix<double, 5, 1>& fixed, const Eigen::Matrix<double, 5, 4>& free)
      : view(s, sqrt_info, lin), t_v(fixed), V(free) {}
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    const Eigen::Matrix<T, 5, 1> delta = t_v.cast<T>() + V.cast<T>() * Eigen::Map<const Eigen::Matrix<T, 4, 1>>(a);
    const T dtheta[3] = {delta(0), delta(1), delta(2)}, dd[2] = {delta(3), delta(4)};
    return view(dtheta, dd, b, r);
  }
  const ViewOneResidual view;
  const Eigen::Matrix<double, 5, 1> t_v;
  const Eigen::Matrix<double, 5, 4> V;
};

// A rigid pose as a correction of a fixed linearisation point: R = exp([δθ]×) R̂, t = t̂ + δt.
struct RigidLinearisation {
  Eigen::Matrix3d R_hat;
  Eigen::Vector3d t_hat;
};

template <typename T>
Eigen::Matrix<T, 3, 1> movedPoint(const RigidLinearisation& L, const T* delta, const Eigen::Vector3d& P) {
  T dR[9];
  ceres::AngleAxisToRotationMatrix(delta, dR);  // column-major
  const Eigen::Map<const Eigen::Matrix<T, 3, 3>> E(dR);
  return E * (L.R_hat * P).cast<T>() + L.t_hat.cast<T>() + Eigen::Matrix<T, 3, 1>(delta[3], delta[4], delta[5]);
}

// The model point P seen from view 0 (b = Ro P + to) and from view 1 (Rᵀ (b − t)).
struct ModelViewZeroResidual {
  ModelViewZeroResidual(const Eigen::Vector3d& s, const Eigen::Matrix2d& sqrt_info, const Eigen::Vector3d& model_point,
                        const RigidLinearisation& object)
      : B(common::tangentBasis(s)), W(sqrt_info), P(model_point), Lo(object) {}
  template <typename T>
  bool operator()(const T* po, T* r) const {
    tangentResidual(B, W, movedPoint(Lo, po, P), r);
    return true;
  }
  const Matrix32 B;
  const Eigen::Matrix2d W;
  const Eigen::Vector3d P;
  const RigidLinearisation Lo;
};

struct ModelViewOneResidual {
  ModelViewOneResidual(const Eigen::Vector3d& s, const Eigen::Matrix2d& sqrt_info, const Eigen::Vector3d& model_point,
                       const RigidLinearisation& object, const RigidLinearisation& camera)
      : B(common::tangentBasis(s)), W(sqrt_info), P(model_point), Lo(object), L1(camera) {}
  template <typename T>
  bool operator()(const T* po, const T* p1, T* r) const {
    const Eigen::Matrix<T, 3, 1> b = movedPoint(Lo, po, P);
    T dR[9];
    ceres::AngleAxisToRotationMatrix(p1, dR);
    const Eigen::Map<const Eigen::Matrix<T, 3, 3>> E(dR);
    const Eigen::Matrix<T, 3, 3> R = E * L1.R_hat.cast<T>();
    const Eigen::Matrix<T, 3, 1> t = L1.t_hat.cast<T>() + Eigen::Matrix<T, 3, 1>(p1[3], p1[4], p1[5]);
    tangentResidual(B, W, Eigen::Matrix<T, 3, 1>(R.transpose() * (b - t)), r);
    return true;
  }
  const Matrix32 B;
  const Eigen::Matrix2d W;
  const Eigen::Vector3d P;
  const RigidLinearisation Lo, L1;
};

struct ModelProblem {
  ceres::Problem problem;
  double po[6] = {0, 0, 0, 0, 0, 0}, p1[6] = {0, 0, 0, 0, 0, 0};
};

void buildModel(ModelProblem& p, const BearingObservations& obs, const Eigen::Matrix3Xd& model,
                const RigidLinearisation& object, const RigidLinearisation& camera) {
  for (Eigen::Index i = 0; i < obs.s0.cols(); ++i) {
    const Eigen::Matrix2d W0 = obs.W0.empty() ? Eigen::Matrix2d::Identity() : obs.W0[static_cast<std::size_t>(i)];
    const Eigen::Matrix2d W1 = obs.W1.empty() ? Eigen::Matrix2d::Identity() : obs.W1[static_cast<std::size_t>(i)];
    p.problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ModelViewZeroResidual, 2, 6>(
                                   new ModelViewZeroResidual(obs.s0.col(i), W0, model.col(i), object)),
                               nullptr, p.po);
    p.problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ModelViewOneResidual, 2, 6, 6>(
                                   new ModelViewOneResidual(obs.s1.col(i), W1, model.col(i), object, camera)),
                               nullptr, p.po, p.p1);
  }
}

Eigen::Matrix3d expRotation(const Eigen::Vector3d& w) {
  return w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

struct Problem {
  ceres::Problem problem;
  double dtheta[3] = {0, 0, 0}, dd[2] = {0, 0};
  std::vector<double> b;
};

void build(Problem& p, const BearingObservations& obs, const PoseLinearisation& L, const Eigen::Matrix3Xd& points) {
  const Eigen::Index n = obs.s0.cols();
  p.b.assign(points.data(), points.data() + 3 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Matrix2d W0 = obs.W0.empty() ? Eigen::Matrix2d::Identity() : obs.W0[static_cast<std::size_t>(i)];
    const Eigen::Matrix2d W1 = obs.W1.empty() ? Eigen::Matrix2d::Identity() : obs.W1[static_cast<std::size_t>(i)];
    double* bi = p.b.data() + 3 * i;
    p.problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ViewZeroResidual, 2, 3>(new ViewZeroResidual(obs.s0.col(i), W0)), nullptr, bi);
    p.problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ViewOneResidual, 2, 3, 2, 3>(new ViewOneResidual(obs.s1.col(i), W1, L)), nullptr,
        p.dtheta, p.dd, bi);
  }
}

// Dense Schur, one thread, silent: the problems are small and run inside studies' own threads.
ceres::Solver::Options solverOptions(int iterations) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  return so;
}

double cost(ceres::Problem& problem) {
  double c = 0;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &c, nullptr, nullptr, nullptr);
  return c;
}

// The covariance from a Gauss-Newton information matrix H (symmetrised), when it is well conditioned
// (smallest eigenvalue above 1e-12 of the largest); false (covariance untouched) otherwise.
template <int N>
bool invertInformation(const Eigen::Matrix<double, N, N>& H, Eigen::Matrix<double, N, N>& covariance) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(0.5 * (H + H.transpose()));
  const auto& ev = eig.eigenvalues();
  if (!(ev(0) > 1e-12 * ev(N - 1) && ev(0) > 0)) return false;
  const Eigen::Matrix<double, N, N> c = eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  if (!c.allFinite()) return false;
  covariance = c;
  return true;
}

// The problem's Jacobian at its current parameters, dense, over eo's parameter blocks in their order.
Eigen::MatrixXd denseJacobian(ceres::Problem& problem, const ceres::Problem::EvaluateOptions& eo) {
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[static_cast<std::size_t>(r)]; k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k)
      J(r, crs.cols[static_cast<std::size_t>(k)]) = crs.values[static_cast<std::size_t>(k)];
  return J;
}

}  // namespace

common::Result<BearingObservations> bearingsFromPixels(const camera::CentralCamera& camera, const Eigen::Matrix2Xd& p0,
                                                       const Eigen::Matrix2Xd& p1, double sigma_px) {
  if (p1.cols() != p0.cols()) throw std::invalid_argument("bearingsFromPixels: the views have different point counts");
  if (!(sigma_px > 0)) throw std::invalid_argument("bearingsFromPixels: sigma_px must be > 0");
  const Eigen::Index n = p0.cols();
  BearingObservations obs;
  obs.s0.resize(3, n);
  obs.s1.resize(3, n);
  for (int view = 0; view < 2; ++view) {
    const Eigen::Matrix2Xd& p = view == 0 ? p0 : p1;
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Vector3d s;
      Matrix32 J;
      const Eigen::Vector2d q = p.col(i);
      if (!camera.lift(q, s, &J))
        return common::Status::failure(common::StatusCode::outside_domain,
                                       "point " + std::to_string(i + 1) + " cannot be lifted (outside the " +
                                           camera.model() + " model's domain)");
      const Eigen::Matrix2d A = common::tangentBasis(s).transpose() * J;  // d r / d p
      (view == 0 ? obs.s0 : obs.s1).col(i) = s;
      (view == 0 ? obs.W0 : obs.W1).push_back(A.inverse() / sigma_px);
    }
  }
  return obs;
}

double TwoViewBundleResult::rotationSigma() const {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance.topLeftCorner<3, 3>());
  return std::sqrt(std::max(0.0, eig.eigenvalues()(2)));
}

double TwoViewBundleResult::directionSigma() const {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(covariance.bottomRightCorner<2, 2>());
  return std::sqrt(std::max(0.0, eig.eigenvalues()(1)));
}

common::Result<Eigen::Vector3d> triangulateBearings(const Eigen::Vector3d& s0, const Eigen::Vector3d& s1,
                                                    const Eigen::Matrix3d& R, const Eigen::Vector3d& d) {
  using common::Status;
  using common::StatusCode;
  // b = λ0 s0 = d + λ1 R s1 in least squares: [s0, −R s1] (λ0, λ1)ᵀ = d.
  const Eigen::Vector3d r1 = R * s1;
  Eigen::Matrix<double, 3, 2> A;
  A << s0, -r1;
  const Eigen::Matrix2d N = A.transpose() * A;
  if (!(std::abs(N.determinant()) > 1e-12)) return Status::failure(StatusCode::degenerate, "the rays are parallel");
  const Eigen::Vector2d l = N.ldlt().solve(A.transpose() * d);
  if (!(l(0) > 0) || !(l(1) > 0)) return Status::failure(StatusCode::degenerate, "the point is behind a camera");
  return Eigen::Vector3d(0.5 * (l(0) * s0 + d + l(1) * r1));
}

TwoViewBundleResult refineTwoView(const BearingObservations& obs, const Eigen::Matrix3d& R0, const Eigen::Vector3d& d0,
                                  const Eigen::Matrix3Xd& points0, const TwoViewBundleOptions& options) {
  options.validate();
  const Eigen::Index n = obs.s0.cols();
  if (obs.s1.cols() != n || points0.cols() != n || (!obs.W0.empty() && static_cast<Eigen::Index>(obs.W0.size()) != n) ||
      (!obs.W1.empty() && static_cast<Eigen::Index>(obs.W1.size()) != n))
    throw std::invalid_argument("refineTwoView: the bearings, weights and points disagree in number");
  TwoViewBundleResult res;
  if (n < 5) {
    res.status = common::Status::failure(common::StatusCode::invalid_input,
                                         "needs at least 5 points (got " + std::to_string(n) + ")");
    return res;
  }
  // The start as a rotation: a start a little off SO(3) (a linear estimate, or a chain of refinements each
  // started from the last) would pass its error on, R = exp([δθ]×) R̂ keeping R̂'s.
  const Eigen::Matrix3d R_start = Eigen::Quaterniond(R0).normalized().toRotationMatrix();
  PoseLinearisation L{R_start, d0.normalized(), common::tangentBasis(d0.normalized())};
  Problem p;
  build(p, obs, L, points0);
  res.initial_cost = cost(p.problem);
  const ceres::Solver::Options so = solverOptions(options.max_iterations);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &p.problem, &summary);
  // Usable is not enough: a solve stopped by the iteration limit has not reached the minimum its
  // covariance would describe.
  if (!summary.IsSolutionUsable() || summary.termination_type == ceres::NO_CONVERGENCE) {
    res.status = common::Status::failure(common::StatusCode::not_converged,
                                         "the bundle adjustment failed: " + summary.message);
    return res;
  }
  Eigen::Matrix3d R;
  Eigen::Vector3d d;
  poseOf(L, p.dtheta, p.dd, R, d);
  res.R = R;
  res.d = d;
  res.points = Eigen::Map<const Eigen::Matrix3Xd>(p.b.data(), 3, n);
  res.final_cost = summary.final_cost;
  res.residuals = static_cast<int>(4 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d b = res.points.col(i), X1 = R.transpose() * (b - d);
    if (!(obs.s0.col(i).dot(b) > options.min_range) || !(obs.s1.col(i).dot(X1) > options.min_range)) {
      res.status = common::Status::failure(common::StatusCode::degenerate,
                                           "point " + std::to_string(i + 1) + " ends behind a camera or on its centre");
      return res;
    }
  }
  res.status = common::Status::success();
  if (!options.compute_covariance) return res;
  // The covariance at the solution: the Gauss-Newton information JᵀJ of the problem linearised there (δ = 0),
  // the points marginalised (Schur complement of their 3 x 3 blocks), inverted when well conditioned.
  const Eigen::MatrixXd J = lineariseTwoView(obs, R, d, res.points).J;
  const Eigen::MatrixXd H = J.transpose() * J;
  Eigen::Matrix<double, 5, 5> S = H.topLeftCorner<5, 5>();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Matrix3d Hbb = H.block<3, 3>(5 + 3 * i, 5 + 3 * i);
    const Eigen::Matrix<double, 5, 3> Hpb = H.block<5, 3>(0, 5 + 3 * i);
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(Hbb);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return res;  // a point not determined
    S -= Hpb * ldlt.solve(Hpb.transpose());
  }
  res.covariance_ok = invertInformation(S, res.covariance);
  res.d_basis = common::tangentBasis(d);
  return res;
}

TwoViewLinearisation lineariseTwoView(const BearingObservations& obs, const Eigen::Matrix3d& R, const Eigen::Vector3d& d,
                                      const Eigen::Matrix3Xd& points) {
  const Eigen::Index n = obs.s0.cols();
  if (obs.s1.cols() != n || points.cols() != n || (!obs.W0.empty() && static_cast<Eigen::Index>(obs.W0.size()) != n) ||
      (!obs.W1.empty() && static_cast<Eigen::Index>(obs.W1.size()) != n))
    throw std::invalid_argument("lineariseTwoView: the bearings, weights and points disagree in number");
  Problem q;
  build(q, obs, PoseLinearisation{R, d.normalized(), common::tangentBasis(d.normalized())}, points);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = {q.dtheta, q.dd};
  for (Eigen::Index i = 0; i < n; ++i) eo.parameter_blocks.push_back(q.b.data() + 3 * i);
  TwoViewLinearisation lin;
  std::vector<double> r;
  q.problem.Evaluate(eo, nullptr, &r, nullptr, nullptr);
  lin.r = Eigen::Map<const Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  lin.J = denseJacobian(q.problem, eo);
  return lin;
}

void retractPose(const TwoViewBundleResult& r, const Eigen::Matrix<double, 5, 1>& delta, Eigen::Matrix3d& R,
                 Eigen::Vector3d& d) {
  const Eigen::Vector3d w = delta.head<3>();
  R = (w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity()) * r.R;
  d = (r.d + r.d_basis * delta.tail<2>()).normalized();
}

// The cost at a fixed pose with the points re-optimised (each point's two residual blocks alone).
double costAtPose(const BearingObservations& obs, const Eigen::Matrix3d& R, const Eigen::Vector3d& d,
                  const Eigen::Matrix3Xd& points0, Eigen::Matrix3Xd& points) {
  Problem p;
  build(p, obs, PoseLinearisation{R, d, common::tangentBasis(d)}, points0);
  p.problem.SetParameterBlockConstant(p.dtheta);
  p.problem.SetParameterBlockConstant(p.dd);
  const ceres::Solver::Options so = solverOptions(30);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &p.problem, &summary);
  points = Eigen::Map<const Eigen::Matrix3Xd>(p.b.data(), 3, points0.cols());
  return summary.IsSolutionUsable() ? summary.final_cost : std::numeric_limits<double>::infinity();
}

double sceneCost(const BearingObservations& obs, const Eigen::Matrix3d& R, const Eigen::Vector3d& d,
                 const Eigen::Matrix3Xd& points) {
  Problem p;
  build(p, obs, PoseLinearisation{R, d, common::tangentBasis(d)}, points);
  double c = 0.0;
  p.problem.Evaluate(ceres::Problem::EvaluateOptions{}, &c, nullptr, nullptr, nullptr);
  return c;
}

int keepPointsInFront(const BearingObservations& obs, const Eigen::Matrix3d& R, const Eigen::Vector3d& d,
                      Eigen::Matrix3Xd& points, double far) {
  if (points.cols() != obs.s0.cols() || obs.s1.cols() != obs.s0.cols())
    throw std::invalid_argument("keepPointsInFront: the bearings and the points disagree in number");
  if (!(far > 0) || !std::isfinite(far)) throw std::invalid_argument("keepPointsInFront: 'far' must be finite and > 0");
  int moved = 0;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector3d b = points.col(i);
    if (obs.s0.col(i).dot(b) > 0 && obs.s1.col(i).dot(R.transpose() * (b - d)) > 0) continue;
    // The direction u (frame 0) of least weighted residual |W0 B0ᵀ u|² + |W1 B1ᵀ Rᵀ u|², the cost of a point at
    // infinity along u: the least eigenvector, signed in front of camera 0 (with equal weights, about the
    // bisector of s0 and R s1, which stands in where the eigenvector is not in front of both).
    Eigen::Matrix<double, 4, 3> A;
    const Eigen::Matrix2d W0 = obs.W0.empty() ? Eigen::Matrix2d::Identity() : obs.W0[static_cast<std::size_t>(i)];
    const Eigen::Matrix2d W1 = obs.W1.empty() ? Eigen::Matrix2d::Identity() : obs.W1[static_cast<std::size_t>(i)];
    A.topRows<2>() = W0 * common::tangentBasis(obs.s0.col(i)).transpose();
    A.bottomRows<2>() = W1 * common::tangentBasis(obs.s1.col(i)).transpose() * R.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(A.transpose() * A);
    Eigen::Vector3d u = es.eigenvectors().col(0);
    if (obs.s0.col(i).dot(u) < 0) u = -u;
    if (!(obs.s0.col(i).dot(u) > 0) || !((R * obs.s1.col(i)).dot(u) > 0)) u = (obs.s0.col(i) + R * obs.s1.col(i)).normalized();
    points.col(i) = far * u;
    ++moved;
  }
  return moved;
}

Eigen::Matrix3Xd ModelTwoViewResult::pointsInView0(const Eigen::Matrix3Xd& model) const {
  return (Ro * model).colwise() + to;
}

Eigen::Matrix<double, 5, 5> ModelTwoViewResult::relativePoseCovariance() const {
  // (δθ, δd) = A (δθ, δt): δd = Bᵀ δt / |t| (the direction's first-order change in basis(d)).
  const Eigen::Vector3d d = t.normalized();
  Eigen::Matrix<double, 5, 6> A = Eigen::Matrix<double, 5, 6>::Zero();
  A.topLeftCorner<3, 3>().setIdentity();
  A.bottomRightCorner<2, 3>() = common::tangentBasis(d).transpose() / t.norm();
  return A * covariance.bottomRightCorner<6, 6>() * A.transpose();
}

std::vector<ModelPoseStart> modelResectionStarts(const BearingObservations& obs, const Eigen::Matrix3Xd& model) {
  const Eigen::Index n = obs.s0.cols();
  if (obs.s1.cols() != n || model.cols() != n)
    throw std::invalid_argument("modelResectionStarts: the bearings and model points disagree in number");
  std::vector<ModelPoseStart> out;
  if (n < 4) return out;
  const Eigen::Matrix3Xd mc = model.colwise() - model.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(mc);
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(1) > 1e-9 * sv(0))) return out;  // on a line
  const bool planar = sv(2) < 1e-6 * sv(0);
  std::vector<std::pair<Eigen::Matrix3d, Eigen::Vector3d>> poses[2];  // cRo, cto per view
  for (int view = 0; view < 2; ++view) {
    const Eigen::Matrix3Xd& s = view == 0 ? obs.s0 : obs.s1;
    std::vector<cv::Point3d> object;
    std::vector<cv::Point2d> image;
    for (Eigen::Index i = 0; i < n; ++i)
      if (s(2, i) > 0.1) {  // about 6 deg in front of the image plane: a finite normalised point
        object.emplace_back(model(0, i), model(1, i), model(2, i));
        image.emplace_back(s(0, i) / s(2, i), s(1, i) / s(2, i));
      }
    if (object.size() < 4) return {};
    std::vector<cv::Mat> rvecs, tvecs;
    try {
      cv::solvePnPGeneric(object, image, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvecs, tvecs, false,
                          planar ? cv::SOLVEPNP_IPPE : cv::SOLVEPNP_SQPNP);
    } catch (const cv::Exception&) {
      return {};
    }
    for (std::size_t k = 0; k < rvecs.size(); ++k) {
      cv::Mat Rm;
      cv::Rodrigues(rvecs[k], Rm);
      Eigen::Matrix3d R;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R(r, c) = Rm.at<double>(r, c);
      const Eigen::Vector3d t(tvecs[k].at<double>(0), tvecs[k].at<double>(1), tvecs[k].at<double>(2));
      if (R.allFinite() && t.allFinite()) poses[view].emplace_back(R, t);
    }
  }
  for (const auto& [R0, t0] : poses[0])
    for (const auto& [R1, t1] : poses[1]) {
      ModelPoseStart st;
      st.Ro = R0;
      st.to = t0;
      st.R = R0 * R1.transpose();
      st.t = t0 - st.R * t1;
      out.push_back(st);
    }
  return out;
}

ModelTwoViewResult retractModel(const ModelTwoViewResult& r, const Eigen::Matrix<double, 12, 1>& delta) {
  ModelTwoViewResult m = r;
  m.Ro = expRotation(delta.segment<3>(0)) * r.Ro;
  m.to = r.to + delta.segment<3>(3);
  m.R = expRotation(delta.segment<3>(6)) * r.R;
  m.t = r.t + delta.segment<3>(9);
  m.covariance_ok = false;
  return m;
}

common::Result<ModelPose> modelPoseFromReconstruction(const Eigen::Matrix3Xd& model, const Eigen::Vector3d& d,
                                                      const Eigen::Matrix3Xd& points) {
  using common::Status;
  using common::StatusCode;
  if (model.cols() != points.cols() || model.cols() < 3)
    return Status::failure(StatusCode::invalid_input, "needs the same points in the model and the reconstruction, 3 at least");
  const Eigen::Matrix3Xd mc = model.colwise() - model.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(mc * mc.transpose());
  if (!(svd.singularValues()(1) > 1e-12 * svd.singularValues()(0)))
    return Status::failure(StatusCode::degenerate, "the model's points are on a line");
  // points ≈ c (Ro P + to): Umeyama's similarity from the model to the points, c its scale.
  const Eigen::Matrix4d T = Eigen::umeyama(model, points, true);
  const double c = T.topLeftCorner<3, 3>().determinant() > 0 ? std::cbrt(T.topLeftCorner<3, 3>().determinant()) : 0.0;
  if (!(c > 0) || !std::isfinite(c))
    return Status::failure(StatusCode::degenerate, "no similarity maps the model onto the points");
  return ModelPose{T.topLeftCorner<3, 3>() / c, T.topRightCorner<3, 1>() / c, d * (1.0 / c)};
}

ModelTwoViewResult refineTwoViewWithModel(const BearingObservations& obs, const Eigen::Matrix3Xd& model,
                                          const Eigen::Matrix3d& Ro0, const Eigen::Vector3d& to0,
                                          const Eigen::Matrix3d& R0, const Eigen::Vector3d& t0,
                                          const TwoViewBundleOptions& options) {
  options.validate();
  const Eigen::Index n = obs.s0.cols();
  if (obs.s1.cols() != n || model.cols() != n || (!obs.W0.empty() && static_cast<Eigen::Index>(obs.W0.size()) != n) ||
      (!obs.W1.empty() && static_cast<Eigen::Index>(obs.W1.size()) != n))
    throw std::invalid_argument("refineTwoViewWithModel: the bearings, weights and model points disagree in number");
  ModelTwoViewResult res;
  if (n < 4) {
    res.status = common::Status::failure(common::StatusCode::invalid_input,
                                         "needs at least 4 points (got " + std::to_string(n) + ")");
    return res;
  }
  const RigidLinearisation Lo{Ro0, to0}, L1{R0, t0};
  ModelProblem p;
  buildModel(p, obs, model, Lo, L1);
  res.initial_cost = cost(p.problem);
  ceres::Solver::Options so = solverOptions(options.max_iterations);
  so.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &p.problem, &summary);
  if (!summary.IsSolutionUsable() || summary.termination_type == ceres::NO_CONVERGENCE) {
    res.status = common::Status::failure(common::StatusCode::not_converged,
                                         "the model bundle adjustment failed: " + summary.message);
    return res;
  }
  Eigen::Matrix<double, 12, 1> delta;
  for (int k = 0; k < 6; ++k) delta(k) = p.po[k], delta(6 + k) = p.p1[k];
  {
    ModelTwoViewResult start;
    start.Ro = Ro0;
    start.to = to0;
    start.R = R0;
    start.t = t0;
    const ModelTwoViewResult moved = retractModel(start, delta);
    res.Ro = moved.Ro;
    res.to = moved.to;
    res.R = moved.R;
    res.t = moved.t;
  }
  res.final_cost = summary.final_cost;
  res.residuals = static_cast<int>(4 * n);
  const double range = options.min_range * res.t.norm();  // min_range is in units of the baseline
  const Eigen::Matrix3Xd b = res.pointsInView0(model);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d X1 = res.R.transpose() * (b.col(i) - res.t);
    if (!(obs.s0.col(i).dot(b.col(i)) > range) || !(obs.s1.col(i).dot(X1) > range)) {
      res.status = common::Status::failure(common::StatusCode::degenerate,
                                           "point " + std::to_string(i + 1) + " ends behind a camera or on its centre");
      return res;
    }
  }
  res.status = common::Status::success();
  if (!options.compute_covariance) return res;
  // The covariance at the solution: the Gauss-Newton information JᵀJ linearised there (δ = 0), inverted when
  // well conditioned.
  ModelProblem q;
  buildModel(q, obs, model, RigidLinearisation{res.Ro, res.to}, RigidLinearisation{res.R, res.t});
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = {q.po, q.p1};
  const Eigen::MatrixXd J = denseJacobian(q.problem, eo);
  const Eigen::Matrix<double, 12, 12> H = J.transpose() * J;
  res.covariance_ok = invertInformation(H, res.covariance);
  return res;
}

void ValleyOptions::validate() const {
  if (directions < 1 || directions > 5) throw std::invalid_argument("ValleyOptions::directions: must be in [1, 5]");
  if (!(step_sigmas > 0) || !std::isfinite(step_sigmas))
    throw std::invalid_argument("ValleyOptions::step_sigmas: must be finite and > 0");
  if (max_steps < 1) throw std::invalid_argument("ValleyOptions::max_steps: must be >= 1");
}

std::vector<PoseBound> profileValley(const BearingObservations& obs, const TwoViewBundleResult& result,
                                     double delta_cost, const ValleyOptions& options) {
  options.validate();
  const int directions = options.directions, max_steps = options.max_steps;
  const double step_sigmas = options.step_sigmas;
  std::vector<PoseBound> out;
  if (!result.ok() || !result.covariance_ok) return out;
  const Eigen::Index n = obs.s0.cols();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 5, 5>> eig(result.covariance);
  const PoseLinearisation L{result.R, result.d, result.d_basis};
  for (int k = 0; k < std::min(directions, 5); ++k) {
    const int col = 4 - k;
    const Eigen::Matrix<double, 5, 1> v = eig.eigenvectors().col(col);
    Eigen::Matrix<double, 5, 4> V;
    for (int j = 0, c = 0; j < 5; ++j)
      if (j != col) V.col(c++) = eig.eigenvectors().col(j);
    const double step = step_sigmas * std::sqrt(std::max(0.0, eig.eigenvalues()(col)));
    for (int sign : {-1, 1}) {
      double a[4] = {0, 0, 0, 0};
      std::vector<double> b(result.points.data(), result.points.data() + 3 * n);
      for (int s_i = 1; s_i <= max_steps; ++s_i) {
        const Eigen::Matrix<double, 5, 1> tv = sign * s_i * step * v;
        ceres::Problem problem;
        for (Eigen::Index i = 0; i < n; ++i) {
          const Eigen::Matrix2d W0 = obs.W0.empty() ? Eigen::Matrix2d::Identity() : obs.W0[static_cast<std::size_t>(i)];
          const Eigen::Matrix2d W1 = obs.W1.empty() ? Eigen::Matrix2d::Identity() : obs.W1[static_cast<std::size_t>(i)];
          double* bi = b.data() + 3 * i;
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<ViewZeroResidual, 2, 3>(new ViewZeroResidual(obs.s0.col(i), W0)), nullptr, bi);
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ViewOneProfileResidual, 2, 4, 3>(
                                       new ViewOneProfileResidual(obs.s1.col(i), W1, L, tv, V)),
                                   nullptr, a, bi);
        }
        const ceres::Solver::Options so = solverOptions(30);
        ceres::Solver::Summary summary;
        ceres::Solve(so, &problem, &summary);
        if (!summary.IsSolutionUsable()) break;
        PoseBound pb;
        const Eigen::Matrix<double, 5, 1> delta = tv + V * Eigen::Map<const Eigen::Matrix<double, 4, 1>>(a);
        retractPose(result, delta, pb.R, pb.d);
        pb.points = Eigen::Map<const Eigen::Matrix3Xd>(b.data(), 3, n);
        pb.cost_increase = summary.final_cost - result.final_cost;
        // A point slid behind a camera: at infinity in front instead, the cost at that scene.
        if (keepPointsInFront(obs, pb.R, pb.d, pb.points) > 0) {
          pb.cost_increase = sceneCost(obs, pb.R, pb.d, pb.points) - result.final_cost;
          std::copy(pb.points.data(), pb.points.data() + 3 * n, b.begin());
        }
        pb.direction = k;
        pb.sign = sign;
        out.push_back(pb);
        if (pb.cost_increase >= delta_cost) break;
      }
    }
  }
  return out;
}

namespace {

// lambda_min of Σ (s0 x R s1)(s0 x R s1)ᵀ, and (if d) its eigenvector, unsigned.
double eigenCost(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1, const Eigen::Matrix3d& R, Eigen::Vector3d* d) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < s0.cols(); ++i) {
    const Eigen::Vector3d a = s0.col(i).cross(R * s1.col(i));
    M.noalias() += a * a.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(M);
  if (d) *d = es.eigenvectors().col(0);
  return es.eigenvalues()(0);
}

}  // namespace

double epipolarEigenCost(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1, const Eigen::Matrix3d& R,
                         Eigen::Vector3d& d) {
  const double cost = eigenCost(s0, s1, R, &d);
  // The sign: more points in front of both views.
  int front = 0;
  for (Eigen::Index i = 0; i < s0.cols(); ++i) front += triangulateBearings(s0.col(i), s1.col(i), R, d).ok() ? 1 : -1;
  if (front < 0) d = -d;
  return cost;
}

namespace {

double angleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle() * 180.0 / EIGEN_PI;
}

// The k-th rotation of a fixed quasi-uniform set: Shoemake's map of a Kronecker sequence.
Eigen::Matrix3d quasiUniformRotation(int k) {
  const double a[3] = {0.41421356237309515, 0.7320508075688772, 0.2360679774997898};  // frac(sqrt 2, 3, 5)
  double u[3];
  for (int j = 0; j < 3; ++j) u[j] = std::fmod(0.5 + (k + 1) * a[j], 1.0);
  const double r1 = std::sqrt(1 - u[0]), r2 = std::sqrt(u[0]), t1 = 2 * EIGEN_PI * u[1], t2 = 2 * EIGEN_PI * u[2];
  return Eigen::Quaterniond(r2 * std::cos(t2), r1 * std::sin(t1), r1 * std::cos(t1), r2 * std::sin(t2))
      .normalized()
      .toRotationMatrix();
}

// A pattern search on the eigenvalue cost from R (steps of the rotation vector about the three axes,
// halved when none improves), down to 0.25 deg.
double polish(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1, Eigen::Matrix3d& R, double cost) {
  for (double step = 8.0 * EIGEN_PI / 180; step > 0.25 * EIGEN_PI / 180;) {
    bool better = false;
    for (int axis = 0; axis < 3; ++axis)
      for (double sign : {-1.0, 1.0}) {
        const Eigen::Matrix3d Rt = Eigen::AngleAxisd(sign * step, Eigen::Vector3d::Unit(axis)).toRotationMatrix() * R;
        const double c = eigenCost(s0, s1, Rt, nullptr);
        if (c < cost) cost = c, R = Rt, better = true;
      }
    if (!better) step *= 0.5;
  }
  return cost;
}

}  // namespace

void RotationSearchOptions::validate() const {
  if (samples < 1) throw std::invalid_argument("RotationSearchOptions::samples: must be >= 1");
  if (keep < 0) throw std::invalid_argument("RotationSearchOptions::keep: must be >= 0");
  if (!(separation_deg >= 0 && separation_deg <= 180))
    throw std::invalid_argument("RotationSearchOptions::separation_deg: must be in [0, 180]");
  if (!(competitive > 0)) throw std::invalid_argument("RotationSearchOptions::competitive: must be > 0");
}

void TwoViewBundleOptions::validate() const {
  if (max_iterations < 1) throw std::invalid_argument("TwoViewBundleOptions::max_iterations: must be >= 1");
  if (!(min_range >= 0)) throw std::invalid_argument("TwoViewBundleOptions::min_range: must be >= 0");
}

std::vector<RelativePose> rotationSearchStarts(const Eigen::Matrix3Xd& s0, const Eigen::Matrix3Xd& s1,
                                               const std::vector<Eigen::Matrix3d>& known,
                                               const RotationSearchOptions& options) {
  options.validate();
  const int samples = options.samples, keep = options.keep;
  const double separation_deg = options.separation_deg, competitive = options.competitive;
  std::vector<std::pair<double, Eigen::Matrix3d>> grid;
  grid.reserve(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k) {
    const Eigen::Matrix3d R = quasiUniformRotation(k);
    grid.emplace_back(eigenCost(s0, s1, R, nullptr), R);
  }
  std::sort(grid.begin(), grid.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  // Polish the best distinct grid rotations, then keep the best distinct results away from `known`.
  std::vector<std::pair<double, Eigen::Matrix3d>> polished;
  for (const auto& [cost, R0] : grid) {
    if (static_cast<int>(polished.size()) >= 4 * keep) break;
    bool near = false;
    for (const auto& p : polished) near = near || angleBetween(p.second, R0) < separation_deg;
    if (near) continue;
    Eigen::Matrix3d R = R0;
    polished.emplace_back(polish(s0, s1, R, cost), R);
  }
  std::sort(polished.begin(), polished.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  // Only basins that compete with the known starts: at most `competitive` x their best cost.
  double known_cost = std::numeric_limits<double>::infinity();
  for (const auto& K : known) known_cost = std::min(known_cost, eigenCost(s0, s1, K, nullptr));
  std::vector<RelativePose> out;
  for (const auto& [cost, R] : polished) {
    if (static_cast<int>(out.size()) >= keep || cost > competitive * known_cost) break;
    bool near = false;
    for (const auto& K : known) near = near || angleBetween(K, R) < separation_deg;
    for (const auto& o : out) near = near || angleBetween(o.R, R) < separation_deg;
    if (near) continue;
    RelativePose p;
    p.R = R;
    epipolarEigenCost(s0, s1, R, p.d);
    p.source = PoseSource::rotation_search;
    out.push_back(p);
  }
  return out;
}

}  // namespace uvs::geometry
