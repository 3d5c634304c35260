#!/usr/bin/env python3
"""A robot written in Python driving the unified IBVS controller of uvs: subclass uvs.EyeInHandRobot and
implement apply_twist(v, dt) (here a free-flying camera integrated by SE(3)'s exponential: where your driver,
ur_rtde or pylibfranka, would send the twist), and a tracker as a uvs.PointSource. The loop runs at the
controller's period; the figure shows the image error decaying.

    PYTHONPATH=build/python python3 examples/python/my_robot.py [OUT_DIR]             (writes my_robot.png)
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import uvs  # noqa: E402


def exp_twist(v, dt):
    """The camera's displacement (4 x 4) at twist v = (v, w), camera frame, over dt."""
    u, w = np.asarray(v[:3]) * dt, np.asarray(v[3:]) * dt
    theta = np.linalg.norm(w)
    W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    a = np.sin(theta) / theta if theta > 1e-12 else 1.0
    b = (1 - np.cos(theta)) / theta**2 if theta > 1e-12 else 0.5
    c = (1 - a) / theta**2 if theta > 1e-12 else 1 / 6
    T = np.eye(4)
    T[:3, :3] = np.eye(3) + a * W + b * W @ W
    T[:3, 3] = (np.eye(3) + b * W + c * W @ W) @ u
    return T


class MyRobot(uvs.EyeInHandRobot):
    """Your robot: a camera on a six-axis cell, commanded by a twist in its own frame."""

    def __init__(self, wMc):
        super().__init__()
        self.wMc = wMc

    def apply_twist(self, v, dt):
        self.wMc = self.wMc @ exp_twist(v, dt)  # a real driver sends v and returns

    def odometry(self):
        return self.wMc


class MyTracker(uvs.PointSource):
    """Your tracker: the pixels of the target's points, in a fixed order (here their projection)."""

    def __init__(self, camera, points, robot):
        super().__init__()
        self.camera, self.points, self.robot = camera, points, robot

    def measure(self):
        cMw = np.linalg.inv(self.robot.wMc)
        pixels, valid = self.camera.project((cMw[:3, :3] @ self.points.T).T + cMw[:3, 3])
        if not valid.all():
            return None  # a point not seen: the loop stops
        return uvs.PointMeasurement(pixels)


def pose(x, y, z, rotation_vector=(0, 0, 0)):
    T = exp_twist([0, 0, 0, *rotation_vector], 1.0)
    T[:3, 3] = [x, y, z]
    return T


def main(out):
    camera = uvs.UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600)  # your calibration: fx, fy, cx, cy, xi, image
    target = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]], float)
    # Teach by showing: the desired image, and the ranges at the desired pose (an estimate is enough).
    desired = MyTracker(camera, target, MyRobot(pose(0, 0, -0.5))).measure().pixels
    reference = uvs.FixedImageReference(camera, desired, np.full(4, 0.51))
    options = uvs.IbvsControllerOptions()
    options.law.gain = 0.8
    options.law.max_linear_speed = 0.1  # m/s: the whole twist is scaled down above it
    options.convergence_px = 0.05
    options.dt = 0.04
    controller = uvs.IbvsController(camera, reference, options)
    robot = MyRobot(pose(0.08, -0.05, -0.7, (0.15, -0.2, 0.5)))
    errors = []
    end = uvs.run_eye_in_hand_loop(robot, MyTracker(camera, target, robot), controller,
                                   uvs.EyeInHandLoopLimits(max_time_s=60),
                                   observer=lambda period: errors.append((period.t, controller.error_px)))
    print(f"my_robot: {end.stop} after {end.iterations} commands ({end.t:.2f} s); image error "
          f"{controller.error_px:.3g} px; camera at z = {robot.wMc[2, 3]:.4f} m")
    t, e = np.array(errors).T
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.semilogy(t, np.maximum(e, 1e-3))
    ax.set(xlabel="t (s)", ylabel="RMS image error (px)", title="a Python robot driving the uvs IBVS loop")
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "my_robot.png", dpi=100, bbox_inches="tight")
    return 0 if end.stop == uvs.LoopStop.converged else 1


if __name__ == "__main__":
    sys.exit(main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")))
