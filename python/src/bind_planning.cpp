// uvs.planning in Python: the main job (two images -> a certified plan or a decline), its options, its result
// (status, estimate, covariance, certificate, hypotheses) and the planned reference sampled at any time.
#include <string>
#include <vector>

#include "bindings.h"
#include "uvs/planning/PlannedTrajectory.h"
#include "uvs/planning/TwoViewPlanner.h"

namespace uvs::python {

namespace {

using namespace uvs::planning;

void bindProblemPieces(py::module_& m) {
  py::class_<Obstacle>(m, "Obstacle", "A sphere the camera keeps clear of: centre (metres, the current camera's frame), radius")
      .def(py::init([](const Eigen::Vector3d& centre, double radius) { return Obstacle{centre, radius}; }),
           py::arg("centre"), py::arg("radius"))
      .def_readwrite("centre", &Obstacle::centre)
      .def_readwrite("radius", &Obstacle::radius);
  py::class_<DeadZone>(m, "DeadZone", "A catadioptric blind spot of the image: centre (px), radius (px)")
      .def(py::init([](const Eigen::Vector2d& c, double r) { return DeadZone{c, r}; }), py::arg("centre_px"),
           py::arg("radius_px"))
      .def_readwrite("centre_px", &DeadZone::centre_px)
      .def_readwrite("radius_px", &DeadZone::radius_px);
  py::class_<ScaleSource>(m, "ScaleSource", "Where the plan's metric scale comes from")
      .def_static("none", &ScaleSource::none, "no scale: the plan is in units of the baseline |d|")
      .def_static("robot_motion", &ScaleSource::robotMotion, py::arg("baseline_m"), py::arg("relative_error") = 0.0,
                  "|d| measured by the robot between the two views, with its relative error (uniform in +-e)")
      .def_static(
          "known_object",
          [](const Eigen::Ref<const RowsX3>& points) { return ScaleSource::knownObject(columns3(points)); },
          py::arg("object_points"), "the points' geometry (N, 3) in any metric frame, in the pixels' order");
  py::class_<TwoViewPlanConstraints>(m, "TwoViewPlanConstraints", "What the path must respect besides visibility")
      .def(py::init<>())
      .def_readwrite("obstacles", &TwoViewPlanConstraints::obstacles)
      .def_readwrite("dead_zone", &TwoViewPlanConstraints::dead_zone)
      .def_readwrite("image_margin_px", &TwoViewPlanConstraints::image_margin_px)
      .def_readwrite("min_depth", &TwoViewPlanConstraints::min_depth)
      .def_readwrite("min_separation_px", &TwoViewPlanConstraints::min_separation_px)
      .def_readwrite("feature_radius_px", &TwoViewPlanConstraints::feature_radius_px)
      .def_readwrite("separation_from_images", &TwoViewPlanConstraints::separation_from_images);
  py::class_<UncertaintyOptions>(m, "UncertaintyOptions", "Planning under the estimate's uncertainty (the certificate)")
      .def(py::init<>())
      .def_readwrite("enabled", &UncertaintyOptions::enabled)
      .def_readwrite("confidence_sigma", &UncertaintyOptions::confidence_sigma)
      .def_readwrite("rounds", &UncertaintyOptions::rounds)
      .def_readwrite("clearance_margin", &UncertaintyOptions::clearance_margin)
      .def_readwrite("focal_sigma_rel", &UncertaintyOptions::focal_sigma_rel)
      .def_readwrite("principal_sigma_px", &UncertaintyOptions::principal_sigma_px)
      .def_readwrite("estimate_intrinsics", &UncertaintyOptions::estimate_intrinsics,
                     "estimate fx, fy, cx, cy with the pose under the prior (focal_sigma_rel, principal_sigma_px)");
  py::class_<PlannerOptions>(m, "PlannerOptions", "The max-min planner (polynomial degrees, samples, budget)")
      .def(py::init<>())
      .def_readwrite("sigma", &PlannerOptions::sigma)
      .def_readwrite("tau", &PlannerOptions::tau)
      .def_readwrite("max_sigma", &PlannerOptions::max_sigma)
      .def_readwrite("max_tau", &PlannerOptions::max_tau)
      .def_readwrite("samples", &PlannerOptions::samples)
      .def_readwrite("starts", &PlannerOptions::starts)
      .def_readwrite("max_evaluations", &PlannerOptions::max_evaluations);
  py::class_<TwoViewPlannerOptions>(m, "TwoViewPlannerOptions")
      .def(py::init<>())
      .def_readwrite("bundle_adjustment", &TwoViewPlannerOptions::bundle_adjustment)
      .def_readwrite("plane_normal_known", &TwoViewPlannerOptions::plane_normal_known)
      .def_readwrite("model_adjustment", &TwoViewPlannerOptions::model_adjustment)
      .def_readwrite("pixel_sigma_px", &TwoViewPlannerOptions::pixel_sigma_px)
      .def_readwrite("planner", &TwoViewPlannerOptions::planner)
      .def_readwrite("uncertainty", &TwoViewPlannerOptions::uncertainty)
      .def("validate", &TwoViewPlannerOptions::validate);
}

void bindResults(py::module_& m) {
  py::class_<TwoViewEstimate>(m, "TwoViewEstimate", "The relative pose, the scene and their uncertainty (steps 1-4)")
      .def_readonly("status", &TwoViewEstimate::status)
      .def("ok", &TwoViewEstimate::ok)
      .def_property_readonly("R", [](const TwoViewEstimate& e) { return e.pose.R; }, "c0Rc1, the goal camera's rotation")
      .def_property_readonly("d", [](const TwoViewEstimate& e) { return e.pose.d; }, "the goal camera's centre, unit (|d| = 1)")
      .def_readonly("scale", &TwoViewEstimate::scale, "metres per unit of |d|")
      .def_property_readonly("covariance", [](const TwoViewEstimate& e) { return e.bundle.covariance; },
                             "the relative pose's 5 x 5 covariance (rotation, direction of d)")
      .def_property_readonly("covariance_ok", [](const TwoViewEstimate& e) { return e.bundle.covariance_ok; })
      .def_property_readonly("points", [](const TwoViewEstimate& e) { return RowsX3(e.problem.points.transpose()); },
                             "the reconstructed points (N, 3) in the current camera's frame (metres with a scale)")
      .def_readonly("planar", &TwoViewEstimate::planar)
      .def_readonly("removed", &TwoViewEstimate::removed);
  py::class_<RobustMargin>(m, "RobustMargin", "The plan's smallest margins over the hypotheses the certificate checked")
      .def_readonly("clearance", &RobustMargin::clearance)
      .def_readonly("obstacle", &RobustMargin::obstacle)
      .def_readonly("clearance_hypothesis", &RobustMargin::clearance_hypothesis)
      .def_readonly("depth", &RobustMargin::depth, "the points' depth margin per unit of their distance (Z/|X| for the paper's half-space)")
      .def_readonly("depth_range", &RobustMargin::depth_range, "that point's distance there (planning units)")
      .def_readonly("point", &RobustMargin::point)
      .def_readonly("resected", &RobustMargin::resected)
      .def("safe", &RobustMargin::safe, py::arg("min_clearance") = 0.0);
  py::class_<PlannedImageReference, servo::ImageReference, std::shared_ptr<PlannedImageReference>>(
      m, "PlannedImageReference", "The planned image trajectory (quintic time law, feed-forward): IbvsController's reference");
  py::class_<TwoViewPlan>(m, "TwoViewPlan", "The decision: a certified plan, or why not")
      .def_readonly("status", &TwoViewPlan::status)
      .def("planned", &TwoViewPlan::planned)
      .def("declined", &TwoViewPlan::declined)
      .def("estimated", &TwoViewPlan::estimated)
      .def_readonly("estimate", &TwoViewPlan::estimate)
      .def_readonly("uncertainty", &TwoViewPlan::uncertainty)
      .def_readonly("certificate", &TwoViewPlan::certificate)
      .def_property_readonly("hypotheses",
                             [](const TwoViewPlan& p) {
                               std::vector<std::string> labels;
                               for (const auto& h : p.hypotheses) labels.push_back(h.label);
                               return labels;
                             },
                             "the labels of the truths the certificate checked (first: the estimate)")
      .def_readonly("region_dimensions", &TwoViewPlan::region_dimensions)
      .def_readonly("region_radius", &TwoViewPlan::region_radius)
      .def_readonly("metres_per_unit", &TwoViewPlan::metres_per_unit)
      .def(
          "reference",
          [](const TwoViewPlan& p, double duration_s) {
            if (!p.planned()) throw py::value_error("TwoViewPlan.reference: no plan (" + p.status.message + ")");
            return std::make_shared<PlannedImageReference>(p.reference(duration_s));
          },
          py::arg("duration_s"), py::keep_alive<0, 1>(),
          "the planned image trajectory over duration_s (it keeps the plan alive)")
      .def(
          "camera_pose",
          [](const TwoViewPlan& p, double w) {
            if (!(w >= 0 && w <= 1)) throw py::value_error("TwoViewPlan.camera_pose: w must be in [0, 1]");
            Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
            T.topLeftCorner<3, 3>() = p.plan.path.R(w);
            T.topRightCorner<3, 1>() = p.plan.path.d(w) * p.metres_per_unit;
            return T;
          },
          py::arg("w"), "the planned camera pose c0Mc at path parameter w (reference.at(t)['w']), metres");
}

// The truth a user knows (a simulation, a motion-capture system): the goal camera's pose c0Mc1 (metres) and
// the camera's true fx, fy, cx, cy.
TrueGeometry trueGeometry(const Eigen::Matrix4d& goal_pose, const Eigen::Vector4d& intrinsics) {
  TrueGeometry t;
  t.R_goal = goal_pose.topLeftCorner<3, 3>();
  t.d_goal = goal_pose.topRightCorner<3, 1>();
  t.intrinsics = intrinsics;
  return t;
}

void bindRegion(py::module_& m) {
  m.def("region_dimensions", &regionDimensionsOf, py::arg("estimate"), py::arg("options") = TwoViewPlannerOptions{},
        "k of the certified region: the pose (5), the scale (1, robot motion with an error), the intrinsics (4)");
  m.def(
      "region_coordinates",
      [](const TwoViewEstimate& e, const TwoViewPlannerOptions& o, const Eigen::Matrix4d& goal_pose,
         const Eigen::Vector4d& intrinsics) { return regionCoordinatesOf(e, o, trueGeometry(goal_pose, intrinsics)); },
      py::arg("estimate"), py::arg("options"), py::arg("goal_pose"), py::arg("intrinsics"), R"doc(
The truth's whitened coordinates z in the estimate's region (pose 5, scale, fx fy cx cy): the truth lies in
the linearised region when |z| <= plan.region_radius. goal_pose: the true c0Mc1 (4 x 4, metres); intrinsics:
the true (fx, fy, cx, cy). None when the data cannot be fitted at the true intrinsics.)doc");
  m.def(
      "likelihood_ratio",
      [](const TwoViewEstimate& e, const TwoViewPlannerOptions& o, const Eigen::Matrix4d& goal_pose,
         const Eigen::Vector4d& intrinsics) { return likelihoodRatioOf(e, o, trueGeometry(goal_pose, intrinsics)); },
      py::arg("estimate"), py::arg("options"), py::arg("goal_pose"), py::arg("intrinsics"), R"doc(
The truth's likelihood ratio: twice the rise of the estimate's cost (bundle adjustment, calibration prior)
from its minimum to the truth, plus the scale's z^2. The likelihood-ratio region at the plan's level is
ratio <= plan.region_radius**2; chi-square with region_dimensions dofs when the noise and the prior are as
stated. Arguments as region_coordinates; None when the data cannot be fitted at the truth.)doc");
}

}  // namespace

void bindPlanning(py::module_& m) {
  bindProblemPieces(m);
  bindResults(m);
  bindRegion(m);
  m.def(
      "estimate_two_view",
      [](const camera::CentralCamera& camera, const Eigen::Ref<const RowsX2>& now, const Eigen::Ref<const RowsX2>& goal,
         const ScaleSource& scale, const TwoViewPlannerOptions& options) {
        const Eigen::Matrix2Xd a = columns2(now), b = columns2(goal);
        py::gil_scoped_release release;
        return estimateTwoView(camera, a, b, scale, options);
      },
      py::arg("camera"), py::arg("pixels_now"), py::arg("pixels_goal"), py::arg("scale") = ScaleSource::none(),
      py::arg("options") = TwoViewPlannerOptions{}, "steps 1-4: the relative pose and the scene from two images (N, 2)");
  m.def(
      "plan_from_images",
      [](const camera::CentralCamera& camera, const Eigen::Ref<const RowsX2>& now, const Eigen::Ref<const RowsX2>& goal,
         const ScaleSource& scale, const TwoViewPlanConstraints& constraints, const TwoViewPlannerOptions& options) {
        const Eigen::Matrix2Xd a = columns2(now), b = columns2(goal);
        py::gil_scoped_release release;
        return planFromImages(camera, a, b, scale, constraints, options);
      },
      py::arg("camera"), py::arg("pixels_now"), py::arg("pixels_goal"), py::arg("scale") = ScaleSource::none(),
      py::arg("constraints") = TwoViewPlanConstraints{}, py::arg("options") = TwoViewPlannerOptions{}, R"doc(
The main job: from the matched pixels (N, 2) of the image now and of the goal image, a path certified under
the estimate's uncertainty, or a decline that says why (plan.status).)doc");
}

}  // namespace uvs::python
