// uvs.camera in Python: every central model, built from its parameters or read from a calibration file, with
// vectorised projection and lifting and their Jacobians.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "bindings.h"
#include "uvs/camera/CameraModels.h"
#include "uvs/io/CameraCalibrationFile.h"

namespace uvs::python {

namespace {

using camera::CentralCamera;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// An (N, k) input, or one point (k,) read as (1, k): the rows and whether the input was one point.
template <int K>
Eigen::Matrix<double, Eigen::Dynamic, K, Eigen::RowMajor> pointRows(
    const py::array_t<double, py::array::c_style | py::array::forcecast>& a, const char* what, bool& single) {
  single = a.ndim() == 1;
  if (!((a.ndim() == 2 && a.shape(1) == K) || (single && a.shape(0) == K)))
    throw py::value_error(std::string(what) + " must be an (N, " + std::to_string(K) + ") array or one point (" +
                          std::to_string(K) + ",)");
  const py::ssize_t n = single ? 1 : a.shape(0);
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, K, Eigen::RowMajor>>(a.data(), n, K);
}

py::array_t<double> newArray(std::initializer_list<py::ssize_t> shape) { return py::array_t<double>(shape); }

// project: (N, 3) camera-frame points -> (pixels (N, 2), valid (N,)[, d p / d X (N, 2, 3)]).
py::tuple project(const CentralCamera& cam, const py::array_t<double, py::array::c_style | py::array::forcecast>& X,
                  bool jacobians) {
  bool single = false;
  const auto P = pointRows<3>(X, "X", single);
  const py::ssize_t n = P.rows();
  py::array_t<double> pixels = newArray({n, 2});
  py::array_t<bool> valid(n);
  py::array_t<double> J = jacobians ? newArray({n, 2, 3}) : newArray({0});
  double* p = pixels.mutable_data();
  bool* ok = valid.mutable_data();
  double* j = J.mutable_data();
  {
    py::gil_scoped_release release;
    CentralCamera::Matrix23 Ji;
    for (py::ssize_t i = 0; i < n; ++i) {
      Eigen::Vector2d pi;
      ok[i] = cam.project(P.row(i).transpose(), pi, jacobians ? &Ji : nullptr);
      p[2 * i] = ok[i] ? pi.x() : kNaN;
      p[2 * i + 1] = ok[i] ? pi.y() : kNaN;
      if (jacobians)
        for (int r = 0; r < 2; ++r)
          for (int c = 0; c < 3; ++c) j[6 * i + 3 * r + c] = ok[i] ? Ji(r, c) : kNaN;
    }
  }
  if (single) {
    pixels = pixels.reshape({2});
    if (jacobians) J = J.reshape({2, 3});
    return jacobians ? py::make_tuple(pixels, bool(ok[0]), J) : py::make_tuple(pixels, bool(ok[0]));
  }
  return jacobians ? py::make_tuple(pixels, valid, J) : py::make_tuple(pixels, valid);
}

// lift: (N, 2) pixels -> (unit bearings (N, 3), valid (N,)[, d s / d p (N, 3, 2)]).
py::tuple lift(const CentralCamera& cam, const py::array_t<double, py::array::c_style | py::array::forcecast>& px,
               bool jacobians) {
  bool single = false;
  const auto P = pointRows<2>(px, "pixels", single);
  const py::ssize_t n = P.rows();
  py::array_t<double> s = newArray({n, 3});
  py::array_t<bool> valid(n);
  py::array_t<double> J = jacobians ? newArray({n, 3, 2}) : newArray({0});
  double* b = s.mutable_data();
  bool* ok = valid.mutable_data();
  double* j = J.mutable_data();
  {
    py::gil_scoped_release release;
    CentralCamera::Matrix32 Ji;
    for (py::ssize_t i = 0; i < n; ++i) {
      Eigen::Vector3d si;
      ok[i] = cam.lift(P.row(i).transpose(), si, jacobians ? &Ji : nullptr);
      for (int r = 0; r < 3; ++r) b[3 * i + r] = ok[i] ? si(r) : kNaN;
      if (jacobians)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 2; ++c) j[6 * i + 2 * r + c] = ok[i] ? Ji(r, c) : kNaN;
    }
  }
  if (single) {
    s = s.reshape({3});
    if (jacobians) J = J.reshape({3, 2});
    return jacobians ? py::make_tuple(s, bool(ok[0]), J) : py::make_tuple(s, bool(ok[0]));
  }
  return jacobians ? py::make_tuple(s, valid, J) : py::make_tuple(s, valid);
}

}  // namespace

