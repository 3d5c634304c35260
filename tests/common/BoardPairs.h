#pragma once
// What the real-board tests share (test helper, not installed): views of a planar board with each view's
// board pose from an independent calibration (OpenCV's), and the two-view estimation of every pair of views
// judged against the relative pose of the two resections.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "uvs/camera/CentralCamera.h"
#include "uvs/planning/TwoViewPlanner.h"

namespace uvs_test {

struct BoardViews {
  std::shared_ptr<const uvs::camera::CentralCamera> camera;
  double rms_px = 0;                     // the calibration's RMS reprojection error
  std::vector<double> view_rms_px;       // each view's own, when the calibration states them (else empty)
  Eigen::Matrix3Xd model;                // board points (its own frame)
  std::vector<Eigen::Matrix2Xd> pixels;  // each view's detections
  std::vector<Eigen::Matrix3d> cRo;      // each view's board pose: X_c = cRo X_o + cto
  std::vector<Eigen::Vector3d> cto;
};

inline double angleDeg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180.0 / EIGEN_PI; }

inline double angleDeg3(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / EIGEN_PI;
}

// The unit normal, away from the camera, of the plane fitted to points (least squares).
inline Eigen::Vector3d planeNormalOf(const Eigen::Matrix3Xd& points) {
  const Eigen::Vector3d mean = points.rowwise().mean();
  const Eigen::Matrix3Xd c = points.colwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c * c.transpose());
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  return n.dot(mean) < 0 ? Eigen::Vector3d(-n) : n;
}

// What the two-view estimation gives on every pair of views.
struct PairStats {
  int pairs = 0, failed = 0, planar = 0, both = 0, truth_missing = 0, wrong_plane_only = 0, beyond_90 = 0;
  double median = 0, p90 = 0;           // best-cost minimum's rotation error (deg)
  double median_sigma_deg = 0;          // its stated rotation sigma, median (deg)
  double median_direction_deg = 0, p90_direction_deg = 0;  // the translation direction's error (deg)
};

