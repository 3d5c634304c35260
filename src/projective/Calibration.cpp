#include "uvs/projective/Calibration.h"

#include <ceres/ceres.h>
#include <ceres/sphere_manifold.h>

#include <Eigen/Dense>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ChainCost.h"
#include "uvs/projective/JointFrameManifold.h"

namespace uvs::projective {

using common::Status;
using common::StatusCode;

namespace {

using RowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

template <typename T>
bool pixelResiduals(const Matrix34& P, const Matrix34& Pp, const Eigen::Matrix<T, 4, 1>& X, const Eigen::Vector2d& s,
                    const Eigen::Vector2d& sp, T* r) {
  const Eigen::Matrix<T, 3, 1> m = P.cast<T>() * X, mp = Pp.cast<T>() * X;
  using std::abs;
  if (!(abs(m(2)) > T(1e-12) * m.norm()) || !(abs(mp(2)) > T(1e-12) * mp.norm())) return false;  // at infinity
  r[0] = T(s.x()) - m(0) / m(2);
  r[1] = T(s.y()) - m(1) / m(2);
  r[2] = T(sp.x()) - mp(0) / mp(2);
  r[3] = T(sp.y()) - mp(1) / mp(2);
  return true;
}

// Reprojection error of one point in both cameras, P = [I|0] fixed, P' free (gold standard).
struct RigResidual {
  RigResidual(const Eigen::Vector2d& s, const Eigen::Vector2d& sp) : s_(s), sp_(sp) {}
  template <typename T>
  bool operator()(const T* pp, const T* M, T* r) const {
    using std::abs;
    if (!(abs(M[2]) > T(1e-12)) ) return false;
    r[0] = T(s_.x()) - M[0] / M[2];
    r[1] = T(s_.y()) - M[1] / M[2];
    T m[3];
    for (int i = 0; i < 3; ++i) m[i] = pp[4 * i] * M[0] + pp[4 * i + 1] * M[1] + pp[4 * i + 2] * M[2] + pp[4 * i + 3] * M[3];
    if (!(abs(m[2]) > T(1e-12))) return false;
    r[2] = T(sp_.x()) - m[0] / m[2];
    r[3] = T(sp_.y()) - m[1] / m[2];
    return true;
  }
  const Eigen::Vector2d s_, sp_;
};

// Reprojection error of a general 4x4 homography between two reconstructions (initial guess).
struct HomographyResidual {
  HomographyResidual(const Matrix34& P, const Matrix34& Pp, const Eigen::Vector2d& s, const Eigen::Vector2d& sp,
                     const Vector4d& M)
      : P_(P), Pp_(Pp), s_(s), sp_(sp), M_(M) {}
  template <typename T>
  bool operator()(const T* h, T* r) const {
    const Eigen::Matrix<T, 4, 4> H = Eigen::Map<const Eigen::Matrix<T, 4, 4, Eigen::RowMajor>>(h);
    return pixelResiduals(P_, Pp_, Eigen::Matrix<T, 4, 1>(H * M_.cast<T>()), s_, sp_, r);
  }
  const Matrix34 P_, Pp_;
  const Eigen::Vector2d s_, sp_;
  const Vector4d M_;
};

std::vector<double> frameToVector(const Matrix4d& A) {
  const RowMajor4 R = A;
  return std::vector<double>(R.data(), R.data() + 16);
}

Matrix4d vectorToFrame(const std::vector<double>& a) { return Matrix4d(Eigen::Map<const RowMajor4>(a.data())); }

double rmsOf(const ceres::Problem& problem) {
  double cost = 0.0;
  ceres::Problem::EvaluateOptions eo;
  const_cast<ceres::Problem&>(problem).Evaluate(eo, &cost, nullptr, nullptr, nullptr);
  return std::sqrt(2.0 * cost / std::max(1, problem.NumResiduals()));
}

ceres::Solver::Options solverOptions(const CalibrationOptions& o) {
  ceres::Solver::Options s;
  s.linear_solver_type = ceres::DENSE_QR;
  s.max_num_iterations = o.max_iterations;
  s.function_tolerance = o.function_tolerance;
  s.parameter_tolerance = o.parameter_tolerance;
  s.gradient_tolerance = 1e-14;
  s.logging_type = ceres::SILENT;
  s.num_threads = 1;
  return s;
}

}  // namespace

double refineRig(const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right, Matrix34& P, Matrix34& Pp,
                 const CalibrationOptions& options) {
  options.validate();
  const Eigen::Index n = left.cols();
  std::vector<double> pp(12);
  const Eigen::Matrix<double, 3, 4, Eigen::RowMajor> R = Pp / Pp.norm();
  std::copy(R.data(), R.data() + 12, pp.begin());
  std::vector<Vector4d> M(static_cast<std::size_t>(n));
  ceres::Problem problem;
  for (Eigen::Index i = 0; i < n; ++i) {
    M[static_cast<std::size_t>(i)] = triangulate(P, Pp, left.col(i), right.col(i));
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RigResidual, 4, 12, 4>(new RigResidual(left.col(i), right.col(i))),
                             nullptr, pp.data(), M[static_cast<std::size_t>(i)].data());
    problem.SetManifold(M[static_cast<std::size_t>(i)].data(), new ceres::SphereManifold<4>);
  }
  problem.SetManifold(pp.data(), new ceres::SphereManifold<12>);
  ceres::Solver::Options o = solverOptions(options);
  o.linear_solver_type = ceres::DENSE_SCHUR;  // points eliminated first
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  Pp = Eigen::Map<const Eigen::Matrix<double, 3, 4, Eigen::RowMajor>>(pp.data());
  P.setZero();
  P.leftCols<3>().setIdentity();
  return std::sqrt(2.0 * summary.final_cost / std::max(1, problem.NumResiduals()));
}

