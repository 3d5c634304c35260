#pragma once
/// \file RobustCertificate.h
/// Certifying a plan against the uncertainty of the estimate it was planned on.
///
/// The executed motion tracks the planned *image* trajectory p̄(w), not the planned poses: if the truth is a
/// scene b_h and goal (R_h, d_h) other than the estimate, the camera that shows p̄(w) is at another pose. For
/// every hypothesis h (a scene the estimate's covariance allows, e.g. its sigma points) and every sampled w,
/// that pose is recovered by resection (Levenberg-Marquardt on the bearings of p̄(w) against b_h, from the
/// previous w's pose), and the constraints that depend on it are checked: the camera centre outside every
/// obstacle's safe sphere and every point inside the plan's view cone by min_depth (Planner.h's
/// viewConeMargin: the depth Z for the paper's cone), that margin taken per unit of the point's distance
/// (RobustMargin::depth). The image constraints are those of p̄(w) itself, which the nominal certificate
/// already holds.
///
/// Frames and units: c0 (the start camera) and the planning units of the problem.

#include <Eigen/Core>

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "uvs/common/Status.h"
#include "uvs/planning/Planner.h"

namespace uvs::planning {

/// A possible truth: the scene and the goal pose (c0Rc1, centre of the goal camera in c0).
struct SceneHypothesis {
  Eigen::Matrix3Xd points;
  Eigen::Matrix3d R_goal = Eigen::Matrix3d::Identity();
  Eigen::Vector3d d_goal = Eigen::Vector3d::Zero();
  std::string label;  ///< e.g. "rotation +3 sigma"
  /// The camera that lifts the planned pixels to bearings under this hypothesis (other intrinsics than the
  /// planner's); unset: the problem's.
  std::optional<camera::AnyCamera> camera;
  /// False when the data could not be fitted at this point of the uncertainty region: the scene is then the
  /// estimate's, kept in its place (a central difference over it becomes one-sided).
  bool fitted = true;
};

/// The smallest margins over the hypotheses, each with where it occurs: the clearance and the depth each name
/// their own hypothesis and w (0-based indices into the caller's list; none: no such minimum).
struct RobustMargin {
  double clearance = std::numeric_limits<double>::infinity();  ///< min of |c - o| - a (planning units)
  std::optional<int> obstacle;              ///< the obstacle of that minimum (none without obstacles)
  std::optional<int> clearance_hypothesis;  ///< the hypothesis of that minimum
  double clearance_w = 0.0;
  /// min of the points' depth (view-cone margin) minus min_depth per unit of their distance from the camera
  /// (for the paper's half-space and min_depth 0: Z/|X|, the cosine of the point's angle off the optical axis;
  /// its sign is the depth's), less the allowance for the gaps between the sampled w (the largest second
  /// difference of that point's value over the samples, over 8: an estimate of a smooth curve's dip between
  /// two samples, not a bound).
  /// Per unit distance since a far point's depth is about 1/parallax, far from linear in the scene's
  /// uncertainty, while its direction is.
  double depth = std::numeric_limits<double>::infinity();
  std::optional<int> point;
  std::optional<int> depth_hypothesis;
  double depth_w = 0.0;
  double depth_range = 1.0;  ///< the point's distance there (planning units): depth * depth_range is a length
  bool resected = true;           ///< false if a pose could not be recovered (that hypothesis counts as unsafe)
  std::optional<int> failed_hypothesis;  ///< the hypothesis whose resection failed, and where
  double failed_w = 0.0;
  /// Every obstacle clear by more than `min_clearance` (planning units) and every point in front, for every
  /// hypothesis. The clearance margin covers the gaps between the sampled hypotheses and w; the depth carries
  /// its own allowance for the gaps in w.
  bool safe(double min_clearance = 0.0) const { return resected && clearance > min_clearance && depth > 0.0; }
  /// Folds another margin into this one (the smaller of each).
  void merge(const RobustMargin& other);
};

/// The planned pixels of every point at `samples` values of w evenly spaced in [0, 1] (2 x n each); fails
/// (outside_domain) if a point is not projectable somewhere. \throws std::invalid_argument for samples < 2.
common::Result<std::vector<Eigen::Matrix2Xd>> plannedPixelsAt(const PlanningProblem& problem, const PolynomialPath& path,
                                                              int samples);

/// The margins of the motion that shows `pixels` (plannedPixelsAt) under one hypothesis, sample by sample,
/// the camera pose at each sample resected from the previous one's: clearance (samples x obstacles) and
/// depth (view-cone margin) minus min_depth (samples x points), and each point's distance from the camera
/// (samples x points, planning units). resected = false (and failed_w) when a resection fails.
struct HypothesisMargins {
  bool resected = true;
  double failed_w = 0.0;
  Eigen::MatrixXd clearance, depth, range;
  /// depth per unit of range (samples x points): the margin RobustMargin::depth is taken on.
  Eigen::MatrixXd depthPerDistance() const { return depth.cwiseQuotient(range); }
};
HypothesisMargins marginsUnderHypothesis(const PlanningProblem& problem, const std::vector<Eigen::Matrix2Xd>& pixels,
                                         const SceneHypothesis& hypothesis);
/// The smallest margins of one hypothesis' (numbered `hypothesis` in the result).
RobustMargin marginOf(const HypothesisMargins& margins, int hypothesis);

/// \param problem the planning problem the path was planned on (camera, constraints, units)
/// \param path the planned path, whose image trajectory p̄(w) the robot will track
/// \param hypotheses the possible truths (each with its scene, goal and, optionally, camera)
/// \param samples the number of w samples in [0, 1] (>= 2); 51 moves the camera of the default scene by about
/// 1 cm between samples, which the clearance margin the caller asks for covers.
RobustMargin certifyUnderHypotheses(const PlanningProblem& problem, const PolynomialPath& path,
                                    const std::vector<SceneHypothesis>& hypotheses, int samples = 51);

/// A camera pose in the first camera's frame c0: orientation R = c0Rc and centre c (planning units).
struct CameraPose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
};

struct ResectionOptions {
  int max_iterations = 200;  ///< Levenberg-Marquardt iterations at most, >= 1
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// The camera pose whose view of `points` best matches the unit bearings (3 x n, same order) in tangent-plane
/// least squares, by Levenberg-Marquardt from `start` (on the full Hessian, by differences of the gradient,
/// once Gauss-Newton converges slowly: large residuals). Fails (not_converged) if it diverges or has not
/// converged (the error left, the last step s times q/(1-q) at the rate q of the last two, above 1e-5 rad or
/// planning units) after options.max_iterations; fails
/// (degenerate) when a point lies on the camera centre.
common::Result<CameraPose> resectFromBearings(const Eigen::Matrix3Xd& points, const Eigen::Matrix3Xd& bearings,
                                              const CameraPose& start, const ResectionOptions& options = {});

}  // namespace uvs::planning
