// Every public options struct refuses a bad value, and the message names the field (or option) at fault.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>

#include "uvs/arm/ArmInterfaces.h"
#include "uvs/arm/ArmServoController.h"
#include "uvs/arm/GoalPath.h"
#include "uvs/arm/ImageJacobians.h"
#include "uvs/common/Error.h"
#include "uvs/geometry/TwoView.h"
#include "uvs/geometry/TwoViewBundleAdjustment.h"
#include "uvs/homography/HomographyController.h"
#include "uvs/homography/HomographyServo.h"
#include "uvs/homography/VisibilityEvidence.h"
#include "uvs/imaging/Detection.h"
#include "uvs/imaging/Renderer.h"
#include "uvs/planning/Planner.h"
#include "uvs/planning/RobustCertificate.h"
#include "uvs/planning/TwoViewPlanner.h"
#include "uvs/projective/Calibration.h"
#include "uvs/projective/MetricUpgrade.h"
#include "uvs/projective/ProjectiveServo.h"
#include "uvs/servo/BroydenJacobian.h"
#include "uvs/servo/EyeInHandLoop.h"
#include "uvs/servo/IbvsController.h"
#include "uvs/servo/FaultHandling.h"
#include "uvs/servo/IbvsLaw.h"
#include "uvs/sim/ArmWorld.h"
#include "uvs/sim/Faults.h"
#include "uvs/study/Study.h"

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// f() must throw E (std::invalid_argument unless told) with a message that contains `field`.
template <class E = std::invalid_argument, class F>
void expectRefusal(F&& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "accepted a bad " << field;
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

// --- servo --------------------------------------------------------------------------------------------------

TEST(Options, IbvsLawOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::servo::IbvsLawOptions{}.validate());
  {
    uvs::servo::IbvsLawOptions o;
    o.lambda = 0.0;
    expectRefusal([&] { o.validate(); }, "'lambda'");
  }
  {
    uvs::servo::IbvsLawOptions o;
    o.damping = kNaN;
    expectRefusal([&] { o.validate(); }, "'damping'");
  }
  {
    uvs::servo::IbvsLawOptions o;
    o.rank_tolerance = 1.0;
    expectRefusal([&] { o.validate(); }, "'rank_tolerance'");
  }
  {
    uvs::servo::IbvsLawOptions o;
    o.max_angular_speed = -1.0;
    expectRefusal([&] { o.validate(); }, "'max_angular_speed'");
  }
}

TEST(Options, IbvsControllerOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::servo::IbvsControllerOptions{}.validate());
  {
    uvs::servo::IbvsControllerOptions o;
    o.convergence_px = 0.0;
    expectRefusal([&] { o.validate(); }, "'convergence_px'");
  }
  {
    uvs::servo::IbvsControllerOptions o;
    o.convergence_px = kInf;
    expectRefusal([&] { o.validate(); }, "'convergence_px'");
  }
  {
    uvs::servo::IbvsControllerOptions o;  // the nested law's options are checked too
    o.law.rank_tolerance = 0.0;
    expectRefusal([&] { o.validate(); }, "'rank_tolerance'");
  }
}

TEST(Options, BroydenOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::servo::BroydenOptions{}.validate());
  {
    uvs::servo::BroydenOptions o;
    o.min_step = -1e-3;
    expectRefusal([&] { o.validate(); }, "'min_step'");
  }
  {
    uvs::servo::BroydenOptions o;
    o.weight = 0.0;
    expectRefusal([&] { o.validate(); }, "'weight'");
  }
  {
    uvs::servo::BroydenOptions o;
    o.weight = 1.5;
    expectRefusal([&] { o.validate(); }, "'weight'");
  }
}