void CalibrationOptions::validate() const {
  if (max_iterations < 1) throw std::invalid_argument("CalibrationOptions: 'max_iterations' must be >= 1");
  if (!(function_tolerance > 0) || !std::isfinite(function_tolerance))
    throw std::invalid_argument("CalibrationOptions: 'function_tolerance' must be finite and > 0");
  if (!(parameter_tolerance > 0) || !std::isfinite(parameter_tolerance))
    throw std::invalid_argument("CalibrationOptions: 'parameter_tolerance' must be finite and > 0");
}

void validate(const CalibrationData& data) {
  const std::size_t joints = data.trials.size();
  if (joints == 0) throw std::invalid_argument("calibration data: no trial motion");
  Eigen::Index markers = -1;
  for (std::size_t j = 0; j < joints; ++j) {
    const TrialMotion& t = data.trials[j];
    const std::string name = "trial " + std::to_string(j + 1);
    if (t.joint != static_cast<int>(j)) throw std::invalid_argument(name + ": trials must be given in joint order");
    if (t.q_start.size() != static_cast<Eigen::Index>(joints))
      throw std::invalid_argument(name + ": q_start has " + std::to_string(t.q_start.size()) + " joints, expected " +
                                  std::to_string(joints));
    for (std::size_t i = 0; i < j; ++i)
      if (t.q_start(static_cast<Eigen::Index>(i)) != 0.0)
        throw std::invalid_argument(name + ": the joints before the moving one must be at 0");
    if (t.angles.size() < 3 || t.left.size() != t.angles.size() || t.right.size() != t.angles.size())
      throw std::invalid_argument(name + ": needs at least 3 positions, with images in both cameras");
    const double step = t.angles[1] - t.angles[0];
    for (std::size_t k = 1; k < t.angles.size(); ++k)
      if (std::abs((t.angles[k] - t.angles[k - 1]) - step) > 1e-9 * std::max(1.0, std::abs(step)))
        throw std::invalid_argument(name + ": the trial angles must be equally spaced");
    if (t.angles[0] != t.q_start(static_cast<Eigen::Index>(j)))
      throw std::invalid_argument(name + ": the first angle must equal q_start of the moving joint");
    for (std::size_t k = 0; k < t.angles.size(); ++k) {
      if (markers < 0) markers = t.left[k].cols();
      if (t.left[k].cols() != markers || t.right[k].cols() != markers)
        throw std::invalid_argument(name + ": every position must see the same markers");
    }
  }
  if (markers < 3) throw std::invalid_argument("calibration data: needs at least 3 markers");
  for (std::size_t c = 0; c < data.configurations.size(); ++c) {
    const Configuration& g = data.configurations[c];
    const std::string name = "configuration " + std::to_string(c + 1);
    if (g.q.size() != static_cast<Eigen::Index>(joints))
      throw std::invalid_argument(name + ": q has " + std::to_string(g.q.size()) + " joints, expected " + std::to_string(joints));
    if (g.left.cols() != markers || g.right.cols() != markers)
      throw std::invalid_argument(name + ": must see the same markers as the trials");
  }
}

