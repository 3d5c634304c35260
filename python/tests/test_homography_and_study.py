"""The homography servo from Python on the library's simulated camera (a planar target, the reference image
taught at the goal), and a study run through the uvs program with its summary as a dict."""
import numpy as np

import uvs
from conftest import pose


def test_the_homography_servo_converges_on_a_planar_target():
    cam = uvs.PinholeCamera(400, 400, 320, 240, 640, 480)
    target = np.array([[x, y, 0.0] for x, y in [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1), (0.03, -0.05), (-0.06, 0.04)]])
    goal = pose(0, 0, -0.6)
    teach = uvs.SimulatedCameraRobot(goal, 0.04)
    reference = uvs.ProjectedPoints(cam, target, teach).measure().pixels
    options = uvs.HomographyControllerOptions()
    options.mode = uvs.HomographyMode.switching
    options.dt = 0.04
    ctrl = uvs.HomographyController.from_reference_pixels(cam, reference, options)
    robot = uvs.SimulatedCameraRobot(pose(0.05, 0.03, -0.75, 0.2, -0.15, 0.25), 0.04)
    end = uvs.run_eye_in_hand_loop(robot, uvs.ProjectedPoints(cam, target, robot), ctrl,
                                   uvs.EyeInHandLoopLimits(max_iterations=4000))
    assert end.stop == uvs.LoopStop.converged, end.controller
    error = np.linalg.inv(goal) @ robot.pose
    assert np.linalg.norm(error[:3, 3]) < 1e-3


def test_a_study_runs_through_the_program_and_returns_its_summary():
    summary = uvs.run_study("homography", trials=4, jobs=1, seed=3)
    assert summary["trials"] == 4
    assert "variants" in summary