TEST(Options, FaultHandlingOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::servo::FaultHandlingOptions{}.validate());
  for (int d : {-1, 65}) {
    uvs::servo::FaultHandlingOptions o;
    o.actuation_delay_periods = d;
    expectRefusal([&] { o.validate(); }, "'actuation_delay_periods'");
  }
  for (double s : {0.0, -1.0, kNaN, kInf}) {
    uvs::servo::FaultHandlingOptions o;
    o.robust_min_sigma_px = s;
    expectRefusal([&] { o.validate(); }, "'robust_min_sigma_px'");
  }
  // Held by every controller's options, which refuse it in turn.
  uvs::servo::IbvsControllerOptions ibvs;
  ibvs.faults.actuation_delay_periods = -1;
  expectRefusal([&] { ibvs.validate(); }, "'actuation_delay_periods'");
  uvs::homography::HomographyControllerOptions homography;
  homography.faults.robust_min_sigma_px = 0;
  expectRefusal([&] { homography.validate(); }, "'robust_min_sigma_px'");
  uvs::arm::ArmServoSettings arm;
  arm.faults.actuation_delay_periods = 100;
  expectRefusal([&] { arm.validate(); }, "'actuation_delay_periods'");
}

TEST(Options, MeasurementFaultsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::sim::MeasurementFaults{}.validate());
  auto refuse = [](auto set, const std::string& field) {
    uvs::sim::MeasurementFaults o;
    set(o);
    expectRefusal([&] { o.validate(); }, field);
  };
  refuse([](auto& o) { o.latency_periods = -1; }, "'latency_periods'");
  refuse([](auto& o) { o.latency_periods = 101; }, "'latency_periods'");
  refuse([](auto& o) { o.drop_rate = 1.0; }, "'drop_rate'");
  refuse([](auto& o) { o.drop_rate = kNaN; }, "'drop_rate'");
  refuse([](auto& o) { o.outlier_rate = 1.5; }, "'outlier_rate'");
  refuse([](auto& o) { o.outlier_min_px = 0.0; }, "'outlier_min_px'");
  refuse([](auto& o) { o.outlier_min_px = kInf; }, "'outlier_min_px'");
  refuse([](auto& o) { o.outlier_max_px = 10.0; }, "'outlier_max_px'");  // below the minimum, 20
  refuse([](auto& o) { o.swap_rate = -0.1; }, "'swap_rate'");
  refuse([](auto& o) { o.occlusions = {{0, 0.0, 1.0}, {-1, 0.0, 1.0}}; }, "'occlusions[1].feature'");
  refuse([](auto& o) { o.occlusions = {{2, 1.0, 1.0}}; }, "'occlusions[0].to_s'");
  refuse([](auto& o) { o.occlusions = {{2, -1.0, 1.0}}; }, "'occlusions[0].from_s'");
}

TEST(Options, ActuationFaultsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::sim::ActuationFaults{}.validate());
  for (int d : {-1, 101}) {
    uvs::sim::ActuationFaults o;
    o.delay_periods = d;
    expectRefusal([&] { o.validate(); }, "'delay_periods'");
    expectRefusal([&] { uvs::sim::FaultySimulatorCamera robot(o); }, "'delay_periods'");
    expectRefusal([&] { uvs::sim::FaultyArm arm(uvs::arm::Vector6::Zero(), 0.02, o); }, "'delay_periods'");
  }
  const std::pair<const char*, double uvs::sim::ActuationFaults::*> limits[] = {
      {"'max_linear_speed'", &uvs::sim::ActuationFaults::max_linear_speed},
      {"'max_angular_speed'", &uvs::sim::ActuationFaults::max_angular_speed},
      {"'max_linear_acceleration'", &uvs::sim::ActuationFaults::max_linear_acceleration},
      {"'max_angular_acceleration'", &uvs::sim::ActuationFaults::max_angular_acceleration},
      {"'max_joint_speed'", &uvs::sim::ActuationFaults::max_joint_speed},
      {"'max_joint_acceleration'", &uvs::sim::ActuationFaults::max_joint_acceleration}};
  for (const auto& [name, field] : limits)
    for (double x : {-1.0, kNaN, kInf}) {
      uvs::sim::ActuationFaults o;
      o.*field = x;
      expectRefusal([&] { o.validate(); }, name);
    }
}

TEST(Options, EyeInHandLoopLimitsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::servo::EyeInHandLoopLimits{}.validate());
  {
    uvs::servo::EyeInHandLoopLimits o;
    o.max_iterations = 0;
    expectRefusal([&] { o.validate(); }, "max_iterations");
  }
  {
    uvs::servo::EyeInHandLoopLimits o;
    o.max_time_s = kNaN;
    expectRefusal([&] { o.validate(); }, "max_time_s");
  }
}

// --- geometry -----------------------------------------------------------------------------------------------

TEST(Options, TwoViewOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::geometry::TwoViewOptions{}.validate());
  {
    uvs::geometry::TwoViewOptions o;
    o.focal_px = 0.0;
    expectRefusal([&] { o.validate(); }, "focal_px");
  }
  {
    uvs::geometry::TwoViewOptions o;
    o.ransac_threshold_px = kNaN;
    expectRefusal([&] { o.validate(); }, "ransac_threshold_px");
  }
  {
    uvs::geometry::TwoViewOptions o;
    o.plane_normal_prior = Eigen::Vector3d::Zero();
    expectRefusal([&] { o.validate(); }, "plane_normal_prior");
  }
}

TEST(Options, TwoViewBundleOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::geometry::TwoViewBundleOptions{}.validate());
  {
    uvs::geometry::TwoViewBundleOptions o;
    o.max_iterations = 0;
    expectRefusal([&] { o.validate(); }, "max_iterations");
  }
  {
    uvs::geometry::TwoViewBundleOptions o;
    o.min_range = -1.0;
    expectRefusal([&] { o.validate(); }, "min_range");
  }
}

TEST(Options, RotationSearchOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::geometry::RotationSearchOptions{}.validate());
  {
    uvs::geometry::RotationSearchOptions o;
    o.samples = 0;
    expectRefusal([&] { o.validate(); }, "samples");
  }
  {
    uvs::geometry::RotationSearchOptions o;
    o.separation_deg = 181.0;
    expectRefusal([&] { o.validate(); }, "separation_deg");
  }
  {
    uvs::geometry::RotationSearchOptions o;
    o.competitive = 0.0;
    expectRefusal([&] { o.validate(); }, "competitive");
  }
}

// --- planning -----------------------------------------------------------------------------------------------

TEST(Options, PlannerOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::planning::PlannerOptions{}.validate());
  {
    uvs::planning::PlannerOptions o;
    o.max_sigma = 1;  // below sigma = 2
    expectRefusal([&] { o.validate(); }, "'max_sigma'");
  }
  {
    uvs::planning::PlannerOptions o;
    o.samples = 3;
    expectRefusal([&] { o.validate(); }, "'samples'");
  }
  {
    uvs::planning::PlannerOptions o;
    o.starts = 6;
    expectRefusal([&] { o.validate(); }, "'starts'");
  }
  {
    uvs::planning::PlannerOptions o;
    o.xtol_rel = -1e-7;
    expectRefusal([&] { o.validate(); }, "'xtol_rel'");
  }
  {
    uvs::planning::PlannerOptions o;
    o.regularisation = kNaN;
    expectRefusal([&] { o.validate(); }, "'regularisation'");
  }
}

