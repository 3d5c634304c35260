// Every installed layer links: a unified IBVS controller regulating to one image, one period.
#include <uvs/servo/IbvsController.h>
#include <uvs/io/ScenarioReader.h>
#include <uvs/sim/Random.h>

#include <cstdio>

int main() {
  const uvs::camera::UnifiedCamera cam(400, 400, 400, 300, 1.0, 800, 600);
  Eigen::Matrix2Xd desired(2, 4);
  desired << 300, 500, 500, 300, 200, 200, 400, 400;
  const uvs::servo::FixedImageReference reference(cam, desired, Eigen::Vector4d::Constant(1.0));
  uvs::servo::IbvsController controller(cam, reference, {});
  uvs::servo::PointMeasurement m;
  m.pixels = desired.array() + 3.0;
  uvs::common::Vector6d v;
  const uvs::servo::StepStatus status = controller.update(0.0, m, v);
  std::printf("status %s, |v| = %g\n", uvs::servo::toString(status.stop), v.norm());
  return status.running() && v.norm() > 0 ? 0 : 1;
}
