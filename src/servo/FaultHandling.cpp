#include "uvs/servo/FaultHandling.h"

#include <stdexcept>
#include <string>

namespace uvs::servo {

void FaultHandlingOptions::validate() const {
  if (actuation_delay_periods < 0 || actuation_delay_periods > 64)
    throw std::invalid_argument("FaultHandlingOptions: 'actuation_delay_periods' must be in [0, 64] (got " +
                                std::to_string(actuation_delay_periods) + ")");
  if (!(robust_min_sigma_px > 0.0) || !std::isfinite(robust_min_sigma_px))
    throw std::invalid_argument("FaultHandlingOptions: 'robust_min_sigma_px' must be finite and > 0");
}

}  // namespace uvs::servo
