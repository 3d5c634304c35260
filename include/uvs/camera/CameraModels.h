#pragma once
/// \file CameraModels.h
/// Every central camera model of uvs (one header each; CentralCamera.h lists them) and the factory that
/// builds one from its name (CameraFactory.h).

#include "uvs/camera/CameraFactory.h"
#include "uvs/camera/CentralCamera.h"
#include "uvs/camera/DoubleSphereCamera.h"
#include "uvs/camera/EnhancedUnifiedCamera.h"
#include "uvs/camera/KannalaBrandtCamera.h"
#include "uvs/camera/OpenCvPinholeCamera.h"
#include "uvs/camera/PinholeCamera.h"
#include "uvs/camera/UnifiedCamera.h"
#include "uvs/camera/UnifiedRadTanCamera.h"