double modelRms(const ProjectiveModel& model, const CalibrationData& data, std::vector<double>* per_trial) {
  ProjectiveData ws(model);
  double sum = 0.0;
  long count = 0;
  if (per_trial) per_trial->clear();
  for (const TrialMotion& t : data.trials) {
    double s = 0.0;
    long c = 0;
    for (std::size_t k = 0; k < t.angles.size(); ++k) {
      Eigen::VectorXd q = t.q_start;
      q(t.joint) = t.angles[k];
      forwardKinematics(model, ws, q);
      for (Eigen::Index m = 0; m < model.markers.cols(); ++m) {
        Eigen::Vector2d l, r;
        if (!predictMarker(model, ws, static_cast<int>(m), l, r)) continue;
        s += (l - t.left[k].col(m)).squaredNorm() + (r - t.right[k].col(m)).squaredNorm();
        c += 4;
      }
    }
    if (per_trial) per_trial->push_back(std::sqrt(s / std::max(1L, c)));
    sum += s;
    count += c;
  }
  return std::sqrt(sum / std::max(1L, count));
}

namespace {

// What the steps of calibrate() share: the data, the options and the reconstructions of every position.
struct Calibrator {
  const CalibrationData& data;
  const CalibrationOptions& options;
  int joints;
  Eigen::Index markers;
  std::vector<std::vector<Eigen::Matrix4Xd>> M;  // [trial][position] 4 x m

  // Step 0: the rig from every observation, and the reconstructions.
  bool rig(ProjectiveModel& model, CalibrationResult& res) {
    std::vector<Eigen::Vector2d> xl, xr;
    for (const TrialMotion& t : data.trials)
      for (std::size_t k = 0; k < t.angles.size(); ++k)
        for (Eigen::Index m = 0; m < markers; ++m) {
          xl.push_back(t.left[k].col(m));
          xr.push_back(t.right[k].col(m));
        }
    Eigen::Matrix2Xd XL(2, static_cast<Eigen::Index>(xl.size())), XR = XL;
    for (std::size_t i = 0; i < xl.size(); ++i) {
      XL.col(static_cast<Eigen::Index>(i)) = xl[i];
      XR.col(static_cast<Eigen::Index>(i)) = xr[i];
    }
    const auto F = fundamentalMatrix(XL, XR);
    if (!F) {
      res.status = Status::failure(F.status().code, "step 0 (stereo rig): " + F.status().message);
      return false;
    }
    canonicalCameras(*F, model.P, model.Pp);
    res.rig_rms_px = refineRig(XL, XR, model.P, model.Pp, options);
    M.assign(static_cast<std::size_t>(joints), {});
    for (int j = 0; j < joints; ++j) {
      const TrialMotion& t = data.trials[static_cast<std::size_t>(j)];
      for (std::size_t k = 0; k < t.angles.size(); ++k) {
        Eigen::Matrix4Xd Mk(4, markers);
        for (Eigen::Index m = 0; m < markers; ++m)
          Mk.col(m) = triangulate(model.P, model.Pp, t.left[k].col(m), t.right[k].col(m));
        M[static_cast<std::size_t>(j)].push_back(Mk);
      }
    }
    return true;
  }

  // Initial operator of joint j: positions `stride` apart are related by one homography exp(stride delta Ĥ_j)
  // (equal spacing), refined on the reprojection error (the algebraic fit on projective points has no metric
  // meaning), then its logarithm (eq. 15).
  bool initialFrame(const ProjectiveModel& model, int j, std::size_t stride, std::vector<double>& frame,
                    std::string& error) const {
    const TrialMotion& t = data.trials[static_cast<std::size_t>(j)];
    const auto& Mj = M[static_cast<std::size_t>(j)];
    const std::size_t pair_count = Mj.size() - stride;
    const Eigen::Index pairs = static_cast<Eigen::Index>(pair_count) * markers;
    Eigen::Matrix4Xd A(4, pairs), B(4, pairs);
    for (std::size_t k = 0; k < pair_count; ++k) {
      A.middleCols(static_cast<Eigen::Index>(k) * markers, markers) = Mj[k + stride];
      B.middleCols(static_cast<Eigen::Index>(k) * markers, markers) = Mj[k];
    }
    const auto H = spaceHomography(A, B);
    if (!H) {
      error = "its marker positions do not determine a space homography (coplanar?)";
      return false;
    }
    std::vector<double> h(16);
    const Matrix4d Hn = *H / H->norm();
    const RowMajor4 R = Hn;
    std::copy(R.data(), R.data() + 16, h.begin());
    ceres::Problem hp;
    for (std::size_t k = 0; k < pair_count; ++k)
      for (Eigen::Index m = 0; m < markers; ++m)
        hp.AddResidualBlock(new ceres::AutoDiffCostFunction<HomographyResidual, 4, 16>(new HomographyResidual(
                                model.P, model.Pp, t.left[k + stride].col(m), t.right[k + stride].col(m), Mj[k].col(m))),
                            nullptr, h.data());
    hp.SetManifold(h.data(), new ceres::SphereManifold<16>);
    ceres::Solver::Summary summary;
    ceres::Solve(solverOptions(options), &hp, &summary);
    const double delta = static_cast<double>(stride) * (t.angles[1] - t.angles[0]);
    const auto est = logRotation(Matrix4d(Eigen::Map<const RowMajor4>(h.data())), delta);
    if (!est) {
      error = est.status().message;
      return false;
    }
    frame = frameToVector(est->frame);
    return true;
  }

