#include "uvs/planning/PlannedTrajectory.h"

#include <algorithm>
#include <stdexcept>

namespace uvs::planning {

void quinticTimeLaw(double t, double T, double& w, double& w_dot) {
  if (t >= T) {
    w = 1.0;
    w_dot = 0.0;
    return;
  }
  const double s = std::max(0.0, t / T);
  w = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
  w_dot = 30.0 * s * s * (1.0 - s) * (1.0 - s) / T;
}

PlannedImageReference::PlannedImageReference(const PlanningProblem& problem, const PolynomialPath& path,
                                             double duration_s, double metres_per_unit)
    : problem_(problem), path_(path), duration_(duration_s), metres_per_unit_(metres_per_unit) {
  if (!(duration_s > 0.0)) throw std::invalid_argument("PlannedImageReference: the duration must be > 0");
  if (!(metres_per_unit > 0.0)) throw std::invalid_argument("PlannedImageReference: metres_per_unit must be > 0");
}

void PlannedImageReference::at(double t, servo::ImageReferenceSample& out) const {
  const camera::CentralCamera& model = *problem_.camera;
  double w, w_dot;
  quinticTimeLaw(t, duration_, w, w_dot);
  out.w = w;
  const double h = 1e-5;
  const double wp = std::min(1.0, w + h), wm = std::max(0.0, w - h);
  for (Eigen::Index i = 0; i < problem_.points.cols(); ++i) {
    Eigen::Vector2d p, pp, pm;
    const int k = static_cast<int>(i);
    plannedPixel(problem_, path_, k, w, p);
    out.s.segment<2>(2 * i) = model.pixelToNormalized(p);
    plannedPixel(problem_, path_, k, wp, pp);
    plannedPixel(problem_, path_, k, wm, pm);
    out.s_dot.segment<2>(2 * i) = (model.pixelToNormalized(pp) - model.pixelToNormalized(pm)) / (wp - wm) * w_dot;
    out.rho(i) = metres_per_unit_ * (problem_.points.col(i) - path_.d(w)).norm();
    out.pixels.col(i) = model.normalizedToPixel(out.s.segment<2>(2 * i));
  }
}

}  // namespace uvs::planning