TEST(Options, PlanningProblemRefusesABadValueNamingIt) {
  // A new problem has no points, and is refused for it.
  const uvs::camera::UnifiedCamera paper(400, 400, 400, 300, 1.0, 800, 600);
  expectRefusal([&] { uvs::planning::PlanningProblem(paper).validate(); }, "point");
  auto valid = [&] {
    uvs::planning::PlanningProblem p(paper);
    p.points = Eigen::Vector3d(0.0, 0.0, 1.0);
    return p;
  };
  EXPECT_NO_THROW(valid().validate());
  {
    uvs::planning::PlanningProblem p = valid();
    p.length_scale = 0.0;
    expectRefusal([&] { p.validate(); }, "length_scale");
  }
  {
    uvs::planning::PlanningProblem p = valid();
    p.image_margin_px = -1.0;
    expectRefusal([&] { p.validate(); }, "image_margin_px");
  }
  {
    uvs::planning::PlanningProblem p = valid();
    p.min_depth = -0.01;
    expectRefusal([&] { p.validate(); }, "min_depth");
  }
  {
    uvs::planning::PlanningProblem p = valid();
    p.R_goal = 2.0 * Eigen::Matrix3d::Identity();
    expectRefusal([&] { p.validate(); }, "R_goal");
  }
  {
    uvs::planning::PlanningProblem p = valid();
    p.dead_zone = uvs::planning::DeadZone{Eigen::Vector2d(400.0, 300.0), 0.0};
    expectRefusal([&] { p.validate(); }, "dead_zone.radius_px");
  }
}

TEST(Options, TwoViewPlannerOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::planning::TwoViewPlannerOptions{}.validate());
  {
    uvs::planning::TwoViewPlannerOptions o;
    o.pixel_sigma_px = 0.0;
    expectRefusal([&] { o.validate(); }, "pixel_sigma_px");
  }
  {
    uvs::planning::TwoViewPlannerOptions o;  // the nested options are checked too
    o.two_view.focal_px = -1.0;
    expectRefusal([&] { o.validate(); }, "focal_px");
  }
  {
    uvs::planning::TwoViewPlannerOptions o;
    o.planner.samples = 3;
    expectRefusal([&] { o.validate(); }, "'samples'");
  }
  {
    uvs::planning::TwoViewPlannerOptions o;
    o.uncertainty.rounds = -1;
    expectRefusal([&] { o.validate(); }, "rounds");
  }
}

TEST(Options, UncertaintyOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::planning::UncertaintyOptions{}.validate());
  {
    uvs::planning::UncertaintyOptions o;
    o.confidence_sigma = 0.0;
    expectRefusal([&] { o.validate(); }, "confidence_sigma");
  }
  {
    uvs::planning::UncertaintyOptions o;
    o.rounds = -1;
    expectRefusal([&] { o.validate(); }, "rounds");
  }
  {
    uvs::planning::UncertaintyOptions o;
    o.focal_sigma_rel = 0.5;
    expectRefusal([&] { o.validate(); }, "focal_sigma_rel");
  }
}

TEST(Options, TwoViewPlanConstraintsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::planning::TwoViewPlanConstraints{}.validate());
  {
    uvs::planning::TwoViewPlanConstraints o;
    o.obstacles.push_back(uvs::planning::Obstacle{Eigen::Vector3d(0.0, 0.0, 0.5), 0.0});
    expectRefusal([&] { o.validate(); }, "obstacles");
  }
  {
    uvs::planning::TwoViewPlanConstraints o;
    o.dead_zone = uvs::planning::DeadZone{Eigen::Vector2d(kNaN, 300.0), 10.0};
    expectRefusal([&] { o.validate(); }, "dead_zone");
  }
  {
    uvs::planning::TwoViewPlanConstraints o;
    o.min_depth = -0.1;
    expectRefusal([&] { o.validate(); }, "min_depth");
  }
}

TEST(Options, ScaleSourceRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::planning::ScaleSource{}.validate());
  EXPECT_NO_THROW(uvs::planning::ScaleSource::robotMotion(0.6, 0.02).validate());
  expectRefusal([] { uvs::planning::ScaleSource::robotMotion(0.0).validate(); }, "baseline_m");
  expectRefusal([] { uvs::planning::ScaleSource::robotMotion(0.6, 1.0).validate(); }, "relative_error");
  expectRefusal([] { uvs::planning::ScaleSource::knownObject(Eigen::Matrix3Xd::Zero(3, 1)).validate(); },
                "object_points");
}