  // Step 1 (eq. 26) of joint j from one initial frame; the RMS before and after, the residual count.
  bool singleJoint(const ProjectiveModel& model, int j, std::vector<double>& frame, double& before, double& after,
                   int& residuals, ceres::Solver::Summary& summary) const {
    const TrialMotion& t = data.trials[static_cast<std::size_t>(j)];
    ceres::Problem problem;
    const Eigen::Matrix4Xd& first = M[static_cast<std::size_t>(j)][0];  // the markers at the first position
    for (std::size_t k = 0; k < t.angles.size(); ++k) {
      std::vector<Eigen::Vector2d> s, sp;
      for (Eigen::Index m = 0; m < markers; ++m) s.push_back(t.left[k].col(m)), sp.push_back(t.right[k].col(m));
      // The chain of one joint, turned by the angle from the first position.
      problem.AddResidualBlock(new ChainCost(model.P, model.Pp, s, sp, Eigen::VectorXd::Constant(1, t.angles[k] - t.angles[0]),
                                             &first),
                               nullptr, frame.data());
    }
    problem.SetManifold(frame.data(), new JointFrameManifold);
    before = rmsOf(problem);
    ceres::Solve(solverOptions(options), &problem, &summary);
    after = rmsOf(problem);
    residuals = problem.NumResiduals();
    return summary.IsSolutionUsable();
  }

  // Step 1 for every joint: every stride from the largest (two position pairs, non-coplanar point sets) down
  // to 2 gives a candidate (large strides condition eq. 15 well, but one stride can land in a wrong basin),
  // each is refined, and the lowest residual wins.
  bool stepOne(const ProjectiveModel& model, std::vector<std::vector<double>>& frames, CalibrationResult& res) const {
    StepReport s1{"step 1: joints separately, markers fixed", 0, 0, {}, 0, 0, true, ""};
    const auto t1 = std::chrono::steady_clock::now();
    double sum1_init = 0, sum1 = 0;
    long n1 = 0;
    frames.assign(static_cast<std::size_t>(joints), {});
    for (int j = 0; j < joints; ++j) {
      const std::size_t positions = M[static_cast<std::size_t>(j)].size();
      double best = std::numeric_limits<double>::infinity(), best_before = 0;
      int best_residuals = 0;
      std::string error;
      const std::size_t largest = std::max<std::size_t>(positions - 2, 1), smallest = std::min<std::size_t>(2, largest);
      for (std::size_t stride = largest; stride >= smallest; --stride) {
        std::vector<double> frame;
        if (!initialFrame(model, j, stride, frame, error)) continue;
        double before = 0, after = 0;
        int residuals = 0;
        ceres::Solver::Summary summary;
        const bool usable = singleJoint(model, j, frame, before, after, residuals, summary);
        s1.iterations += static_cast<int>(summary.iterations.size());
        if (usable && after < best) {
          best = after;
          best_before = before;
          best_residuals = residuals;
          frames[static_cast<std::size_t>(j)] = frame;
          s1.message = summary.message;
        }
      }
      if (!std::isfinite(best)) {
        res.status = Status::failure(StatusCode::degenerate, "initial guess of joint " + std::to_string(j + 1) + ": " +
                                                                 (error.empty() ? "step 1 failed" : error));
        return false;
      }
      sum1_init += best_before * best_before * best_residuals;
      sum1 += best * best * best_residuals;
      n1 += best_residuals;
      s1.rms_px_per_axis.push_back(best);
    }
    s1.initial_rms_px = std::sqrt(sum1_init / n1);
    s1.final_rms_px = std::sqrt(sum1 / n1);
    s1.time_ms = msSince(t1);
    res.steps.push_back(s1);
    return true;
  }

  // Markers at zero from joint 1's first position and the step-1 operators.
  void markersAtZero(ProjectiveModel& model) const {
    ProjectiveData ws(model);
    forwardKinematics(model, ws, data.trials[0].q_start);
    const Matrix4d Hinv = displacement(ws).inverse();
    model.markers.resize(4, markers);
    for (Eigen::Index m = 0; m < markers; ++m) model.markers.col(m) = (Hinv * M[0][0].col(m)).normalized();
  }

