#pragma once
/// \file Config.h
/// Scenario pieces shared by the simulations: camera, camera poses, noise.

#include <visp3/core/vpHomogeneousMatrix.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "uvs/camera/UnifiedRadTanCamera.h"
#include "uvs/camera/UnifiedCamera.h"
#include "uvs/sim/ArmSimulation.h"
#include "uvs/servo/IbvsController.h"
#include "uvs/sim/Faults.h"
#include "uvs/sim/Random.h"
#include "uvs/io/ScenarioReader.h"

namespace uvs::experiments {

/// The `arm` key of the arm experiments.
inline constexpr io::NamedValue<sim::ArmKind> kArms[] = {{"puma560", sim::ArmKind::puma560},
                                                         {"viper850", sim::ArmKind::viper850}};

/// Keys: px, py, u0, v0 (pixels), xi, width, height (pixels); a real lens: skew (pixels),
/// distortion {k1, k2, p1, p2} (radial-tangential on the normalised unified coordinates); or another
/// central model inline: model (`unified`, the default with the keys above; `kannala-brandt` with fx, fy,
/// cx, cy, k1..k4; `double-sphere` with fx, fy, cx, cy, xi, alpha; `eucm` with fx, fy, cx, cy, alpha, beta),
/// width, height; or calibration: a file of any format io/CameraCalibrationFile.h reads (relative to the
/// scenario's folder) that gives all of them, with calibration_camera (kalibr entry, default cam0).
///
/// The unified model: the controllers use make(), the ideal camera, and images are rendered and undistorted
/// with makeReal(). Another model (`model` set): the controllers, the renderer and the detectors all use it,
/// in its own pixels. controller() and sensor() give the two for either.
struct CameraConfig {
  double px = 400.0, py = 400.0, u0 = 400.0, v0 = 300.0, xi = 1.0;
  int width = 800, height = 600;
  double skew = 0.0;
  camera::RadTanDistortion distortion;
  std::string calibration;  ///< the file as resolved; empty when none
  std::string calibration_camera = "cam0";
  void read(io::ObjectReader r);
  nlohmann::json toJson() const;
  /// A model other than the unified one (Kannala-Brandt, Double Sphere, EUCM), or null.
  std::shared_ptr<const camera::CentralCamera> model;
  bool unified() const { return !model; }
  /// The unified camera. \throws std::logic_error when the camera is another model.
  camera::UnifiedCamera make() const;
  camera::UnifiedRadTanCamera makeReal() const { return camera::UnifiedRadTanCamera(make(), distortion, skew); }
  /// The camera the controllers and the planner work with: make() or the model.
  camera::AnyCamera controller() const;
  /// The camera that takes the images: makeReal() or the model.
  camera::AnyCamera sensor() const;
  /// The model's name (`unified` for the unified one).
  std::string modelName() const { return model ? model->model() : "unified"; }
  /// For titles: "xi = 1" for the unified camera, the model's name otherwise.
  std::string label() const;
};

/// Intrinsics alone (px, py, u0, v0), e.g. the controller's estimate of a camera.
/// An estimate of a camera's pinhole part (the `estimated_camera` block: px, py, u0, v0). It estimates the
/// scenario's camera, of the image given: the focal lengths within 100 times the image's larger side, the
/// principal point within one image size of the image.
struct IntrinsicsConfig {
  double px = 400.0, py = 400.0, u0 = 400.0, v0 = 300.0;
  void read(io::ObjectReader r, int width, int height);
  nlohmann::json toJson() const;
};

/// Pose of a camera in the world frame, wMc. Keys: position [x, y, z] (m),
/// axis [x, y, z] (any non-zero length; normalised), angle_deg.
/// The rotation is wRc = exp(angle [axis]x).
struct PoseConfig {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double angle_deg = 0.0;
  void read(io::ObjectReader r);
  nlohmann::json toJson() const;
  vpHomogeneousMatrix wMc() const;
};

/// Pixel noise added to every measured image point. Keys: model
/// ("uniform": each coordinate uniform in [-amplitude_px, amplitude_px];
/// "gaussian": standard deviation amplitude_px), amplitude_px.
struct NoiseConfig {
  sim::PixelNoise::Model model = sim::PixelNoise::Model::uniform;
  double amplitude_px = 0.0;
  sim::PixelNoise pixelNoise() const { return {model, amplitude_px}; }
  void read(io::ObjectReader r);
  nlohmann::json toJson() const;
};

/// What a real loop meets (sim/Faults.h), the `faults` block of the eye-in-hand scenarios: latency_periods,
/// drop_rate, outlier_rate, outlier_px [min, max], swap_rate, occlusion [{feature (1-based), from_s, to_s}]
/// (the measurement's), actuation_delay_periods, max_speed [linear m/s, angular rad/s] and max_acceleration
/// [linear m/s², angular rad/s²] (the robot's, each axis clipped by its drives; 0: none); for an arm
/// (`joints`), max_joint_speed (rad/s) and max_acceleration (rad/s², one number), every joint. With `compensation` (true by default) the controller is told the robot's delay and
/// limits and handles the faults (IbvsControllerOptions: delay compensation, robust weighting, acceleration
/// limits); false runs the same faults on the plain controller.
struct FaultsConfig : sim::LoopFaults {
  bool joints = false;  ///< read and written for an arm (`max_acceleration` one number, `max_joint_speed`)
  /// With `joints` set first, the arm's form of the limits.
  void read(io::ObjectReader r);
  /// \throws InputError (through r) when an occlusion names a feature the scene of n features lacks.
  void checkFeatures(const io::ObjectReader& r, std::size_t n) const;
  nlohmann::json toJson() const;
};

/// A number for a summary file: null when not finite (JSON has no infinity or NaN).
nlohmann::json finiteOrNull(double x);

/// A rotation as its θu vector (rad), what the run files write for an orientation.
Eigen::Vector3d thetaU(const Eigen::Matrix3d& R);

/// The summary's `faults` entry: the configuration and what the loop met (counts of the source and plant).
nlohmann::json faultsJson(const FaultsConfig& faults, const sim::FaultyPointSource* source,
                          const sim::FaultySimulatorCamera& robot, const servo::IbvsController* controller);

/// Checks that every point (world frame) is projectable by `camera` and
/// inside its image shrunk by margin_px, seen from the camera pose wMc.
/// \throws InputError "<source>: <pose_name>: point <i> ..." on the first failure.
void checkPointsVisible(const std::string& source, const std::string& pose_name, const camera::CentralCamera& camera,
                        const std::vector<Eigen::Vector3d>& points, const vpHomogeneousMatrix& wMc,
                        double margin_px = 0.0);

/// The keys every scenario starts with: name, description (strings) and seed (integer >= 0).
void readScenarioHeader(io::ObjectReader& r, std::string& name, std::string& description, std::uint64_t& seed);

/// Degrees per radian, for the keys and columns that say _deg.
constexpr double kDeg = EIGEN_PI / 180.0;
/// Six joint angles (rad) as a JSON list of degrees.
nlohmann::json degreesJson(const Eigen::Matrix<double, 6, 1>& q);
/// A number as printf's %g writes it (gains and levels in file names and labels).
std::string numberText(double value);

/// Angle of the relative rotation between two poses, in degrees, and the
/// distance between their origins, in metres.
double rotationErrorDeg(const vpHomogeneousMatrix& aMb, const vpHomogeneousMatrix& aMc);
double translationError(const vpHomogeneousMatrix& aMb, const vpHomogeneousMatrix& aMc);

}  // namespace uvs::experiments
