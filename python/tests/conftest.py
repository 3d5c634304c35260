"""Shared fixtures of the Python suites: the repository's examples folder, a free-flying camera written in
Python (the robot seam implemented in Python), and a point source that projects through any camera."""
import os
import pathlib

import numpy as np
import pytest

import uvs

EXAMPLES = pathlib.Path(os.environ.get("UVS_EXAMPLES", pathlib.Path(__file__).resolve().parents[2] / "examples"))


def hat(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def exp_twist(v, dt):
    """The displacement (4 x 4) of a camera moving at twist (v, w), camera frame, for dt: SE(3)'s exponential."""
    v = np.asarray(v, float) * dt
    u, w = v[:3], v[3:]
    theta = np.linalg.norm(w)
    W = hat(w)
    if theta < 1e-12:
        R, V = np.eye(3) + W, np.eye(3) + 0.5 * W
    else:
        a, b = np.sin(theta) / theta, (1 - np.cos(theta)) / theta**2
        c = (1 - a) / theta**2
        R = np.eye(3) + a * W + b * W @ W
        V = np.eye(3) + b * W + c * W @ W
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, V @ u
    return T


class PythonCamera(uvs.EyeInHandRobot):
    """A free-flying camera driven by its twist, integrated by SE(3)'s exponential: a robot written in Python."""

    def __init__(self, wMc):
        super().__init__()
        self.wMc = np.array(wMc, float)
        self.twists = 0

    def apply_twist(self, v, dt):
        self.wMc = self.wMc @ exp_twist(v, dt)
        self.twists += 1

    def odometry(self):
        return self.wMc


class Projector(uvs.PointSource):
    """The world points' pixels through `camera` from the robot's pose, with the ranges; a point outside the
    image is lost."""

    def __init__(self, camera, world_points, robot):
        super().__init__()
        self.camera, self.points, self.robot = camera, np.asarray(world_points, float), robot

    def measure(self):
        cMw = np.linalg.inv(self.robot.wMc)
        X = (cMw[:3, :3] @ self.points.T).T + cMw[:3, 3]
        pixels, valid = self.camera.project(X)
        lost = [int(i) for i in np.flatnonzero(~valid | ~np.array([self.camera.is_inside_image(p) if v else False
                                                                       for p, v in zip(pixels, valid)]))]
        return uvs.PointMeasurement(np.nan_to_num(pixels), lost=lost, ranges=np.linalg.norm(X, axis=1))


def pose(x, y, z, rx=0.0, ry=0.0, rz=0.0):
    """wMc from a position and a rotation vector (theta u)."""
    T = exp_twist([0, 0, 0, rx, ry, rz], 1.0)
    T[:3, 3] = [x, y, z]
    return T


@pytest.fixture
def square():
    """Four points of a 20 cm square at z = 0 and a camera's goal 0.5 m in front of it."""
    return np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]])
