#pragma once
/// \file Planner.h
/// Constrained path planning for unified-model cameras (Shen, Chesi, Hung,
/// CCA 2010, eq. 18-30): polynomial paths that keep the points in front of
/// the camera and inside its (unified) image, outside a catadioptric dead
/// zone, and the camera centre away from spherical obstacles, found by
/// maximising the smallest margin G(Q) = min_k g_k (eq. 29-30).
///
/// All geometry is in the initial camera frame c0, in "planning units"
/// (metres when the object size is known, units of |d| = 1 otherwise).
///
/// ## Margins (each positive when satisfied), normalised to be comparable
/// | kind | raw margin | unit |
/// |---|---|---|
/// | depth | c_i(w) - min_depth: the view-cone margin (viewConeMargin; Z_i(w) for the paper's cone, π/2) | length_scale |
/// | image | distance of p̄_i(w) (eq. 31, with the noise terms of eq. 12) to the border of the image shrunk by image_margin_px | pixel_scale |
/// | dead_zone | \|p̄_i(w) - centre\| - radius (eq. 21, as a distance) | pixel_scale |
/// | obstacle | \|d(w) - o_j\| - a_j (eq. 24) | length_scale |
/// | separation | \|p̄_i(w) - p̄_j(w)\| - ρ_i(w) - ρ_j(w) - min_separation_px, every pair i < j | separation_scale_px |
/// G(Q) is the smallest normalised margin over points, constraints and w.
///
/// ## Separation (not in the paper)
/// The paper's points have no size; a detector's features do, and two blobs whose images touch become one
/// (vpDot2 then tracks their union). With min_separation_px > 0 every pair of feature images keeps a gap of
/// at least that many pixels between their discs along the whole path: ρ_i(w) = r_i px / (Z_i + ξ |X_i|) is
/// the image radius of feature i, a disc of radius r_i (feature_radius, planning units) at the magnification
/// of the unified model at its depth (exact on the optical axis; off the axis the radius is scaled by the
/// ratio of that magnification to the start's, which is how r_i is usually obtained: from the blob's measured
/// radius in the start image, TwoViewPlanConstraints::feature_radius_px). Its own normalisation
/// (separation_scale_px) keeps a comfortable pair from driving the max-min.
///
/// The pixel paths are not polynomial, so separation has no exact minima; it is certified by a bound between
/// the certification grid's samples instead. On each interval [w_k, w_k+1] of width h the pair's difference
/// r(w) = p̄_i - p̄_j differs from its chord by at most h² max|r''| / 8; the chord's distance to the origin
/// is exact (a crossing between two samples shows as a chord through 0), |r''| h² is taken as twice the
/// largest second difference of r around the interval (extrapolated at the two ends of the path), and the
/// radii sum by the larger end plus their change plus their own interpolation error. The certified
/// separation is the chord distance minus these terms, minimised over intervals and pairs. An independent
/// check (numpy, 72 000 random pairs of unified-camera paths, dense minima of 2e5 samples) found the bound
/// without the radii's interpolation term and the end extrapolation exceeding the truth by at most 0.003 px
/// (deep overlaps, and end intervals on coarse grids); both terms are here for that. At 500 samples it is
/// typically 0.035 px below the dense minimum; loose only where the camera passes within a few centimetres
/// of a point (the depth margin's business). No bound from samples sees motion on the scale of two samples,
/// which these polynomial paths do not have.
///
/// ## Method
/// The max-min problem is solved in its smooth epigraph form, maximise
/// s - regularisation ||Q||² subject to g_k(w_j, Q) >= s, s <= margin_target,
/// on a grid of w_j, with analytic gradients
/// (NLopt SLSQP by default, MMA or derivative-free COBYLA on request, and
/// MMA as fallback when SLSQP fails), from the straight path and from
/// deterministic side-stepping starts, raising the degrees (sigma, tau)
/// from low to high until the certified G is positive. A plan is
/// certified on a grid `certify_factor` times finer than the optimiser's,
/// plus the exact minima of the polynomial margins (depth as a ratio of
/// polynomials, obstacle distance) from the real roots of their
/// derivatives: the reported margins are the certified ones.

#include <Eigen/Core>

#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "uvs/camera/UnifiedCamera.h"
#include "uvs/planning/PolynomialPath.h"

