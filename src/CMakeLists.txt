# One library per layer (see README, "Library targets").
uvs_add_library(camera
  SOURCES camera/UnifiedCamera.cpp camera/PinholeCamera.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS visp_core)

uvs_add_library(servo
  SOURCES servo/FeaturePointUnified.cpp servo/IbvsLaw.cpp servo/BroydenJacobian.cpp servo/EyeInHandLoop.cpp servo/IbvsController.cpp
  PUBLIC_DEPS uvs::camera visp_core visp_visual_features visp_vs visp_robot)

uvs_add_library(geometry
  SOURCES geometry/TwoView.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS opencv_core opencv_calib3d)

uvs_add_library(planning
  SOURCES planning/Polynomial.cpp planning/PolynomialPath.cpp planning/Planner.cpp planning/PlannedTrajectory.cpp
  PUBLIC_DEPS uvs::camera Eigen3::Eigen
  PRIVATE_DEPS NLopt::nlopt)

uvs_add_library(homography
  SOURCES homography/Homography.cpp homography/HomographyServo.cpp homography/HomographyController.cpp
  PUBLIC_DEPS uvs::servo Eigen3::Eigen visp_core visp_visual_features
  PRIVATE_DEPS opencv_core opencv_calib3d)

uvs_add_library(projective
  SOURCES projective/ProjectiveGeometry.cpp projective/ProjectiveKinematics.cpp projective/JointFrameManifold.cpp
          projective/Calibration.cpp projective/ProjectiveServo.cpp
  PUBLIC_DEPS Eigen3::Eigen Ceres::ceres)

uvs_add_library(arm
  SOURCES arm/ImageJacobians.cpp arm/ArmServoController.cpp
  PUBLIC_DEPS uvs::projective uvs::servo uvs::camera Eigen3::Eigen)

uvs_add_library(report
  SOURCES report/RunFolder.cpp report/Plot.cpp report/Csv.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json
  PRIVATE_DEPS mgl)

uvs_add_library(sim
  SOURCES sim/ScenarioReader.cpp sim/CommonConfig.cpp sim/PlanScenario.cpp sim/PlanSimulation.cpp sim/PlanReport.cpp sim/HomographyScenario.cpp sim/HomographySimulation.cpp sim/ArmSimulation.cpp sim/ProjectiveCalibrationRun.cpp sim/ArmServo.cpp sim/ProjectiveServoRun.cpp sim/ProjectiveServoStudy.cpp sim/IbvsScenario.cpp sim/IbvsSimulation.cpp sim/IbvsReport.cpp sim/Random.cpp sim/SimulatedCamera.cpp
  PUBLIC_DEPS uvs::servo uvs::planning uvs::geometry uvs::homography uvs::projective uvs::arm uvs::report nlohmann_json::nlohmann_json visp_robot
  PRIVATE_DEPS yaml-cpp)

# uvs::uvs brings every layer.
add_library(uvs_all INTERFACE)
add_library(uvs::uvs ALIAS uvs_all)
set_target_properties(uvs_all PROPERTIES EXPORT_NAME uvs)
target_link_libraries(uvs_all INTERFACE uvs::camera uvs::servo uvs::geometry uvs::planning uvs::homography uvs::projective uvs::arm uvs::report uvs::sim)
install(TARGETS uvs_all EXPORT uvsTargets)
