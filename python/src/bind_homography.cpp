// uvs.homography in Python: the homography servo (the mean of the two decompositions, the false one detected
// by visibility, the smooth switch) as an eye-in-hand controller.
#include "bindings.h"
#include "uvs/homography/HomographyController.h"

namespace uvs::python {

void bindHomography(py::module_& m) {
  using homography::HomographyController;
  using homography::HomographyControllerOptions;
  py::enum_<homography::Mode>(m, "HomographyMode")
      .value("mean", homography::Mode::mean)
      .value("switching", homography::Mode::switching)
      .value("oracle", homography::Mode::oracle);
  py::class_<HomographyControllerOptions>(m, "HomographyControllerOptions")
      .def(py::init<>())
      .def_property(
          "mode", [](const HomographyControllerOptions& o) { return o.servo.mode; },
          [](HomographyControllerOptions& o, homography::Mode mode) { o.servo.mode = mode; })
      .def_property(
          "gain", [](const HomographyControllerOptions& o) { return o.servo.lambda; },
          [](HomographyControllerOptions& o, double g) { o.servo.lambda = g; })
      .def_property(
          "switching_rate", [](const HomographyControllerOptions& o) { return o.servo.lambda_f; },
          [](HomographyControllerOptions& o, double r) { o.servo.lambda_f = r; })
      .def_readwrite("convergence", &HomographyControllerOptions::convergence)
      .def_readwrite("convergence_sigmas", &HomographyControllerOptions::convergence_sigmas)
      .def_readwrite("average_weight", &HomographyControllerOptions::average_weight)
      .def_readwrite("dt", &HomographyControllerOptions::dt, "the control period (s): the loop runs at it")
      .def_readwrite("faults", &HomographyControllerOptions::faults)
      .def_readwrite("robust_threshold_px", &HomographyControllerOptions::robust_threshold_px)
      .def_readwrite("plane_distance", &HomographyControllerOptions::plane_distance)
      .def_readwrite("max_linear_speed", &HomographyControllerOptions::max_linear_speed)
      .def_readwrite("max_angular_speed", &HomographyControllerOptions::max_angular_speed)
      .def_readwrite("max_linear_acceleration", &HomographyControllerOptions::max_linear_acceleration)
      .def_readwrite("max_angular_acceleration", &HomographyControllerOptions::max_angular_acceleration)
      .def("validate", &HomographyControllerOptions::validate);
  py::class_<HomographyController, servo::EyeInHandController>(m, "HomographyController", R"doc(
The homography servo (Vargas, Malis) of any central camera: measured pixels in, camera twist out.)doc")
      .def_static(
          "from_reference_pixels",
          [](const camera::CentralCamera& camera, const Eigen::Ref<const RowsX2>& reference_pixels,
             const HomographyControllerOptions& options) {
            return HomographyController::fromReferencePixels(camera, columns2(reference_pixels), options);
          },
          py::arg("camera"), py::arg("reference_pixels"), py::arg("options") = HomographyControllerOptions{},
          "teach by showing: the pixels (N, 2) measured at the goal, the same points as every later measurement")
      .def_property_readonly("threshold", &HomographyController::threshold)
      .def_property_readonly("rejected_points", &HomographyController::rejectedPoints);
}

}  // namespace uvs::python
