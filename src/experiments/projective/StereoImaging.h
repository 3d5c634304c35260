#pragma once
/// \file StereoImaging.h
/// The stereo rig of `uvs projective servo` on rendered images: the flange's markers drawn as dots (fixed in
/// the flange frame, each facing the middle of the two camera centres at the start), rendered by each camera
/// from the arm's true configuration and tracked by vpDot2. The controller gets the detected pixels as they
/// are: the projective method is uncalibrated and works on raw pixels (the rig's pinhole cameras have no
/// distortion to undo).

#include <Eigen/Core>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "experiments/common/Imaging.h"
#include "uvs/arm/ArmInterfaces.h"
#include "uvs/sim/ArmWorld.h"

namespace uvs::experiments {

/// A rig camera as a UnifiedRadTanCamera (K's skew kept, no distortion).
camera::UnifiedRadTanCamera rigCamera(const camera::PosedCamera& camera);
/// The same as the scenario's camera keys (for replay.json).
CameraConfig rigCameraConfig(const camera::PosedCamera& camera);

/// What an image loop of the arm leaves for its report: one record per camera.
struct StereoImagingOutcome {
  ImagingOutcome left, right;
};

class StereoImaging final : public arm::StereoPointSource {
 public:
  /// `wMf()`: the flange's true pose now; `views`: flange poses at which the dots must not overlap
  /// (the start and the goal); the dots face the rig from views.front(). `videos`: left and right run videos
  /// (empty: none); `frame_folders`: the same for the lossless frames.
  StereoImaging(const MeasurementConfig& config, const sim::ArmWorld& world,
                std::function<Eigen::Matrix4d()> wMf, const std::vector<Eigen::Matrix4d>& views,
                std::uint64_t seed, const std::array<std::filesystem::path, 2>& videos = {},
                const std::array<std::filesystem::path, 2>& frame_folders = {});
  ~StereoImaging() override;
  bool measure(Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right) override;
  /// Teach by showing: both images rendered at a flange pose and detected by fresh trackers (real pixels).
  bool detectAt(const Eigen::Matrix4d& wMf, Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right,
                std::string& problem);
  /// "left camera: features lost: point 2 ..." after a failed measure.
  const std::string& problem() const { return problem_; }
  void setDesired(const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right);
  StereoImagingOutcome finish();

 private:
  const sim::ArmWorld& world_;
  std::function<Eigen::Matrix4d()> flange_;
  std::array<std::unique_ptr<SimulatedImaging>, 2> cameras_;
  servo::PointMeasurement scratch_;  // the ideal pixels, unused: the controller takes the raw ones
  std::string problem_;
};

}  // namespace uvs::experiments
