#pragma once
/// \file CameraCalibrationFile.h
/// A real camera's calibration, read into a CentralCamera (any model uvs has, what the loops take) or, for
/// code that needs Mei's model itself, a UnifiedRadTanCamera.
///
/// The formats, told apart by their content:
/// - OpenCV's cv::FileStorage files (YAML `%YAML:1.0` or XML):
///   - CamOdoCal's (`model_type`): `MEI` (mirror_parameters.xi, distortion_parameters k1 k2 p1 p2,
///     projection_parameters gamma1 gamma2 u0 v0), `KANNALA_BRANDT` (projection_parameters k2 k3 k4 k5 mu mv
///     u0 v0) and `PINHOLE` (distortion_parameters, projection_parameters fx fy cx cy), with image_width and
///     image_height;
///   - cv::omnidir's: `camera_matrix` (3x3: fx, skew, cx / 0, fy, cy), `distortion_coefficients` (k1 k2 p1 p2)
///     and `xi`; without `xi` the pinhole model: 4 coefficients (or 5 with k3 = 0) as Mei's model at
///     xi = 0, 5, 8, 12 or 14 (k1 k2 p1 p2 k3 [k4 k5 k6 [s1 s2 s3 s4 [τx τy = 0]]]) as `opencv-pinhole`; with
///     `distortion_model: fisheye` (or `equidistant`) cv::fisheye's Kannala-Brandt (k1 k2 k3 k4); the image
///     size as `image_width`/`image_height` or `image_size` [w, h] (else the caller's fallback).
/// - kalibr's camchain (`camchain.yaml`), the entry `camN`: `camera_model` `pinhole` ([fu, fv, pu, pv]),
///   `omni` ([xi, fu, fv, pu, pv]), `ds` ([xi, alpha, fu, fv, pu, pv]) or `eucm` ([alpha, beta, fu, fv,
///   pu, pv]); `distortion_model` `radtan` ([k1, k2, r1, r2]), `equidistant` (with pinhole: [k1..k4]) or
///   `none`; `resolution` [w, h].
/// - ROS camera_info YAML: `camera_matrix.data`, `distortion_model` `plumb_bob` (k1 k2 p1 p2 k3),
///   `rational_polynomial` (k1 k2 p1 p2 k3 k4 k5 k6; both `opencv-pinhole`, or Mei's at xi = 0 when k3..k6 are 0) or `equidistant`,
///   `distortion_coefficients.data`, `image_width`, `image_height`.
/// - ViSP's camera XML (read by vpXmlParserCamera): `perspectiveProjWithoutDistortion`,
///   `perspectiveProjWithDistortion` (kud as radtan's k1) and `ProjWithKannalaBrandtDistortion`.
///
/// Any other model (kalibr's fov; OpenCV's tilted sensor; CamOdoCal's SCARAMUZZA) is
/// refused with a line that names it and the file; a known format with a missing key names the key.

#include <filesystem>
#include <string>

#include <memory>

#include "uvs/camera/CameraModels.h"
#include "uvs/camera/UnifiedRadTanCamera.h"

namespace uvs::io {

/// \param file the calibration file (any format above)
/// \param camera the kalibr entry, or ViSP camera name, to read (ignored by the other formats; a ViSP file
///   without it gives its first camera).
/// \param fallback_width, fallback_height the image size when an OpenCV file does not give it (0: required).
/// \throws uvs::common::InputError "<file>: <problem>".
std::unique_ptr<camera::CentralCamera> readCentralCamera(const std::filesystem::path& file,
                                                         const std::string& camera = "cam0", int fallback_width = 0,
                                                         int fallback_height = 0);

/// The same, for code that needs Mei's unified model with radtan itself: a file of another model is refused
/// naming it.
/// \param file the calibration file (any format above)
/// \param camera the kalibr entry to read (ignored for OpenCV files).
/// \param fallback_width, fallback_height the image size when an OpenCV file does not give it (0: required).
/// \throws uvs::common::InputError "<file>: <problem>" (missing file, syntax, a missing key, an unsupported model,
///   a value out of range).
camera::UnifiedRadTanCamera readCameraCalibration(const std::filesystem::path& file, const std::string& camera = "cam0",
                                      int fallback_width = 0, int fallback_height = 0);

}  // namespace uvs::io
