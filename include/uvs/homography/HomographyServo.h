#pragma once
/// \file HomographyServo.h
/// The controller of Vargas and Malis (CDC-ECC 2005): the mean of the two
/// visible homography decompositions, detection of the false one by
/// visibility, and the smooth switch of eq. 31 to the true one. Also the
/// classical baseline that is told the true normal ("oracle"), and a
/// vpBasicFeature so that the task can run in a vpServo.
///
/// Detection under noise (VisibilityEvidence.h): each candidate's visibility margin is normalised by what
/// the pixel noise can produce, and a sequential test (Page's CUSUM) per candidate decides only when the
/// violations are persistently beyond noise; until then the mean law runs. A decision that later evidence
/// contradicts (the candidate believed true then fails the same test, more strongly than the other) is
/// revised: the weights continue from where they were (no jump in the task) and move to the other
/// candidate. The noise is `detection.sigma` per normalised coordinate when given, else estimated from
/// the homography's transfer residuals pooled over the iterations, each whitened by its covariance
/// I + A Aᵀ (VisibilityEvidence.h; 2n - 8 degrees of freedom each; with 4 points there is nothing to
/// estimate from, and the test decides as the paper's rule does; so it does when
/// the estimate is below 1e-9, rounding rather than noise).
///
/// First iteration: of the two pairs (R_a, ±t_a, ±n_a), (R_b, ±t_b, ±n_b) each gives the sign with n
/// facing the reference points (the larger sum of nᵀ m̂*_j); the two are then labelled by continuity.
/// Near the goal t -> 0, the two solutions meet and their normals become noise (their information grows
/// as |t|²), so continuity alone can swap the labels there. The true normal is constant (the plane does
/// not move in F*), so once a decision is in force the candidate believed true is the solution (of the four,
/// either sign) whose normal is nearest the |t|²-weighted mean of the normals its label had so far, and the
/// other is the member of the other pair nearest by continuity.

#include <visp3/visual_features/vpBasicFeature.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "uvs/common/Status.h"
#include "uvs/homography/Homography.h"
#include "uvs/homography/VisibilityEvidence.h"