// Every pair of views, on the corners whose bearings have z > min_z in both views (every corner for
// min_z = -1), with the pixel noise the calibration's RMS error (the larger of the two views' own, when it
// states them: one photo may fit three times worse than the average) and the intrinsics held (the camera was
// calibrated on these very photos). `label` names the variant in the recorded properties.
inline PairStats estimateEveryPair(const BoardViews& b, bool model_adjustment, double min_z, const std::string& label) {
  using namespace uvs::planning;
  TwoViewPlannerOptions options;
  options.pixel_sigma_px = b.rms_px;
  options.model_adjustment = model_adjustment;
  options.uncertainty.estimate_intrinsics = false;
  PairStats st;
  std::vector<double> errors, sigmas, directions;
  for (std::size_t i = 0; i < b.pixels.size(); ++i)
    for (std::size_t j = i + 1; j < b.pixels.size(); ++j) {
      // The truth: c_i R c_j and the centre of camera j in frame i, from the two board resections.
      const Eigen::Matrix3d R = b.cRo[i] * b.cRo[j].transpose();
      const Eigen::Vector3d d = (b.cto[i] - R * b.cto[j]).normalized();
      std::vector<Eigen::Index> keep;
      bool beyond = false;
      for (Eigen::Index c = 0; c < b.model.cols(); ++c) {
        Eigen::Vector3d s0, s1;
        if (b.camera->lift(b.pixels[i].col(c), s0) && b.camera->lift(b.pixels[j].col(c), s1) && s0.z() > min_z &&
            s1.z() > min_z) {
          keep.push_back(c);
          beyond = beyond || s0.z() <= 0 || s1.z() <= 0;
        }
      }
      if (keep.size() < 12) continue;
      ++st.pairs;
      options.pixel_sigma_px = b.view_rms_px.empty() ? b.rms_px : std::max(b.view_rms_px[i], b.view_rms_px[j]);
      st.beyond_90 += beyond;
      Eigen::Matrix2Xd q0(2, keep.size()), q1(2, keep.size());
      Eigen::Matrix3Xd model(3, keep.size());
      for (std::size_t c = 0; c < keep.size(); ++c) {
        q0.col(static_cast<Eigen::Index>(c)) = b.pixels[i].col(keep[c]);
        q1.col(static_cast<Eigen::Index>(c)) = b.pixels[j].col(keep[c]);
        model.col(static_cast<Eigen::Index>(c)) = b.model.col(keep[c]);
      }
      const TwoViewEstimate e = estimateTwoView(*b.camera, q0, q1, ScaleSource::knownObject(model), options);
      if (!e.ok()) {
        ++st.failed;
        ADD_FAILURE() << label << ": views " << i << ", " << j << ": " << e.status.message;
        continue;
      }
      EXPECT_EQ(e.model.has_value(), model_adjustment);
      st.planar += e.planar;
      st.both += !e.rival_minima.empty();
      auto within = [&](const uvs::geometry::TwoViewBundleResult& m) {
        const double rot = angleDeg(m.R.transpose() * R) * EIGEN_PI / 180;
        const double dir = std::acos(std::clamp(m.d.dot(d), -1.0, 1.0));
        return rot <= 3 * m.rotationSigma() && dir <= 3 * m.directionSigma();
      };
      bool kept = within(e.bundle);
      for (const auto& r : e.rival_minima) kept = kept || within(r);
      st.truth_missing += !kept;
      // Confidently wrong: the estimate beyond 3 of its sigmas from the truth while the true decomposition
      // is not among the kept minima (a kept minimum is the true one when the truth is within 3 of its
      // sigmas, or when its plane's normal is the board's within 10 deg).
      const Eigen::Vector3d n_true = b.cRo[i].col(2) * (b.cRo[i].col(2).dot(b.cto[i]) > 0 ? 1.0 : -1.0);
      bool true_plane_kept = kept || angleDeg3(planeNormalOf(e.bundle.points), n_true) < 10;
      for (const auto& r : e.rival_minima) true_plane_kept = true_plane_kept || angleDeg3(planeNormalOf(r.points), n_true) < 10;
      if (!within(e.bundle) && !true_plane_kept) {
        ++st.wrong_plane_only;
        std::printf("%s: views %zu, %zu confidently wrong: rotation error %.3f deg (sigma %.3f), direction %.3f deg "
                    "(sigma %.3f), planar %d, %zu rival minima, %ld points\n",
                    label.c_str(), i, j, angleDeg(e.bundle.R.transpose() * R), static_cast<double>(e.bundle.rotationSigma() * 180 / EIGEN_PI),
                    angleDeg3(e.bundle.d, d), static_cast<double>(e.bundle.directionSigma() * 180 / EIGEN_PI), e.planar ? 1 : 0,
                    e.rival_minima.size(), static_cast<long>(keep.size()));
        std::printf("  final cost %.3f; removed:", e.bundle.final_cost);
        for (const auto& why : e.removed) std::printf(" [%s]", why.c_str());
        std::printf("\n");
      }
      errors.push_back(angleDeg(e.bundle.R.transpose() * R));
      sigmas.push_back(e.bundle.rotationSigma() * 180 / EIGEN_PI);
      directions.push_back(angleDeg3(e.bundle.d, d));
    }
  if (errors.empty()) return st;
  const auto quantile = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
  };
  st.median = quantile(errors, 0.5);
  st.p90 = quantile(errors, 0.9);
  st.median_sigma_deg = quantile(sigmas, 0.5);
  st.median_direction_deg = quantile(directions, 0.5);
  st.p90_direction_deg = quantile(directions, 0.9);
  const std::string who = label + (model_adjustment ? ", board known: " : ", free points: ");
  ::testing::Test::RecordProperty(who + "pairs, failed, planar, both kept, truth not within 3 sigma of a kept minimum, "
                                        "beyond 3 sigma without the true plane kept, pairs with a point beyond 90 deg",
                                  std::to_string(st.pairs) + ", " + std::to_string(st.failed) + ", " +
                                      std::to_string(st.planar) + ", " + std::to_string(st.both) + ", " +
                                      std::to_string(st.truth_missing) + ", " + std::to_string(st.wrong_plane_only) +
                                      ", " + std::to_string(st.beyond_90));
  ::testing::Test::RecordProperty(who + "rotation error median, 90th percentile, stated sigma median (deg); "
                                        "direction error median, 90th percentile (deg)",
                                  std::to_string(st.median) + ", " + std::to_string(st.p90) + ", " +
                                      std::to_string(st.median_sigma_deg) + "; " +
                                      std::to_string(st.median_direction_deg) + ", " +
                                      std::to_string(st.p90_direction_deg));
  return st;
}

}  // namespace uvs_test
