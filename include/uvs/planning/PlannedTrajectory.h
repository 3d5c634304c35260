#pragma once
/// \file PlannedTrajectory.h
/// The image trajectory of a planned camera path as the reference of an IBVS tracker (seed 000, eq. 31;
/// docs/notes.md §2): the path parameter follows the quintic time law w(t) = 10τ³ − 15τ⁴ + 6τ⁵, τ = t/T (zero
/// velocity and acceleration at both ends), s*(t) = K⁻¹ p(w(t)) through the controller's camera model,
/// ds*/dt = ds*/dw · dw/dt (central differences in w), and the ranges ρ_i(w) = |b_i − d(w)| of the plan's
/// reconstruction. After T the reference is the end of the path (regulation to the measured goal image).

#include "uvs/servo/ImageReference.h"
#include "uvs/planning/Planner.h"

namespace uvs::planning {

/// w(t) and dw/dt of the quintic time law over [0, T]; w = 1, dw/dt = 0 from T on.
void quinticTimeLaw(double t, double T, double& w, double& w_dot);

class PlannedImageReference final : public servo::ImageReference {
 public:
  /// `problem` and `path` must outlive the reference; duration_s > 0. metres_per_unit converts the plan's
  /// ranges to the metres the robot moves in (1 when the plan is metric), so that the feed-forward
  /// L⁺ ds*/dt commands the velocity the plan assumes.
  PlannedImageReference(const PlanningProblem& problem, const PolynomialPath& path, double duration_s,
                        double metres_per_unit = 1.0);
  PlannedImageReference(const PlanningProblem&&, const PolynomialPath&, double, double = 1.0) = delete;
  PlannedImageReference(const PlanningProblem&, const PolynomialPath&&, double, double = 1.0) = delete;
  int points() const override { return static_cast<int>(problem_.points.cols()); }
  void at(double t, servo::ImageReferenceSample& out) const override;
  double endTime() const override { return duration_; }

 private:
  const PlanningProblem& problem_;
  const PolynomialPath& path_;
  double duration_, metres_per_unit_;
};

}  // namespace uvs::planning