// --- homography ---------------------------------------------------------------------------------------------

TEST(Options, HomographyServoOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::homography::HomographyServoOptions{}.validate());
  {
    uvs::homography::HomographyServoOptions o;
    o.detection.sigma = 0.0;  // a given sigma of 0 is allowed
    EXPECT_NO_THROW(o.validate());
  }
  for (const double value : {-1e-3, kNaN, kInf}) {
    uvs::homography::HomographyServoOptions o;
    o.detection.sigma = value;
    expectRefusal([&] { o.validate(); }, "'detection.sigma'");
  }
  {
    uvs::homography::HomographyServoOptions o;
    o.lambda_f = 0.0;
    expectRefusal([&] { o.validate(); }, "'lambda_f'");
  }
  {
    uvs::homography::HomographyServoOptions o;
    o.switched_weight = 1.0;
    expectRefusal([&] { o.validate(); }, "'switched_weight'");
  }
}

TEST(Options, HomographyControllerOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::homography::HomographyControllerOptions{}.validate());
  {
    uvs::homography::HomographyControllerOptions o;
    o.convergence = 0.0;
    expectRefusal([&] { o.validate(); }, "'convergence'");
  }
  {
    uvs::homography::HomographyControllerOptions o;
    o.average_weight = 0.0;
    expectRefusal([&] { o.validate(); }, "'average_weight'");
  }
  {
    uvs::homography::HomographyControllerOptions o;
    o.convergence_sigmas = -1.0;
    expectRefusal([&] { o.validate(); }, "'convergence_sigmas'");
  }
  {
    uvs::homography::HomographyControllerOptions o;  // the nested servo options are checked too
    o.servo.detection.sigma = -1.0;
    expectRefusal([&] { o.validate(); }, "'detection.sigma'");
  }
}

// --- imaging ------------------------------------------------------------------------------------------------

TEST(Options, DotTrackerOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::imaging::DotTrackerOptions{}.validate());
  {
    uvs::imaging::DotTrackerOptions o;
    o.merge_area_ratio = 1.0;
    expectRefusal([&] { o.validate(); }, "merge_area_ratio");
  }
  {
    uvs::imaging::DotTrackerOptions o;
    o.merge_distance_px = -1.0;
    expectRefusal([&] { o.validate(); }, "merge_distance_px");
  }
  {
    uvs::imaging::DotTrackerOptions o;
    o.size_precision = 1.5;
    expectRefusal([&] { o.validate(); }, "size_precision");
  }
}

TEST(Options, SensorModelRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::imaging::SensorModel{}.validate());
  EXPECT_NO_THROW(uvs::imaging::SensorModel::typical().validate());
  {
    uvs::imaging::SensorModel o;
    o.supersampling = 0;
    expectRefusal([&] { o.validate(); }, "supersampling");
  }
  {
    uvs::imaging::SensorModel o;
    o.vignetting = 1.0;
    expectRefusal([&] { o.validate(); }, "vignetting");
  }
  {
    uvs::imaging::SensorModel o;
    o.dead_zone_centre = Eigen::Vector2d(kNaN, 0.0);
    expectRefusal([&] { o.validate(); }, "dead_zone_centre");
  }
}

// --- projective ---------------------------------------------------------------------------------------------

TEST(Options, CalibrationOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::projective::CalibrationOptions{}.validate());
  {
    uvs::projective::CalibrationOptions o;
    o.max_iterations = 0;
    expectRefusal([&] { o.validate(); }, "'max_iterations'");
  }
  {
    uvs::projective::CalibrationOptions o;
    o.function_tolerance = 0.0;
    expectRefusal([&] { o.validate(); }, "'function_tolerance'");
  }
  {
    uvs::projective::CalibrationOptions o;
    o.parameter_tolerance = std::numeric_limits<double>::infinity();
    expectRefusal([&] { o.validate(); }, "'parameter_tolerance'");
  }
}

