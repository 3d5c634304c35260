#include <uvs/sim/IbvsSimulation.h>

#include <cstdio>

int main() {
  const uvs::sim::IbvsScenario sc = uvs::sim::IbvsScenario::defaults();
  const uvs::sim::IbvsOutcome o = uvs::sim::simulateIbvs(sc, sc.camera.make(), sc.seed);
  std::printf("converged %d after %d iterations\n", int(o.converged), o.iterations);
  return o.converged ? 0 : 1;
}