namespace uvs::planning {

/// The paper's view cone: the half-space in front of the image plane.
inline constexpr double kFrontCone = 1.57079632679489661923;

/// The view-cone margin of a camera-frame point X: its signed distance (planning units) from the surface of
/// the cone of half-angle a = `half_angle` about the optical axis (+Z), positive inside: |X| sin(a − θ) for θ
/// its angle from the axis (sin(a) Z − cos(a) |(X, Y)|), and |X| (the apex's distance) within a − π/2 of the
/// axis; exactly Z for a = kFrontCone. Continuous with its gradient (its second derivative jumps where the two
/// forms meet) except on the axis behind the camera, where it has a kink (for a = π, at margin 0: the
/// back ray the model cannot project); optional gradient d/dX. A wider cone's depth rows are certified by the
/// samples' second differences (an estimate of the dip between samples, not the exact minimum Z has).
double viewConeMargin(const Eigen::Vector3d& X, double half_angle, Eigen::RowVector3d* d_dX = nullptr);

/// The view cone a planner uses for `camera`: its projectable cone (maxIncidence) where that is wider than
/// the paper's half-space, else the half-space (the image constraint bounds a narrower camera's view).
double viewConeOf(const camera::CentralCamera& camera);

struct Obstacle {
  Eigen::Vector3d centre;  ///< in c0, planning units
  double radius;           ///< the safe distance a of eq. 24 (sphere radius plus clearance)
};

struct DeadZone {
  Eigen::Vector2d centre_px;
  double radius_px;
};

struct PlanningProblem {
  /// A problem of the planner's camera (any central model; its estimated intrinsics, image size), with no
  /// points, goal or constraints yet.
  explicit PlanningProblem(camera::AnyCamera planner_camera) : camera(std::move(planner_camera)) {}
  camera::AnyCamera camera;
  Eigen::Matrix3Xd points;  ///< reconstructed b_i in c0
  Eigen::Matrix3d R_goal = Eigen::Matrix3d::Identity();
  Eigen::Vector3d d_goal = Eigen::Vector3d::Zero();
  std::vector<Obstacle> obstacles;
  std::optional<DeadZone> dead_zone;
  bool image_constraint = true;
  double image_margin_px = 0.0;
  double min_depth = 0.0;
  /// The half-angle (rad) of the cone about the optical axis every point stays inside, by min_depth (the depth
  /// rows): π/2 is the paper's "in front of the image plane" (Z > min_depth); a camera that sees beyond 90 deg
  /// (a wide fisheye, a catadioptric camera) gets its model's projectable cone, viewConeOf (the two-view
  /// planner sets that). In [π/2, π].
  double view_cone = kFrontCone;
  /// Noise terms of eq. 13 (pixels, 2 x n): model image minus measured image
  /// at the start and at the goal. The planned image is p̄(w) - (1-w) eps_start - w eps_goal.
  Eigen::Matrix2Xd eps_start, eps_goal;
  /// The same on the virtual plane (perspective pixels K̃ m), for the planned virtual-plane image.
  Eigen::Matrix2Xd eps_virtual_start, eps_virtual_goal;
  double length_scale = 1.0;  ///< depth and obstacle margins are divided by this
  double pixel_scale = 300.0; ///< image and dead-zone margins are divided by this
  /// The gap every pair of feature images keeps between their discs (px; 0: no separation constraint).
  double min_separation_px = 0.0;
  /// Per pair, a smaller gap than min_separation_px (n x n, read at (i, j) with i < j; empty: none): a pair
  /// the measured images show closer, yet told apart (TwoViewPlanConstraints::separation_from_images).
  Eigen::MatrixXd pair_separation_px;
  /// The gap pair (i, j), i < j, keeps.
  double separationRequired(Eigen::Index i, Eigen::Index j) const {
    return pair_separation_px.size() > 0 ? std::min(min_separation_px, pair_separation_px(i, j)) : min_separation_px;
  }
  /// Each feature's radius r_i (planning units, >= 0; empty: every feature is a point, ρ = 0).
  Eigen::VectorXd feature_radius;
  double separation_scale_px = 10.0;  ///< separation margins are divided by this
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// The NLopt algorithm of the max-min: SLSQP and MMA on the smooth epigraph form (gradients), COBYLA
/// derivative-free.
enum class PlannerAlgorithm { slsqp, mma, cobyla };
const char* toString(PlannerAlgorithm algorithm);

struct PlannerOptions {
  int sigma = 2, tau = 2;          ///< first degrees tried (>= 1)
  int max_sigma = 5, max_tau = 5;  ///< degrees are raised together up to these
  int samples = 24;                ///< interior grid points of w seen by the optimiser
  int certify_factor = 20;         ///< certification grid is this many times finer (>= 10)
  PlannerAlgorithm algorithm = PlannerAlgorithm::slsqp;
  int max_evaluations = 400;       ///< per start
  double xtol_rel = 1e-7;
  int starts = 5;                  ///< straight path plus up to 4 side-stepping starts
  bool feasibility_only = false;   ///< stop as soon as every margin is positive
  double max_time_s = 10.0;        ///< overall budget
  /// Margins count only up to this normalised level: the optimiser maximises
  /// min(G(Q), margin_target). The pure max-min of eq. 30 (margin_target =
  /// infinity) rewards moving the camera ever farther from the obstacles and
  /// the points, since those margins grow without bound; saturating them
  /// asks for a comfortable clearance and no more.
  double margin_target = 0.15;
  /// Weight of the least-detour term ||U||² + ||V / length_scale||² subtracted
  /// from the objective (0: the paper's pure max-min).
  double regularisation = 1e-3;
  /// \throws std::invalid_argument naming the field.
  void validate() const;
};

/// Smallest certified margin of one kind.
struct Margin {
  std::string kind;          ///< depth | image | dead_zone | obstacle | separation
  double raw = 0.0;          ///< in its own unit (planning length or pixels)
  double normalised = 0.0;   ///< raw / scale
  double w = 0.0;            ///< where it occurs
  int index = -1;            ///< point or obstacle (0-based; every published margin has one)
  std::optional<int> other;  ///< separation: the pair's second point (0-based); none for the other kinds
  /// "separation of points 3 and 7", "obstacle 1", "image of point 2" (1-based).
  std::string subject() const;
};

struct Certificate {
  std::vector<Margin> margins;  ///< one per active kind
  double G = 0.0;               ///< min normalised margin
  int samples = 0;              ///< grid size used
  bool feasible() const { return G > 0.0; }
  /// The kind with the smallest margin.
  const Margin& worst() const;
};

struct DegreeAttempt {
  int sigma, tau;
  double G;  ///< certified
  int evaluations;
};

struct PlanResult {
  PolynomialPath path{1, 1, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
  Certificate certificate;
  bool feasible = false;
  double G_optimiser = 0.0;  ///< s at the optimum (on the optimiser grid)
  std::string algorithm;     ///< the algorithm that produced the plan
  std::string status;        ///< NLopt's result of the kept run
  int evaluations = 0;       ///< constraint evaluations, all starts and degrees
  double time_ms = 0.0;
  std::vector<DegreeAttempt> attempts;
};

/// Normalised margins g_k(w_j, Q) on a grid (rows: for each w, for each point
/// depth, 4 image sides, dead zone; then for each obstacle; then, with
/// separation, for each interval between consecutive w and each pair, the
/// distance of the chord of their pixel difference to the origin), with their
/// gradients with respect to Q if G is non-null: what the optimiser sees.
void marginsOnGrid(const PlanningProblem& problem, const PolynomialPath& path, const std::vector<double>& grid,
                   Eigen::VectorXd& g, Eigen::MatrixXd* G);

/// Margins of a path on a uniform grid of `samples` + 1 points of [0, 1]
/// plus the exact minima of the polynomial margins.
Certificate certify(const PlanningProblem& problem, const PolynomialPath& path, int samples);

/// Plans: see the file comment. Never throws for an infeasible problem: the
/// result then has feasible = false and the certificate names the worst margin.
/// When a separation margin is what stops it, the optimiser's grid is refined once (twice `samples`, the
/// certificate's grid with it) and the better of the two results is kept (the attempts of both listed).
/// \throws std::invalid_argument for invalid problems or options.
PlanResult plan(const PlanningProblem& problem, const PlannerOptions& options = {});

/// Each pair's gap between its discs (px, n x n, upper triangle i < j) in the start and in the goal image,
/// the smaller of the two (they are the path's ends, which no path changes); +inf where a feature does not
/// project.
Eigen::MatrixXd separationAtEnds(const PlanningProblem& problem);

/// The separation's image radius of a disc of radius r at X (camera frame): r camera.imageScale(X) (for the
/// unified model r f̄ / (Z + ξ |X|), f̄ the mean focal length); 0 outside the projectable domain.
/// featureRadiusFromImage is its inverse in r (0 there too).
double featureImageRadius(const camera::CentralCamera& camera, double r, const Eigen::Vector3d& X);
double featureRadiusFromImage(const camera::CentralCamera& camera, double radius_px, const Eigen::Vector3d& X);

/// The planned unified pixel of point i at w (eq. 31 with the rotation
/// normalised, i.e. the xi-term carrying |phi|², and the noise terms of eq. 12).
/// False if the point is not projectable there.
bool plannedPixel(const PlanningProblem& problem, const PolynomialPath& path, int i, double w, Eigen::Vector2d& p);
/// The planned virtual-plane pixel K̃ (X/Z) of point i at w, with the noise
/// terms carried to the virtual plane. False if the point is not in front.
bool plannedVirtualPixel(const PlanningProblem& problem, const PolynomialPath& path, int i, double w,
                         Eigen::Vector2d& p);

}  // namespace uvs::planning