TEST(Options, ProjectiveServoOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::projective::ProjectiveServoOptions{}.validate());
  {
    uvs::projective::ProjectiveServoOptions o;
    o.lambda = 0.0;
    expectRefusal([&] { o.validate(); }, "'lambda'");
  }
  {
    uvs::projective::ProjectiveServoOptions o;
    o.adaptive = true;
    o.lambda_inf = 1.0;  // above lambda = 0.5
    expectRefusal([&] { o.validate(); }, "'lambda_inf'");
  }
  {
    uvs::projective::ProjectiveServoOptions o;
    o.damping = -1.0;
    expectRefusal([&] { o.validate(); }, "'damping'");
  }
}

TEST(Options, ImageInverseOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::projective::ImageInverseOptions{}.validate());
  {
    uvs::projective::ImageInverseOptions o;
    o.random_starts = -1;
    expectRefusal([&] { o.validate(); }, "'random_starts'");
  }
  {
    uvs::projective::ImageInverseOptions o;
    o.max_iterations = 0;
    expectRefusal([&] { o.validate(); }, "'max_iterations'");
  }
  {
    uvs::projective::ImageInverseOptions o;
    o.max_rms_px = 0.0;
    expectRefusal([&] { o.validate(); }, "'max_rms_px'");
  }
}

// --- arm ----------------------------------------------------------------------------------------------------

TEST(Options, JointLimitsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::arm::JointLimits{}.validate());
  {
    uvs::arm::JointLimits o;
    o.min(2) = 1.0;
    o.max(2) = 0.0;
    expectRefusal([&] { o.validate(); }, "joint 3");
    expectRefusal([&] { o.validate(); }, "min");
  }
  {
    uvs::arm::JointLimits o;
    o.max(0) = kNaN;
    expectRefusal([&] { o.validate(); }, "joint 1");
  }
}

TEST(Options, ResectionOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::planning::ResectionOptions{}.validate());
  uvs::planning::ResectionOptions o;
  o.max_iterations = 0;
  expectRefusal([&] { o.validate(); }, "'max_iterations'");
  expectRefusal([&] { uvs::planning::resectFromBearings(Eigen::Matrix3Xd::Random(3, 5), Eigen::Matrix3Xd::Random(3, 5), {}, o); },
                "'max_iterations'");
}

TEST(Options, MetricUpgradeOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::projective::MetricUpgradeOptions{}.validate());
  for (double x : {0.0, 1.0, kNaN}) {
    uvs::projective::MetricUpgradeOptions o;
    o.null_floor = x;
    expectRefusal([&] { o.validate(); }, "::null_floor");
  }
  for (double x : {1.0, 0.5, kNaN}) {
    uvs::projective::MetricUpgradeOptions o;
    o.min_gap = x;
    expectRefusal([&] { o.validate(); }, "::min_gap");
  }
}

TEST(Options, BroydenImageJacobianOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::arm::BroydenImageJacobianOptions{}.validate());
  uvs::arm::BroydenImageJacobianOptions o;
  o.max_renewals = -1;
  expectRefusal([&] { o.validate(); }, "'max_renewals'");
  expectRefusal([&] { uvs::arm::BroydenImageJacobian(Eigen::MatrixXd::Identity(12, 6), o); }, "'max_renewals'");
  uvs::arm::BroydenImageJacobianOptions w;
  w.update.weight = 0.0;
  expectRefusal([&] { w.validate(); }, "'weight'");
}

TEST(Options, FalseSolutionDetectorOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::homography::FalseSolutionDetectorOptions{}.validate());
  for (double x : {-1.0, kNaN, kInf}) {
    uvs::homography::FalseSolutionDetectorOptions a, b;
    a.threshold = x;
    expectRefusal([&] { uvs::homography::FalseSolutionDetector d(a); }, "'threshold'");
    b.drift = x;
    expectRefusal([&] { uvs::homography::FalseSolutionDetector d(b); }, "'drift'");
  }
}