  // Step 2 (eq. 27: all joints, markers fixed) or 3 (eq. 28: all joints and markers).
  bool chainStep(int step, ProjectiveModel& model, std::vector<std::vector<double>>& frames,
                 CalibrationResult& res) const {
    StepReport sr{step == 2 ? "step 2: all joints, markers fixed" : "step 3: all joints and markers", 0, 0, {}, 0, 0, true, ""};
    const auto t2 = std::chrono::steady_clock::now();
    ceres::Problem problem;
    std::vector<std::vector<double>> marker_blocks(static_cast<std::size_t>(markers));
    for (Eigen::Index m = 0; m < markers; ++m)
      marker_blocks[static_cast<std::size_t>(m)] = std::vector<double>(model.markers.col(m).data(), model.markers.col(m).data() + 4);
    std::vector<double*> blocks;
    for (int j = 0; j < joints; ++j) blocks.push_back(frames[static_cast<std::size_t>(j)].data());
    if (step == 3)
      for (auto& b : marker_blocks) blocks.push_back(b.data());
    const Eigen::Matrix4Xd fixed = model.markers;
    for (const TrialMotion& t : data.trials)
      for (std::size_t k = 0; k < t.angles.size(); ++k) {
        Eigen::VectorXd q = t.q_start;
        q(t.joint) = t.angles[k];
        std::vector<Eigen::Vector2d> s, sp;
        for (Eigen::Index m = 0; m < markers; ++m) s.push_back(t.left[k].col(m)), sp.push_back(t.right[k].col(m));
        problem.AddResidualBlock(new ChainCost(model.P, model.Pp, s, sp, q, step == 2 ? &fixed : nullptr), nullptr,
                                 blocks);
      }
    for (const Configuration& g : data.configurations) {
      std::vector<Eigen::Vector2d> s, sp;
      for (Eigen::Index m = 0; m < markers; ++m) s.push_back(g.left.col(m)), sp.push_back(g.right.col(m));
      problem.AddResidualBlock(new ChainCost(model.P, model.Pp, s, sp, g.q, step == 2 ? &fixed : nullptr), nullptr, blocks);
    }
    for (auto& f : frames) problem.SetManifold(f.data(), new JointFrameManifold);
    if (step == 3)
      for (auto& b : marker_blocks) problem.SetManifold(b.data(), new ceres::SphereManifold<4>);
    sr.initial_rms_px = rmsOf(problem);
    ceres::Solver::Summary summary;
    ceres::Solve(solverOptions(options), &problem, &summary);
    sr.final_rms_px = rmsOf(problem);
    sr.iterations = static_cast<int>(summary.iterations.size());
    sr.converged = summary.IsSolutionUsable();
    sr.message = summary.message;
    sr.time_ms = msSince(t2);
    model.operators.clear();
    for (const auto& f : frames) model.operators.push_back(operatorFromFrame(vectorToFrame(f)));
    if (step == 3)
      for (Eigen::Index m = 0; m < markers; ++m)
        model.markers.col(m) = Eigen::Map<const Vector4d>(marker_blocks[static_cast<std::size_t>(m)].data());
    modelRms(model, data, &sr.rms_px_per_axis);
    res.residual_coordinates = problem.NumResiduals();
    if (step == 3) res.free_parameters = 10 * joints + 3 * static_cast<int>(markers);
    res.steps.push_back(sr);
    if (sr.converged) return true;
    res.status = Status::failure(StatusCode::not_converged, sr.name + " did not converge: " + summary.message);
    return false;
  }

  static double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
};

}  // namespace

CalibrationResult calibrate(const CalibrationData& data, const CalibrationOptions& options) {
  validate(data);
  options.validate();
  const auto t_start = std::chrono::steady_clock::now();
  CalibrationResult res;
  Calibrator c{data, options, static_cast<int>(data.trials.size()), data.trials[0].left[0].cols(), {}};
  ProjectiveModel& model = res.model;
  if (!c.rig(model, res)) return res;
  std::vector<std::vector<double>> frames;
  if (!c.stepOne(model, frames, res)) return res;
  model.operators.clear();
  for (const auto& f : frames) model.operators.push_back(operatorFromFrame(vectorToFrame(f)));
  c.markersAtZero(model);
  for (int step = 2; step <= 3; ++step)
    if (!c.chainStep(step, model, frames, res)) return res;
  res.status = Status::success();
  res.total_time_ms = Calibrator::msSince(t_start);
  return res;
}

}  // namespace uvs::projective
