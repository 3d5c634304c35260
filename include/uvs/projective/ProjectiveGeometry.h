#pragma once
/// \file ProjectiveGeometry.h
/// Projective geometry for the uncalibrated stereo rig of Ruf, Martin,
/// Lamiroy and Horaud (ISRR 1999): the fundamental matrix, the canonical
/// projection matrices, projective triangulation, 4x4 space homographies,
/// and projective rotations (eq. 13-15).
///
/// Conventions: pixels x (left) and x' (right) of the same point satisfy
/// x'ᵀ F x = 0. Projective points are homogeneous 4-vectors M, defined up to
/// scale; the left camera is P = [I | 0], the right one P' = [[e']x F | e']
/// with e' the left null vector of F (Fᵀ e' = 0), Hartley-Zisserman Result 9.14.

#include <Eigen/Core>

#include "uvs/common/Status.h"

#include <optional>
#include <string>

namespace uvs::projective {

using Matrix34 = Eigen::Matrix<double, 3, 4>;
using Matrix4d = Eigen::Matrix4d;
using Vector4d = Eigen::Vector4d;

/// Normalised 8-point fundamental matrix from n >= 8 correspondences (2 x n
/// pixels), rank 2 enforced. A failed result says why: invalid_input (fewer than 8) or degenerate.
common::Result<Eigen::Matrix3d> fundamentalMatrix(const Eigen::Matrix2Xd& x, const Eigen::Matrix2Xd& xp);

/// The canonical pair P = [I | 0], P' = [[e']x F | e'] of a rank-2 F.
void canonicalCameras(const Eigen::Matrix3d& F, Matrix34& P, Matrix34& Pp);

/// Pixel of a projective point through a camera; false if it projects to infinity.
bool projectPoint(const Matrix34& P, const Vector4d& M, Eigen::Vector2d& x, Eigen::Matrix<double, 2, 4>* d_x_d_M = nullptr);

/// Projective triangulation: the linear DLT on Hartley-normalised pixels,
/// then a Gauss-Newton refinement of the reprojection error in both images.
/// Returns M with unit norm.
Vector4d triangulate(const Matrix34& P, const Matrix34& Pp, const Eigen::Vector2d& x, const Eigen::Vector2d& xp);

/// 4x4 space homography H with A_p ∝ H B_p from n >= 5 pairs (columns,
/// homogeneous), by the SVD null vector of the stacked equations
/// A_i (H B)_j - A_j (H B)_i = 0 after whitening both sets. nullopt if degenerate.
std::optional<Matrix4d> spaceHomography(const Eigen::Matrix4Xd& A, const Eigen::Matrix4Xd& B);
/// The exact form from exactly five pairs in general position:
/// lambda = (A⁻¹A5) ./ (B⁻¹B5), H = A diag(lambda) B⁻¹ with A = [A1..A4], B = [B1..B4].
std::optional<Matrix4d> spaceHomographyFivePoint(const Eigen::Matrix<double, 4, 5>& A, const Eigen::Matrix<double, 4, 5>& B);

/// exp(theta Ĥ) = I + sin(theta) Ĥ + (1 - cos(theta)) Ĥ² for a projective rotation operator (Ĥ³ = -Ĥ), eq. 13.
Matrix4d expRotation(const Matrix4d& Hhat, double theta);

/// The Jordan generator Ĵ = [[0, -1, 0, 0], [1, 0, 0, 0], 0, 0] (eq. 14).
const Matrix4d& jordanGenerator();
/// Ĥ = A Ĵ A⁻¹, the 10-parameter operator family (eq. 14).
Matrix4d operatorFromFrame(const Matrix4d& A);

/// Recovery of (theta, Ĥ) from a measured group element known up to scale
/// (eq. 15): H is normalised by |det H|^(1/4) and the sign that makes its
/// trace >= 2 cos(theta) consistent, cos(theta) = (tr H - 2)/2,
/// Ĥ = (H - H⁻¹)/(2 sin theta), then projected onto the operators
/// A Ĵ A⁻¹ through the eigenvectors. `theta_sign` (+1 or -1) is the sign of
/// the recorded joint motion. nullopt near theta = 0 or pi (ill-conditioned).
struct RotationEstimate {
  double theta;
  Matrix4d Hhat;
  Matrix4d frame;  ///< A with Ĥ = A Ĵ A⁻¹
};
/// A failed result (degenerate) says why: a singular H, a motion too close to 0 or pi, no valid frame.
common::Result<RotationEstimate> logRotation(const Matrix4d& H, double theta_sign);

}  // namespace uvs::projective
