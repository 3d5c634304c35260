#pragma once
/// \file Homography.h
/// Homography-based visual servoing of Vargas and Malis (CDC-ECC 2005):
/// estimation, the analytical decomposition (Malis-Vargas, INRIA RR-6303),
/// the relations between its two visible solutions (eq. 9-11), the mean
/// rotation (eq. 13-15), the task e = (t_m, r_m) and its interaction
/// matrix blocks (eq. 19-23).
///
/// ## Conventions (as in the paper, and as OpenCV's decomposeHomographyMat)
/// The reference camera frame F* is the absolute frame; the plane is
/// n*ᵀ X* = d* with d* = 1. A point X* of F* is seen in the current frame
/// F at X = R X* + t, so (R, t) is cMc* (ViSP's name) and the normalised
/// image points satisfy m ∝ H m* with H = R + t n*ᵀ. A solution is the triple
/// (R, t, n) with n = n* in F*.
///
/// Velocity: the paper's input (v, w) obeys dt/dt = v - [t]x w, which is
/// minus the camera twist (v_c, w_c) in the camera frame (ViSP's
/// convention). Its law v = -lambda e (eq. 16) is therefore the camera twist
/// (v_c, w_c) = +lambda e; `cameraTwist()` returns that, and the tests prove
/// it by closed loops that converge.

#include <Eigen/Core>

#include "uvs/common/Status.h"
#include "uvs/common/Types.h"

#include <optional>
#include <string>
#include <vector>

namespace uvs::homography {

using Matrix3d = Eigen::Matrix3d;
using Vector3d = Eigen::Vector3d;
using Matrix2Xd = Eigen::Matrix2Xd;

struct Solution {
  Matrix3d R = Matrix3d::Identity();
  Vector3d t = Vector3d::Zero();
  Vector3d n = Vector3d::Zero();  ///< unit normal in F* (zero for a pure rotation)
};

/// Why an input is degenerate, or empty when it is not: fewer than 4 points,
/// non-finite values, three or more (nearly) collinear points.
std::string degeneracy(const Matrix2Xd& m_star, const Matrix2Xd& m);

/// Normalised DLT (Hartley scaling; the 9x9 normal equations of the 2n x 9
/// system, accumulated without allocation, and their smallest eigenvector):
/// H with m ∝ H m*. A failed result says why: invalid_input (fewer than 4 pairs, sizes that disagree) or
/// degenerate (the points do not determine H).
common::Result<Matrix3d> estimateHomography(const Matrix2Xd& m_star, const Matrix2Xd& m);

/// Robust estimation for data with outliers: the largest consensus of one homography within `threshold`
/// (transfer error, normalised units), then the DLT above on it. With at most 10 points, an exhaustive
/// locally optimised RANSAC: every four-point model, its consensus at twice the threshold (a minimal model
/// extrapolates its noise), then the DLT on that consensus and its consensus at the threshold, refined once;
/// the largest kept, of equal sizes the one with the smaller squared error of its own fit. It is
/// deterministic; OpenCV's RANSAC, whose adaptive sampler stops early on so few points, can return a
/// four-point fit. With more points, OpenCV's RANSAC (findHomography). A consensus of fewer than 5 is
/// refused (degenerate): four points fit any homography. `inliers` (optional) receives the mask.
common::Result<Matrix3d> estimateHomographyRobust(const Matrix2Xd& m_star, const Matrix2Xd& m, double threshold,
                                                  std::vector<bool>* inliers = nullptr);

/// H divided by its middle singular value, with the sign that makes det > 0:
/// the scale of R + t nᵀ (its middle singular value is 1; det = 1 + nᵀRᵀt > 0).
Matrix3d normalise(const Matrix3d& H);

/// Analytical decomposition of a normalised H (RR-6303): the four solutions
/// (R_a, ±t_a, ±n_a), (R_b, ±t_b, ±n_b), or a single pure rotation when
/// |HᵀH - I| < pure_rotation_tol. Square roots of minors are clamped at 0
/// (noise can make them slightly negative), and when every diagonal entry of
/// HᵀH - I vanishes while the matrix does not, the decomposition is done on
/// QᵀHQ for a fixed rotation Q and rotated back. An H that is not normalised (normalise) can give non-finite
/// solutions: they are left out (an empty list for an H that has none).
std::vector<Solution> decompose(const Matrix3d& H_normalised, double pure_rotation_tol = 1e-12);

/// The visibility constraint: n ᵀ m*_j > 0 and (R n)ᵀ m_j > 0 for every point.
bool isVisible(const Solution& s, const Matrix2Xd& m_star, const Matrix2Xd& m);
std::vector<Solution> visibleSolutions(const std::vector<Solution>& all, const Matrix2Xd& m_star, const Matrix2Xd& m);

/// rho = |2 n + Rᵀt| and nu = 2 (1 + nᵀRᵀt) of a solution (eq. after 11).
double rho(const Solution& s);
double nu(const Solution& s);
/// The other visible solution predicted by relations (9)-(11) from one (t != 0).
Solution otherSolution(const Solution& a);

/// Gibbs vector r = tan(theta/2) u (eq. 3) and back; undefined at theta = pi.
Vector3d gibbs(const Matrix3d& R);
Matrix3d fromGibbs(const Vector3d& r);

/// R_a (R_aᵀ R_b)^alpha, the geodesic from R_a (alpha = 0) to R_b (alpha = 1);
/// alpha = 1/2 is the Riemannian mean of eq. 13.
Matrix3d geodesic(const Matrix3d& Ra, const Matrix3d& Rb, double alpha);
/// The mean rotation in closed form from the true solution alone (eq. 14-15), as a Gibbs vector.
Vector3d meanRotationClosedForm(const Solution& a);

/// The task of eq. 12-13, weighted as in eq. 31: t_m = (alpha_a t_a + alpha_b t_b)/2,
/// R_m = R_a (R_aᵀR_b)^(alpha_b/2), e = (t_m, r_m). alpha_a + alpha_b = 2.
common::Vector6d task(const Solution& a, const Solution& b, double alpha_b = 1.0);

/// Interaction blocks of the unweighted mean task, d e / dt = L (v, w) with the
/// paper's (v, w) (minus the camera twist): L11 (eq. 19-20), L12 = -[e_t]x
/// (eq. 21), L22 (eq. 23). `a` is the true solution.
Matrix3d L11(const Solution& a);
Matrix3d L12(const common::Vector6d& e);
Matrix3d L22(const common::Vector6d& e);
/// Eigenvalues lambda_1..3 of the symmetric part of L11 (section IV), in closed form.
Vector3d S11EigenvaluesClosedForm(const Solution& a);

/// The camera twist (camera frame, ViSP's convention) of the law v = -lambda e: +lambda e.
inline common::Vector6d cameraTwist(const common::Vector6d& e, double lambda) { return lambda * e; }

}  // namespace uvs::homography
