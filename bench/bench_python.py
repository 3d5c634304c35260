#!/usr/bin/env python3
"""The Python module's cost against the C++ library, in one run (the machine is shared: ratios, not times):
- projecting 1e5 points through uvs.KannalaBrandtCamera.project against the C++ call (bench_camera's
  project_kb_1e5/uvs, the same camera and the same kind of cloud);
- one IBVS update from Python (8 points) against the C++ update (bench_ibvs's ibvs_controller/uvs/8);
- a 1000-period loop on a robot written in Python against the same loop on the library's C++ robot (the same
  simulated camera and measurement; the Python robot forwards each twist to it, so only the seam differs).

    PYTHONPATH=build/python python3 bench/bench_python.py [BUILD_DIR]
"""
import json
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

import uvs


def best(f, repeat=7, number=1):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            f()
        times.append((time.perf_counter() - t0) / number)
    return min(times)


def cpp(binary, pattern):
    """The fastest repetition of the C++ benchmarks matching `pattern`, seconds (their JSON output file: the
    programs print their own comparison tables on stdout)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "out.json"
        subprocess.run([str(binary), f"--benchmark_filter={pattern}", f"--benchmark_out={out}",
                        "--benchmark_out_format=json", "--benchmark_min_time=0.3", "--benchmark_repetitions=3"],
                       capture_output=True, text=True, check=True)
        runs = json.loads(out.read_text())["benchmarks"]
    unit = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    return min(r["real_time"] * unit[r["time_unit"]] for r in runs if r.get("run_type") != "aggregate")


class Forwarding(uvs.EyeInHandRobot):
    """A robot written in Python that forwards each twist to the simulated camera."""

    def __init__(self, simulated):
        super().__init__()
        self.simulated = simulated

    def apply_twist(self, v, dt):
        self.simulated.apply_twist(v, dt)


def main(build):
    rows = []
    # 1. Projection of 1e5 points.
    kb = uvs.KannalaBrandtCamera(190.97847715128717, 190.9733070521226, 254.93170605935475, 256.8974428996504,
                                 0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202,
                                 0.00020293673591811182, 512, 512)
    rng = np.random.default_rng(1)
    X = np.column_stack([rng.uniform(-1, 1, 100000), rng.uniform(-1, 1, 100000), rng.uniform(0.2, 3.0, 100000)])
    py_project = best(lambda: kb.project(X))
    cpp_project = cpp(build / "bench" / "bench_camera", "^project_kb_1e5/uvs$")
    rows.append(("project 1e5 points (Kannala-Brandt)", cpp_project, py_project, "ratio <= 1.3"))
    # 2. One IBVS update with 8 points.
    cam = uvs.UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600)
    target = np.column_stack([0.1 * np.cos(np.arange(8) * np.pi / 4), 0.1 * np.sin(np.arange(8) * np.pi / 4),
                              0.02 * (np.arange(8) % 2)])
    goal = np.eye(4)
    goal[2, 3] = -0.5
    at_goal = uvs.SimulatedCameraRobot(goal, 0.04)
    desired = uvs.ProjectedPoints(cam, target, at_goal).measure()
    start = goal.copy()
    start[:3, 3] = [0.03, -0.02, -0.6]
    now = uvs.ProjectedPoints(cam, target, uvs.SimulatedCameraRobot(start, 0.04)).measure()
    controller = uvs.IbvsController(cam, uvs.FixedImageReference(cam, desired.pixels, desired.ranges))
    t = [0.0]

    def update():
        t[0] += 0.04
        controller.update(t[0], now)

    py_update = best(update, repeat=7, number=2000)
    cpp_update = cpp(build / "bench" / "bench_ibvs", "^ibvs_controller/uvs/8$")
    rows.append(("one IBVS update (8 points)", cpp_update, py_update, "difference <= 10 us"))
    # 3. A 1000-period loop on a C++ robot and on a robot written in Python.
    options = uvs.IbvsControllerOptions()
    options.law.gain = 0.05
    options.convergence_px = 1e-9  # never converges: 1000 periods exactly

    def loop(python_robot):
        simulated = uvs.SimulatedCameraRobot(start, 0.04)
        robot = Forwarding(simulated) if python_robot else simulated
        ctrl = uvs.IbvsController(cam, uvs.FixedImageReference(cam, desired.pixels, desired.ranges), options)
        end = uvs.run_eye_in_hand_loop(robot, uvs.ProjectedPoints(cam, target, simulated), ctrl,
                                       uvs.EyeInHandLoopLimits(max_iterations=1000))
        assert end.stop == uvs.LoopStop.iteration_limit and end.iterations == 1000

    cpp_loop = best(lambda: loop(False), repeat=5)
    py_loop = best(lambda: loop(True), repeat=5)
    rows.append(("1000-period loop (robot in Python vs in C++)", cpp_loop, py_loop, "ratio <= 3"))
    print(f"{'':48s} {'C++':>12s} {'Python':>12s} {'ratio':>7s} {'difference':>11s}  target")
    for name, c, p, target_text in rows:
        print(f"{name:48s} {c * 1e6:10.2f}us {p * 1e6:10.2f}us {p / c:7.2f} {(p - c) * 1e6:9.2f}us  {target_text}")
    return 0


if __name__ == "__main__":
    sys.exit(main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "build")))
