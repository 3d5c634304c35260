#pragma once
/// \file PolynomialPath.h
/// Polynomial camera paths of Shen, Chesi and Hung (CCA 2010, eq. 14-17).
///
/// Frames: everything is expressed in the initial camera frame c0 (the
/// paper's "world"). Along the abscissa w in [0, 1] the camera has centre
/// d(w) and orientation R(w) (c0Rc(w), columns = camera axes in c0), so a
/// scene point b (in c0) is seen at X(w) = R(w)ᵀ (b - d(w)) in the camera frame.
///
/// Parametrisation (ascending powers):
///   phi(w) = e4 + sum_{k=1}^{sigma-1} U_k w^k + (phi* - e4 - sum_k U_k) w^sigma,
///   d(w)   =      sum_{k=1}^{tau-1}   V_k w^k + (d    -      sum_k V_k) w^tau,
/// so that phi(0) = e4 = (0, 0, 0, 1), phi(1) = phi*, d(0) = 0, d(1) = d for
/// every U (4 x (sigma-1)) and V (3 x (tau-1)): U_k and V_k are the
/// coefficients of w^k, which equals the seed's eq. 17 with its columns
/// reversed. U = V = 0 is the straight path (linear interpolation).
///
/// Quaternions are (vector, scalar) = (phi1, phi2, phi3, phi4). phi(w) is
/// not unit: the rotation is R(w) = Lambda(phi)/|phi|², with the homogeneous form
///   Lambda(phi) = (phi4² - |phi_v|²) I + 2 phi_v phi_vᵀ + 2 phi4 [phi_v]x = |phi|² R(phi/|phi|).

#include <Eigen/Core>

#include "uvs/planning/Polynomial.h"

namespace uvs::planning {

using Vector4d = Eigen::Vector4d;
using Matrix3d = Eigen::Matrix3d;
using Vector3d = Eigen::Vector3d;

/// Lambda(phi), the homogeneous quadratic rotation form.
Matrix3d lambda(const Vector4d& phi);
/// Unit quaternion (vector, scalar) with scalar >= 0 of a rotation matrix (theta in [0, pi], eq. 14).
Vector4d quaternionFromRotation(const Matrix3d& R);

class PolynomialPath {
 public:
  /// Straight path of degrees (sigma, tau) >= 1 from the identity at the origin to (R_goal, d_goal).
  PolynomialPath(int sigma, int tau, const Matrix3d& R_goal, const Vector3d& d_goal);

  int sigma() const { return sigma_; }
  int tau() const { return tau_; }
  /// Number of free parameters 4(sigma - 1) + 3(tau - 1); Q = (U_1..U_{sigma-1}, V_1..V_{tau-1}).
  int parameterCount() const { return 4 * (sigma_ - 1) + 3 * (tau_ - 1); }
  const Eigen::VectorXd& parameters() const { return Q_; }
  void setParameters(const Eigen::VectorXd& Q);
  /// The same path in degrees (sigma', tau') >= (sigma, tau) (exact: lower
  /// degrees are a special case of higher ones).
  PolynomialPath elevated(int sigma, int tau) const;

  const Vector4d& phiGoal() const { return phi_goal_; }
  const Vector3d& dGoal() const { return d_goal_; }

  Vector4d phi(double w) const;
  Vector3d d(double w) const;
  /// R(w) = Lambda(phi)/|phi|² (orientation of the camera in c0).
  Matrix3d R(double w) const;
  /// Coefficients (ascending) of phi_r(w), r = 0..3, and d_r(w), r = 0..2.
  poly::Poly phiPolynomial(int r) const;
  poly::Poly dPolynomial(int r) const;

  /// Quantities of the path at one w, shared by every point (see pointInCamera).
  struct Frame {
    double w = 0.0;
    Vector4d phi;
    double phi_norm2 = 1.0;
    Matrix3d Lambda;
    Vector3d d;
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1> cu, cv;  ///< w^k - w^sigma, w^k - w^tau
  };
  void frame(double w, Frame& f) const;
  /// pointInCamera with the per-w work already done in `f`.
  bool pointInCamera(const Frame& f, const Vector3d& b, Vector3d& X, Eigen::Ref<Eigen::MatrixXd>* d_X_d_Q) const;

  /// Point b (in c0) in the camera frame at w, with optional Jacobian with
  /// respect to Q (3 x parameterCount()). Returns false if |phi(w)|² is ~ 0.
  bool pointInCamera(const Vector3d& b, double w, Vector3d& X, Eigen::Ref<Eigen::MatrixXd>* d_X_d_Q = nullptr) const;
  /// d(w) with its Jacobian with respect to Q (3 x parameterCount(); zero in the U block).
  Vector3d centre(double w, Eigen::Ref<Eigen::MatrixXd>* d_d_d_Q) const;

  /// Depth Z(w) = n(w)/q(w) of a point as a ratio of polynomials: n = e3ᵀ Lambda(phi)ᵀ (b - d)
  /// (degree 2 sigma + tau; the seed's eq. 22-23 with the sign of eq. 23 corrected) and q = |phi|²
  /// (degree 2 sigma).
  void depthPolynomials(const Vector3d& b, poly::Poly& numerator, poly::Poly& denominator) const;
  /// |d(w) - o|², degree 2 tau (the seed's eq. 25, squared).
  poly::Poly distanceSquaredPolynomial(const Vector3d& o) const;

 private:
  int sigma_, tau_;
  Vector4d phi_goal_;
  Vector3d d_goal_;
  Eigen::VectorXd Q_;
};

}  // namespace uvs::planning
