#pragma once
/// \file Calibration.h
/// Projective calibration of an arm seen by an uncalibrated stereo rig, in the
/// three steps of Ruf et al. (ISRR 1999, §5.1, eq. 26-29), with Ceres. Only
/// images and joint readings are used: no camera or arm calibration.
///
/// Data: for each joint j a trial motion that moves joint j alone through
/// equally spaced angles from a start configuration whose joints before j are
/// at zero (so that the operator seen is the operator at zero), with the
/// markers' pixels in both images at every position.
///
/// Steps:
///  0. the rig: F from every correspondence (normalised 8-point), P = [I|0],
///     P' = [[e']x F | e'], refined by the gold standard (refineRig), and the
///     markers triangulated at every position;
///     initial operators from the data alone: consecutive positions of a trial
///     are related by one homography exp(delta Ĥ_j) (equal spacing), fitted
///     to all its marker pairs and turned into Ĥ_j by eq. 15;
///  1. each joint alone, markers fixed at their first-position reconstruction (eq. 26);
///  2. all joints together, one marker reconstruction at zero fixed (eq. 27);
///  3. as 2 with the markers free too (eq. 28).
/// Residuals are pixel 2-vectors (s_u - m1/m3, s_v - m2/m3) in both images
/// (eq. 29). Each operator is Ĥ = A Ĵ A⁻¹ with A on a 10-dimensional manifold
/// (JointFrameManifold); each marker is a point of the unit sphere in R⁴.

#include <Eigen/Core>

#include "uvs/common/Status.h"

#include <string>
#include <vector>

#include "uvs/projective/ProjectiveKinematics.h"

namespace uvs::projective {

struct TrialMotion {
  int joint = 0;                       ///< 0-based
  Eigen::VectorXd q_start;             ///< configuration at the first position
  std::vector<double> angles;          ///< joint angle at each position (equally spaced)
  std::vector<Eigen::Matrix2Xd> left, right;  ///< per position, pixels of every marker (2 x m)
};

/// A configuration with several joints away from their trial sweeps, and its images.
struct Configuration {
  Eigen::VectorXd q;
  Eigen::Matrix2Xd left, right;  ///< pixels of every marker (2 x m)
};

struct CalibrationData {
  std::vector<TrialMotion> trials;  ///< one per joint
  /// Optional multi-joint configurations, used by steps 2 and 3 (the sweeps move one joint at a time and
  /// leave the combinations of joints poorly determined: a model that fits them may predict new
  /// configurations badly).
  std::vector<Configuration> configurations;
};

struct CalibrationOptions {
  int max_iterations = 100;           ///< per step
  double function_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// Gold-standard refinement of the rig: P = [I | 0] fixed, P' (12) and every
/// point (4, on the unit sphere) minimise the reprojection error in both
/// images, starting from the canonical pair of the 8-point F and its
/// triangulations, with the calibration's solver settings (max_iterations and the tolerances, as every step).
/// Returns the RMS reprojection error (pixels) after.
double refineRig(const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Matrix34& P, Matrix34& Pp,
                 const CalibrationOptions& options = {});

struct StepReport {
  std::string name;
  double initial_rms_px = 0, final_rms_px = 0;  ///< over every residual coordinate of the step
  std::vector<double> rms_px_per_axis;          ///< per trial (joint)
  int iterations = 0;
  double time_ms = 0;
  bool converged = false;
  std::string message;                          ///< Ceres' termination message
};

struct CalibrationResult {
  common::Status status{common::StatusCode::not_converged, "not computed"};  ///< ok, or which step failed and why
  bool ok() const { return status.ok(); }
  ProjectiveModel model;  ///< operators at zero, cameras, markers at zero
  double rig_rms_px = 0.0;  ///< reprojection RMS of the refined rig (step 0)
  std::vector<StepReport> steps;
  int residual_coordinates = 0;  ///< of steps 2-3
  int free_parameters = 0;       ///< of step 3 (manifold dimensions)
  double total_time_ms = 0;
};

/// Validates the data (one trial per joint, equal spacing, joints before j at
/// zero, the same marker count everywhere); \throws std::invalid_argument.
void validate(const CalibrationData& data);

/// Runs steps 0-3. Never reads ground truth (there is none in its inputs).
CalibrationResult calibrate(const CalibrationData& data, const CalibrationOptions& options = {});

/// RMS of the residual coordinates and per-trial RMS of a model on data (pixels).
double modelRms(const ProjectiveModel& model, const CalibrationData& data, std::vector<double>* per_trial = nullptr);

}  // namespace uvs::projective
