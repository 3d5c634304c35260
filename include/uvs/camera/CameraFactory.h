#pragma once
/// \file CameraFactory.h
/// Every camera model of uvs by its name, and the one factory that builds any of them from its name and its
/// parameter vector (in the order of the model's parameterNames(): fx, fy, cx, cy, then the model's own).
/// The scenario reader and every calibration file reader build their cameras through it.
///
/// \code
/// const auto cam = uvs::camera::makeCamera("double-sphere", (Eigen::VectorXd(6) << 313, 313, 638, 514, -0.18, 0.59).finished(), 1280, 1024);
/// \endcode

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "uvs/camera/CentralCamera.h"

namespace uvs::camera {

/// A model's name and the names of its parameters, in order.
struct CameraModelInfo {
  std::string name;
  std::vector<std::string> parameters;
};

/// Every model: pinhole, unified, unified-radtan, kannala-brandt, double-sphere, eucm, opencv-pinhole.
const std::vector<CameraModelInfo>& cameraModels();

/// The parameter names of `model`, in order. \throws std::invalid_argument naming the model and the known ones.
const std::vector<std::string>& cameraParameterNames(const std::string& model);

/// The model `model` with `parameters` (in the order of cameraParameterNames(model)) and the image size.
/// \throws std::invalid_argument for an unknown model, a wrong number of parameters, or a value the model
///   refuses (its constructor's message, naming the parameter).
std::unique_ptr<CentralCamera> makeCamera(const std::string& model, const Eigen::VectorXd& parameters, int width,
                                          int height);

}  // namespace uvs::camera
