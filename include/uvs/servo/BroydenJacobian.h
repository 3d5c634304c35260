#pragma once
/// \file BroydenJacobian.h
/// Online estimate of an image Jacobian J ≈ ds/dq without any model
/// (Jägersand et al. 1997; Hosoda and Asada 1994): the rank-one Broyden
/// update after each executed step,
///   J ← J + w (Δs − J Δq) Δqᵀ / (Δqᵀ Δq),
/// which makes J satisfy the secant condition J Δq = Δs (for w = 1) and leaves
/// it unchanged on the directions orthogonal to Δq. The initial J comes from
/// exploratory moves of each joint (initialFromProbes) or from any prior.

#include <Eigen/Core>

namespace uvs::servo {

struct BroydenOptions {
  double min_step = 1e-4;  ///< |Δq| (rad) below which no update is made: small steps only bring noise
  double weight = 1.0;     ///< w in (0, 1]: 1 = classical Broyden, smaller = slower, noise-tolerant
  void validate() const;   ///< throws std::invalid_argument naming the field
};

class BroydenJacobian {
 public:
  /// \throws std::invalid_argument for an empty J0 or bad options.
  explicit BroydenJacobian(Eigen::MatrixXd J0, BroydenOptions options = {});
  /// Rank-one update from one executed step (Δs: features, Δq: joints). Returns false, and leaves J
  /// unchanged, for a step shorter than min_step or non-finite input. \throws on a size mismatch.
  bool update(const Eigen::VectorXd& ds, const Eigen::VectorXd& dq);
  const Eigen::MatrixXd& jacobian() const { return J_; }
  int updates() const { return updates_; }

 private:
  Eigen::MatrixXd J_;
  Eigen::VectorXd r_;  // scratch: Δs − J Δq
  BroydenOptions options_;
  int updates_ = 0;
};

/// Initial Jacobian by one-sided differences of probe moves: column j = (s_j − s_0) / h_j, where s_j is
/// measured after moving joint j alone by h_j from the configuration where s_0 was measured.
/// \throws std::invalid_argument on a size mismatch or a zero step.
Eigen::MatrixXd initialFromProbes(const Eigen::VectorXd& s0, const Eigen::MatrixXd& s_probes, const Eigen::VectorXd& steps);

}  // namespace uvs::servo
