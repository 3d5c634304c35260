#pragma once
/// \file HomographyServo.h
/// The controller of Vargas and Malis (CDC-ECC 2005): the mean of the two
/// visible homography decompositions, detection of the false one by
/// visibility, and the smooth switch of eq. 31 to the true one. Also the
/// classical baseline that is told the true normal ("oracle"), and a
/// vpBasicFeature so that the task can run in a vpServo.

#include <visp3/visual_features/vpBasicFeature.h>

#include <string>
#include <utility>
#include <vector>

#include "uvs/homography/Homography.h"

namespace uvs::homography {

enum class Mode { mean, switching, oracle };
Mode modeFromString(const std::string& name);  ///< "mean", "switching", "oracle"; throws std::invalid_argument
const char* toString(Mode mode);

struct HomographyServoOptions {
  Mode mode = Mode::switching;
  double lambda = 1.0;     ///< gain of eq. 16
  double lambda_f = 0.25;  ///< switching rate of eq. 31 (per iteration)
  Vector3d normal_prior = Vector3d::UnitZ();  ///< oracle mode: the plane normal in F*
  void validate() const;   ///< throws std::invalid_argument naming the field
};

/// What one control iteration saw and did.
struct ServoStep {
  bool ok = false;
  std::string failure;
  Solution a, b;           ///< the two candidates, labelled by continuity across iterations
  bool a_visible = false, b_visible = false;
  int believed_true = -1;  ///< -1 undecided, 0 = a, 1 = b
  bool detected_now = false;
  double alpha_a = 1.0, alpha_b = 1.0;  ///< weights of a and b in the task (eq. 31)
  Vector6d e = Vector6d::Zero();        ///< task (t_m, r_m)
  Vector6d v = Vector6d::Zero();        ///< camera twist, camera frame (ViSP): +lambda e
};

/// Labels two of the decomposition's solutions as (a, b) by continuity: the
/// pair (i != j) nearest to the previous (a, b) in |R - R'| + |t - t'| + |n - n'|.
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
  int detectionIteration() const { return k_detect_; }  ///< -1 if the false solution has not been found
  void reset();
  const HomographyServoOptions& options() const { return options_; }

 private:
  HomographyServoOptions options_;
  int k_ = 0, k_detect_ = -1, true_index_ = -1;
  bool has_previous_ = false;
  Solution prev_a_, prev_b_;
};

/// The task e = (t_m, r_m) as a 6-dimensional ViSP feature (s* = 0). Its
/// interaction matrix is -I: with it vpServo's v = -lambda L⁺ e is the camera
/// twist +lambda e, the paper's law (eq. 16) in ViSP's convention.
class FeatureHomographyTask final : public vpBasicFeature {
 public:
  FeatureHomographyTask();
  void set(const Vector6d& e);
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
