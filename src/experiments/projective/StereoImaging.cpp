#include "experiments/projective/StereoImaging.h"

#include <Eigen/LU>

namespace uvs::experiments {

namespace {
vpHomogeneousMatrix toVisp(const Eigen::Matrix4d& T) {
  vpHomogeneousMatrix M;
  for (unsigned r = 0; r < 4; ++r)
    for (unsigned c = 0; c < 4; ++c) M[r][c] = T(r, c);
  return M;
}
const char* kSide[2] = {"left", "right"};
}  // namespace

camera::UnifiedRadTanCamera rigCamera(const camera::PosedCamera& c) {
  const camera::UnifiedCamera ideal(c.K(0, 0), c.K(1, 1), c.K(0, 2), c.K(1, 2), 0.0, static_cast<int>(c.width),
                            static_cast<int>(c.height));
  return camera::UnifiedRadTanCamera(ideal, camera::RadTanDistortion(), c.K(0, 1));
}

CameraConfig rigCameraConfig(const camera::PosedCamera& c) {
  CameraConfig cc;
  cc.px = c.K(0, 0);
  cc.py = c.K(1, 1);
  cc.u0 = c.K(0, 2);
  cc.v0 = c.K(1, 2);
  cc.xi = 0.0;
  cc.skew = c.K(0, 1);
  cc.width = static_cast<int>(c.width);
  cc.height = static_cast<int>(c.height);
  return cc;
}

StereoImaging::StereoImaging(const MeasurementConfig& config, const sim::ArmWorld& world,
                             std::function<Eigen::Matrix4d()> wMf, const std::vector<Eigen::Matrix4d>& views,
                             std::uint64_t seed, const std::array<std::filesystem::path, 2>& videos,
                             const std::array<std::filesystem::path, 2>& frame_folders)
    : world_(world), flange_(std::move(wMf)) {
  const Eigen::Index n = static_cast<Eigen::Index>(world.markers.size());
  Eigen::Matrix3Xd markers(3, n);
  for (Eigen::Index i = 0; i < n; ++i) markers.col(i) = world.markers[static_cast<std::size_t>(i)];
  const camera::PosedCamera* rig[2] = {&world.rig.left, &world.rig.right};
  // The middle of the camera centres, in the flange frame at the first view.
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();
  for (const camera::PosedCamera* c : rig) {
    const Eigen::Matrix4d wMc = c->cMw.inverse();
    middle += 0.5 * (views.front().inverse() * wMc.col(3)).head<3>();
  }
  std::vector<vpHomogeneousMatrix> cMf;  // every camera at every view: the dots must stay apart in all
  for (const Eigen::Matrix4d& wTf : views)
    for (const camera::PosedCamera* c : rig) cMf.push_back(toVisp(c->cMw * wTf));
  MeasurementConfig cfg = config;
  if (cfg.dot_radius_m <= 0.0) cfg.dot_radius_m = automaticDotRadius(markers, cMf);
  for (int k = 0; k < 2; ++k) {
    const Eigen::Matrix4d cTw = rig[k]->cMw;
    cameras_[static_cast<std::size_t>(k)] = std::make_unique<SimulatedImaging>(
        cfg, rigCamera(*rig[k]), markers, cMf, middle, [this, cTw] { return toVisp(cTw * flange_()); },
        seed * 2 + static_cast<std::uint64_t>(k), Eigen::Matrix2Xd(), videos[static_cast<std::size_t>(k)],
        frame_folders[static_cast<std::size_t>(k)]);
  }
}

StereoImaging::~StereoImaging() = default;

bool StereoImaging::measure(Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right) {
  problem_.clear();
  Eigen::Matrix2Xd* out[2] = {&left, &right};
  bool ok = true;
  for (int k = 0; k < 2; ++k) {  // both frames every period, so that the two recordings stay in step
    SimulatedImaging& cam = *cameras_[static_cast<std::size_t>(k)];
    const bool found = cam.source().measure(scratch_);
    *out[k] = cam.images().detected();  // raw pixels: the uncalibrated method's measurement
    if (!found && ok) problem_ = std::string(kSide[k]) + " camera: " + cam.images().problem();
    ok = ok && found;
  }
  return ok;
}

bool StereoImaging::detectAt(const Eigen::Matrix4d& wMf, Eigen::Matrix2Xd& left, Eigen::Matrix2Xd& right,
                             std::string& problem) {
  const camera::PosedCamera* rig[2] = {&world_.rig.left, &world_.rig.right};
  Eigen::Matrix2Xd* out[2] = {&left, &right};
  for (int k = 0; k < 2; ++k) {
    Eigen::Matrix2Xd ideal;
    if (!cameras_[static_cast<std::size_t>(k)]->detectAt(toVisp(rig[k]->cMw * wMf), ideal, *out[k],
                                                         problem)) {
      problem = std::string(kSide[k]) + " camera: " + problem;
      return false;
    }
  }
  return true;
}

void StereoImaging::setDesired(const Eigen::Matrix2Xd& left, const Eigen::Matrix2Xd& right) {
  if (imaging::FrameRecorder* r = cameras_[0]->recorder()) r->setDesired(left);
  if (imaging::FrameRecorder* r = cameras_[1]->recorder()) r->setDesired(right);
}

StereoImagingOutcome StereoImaging::finish() { return {cameras_[0]->finish(), cameras_[1]->finish()}; }

}  // namespace uvs::experiments