TEST(Options, GoalPathOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::arm::GoalPathOptions{}.validate());
  for (double x : {-1.0, kNaN, kInf}) {
    uvs::arm::GoalPathOptions a, b, c;
    a.max_joint_speed = x;
    expectRefusal([&] { a.validate(); }, "::max_joint_speed");
    b.duration_s = x;
    expectRefusal([&] { b.validate(); }, "::duration_s");
    c.margin_px = x;
    expectRefusal([&] { c.validate(); }, "::margin_px");
  }
  uvs::arm::GoalPathOptions o;
  o.samples = 1;
  expectRefusal([&] { o.validate(); }, "::samples");
}

TEST(Options, ArmServoSettingsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::arm::ArmServoSettings{}.validate());
  {
    uvs::arm::ArmServoSettings o;
    o.dt = 0.0;
    expectRefusal([&] { o.validate(); }, "::dt");
  }
  {
    uvs::arm::ArmServoSettings o;
    o.diverged_px = 0.01;  // below stop_px = 0.05
    expectRefusal([&] { o.validate(); }, "diverged_px");
  }
  {
    uvs::arm::ArmServoSettings o;
    o.stall_decrease = 1.0;
    expectRefusal([&] { o.validate(); }, "stall_decrease");
  }
  {
    uvs::arm::ArmServoSettings o;  // the nested law and limits are checked too
    o.law.lambda = -1.0;
    expectRefusal([&] { o.validate(); }, "'lambda'");
  }
  {
    uvs::arm::ArmServoSettings o;
    o.limits.min(5) = 0.0;
    o.limits.max(5) = 0.0;
    expectRefusal([&] { o.validate(); }, "joint 6");
  }
}

// --- sim ----------------------------------------------------------------------------------------------------

TEST(Options, MiscalibrationRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::sim::Miscalibration{}.validate());
  {
    uvs::sim::Miscalibration o;
    o.intrinsics = -0.01;
    expectRefusal([&] { o.validate(); }, "'intrinsics'");
  }
  {
    uvs::sim::Miscalibration o;
    o.link_lengths = kNaN;
    expectRefusal([&] { o.validate(); }, "'link_lengths'");
  }
  {
    uvs::sim::Miscalibration o;
    o.rig_rotation_deg = 90.0;
    expectRefusal([&] { o.validate(); }, "'rig_rotation_deg'");
  }
}

// --- study --------------------------------------------------------------------------------------------------

TEST(Options, StudyPlanRefusesABadValueNamingIt) {
  // StudyPlan is command-line input: it throws common::InputError (a std::runtime_error, not a
  // std::invalid_argument) naming the option (--trials, --jobs, --shard).
  EXPECT_NO_THROW(uvs::study::StudyPlan{}.validate());
  {
    uvs::study::StudyPlan o;
    o.trials = 0;
    expectRefusal<uvs::common::InputError>([&] { o.validate(); }, "--trials");
  }
  {
    uvs::study::StudyPlan o;
    o.jobs = -1;
    expectRefusal<uvs::common::InputError>([&] { o.validate(); }, "--jobs");
  }
  {
    uvs::study::StudyPlan o;
    o.shard_index = 1;  // not below shard_count = 1
    expectRefusal<uvs::common::InputError>([&] { o.validate(); }, "--shard");
  }
}

TEST(Options, ValleyOptionsRefusesABadValueNamingIt) {
  EXPECT_NO_THROW(uvs::geometry::ValleyOptions{}.validate());
  {
    uvs::geometry::ValleyOptions o;
    o.directions = 6;
    expectRefusal([&] { o.validate(); }, "directions");
  }
  {
    uvs::geometry::ValleyOptions o;
    o.step_sigmas = 0.0;
    expectRefusal([&] { o.validate(); }, "step_sigmas");
  }
}

}  // namespace
