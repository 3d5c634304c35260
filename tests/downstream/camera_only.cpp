#include <uvs/camera/UnifiedCamera.h>

#include <cstdio>

int main() {
  const uvs::camera::UnifiedCamera cam(400, 400, 400, 300, 1.0, 800, 600);
  Eigen::Vector2d p;
  // A point 100 deg off the optical axis (behind the camera plane) is visible to xi = 1.
  if (!cam.project(Eigen::Vector3d(1.0, 0.0, -0.17), p)) return 1;
  Eigen::Vector3d s;
  if (!cam.lift(p, s) || (s - Eigen::Vector3d(1.0, 0.0, -0.17).normalized()).norm() > 1e-12) return 2;
  std::printf("pixel %.3f %.3f\n", p.x(), p.y());
  return 0;
}
