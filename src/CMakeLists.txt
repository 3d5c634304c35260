# One library per layer (see docs/library.md): folder include/uvs/<layer>/, target uvs::<layer>, namespace uvs::<layer>.

# uvs::common: the vocabulary every layer shares (Status, the input-error types, Vector6d, skew), header-only.
add_library(uvs_common INTERFACE)
add_library(uvs::common ALIAS uvs_common)
set_target_properties(uvs_common PROPERTIES EXPORT_NAME common)
target_compile_features(uvs_common INTERFACE cxx_std_17)
target_include_directories(uvs_common INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(uvs_common INTERFACE Eigen3::Eigen)
install(TARGETS uvs_common EXPORT uvsTargets)

uvs_add_library(camera
  SOURCES camera/CentralCamera.cpp camera/PinholeCamera.cpp camera/UnifiedCamera.cpp camera/UnifiedRadTanCamera.cpp
          camera/KannalaBrandtCamera.cpp camera/DoubleSphereCamera.cpp camera/EnhancedUnifiedCamera.cpp camera/OpenCvPinholeCamera.cpp camera/CameraFactory.cpp
  PUBLIC_DEPS uvs::common Eigen3::Eigen
  PRIVATE_DEPS visp_core Ceres::ceres)

uvs_add_library(servo
  SOURCES servo/FeaturePointUnified.cpp servo/IbvsLaw.cpp servo/BroydenJacobian.cpp servo/EyeInHandLoop.cpp servo/IbvsController.cpp servo/FaultHandling.cpp
  PUBLIC_DEPS uvs::camera visp_core visp_visual_features visp_vs visp_robot)

uvs_add_library(geometry
  SOURCES geometry/TwoView.cpp geometry/TwoViewBundleAdjustment.cpp geometry/TwoViewCalibration.cpp
  PUBLIC_DEPS uvs::camera Eigen3::Eigen
  PRIVATE_DEPS opencv_core opencv_calib3d Ceres::ceres)

uvs_add_library(planning
  SOURCES planning/Polynomial.cpp planning/PolynomialPath.cpp planning/Planner.cpp planning/PlannedTrajectory.cpp planning/RobustCertificate.cpp
          planning/TwoViewEstimation.cpp planning/UncertaintyRegion.cpp planning/TwoViewPlanning.cpp
  PUBLIC_DEPS uvs::geometry uvs::servo uvs::camera Eigen3::Eigen
  PRIVATE_DEPS NLopt::nlopt)

uvs_add_library(homography
  SOURCES homography/Homography.cpp homography/HomographyServo.cpp homography/HomographyController.cpp
    homography/VisibilityEvidence.cpp
  PUBLIC_DEPS uvs::servo Eigen3::Eigen visp_core visp_visual_features
  PRIVATE_DEPS opencv_core opencv_calib3d)

uvs_add_library(projective
  SOURCES projective/ProjectiveGeometry.cpp projective/ProjectiveKinematics.cpp projective/JointFrameManifold.cpp
          projective/Calibration.cpp projective/ChainCost.cpp projective/MetricUpgrade.cpp projective/ProjectiveServo.cpp
  PUBLIC_DEPS Eigen3::Eigen Ceres::ceres)

uvs_add_library(arm
  SOURCES arm/ImageJacobians.cpp arm/ArmServoController.cpp arm/GoalPath.cpp
  PUBLIC_DEPS uvs::projective uvs::servo uvs::camera Eigen3::Eigen)

uvs_add_library(imaging
  SOURCES imaging/Renderer.cpp imaging/RecordedFrames.cpp imaging/DotTracker.cpp imaging/AprilTagCorners.cpp
          imaging/ImagePointSource.cpp imaging/FrameRecorder.cpp imaging/Targets.cpp
  PUBLIC_DEPS uvs::camera uvs::servo visp_core
  PRIVATE_DEPS visp_blob visp_detection visp_io opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_aruco
               opencv_calib3d)

uvs_add_library(report
  SOURCES report/RunFolder.cpp report/Plot.cpp report/Csv.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json
  PRIVATE_DEPS mgl)

uvs_add_library(io
  SOURCES io/ScenarioReader.cpp io/ProjectiveModelFile.cpp io/CameraCalibrationFile.cpp
  PUBLIC_DEPS uvs::projective uvs::camera Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp opencv_core visp_core)

uvs_add_library(study
  SOURCES study/Study.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json
  PRIVATE_DEPS uvs::report)
find_package(Threads REQUIRED)
target_link_libraries(uvs_study PUBLIC Threads::Threads)

uvs_add_library(sim
  SOURCES sim/Random.cpp sim/SimulatedCamera.cpp sim/Faults.cpp sim/ArmSimulation.cpp sim/ArmWorld.cpp
  PUBLIC_DEPS uvs::arm uvs::servo uvs::homography uvs::projective uvs::camera uvs::imaging visp_core visp_robot)

# What only the command-line program needs (scenario, run, report of each experiment): not installed.
add_library(uvs_experiments STATIC
  experiments/common/Config.cpp experiments/common/Imaging.cpp
  experiments/ibvs/IbvsScenario.cpp experiments/ibvs/IbvsRun.cpp experiments/ibvs/IbvsReport.cpp experiments/ibvs/BiasStudy.cpp
  experiments/plan/PlanScenario.cpp experiments/plan/PlanRun.cpp experiments/plan/PlanReport.cpp
  experiments/plan/PlanStudy.cpp experiments/plan/PhotoPlan.cpp
  experiments/homography/HomographyScenario.cpp experiments/homography/HomographyRun.cpp experiments/homography/HomographyReport.cpp
  experiments/homography/HomographyStudy.cpp
  experiments/projective/CalibrationScenario.cpp experiments/projective/CalibrationRun.cpp experiments/projective/CalibrationReport.cpp experiments/projective/ServoLoop.cpp experiments/projective/StereoImaging.cpp experiments/projective/ServoScenario.cpp experiments/projective/ServoRun.cpp experiments/projective/ServoReport.cpp
  experiments/projective/ServoStudy.cpp
  experiments/replay/Replay.cpp)
add_library(uvs::experiments ALIAS uvs_experiments)
uvs_target_defaults(uvs_experiments)
target_include_directories(uvs_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uvs_experiments PRIVATE visp_io opencv_core opencv_imgproc opencv_imgcodecs PUBLIC uvs::imaging uvs::sim uvs::io uvs::study uvs::planning uvs::geometry uvs::homography uvs::report)

# uvs::uvs brings every layer.
add_library(uvs_all INTERFACE)
add_library(uvs::uvs ALIAS uvs_all)
set_target_properties(uvs_all PROPERTIES EXPORT_NAME uvs)
target_link_libraries(uvs_all INTERFACE uvs::common uvs::camera uvs::servo uvs::geometry uvs::planning uvs::homography uvs::projective uvs::arm uvs::imaging uvs::io uvs::report uvs::sim uvs::study)
install(TARGETS uvs_all EXPORT uvsTargets)
