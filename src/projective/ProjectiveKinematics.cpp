#include "uvs/projective/ProjectiveKinematics.h"

#include <Eigen/Dense>

#include <cassert>

namespace uvs::projective {

ProjectiveData::ProjectiveData(const ProjectiveModel& model)
    : exps(model.operators.size()), prefix(model.operators.size()), operators_at_q(model.operators.size()),
      q(Eigen::VectorXd::Zero(model.joints())) {}

void forwardKinematics(const ProjectiveModel& model, ProjectiveData& data, const Eigen::VectorXd& q) {
  assert(q.size() == model.joints() && data.exps.size() == model.operators.size());
  data.q = q;
  Matrix4d acc = Matrix4d::Identity();
  for (int i = 0; i < model.joints(); ++i) {
    // Ĥ_i(q) = 𝓗_{i-1} Ĥ_i 𝓗_{i-1}⁻¹, with 𝓗_{i-1} = acc.
    data.operators_at_q[static_cast<std::size_t>(i)] = acc * model.operators[static_cast<std::size_t>(i)] * acc.inverse();
    data.exps[static_cast<std::size_t>(i)] = expRotation(model.operators[static_cast<std::size_t>(i)], q(i));
    acc = acc * data.exps[static_cast<std::size_t>(i)];
    data.prefix[static_cast<std::size_t>(i)] = acc;
  }
}

bool predictMarker(const ProjectiveModel& model, const ProjectiveData& data, int k, Eigen::Vector2d& left,
                   Eigen::Vector2d& right) {
  const Vector4d M = displacement(data) * model.markers.col(k);
  return projectPoint(model.P, M, left) && projectPoint(model.Pp, M, right);
}

}  // namespace uvs::projective
