// uvs.arm in Python: the projective arm servo (an uncalibrated stereo rig's projective kinematic model, the
// motor-image Jacobian, the joint-velocity law) stepping from NumPy pixels and joint readings to joint
// velocities; its model read from the file `uvs projective calibrate` writes.
#include <memory>
#include <string>

#include "bindings.h"
#include "uvs/arm/ArmServoController.h"
#include "uvs/arm/ImageJacobians.h"
#include "uvs/io/ProjectiveModelFile.h"
#include "uvs/projective/ProjectiveKinematics.h"

namespace uvs::python {

namespace {

// The controller with the model and the Jacobian it refers to, kept together (Python owns one object).
class ProjectiveArmServo {
 public:
  ProjectiveArmServo(projective::ProjectiveModel model, const arm::ArmServoSettings& settings,
                     const Eigen::Ref<const RowsX2>& goal_left, const Eigen::Ref<const RowsX2>& goal_right)
      : model_(std::make_unique<projective::ProjectiveModel>(std::move(model))),
        jacobian_(std::make_unique<arm::ProjectiveImageJacobian>(*model_)),
        controller_(*jacobian_, settings, columns2(goal_left), columns2(goal_right)) {}
  arm::ArmStep update(double t, const arm::Vector6& q, const Eigen::Ref<const RowsX2>& left,
                      const Eigen::Ref<const RowsX2>& right) {
    return controller_.update(t, q, columns2(left), columns2(right));
  }
  const arm::ArmServoController& controller() const { return controller_; }

 private:
  std::unique_ptr<projective::ProjectiveModel> model_;
  std::unique_ptr<arm::ProjectiveImageJacobian> jacobian_;
  arm::ArmServoController controller_;
};

}  // namespace

void bindArm(py::module_& m) {
  py::class_<projective::ProjectiveServoOptions>(m, "ProjectiveServoOptions", "The joint-velocity law (eq. 25)")
      .def(py::init<>())
      .def_readwrite("gain", &projective::ProjectiveServoOptions::lambda)
      .def_readwrite("adaptive", &projective::ProjectiveServoOptions::adaptive)
      .def_readwrite("gain_at_large_error", &projective::ProjectiveServoOptions::lambda_inf)
      .def_readwrite("damping", &projective::ProjectiveServoOptions::damping)
      .def_readwrite("max_joint_speed", &projective::ProjectiveServoOptions::max_joint_speed);
  py::class_<arm::JointLimits>(m, "JointLimits")
      .def(py::init<>())
      .def_readwrite("min", &arm::JointLimits::min)
      .def_readwrite("max", &arm::JointLimits::max);
  py::class_<arm::ArmServoSettings>(m, "ArmServoSettings")
      .def(py::init<>())
      .def_readwrite("law", &arm::ArmServoSettings::law)
      .def_readwrite("dt", &arm::ArmServoSettings::dt, "the control period (s)")
      .def_readwrite("max_time_s", &arm::ArmServoSettings::max_time_s)
      .def_readwrite("stop_px", &arm::ArmServoSettings::stop_px)
      .def_readwrite("diverged_px", &arm::ArmServoSettings::diverged_px)
      .def_readwrite("limits", &arm::ArmServoSettings::limits)
      .def_readwrite("faults", &arm::ArmServoSettings::faults)
      .def_readwrite("max_joint_acceleration", &arm::ArmServoSettings::max_joint_acceleration)
      .def("validate", &arm::ArmServoSettings::validate);
  py::class_<arm::ArmStep>(m, "ArmStep", "One period of the arm servo")
      .def_readonly("status", &arm::ArmStep::status)
      .def_readonly("dq", &arm::ArmStep::dq, "the joint velocities to send (rad/s; zero when stopping)")
      .def_readonly("error_px", &arm::ArmStep::error_px)
      .def_readonly("condition", &arm::ArmStep::condition)
      .def_readonly("limited", &arm::ArmStep::limited);
  py::class_<projective::ProjectiveModel>(m, "ProjectiveModel", "A calibrated projective kinematic model")
      .def_property_readonly("markers", [](const projective::ProjectiveModel& p) { return p.markers.cols(); })
      .def(
          "predict",
          [](const projective::ProjectiveModel& model, const arm::Vector6& q) -> py::object {
            projective::ProjectiveData data(model);
            projective::forwardKinematics(model, data, Eigen::VectorXd(q));
            Eigen::Matrix2Xd l(2, model.markers.cols()), r(2, model.markers.cols());
            for (Eigen::Index k = 0; k < model.markers.cols(); ++k) {
              Eigen::Vector2d a, b;
              if (!projective::predictMarker(model, data, static_cast<int>(k), a, b)) return py::none();
              l.col(k) = a;
              r.col(k) = b;
            }
            return py::make_tuple(rows2(l), rows2(r));
          },
          py::arg("q"), "the markers' predicted pixels (left (M, 2), right (M, 2)) at the joints q, None if one is at infinity");
  m.def(
      "load_projective_model", [](const std::string& path) { return io::loadProjectiveModel(path); }, py::arg("path"),
      "the model.json of `uvs projective calibrate`; ValueError naming the file and the problem");
  py::class_<ProjectiveArmServo>(m, "ProjectiveArmServo", R"doc(
The arm servo of an uncalibrated stereo rig: the projective model's motor-image Jacobian and the joint-velocity
law, from the markers' pixels in both cameras (M, 2) and the joint reading q (6,) to the joint velocities.)doc")
      .def(py::init<projective::ProjectiveModel, const arm::ArmServoSettings&, const Eigen::Ref<const RowsX2>&,
                    const Eigen::Ref<const RowsX2>&>(),
           py::arg("model"), py::arg("settings"), py::arg("goal_left"), py::arg("goal_right"))
      .def("update", &ProjectiveArmServo::update, py::arg("t"), py::arg("q"), py::arg("left"), py::arg("right"),
           "one period: the ArmStep (its status, dq)")
      .def_property_readonly("rejected_points", [](const ProjectiveArmServo& s) { return s.controller().rejectedPoints(); });
}

}  // namespace uvs::python