namespace uvs::homography {

enum class Mode { mean, switching, oracle };
Mode modeFromString(const std::string& name);  ///< "mean", "switching", "oracle"; throws std::invalid_argument
const char* toString(Mode mode);

struct HomographyServoOptions {
  Mode mode = Mode::switching;
  double lambda = 1.0;     ///< gain of eq. 16
  double lambda_f = 0.25;  ///< switching rate of eq. 31 (per iteration)
  Vector3d normal_prior = Vector3d::UnitZ();  ///< oracle mode: the plane normal in F*
  /// The false solution's detection: the CUSUM's threshold, drift and revision (FalseSolutionDetectorOptions),
  /// and the noise it assumes.
  struct Detection : FalseSolutionDetectorOptions {
    /// Pixel noise per normalised coordinate (px / focal, >= 0); unset: estimated from the homography's residual.
    std::optional<double> sigma;
  } detection;
  double switched_weight = 0.01;  ///< switching: the switch is complete when the false weight f is below this
  void validate() const;   ///< throws std::invalid_argument naming the field
};

/// What one control iteration saw and did.
struct ServoStep {
  common::Status status{common::StatusCode::not_converged, "not computed"};  ///< ok, or why the step gave no command
  bool ok() const { return status.ok(); }
  Solution a, b;           ///< the two candidates, labelled by continuity across iterations
  bool a_visible = false, b_visible = false;
  std::optional<int> believed_true;  ///< 0 = a, 1 = b; none: undecided
  bool detected_now = false;
  bool revised_now = false;  ///< a decision reversed at this iteration
  VisibilityMargin margin_a, margin_b;  ///< normalised visibility margins (z in standard deviations)
  double evidence_a = 0, evidence_b = 0;  ///< CUSUM statistics that a (b) is false
  double sigma = 0;          ///< noise per normalised coordinate used at this iteration
  double task_sigma = 0;     ///< standard deviation of e under that noise (the candidate believed true, else a)
  bool switch_complete = true;  ///< switching: decided and the false weight below switched_weight
  double candidate_gap = 0;     ///< |(t_a - t_b, r_a - r_b)|: 0 where the two candidates give the same task
  double alpha_a = 1.0, alpha_b = 1.0;  ///< weights of a and b in the task (eq. 31)
  common::Vector6d e = common::Vector6d::Zero();        ///< task (t_m, r_m)
  common::Vector6d v = common::Vector6d::Zero();        ///< camera twist, camera frame (ViSP): +lambda e
};

/// Labels two of the decomposition's solutions as (a, b) by continuity: the
/// pair (i != j) nearest to the previous (a, b) in |R - R'| + |t - t'| + |n - n'|, one member of each of
/// decompose()'s pairs (R_a, ±t_a, ±n_a), (R_b, ±t_b, ±n_b) when it gives four: near the goal R_a ~ R_b and
/// t -> 0, and the negation of the false solution comes close to the true one.
/// The decomposition's order is arbitrary; this makes the labels follow the
/// physical solutions.
std::pair<Solution, Solution> labelByContinuity(const std::vector<Solution>& all, const Solution& prev_a,
                                                const Solution& prev_b);

class HomographyServo {
 public:
  explicit HomographyServo(const HomographyServoOptions& options = {});
  /// One iteration from the reference and current normalised image points.
  ServoStep step(const Matrix2Xd& m_star, const Matrix2Xd& m);
  /// The same from a known homography (m ∝ H m*), e.g. estimated elsewhere.
  ServoStep stepFromHomography(const Matrix3d& H, const Matrix2Xd& m_star, const Matrix2Xd& m);
  int iteration() const { return k_; }
  /// The iteration of the decision in force (none: undecided); the first decision's; how many were revised.
  std::optional<int> detectionIteration() const { return detector_.decisionIteration(); }
  std::optional<int> firstDetectionIteration() const { return detector_.firstDecisionIteration(); }
  int revisions() const { return detector_.revisions(); }
  void reset();
  const HomographyServoOptions& options() const { return options_; }

 private:
  HomographyServoOptions options_;
  double noiseSigma(const Matrix3d& H, const Matrix2Xd& m_star, const Matrix2Xd& m);
  void decide(int k, ServoStep& out);
  bool label(const std::vector<Solution>& all, const Matrix2Xd& m_star, ServoStep& out);
  void weigh(const Matrix2Xd& m_star, const Matrix2Xd& m, ServoStep& out, Matrix8d& info_a, Matrix8d& info_b) const;
  mutable std::vector<TransferJacobians> work_;  ///< weigh()'s per-point Jacobians, reused
  int k_ = 0;
  double f0_ = 1.0;  ///< the false weight at the decision in force
  bool has_previous_ = false;
  Solution prev_a_, prev_b_;
  FalseSolutionDetector detector_;
  Vector3d n_sum_[2];  ///< |t|²-weighted sums of the normals of labels a and b
  double rss_ = 0;  ///< pooled transfer residuals and their degrees of freedom
  long dof_ = 0;
};

/// The task e = (t_m, r_m) as a 6-dimensional ViSP feature (s* = 0). Its
/// interaction matrix is -I: with it vpServo's v = -lambda L⁺ e is the camera
/// twist +lambda e, the paper's law (eq. 16) in ViSP's convention.
class FeatureHomographyTask final : public vpBasicFeature {
 public:
  FeatureHomographyTask();
  void set(const common::Vector6d& e);
  vpMatrix interaction(unsigned int select = FEATURE_ALL) override;
  void print(unsigned int select = FEATURE_ALL) const override;
  vpBasicFeature* duplicate() const override;
  void display(const vpCameraParameters&, const vpImage<unsigned char>&, const vpColor& = vpColor::green,
               unsigned int = 1) const override {}
  void display(const vpCameraParameters&, const vpImage<vpRGBa>&, const vpColor& = vpColor::green,
               unsigned int = 1) const override {}
  void init() override;
};

}  // namespace uvs::homography
