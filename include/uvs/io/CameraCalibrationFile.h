#pragma once
/// \file CameraCalibrationFile.h
/// A real camera's calibration read into a DistortedCamera (unified model, radial-tangential distortion).
///
/// Two formats, told apart by their content:
/// - OpenCV's cv::omnidir (a cv::FileStorage file, YAML or XML, as its calibration sample writes it):
///   `camera_matrix` (3x3: fx, skew, cx / 0, fy, cy), `distortion_coefficients` (4: k1 k2 p1 p2), `xi`, and
///   the image size as `image_width`/`image_height` or `image_size` [w, h] (else the caller's fallback).
/// - kalibr's camchain (`camchain.yaml`): the entry `camN` with `camera_model: omni` (intrinsics
///   [xi, fu, fv, pu, pv]) or `pinhole` ([fu, fv, pu, pv]; xi = 0), `distortion_model: radtan`
///   (`distortion_coeffs` [k1, k2, r1, r2]) or `none`, and `resolution` [w, h].
///
/// Any other model (kalibr's ds, eucm, fov, equidistant; OpenCV's 5- and 8-coefficient pinhole models) is
/// refused with a line that names it: uvs has no projection for it.

#include <filesystem>
#include <string>

#include "uvs/camera/DistortedCamera.h"

namespace uvs::io {

/// \param file the calibration file (kalibr camchain YAML or OpenCV FileStorage)
/// \param camera the kalibr entry to read (ignored for OpenCV files).
/// \param fallback_width, fallback_height the image size when an OpenCV file does not give it (0: required).
/// \throws uvs::InputError "<file>: <problem>" (missing file, syntax, a missing key, an unsupported model,
///   a value out of range).
camera::DistortedCamera readCameraCalibration(const std::filesystem::path& file, const std::string& camera = "cam0",
                                      int fallback_width = 0, int fallback_height = 0);

}  // namespace uvs::io
