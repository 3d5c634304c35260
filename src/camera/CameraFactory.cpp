#include "uvs/camera/CameraFactory.h"

#include <stdexcept>

#include "uvs/camera/DoubleSphereCamera.h"
#include "uvs/camera/EnhancedUnifiedCamera.h"
#include "uvs/camera/KannalaBrandtCamera.h"
#include "uvs/camera/OpenCvPinholeCamera.h"
#include "uvs/camera/PinholeCamera.h"
#include "uvs/camera/UnifiedCamera.h"
#include "uvs/camera/UnifiedRadTanCamera.h"

namespace uvs::camera {

const std::vector<CameraModelInfo>& cameraModels() {
  static const std::vector<CameraModelInfo> models = {
      {"pinhole", {"fx", "fy", "cx", "cy"}},
      {"unified", {"fx", "fy", "cx", "cy", "xi"}},
      {"unified-radtan", {"fx", "fy", "cx", "cy", "xi", "k1", "k2", "p1", "p2", "skew"}},
      {"kannala-brandt", {"fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"}},
      {"double-sphere", {"fx", "fy", "cx", "cy", "xi", "alpha"}},
      {"eucm", {"fx", "fy", "cx", "cy", "alpha", "beta"}},
      {"opencv-pinhole", {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6", "s1", "s2", "s3", "s4"}},
  };
  return models;
}

const std::vector<std::string>& cameraParameterNames(const std::string& model) {
  std::string known;
  for (const CameraModelInfo& m : cameraModels()) {
    if (m.name == model) return m.parameters;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  throw std::invalid_argument("unknown camera model '" + model + "' (" + known + ")");
}

std::unique_ptr<CentralCamera> makeCamera(const std::string& model, const Eigen::VectorXd& p, int width, int height) {
  const std::size_t n = cameraParameterNames(model).size();
  if (static_cast<std::size_t>(p.size()) != n)
    throw std::invalid_argument("camera model '" + model + "': " + std::to_string(n) + " parameters expected, got " +
                                std::to_string(p.size()));
  if (model == "pinhole") return std::make_unique<PinholeCamera>(p, width, height);
  if (model == "unified") return std::make_unique<UnifiedCamera>(p, width, height);
  if (model == "unified-radtan") return std::make_unique<UnifiedRadTanCamera>(p, width, height);
  if (model == "kannala-brandt") return std::make_unique<KannalaBrandtCamera>(p, width, height);
  if (model == "double-sphere") return std::make_unique<DoubleSphereCamera>(p, width, height);
  if (model == "opencv-pinhole") return std::make_unique<OpenCvPinholeCamera>(p, width, height);
  return std::make_unique<EnhancedUnifiedCamera>(p, width, height);
}

}  // namespace uvs::camera
