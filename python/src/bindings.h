#pragma once
// What the binding files of the Python module share (not installed): the array conventions and the
// registration functions, one per layer.
//
// NumPy-first: points are float64 arrays of shape (N, 3), pixels (N, 2), read without a copy when they are
// C-contiguous float64 (Eigen::Ref of a row-major matrix), converted otherwise; outputs are new arrays, with a
// boolean validity mask where a model's domain can refuse a point (the refused rows hold NaN).

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>

namespace uvs::python {

namespace py = pybind11;

using RowsX2 = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
using RowsX3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// (N, 2) or (N, 3) as the 2 x N / 3 x N matrices of the C++ API (a copy).
Eigen::Matrix2Xd columns2(const Eigen::Ref<const RowsX2>& rows);
Eigen::Matrix3Xd columns3(const Eigen::Ref<const RowsX3>& rows);
/// A 2 x N matrix as an (N, 2) array.
py::array_t<double> rows2(const Eigen::Matrix2Xd& m);

void bindCommon(py::module_& m);
void bindCamera(py::module_& m);
void bindServo(py::module_& m);
void bindPlanning(py::module_& m);
void bindHomography(py::module_& m);
void bindArm(py::module_& m);
void bindImaging(py::module_& m);

}  // namespace uvs::python