void bindCamera(py::module_& m) {
  using camera::CentralCamera;
  py::class_<CentralCamera, std::shared_ptr<CentralCamera>> cam(m, "CentralCamera", R"doc(
A central camera (every ray through one centre): the one interface of every model.

Frames are ViSP's: +Z the optical axis, +X right, +Y down; pixels u right, v down. project() and lift()
take and return NumPy arrays, (N, 3) points in the camera frame and (N, 2) pixels, with a boolean mask of
the points inside the model's domain (the others hold NaN).)doc");
  cam.def_property_readonly("model", &CentralCamera::model, "the model's name: pinhole, unified, ...")
      .def_property_readonly("parameter_names", &CentralCamera::parameterNames)
      .def_property_readonly("parameters", &CentralCamera::parameters, "fx, fy, cx, cy, then the model's own")
      .def_property_readonly("width", &CentralCamera::width)
      .def_property_readonly("height", &CentralCamera::height)
      .def_property_readonly("fx", &CentralCamera::fx)
      .def_property_readonly("fy", &CentralCamera::fy)
      .def_property_readonly("cx", &CentralCamera::cx)
      .def_property_readonly("cy", &CentralCamera::cy)
      .def_property_readonly("K", &CentralCamera::K, "the pinhole part's 3 x 3 matrix")
      .def_property_readonly("max_incidence", &CentralCamera::maxIncidence, "the largest angle from the axis it projects (rad)")
      .def("project", &project, py::arg("X"), py::arg("jacobians") = false, R"doc(
Camera-frame points (N, 3) to pixels: (pixels (N, 2), valid (N,)) and, with jacobians=True, d p / d X
(N, 2, 3). One point (3,) gives (pixel (2,), valid)[, (2, 3)].)doc")
      .def("lift", &lift, py::arg("pixels"), py::arg("jacobians") = false, R"doc(
Pixels (N, 2) to unit bearings: (bearings (N, 3), valid (N,)) and, with jacobians=True, d s / d p (N, 3, 2).)doc")
      .def(
          "to_virtual_plane",
          [](const CentralCamera& c, const Eigen::Vector2d& p) -> py::object {
            Eigen::Vector2d v;
            if (!c.toVirtualPlane(p, v)) return py::none();
            return py::cast(v);
          },
          py::arg("pixel"), "the point (X/Z, Y/Z) of the pixel's ray on the virtual plane Z = 1, None if not in front")
      .def(
          "interaction_matrix",
          [](const CentralCamera& c, const Eigen::Vector2d& n, double rho) -> py::object {
            CentralCamera::Matrix26 L;
            if (!c.interactionMatrix(n, rho, L)) return py::none();
            return py::cast(Eigen::Matrix<double, 2, 6>(L));
          },
          py::arg("normalized"), py::arg("rho"),
          "L (2 x 6) of the normalised coordinates n at range rho for the camera twist (v, w), ViSP's convention")
      .def("pixel_to_normalized", &CentralCamera::pixelToNormalized, py::arg("pixel"))
      .def("normalized_to_pixel", &CentralCamera::normalizedToPixel, py::arg("normalized"))
      .def("is_inside_image", &CentralCamera::isInsideImage, py::arg("pixel"), py::arg("margin") = 0.0)
      .def("with_intrinsics",
           [](const CentralCamera& c, double fx, double fy, double cx, double cy) {
             return std::shared_ptr<CentralCamera>(c.withIntrinsics({fx, fy, cx, cy}));
           },
           py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), "the same model with another pinhole part")
      .def("__repr__", [](const CentralCamera& c) {
        std::string s = "<" + c.model() + " camera " + std::to_string(c.width()) + "x" + std::to_string(c.height());
        const auto names = c.parameterNames();
        const Eigen::VectorXd q = c.parameters();
        for (std::size_t i = 0; i < names.size(); ++i) s += " " + names[i] + "=" + std::to_string(q(Eigen::Index(i)));
        return s + ">";
      });

  py::class_<camera::PinholeCamera, CentralCamera, std::shared_ptr<camera::PinholeCamera>>(m, "PinholeCamera")
      .def(py::init<double, double, double, double, int, int>(), py::arg("fx"), py::arg("fy"), py::arg("cx"),
           py::arg("cy"), py::arg("width"), py::arg("height"));
  py::class_<camera::UnifiedCamera, CentralCamera, std::shared_ptr<camera::UnifiedCamera>>(m, "UnifiedCamera")
      .def(py::init<double, double, double, double, double, int, int>(), py::arg("fx"), py::arg("fy"), py::arg("cx"),
           py::arg("cy"), py::arg("xi"), py::arg("width"), py::arg("height"))
      .def_property_readonly("xi", &camera::UnifiedCamera::xi);
  py::class_<camera::UnifiedRadTanCamera, CentralCamera, std::shared_ptr<camera::UnifiedRadTanCamera>>(m, "UnifiedRadTanCamera")
      .def(py::init([](double fx, double fy, double cx, double cy, double xi, double k1, double k2, double p1, double p2,
                       double skew, int width, int height) {
             return std::make_shared<camera::UnifiedRadTanCamera>(fx, fy, cx, cy, xi, camera::RadTanDistortion{k1, k2, p1, p2},
                                                                  skew, width, height);
           }),
           py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("xi"), py::arg("k1") = 0.0,
           py::arg("k2") = 0.0, py::arg("p1") = 0.0, py::arg("p2") = 0.0, py::arg("skew") = 0.0, py::arg("width"),
           py::arg("height"));
  py::class_<camera::KannalaBrandtCamera, CentralCamera, std::shared_ptr<camera::KannalaBrandtCamera>>(m, "KannalaBrandtCamera")
      .def(py::init([](double fx, double fy, double cx, double cy, double k1, double k2, double k3, double k4, int width,
                       int height) {
             return std::make_shared<camera::KannalaBrandtCamera>(fx, fy, cx, cy, Eigen::Vector4d(k1, k2, k3, k4), width, height);
           }),
           py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("k1"), py::arg("k2"), py::arg("k3"),
           py::arg("k4"), py::arg("width"), py::arg("height"));
  py::class_<camera::OpenCvPinholeCamera, CentralCamera, std::shared_ptr<camera::OpenCvPinholeCamera>>(m, "OpenCvPinholeCamera",
      "OpenCV's pinhole camera with its distortion: dist_coeffs as OpenCV orders them (4, 5, 8, 12 or 14 values).")
      .def(py::init([](double fx, double fy, double cx, double cy, const std::vector<double>& dist_coeffs, int width,
                       int height) {
             return std::make_shared<camera::OpenCvPinholeCamera>(
                 fx, fy, cx, cy, camera::OpenCvDistortion::fromVector(dist_coeffs), width, height);
           }),
           py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("dist_coeffs"), py::arg("width"),
           py::arg("height"))
      .def_property_readonly("max_radius", &camera::OpenCvPinholeCamera::maxRadius);
  py::class_<camera::DoubleSphereCamera, CentralCamera, std::shared_ptr<camera::DoubleSphereCamera>>(m, "DoubleSphereCamera")
      .def(py::init<double, double, double, double, double, double, int, int>(), py::arg("fx"), py::arg("fy"),
           py::arg("cx"), py::arg("cy"), py::arg("xi"), py::arg("alpha"), py::arg("width"), py::arg("height"));
  py::class_<camera::EnhancedUnifiedCamera, CentralCamera, std::shared_ptr<camera::EnhancedUnifiedCamera>>(m, "EnhancedUnifiedCamera")
      .def(py::init<double, double, double, double, double, double, int, int>(), py::arg("fx"), py::arg("fy"),
           py::arg("cx"), py::arg("cy"), py::arg("alpha"), py::arg("beta"), py::arg("width"), py::arg("height"));

  m.def(
      "make_camera",
      [](const std::string& model, const Eigen::VectorXd& parameters, int width, int height) {
        return std::shared_ptr<CentralCamera>(camera::makeCamera(model, parameters, width, height));
      },
      py::arg("model"), py::arg("parameters"), py::arg("width"), py::arg("height"),
      "any model from its name and its parameters (fx, fy, cx, cy, then its own); ValueError for a bad one");
  m.def(
      "camera_models",
      [] {
        py::dict d;
        for (const auto& info : camera::cameraModels()) d[py::str(info.name)] = info.parameters;
        return d;
      },
      "every model's name and its parameter names");
  m.def(
      "read_camera",
      [](const std::string& path, const std::string& camera, int fallback_width, int fallback_height) {
        return std::shared_ptr<CentralCamera>(io::readCentralCamera(path, camera, fallback_width, fallback_height));
      },
      py::arg("path"), py::arg("camera") = "cam0", py::arg("fallback_width") = 0, py::arg("fallback_height") = 0,
      "a camera from any calibration file uvs reads (CamOdoCal, kalibr, OpenCV, ROS camera_info, ViSP XML); "
      "ValueError naming the file and the problem");
}

}  // namespace uvs::python
