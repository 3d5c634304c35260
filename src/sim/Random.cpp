#include "uvs/sim/Random.h"

#include <cmath>

namespace uvs::sim {

double Random::gaussian() {
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

double PixelNoise::pointRms() const {
  return model == Model::gaussian ? amplitude_px * std::sqrt(2.0) : amplitude_px * std::sqrt(2.0 / 3.0);
}

}  // namespace uvs::sim
