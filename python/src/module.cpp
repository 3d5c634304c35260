// The Python module uvs: the cameras, the main job, the controllers and the robot seam of the C++ library.
#include "bindings.h"

#include <string>

#include "uvs/common/Error.h"
#include "uvs/common/Status.h"

namespace uvs::python {

Eigen::Matrix2Xd columns2(const Eigen::Ref<const RowsX2>& rows) { return rows.transpose(); }
Eigen::Matrix3Xd columns3(const Eigen::Ref<const RowsX3>& rows) { return rows.transpose(); }

py::array_t<double> rows2(const Eigen::Matrix2Xd& m) {
  py::array_t<double> out({static_cast<py::ssize_t>(m.cols()), py::ssize_t(2)});
  auto a = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < m.cols(); ++i) a(i, 0) = m(0, i), a(i, 1) = m(1, i);
  return out;
}

void bindCommon(py::module_& m) {
  py::enum_<common::StatusCode>(m, "StatusCode", "What happened, in the words every layer shares.")
      .value("ok", common::StatusCode::ok)
      .value("invalid_input", common::StatusCode::invalid_input)
      .value("outside_domain", common::StatusCode::outside_domain)
      .value("degenerate", common::StatusCode::degenerate)
      .value("not_converged", common::StatusCode::not_converged)
      .value("infeasible", common::StatusCode::infeasible)
      .value("declined", common::StatusCode::declined)
      .value("not_found", common::StatusCode::not_found);
  py::class_<common::Status>(m, "Status", "A code and, unless ok, one line saying why.")
      .def_readonly("code", &common::Status::code)
      .def_readonly("message", &common::Status::message)
      .def("ok", &common::Status::ok)
      .def("__bool__", &common::Status::ok)
      .def("__repr__", [](const common::Status& s) {
        return std::string("Status(") + common::toString(s.code) + (s.message.empty() ? "" : ": " + s.message) + ")";
      });
  // Bad input is a ValueError with the library's message; a refusal to move a RuntimeError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const common::InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

}  // namespace uvs::python

PYBIND11_MODULE(_uvs, m) {
  m.doc() = "uvs: visual servoing for unified-model cameras (the C++ library's public API, NumPy-first)";
  uvs::python::bindCommon(m);
  uvs::python::bindCamera(m);
  uvs::python::bindServo(m);
  uvs::python::bindPlanning(m);
  uvs::python::bindHomography(m);
  uvs::python::bindArm(m);
  uvs::python::bindImaging(m);
}
