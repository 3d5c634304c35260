"""The projective arm servo from Python: a model calibrated by the uvs program (model.json), an arm that moves
as the model predicts, and the controller stepping from the markers' pixels and the joint readings to joint
velocities that reach the goal configuration."""
import pathlib
import subprocess

import numpy as np
import pytest

import uvs


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    out = tmp_path_factory.mktemp("calibration")
    subprocess.run([uvs.uvs_program(), "projective", "calibrate", "--out", str(out / "cal"), "--quiet"], check=True)
    return uvs.load_projective_model(str(out / "cal" / "model.json"))


def test_the_projective_servo_steps_from_pixels_to_joint_velocities_that_reach_the_goal(model):
    q_goal = np.radians([10, -15, 20, 5, -10, 15])
    goal_left, goal_right = model.predict(q_goal)
    settings = uvs.ArmServoSettings()
    settings.law.gain = 1.0
    settings.dt = 0.02
    servo = uvs.ProjectiveArmServo(model, settings, goal_left, goal_right)
    q = np.zeros(6)
    for k in range(3000):
        left, right = model.predict(q)
        step = servo.update(k * settings.dt, q, left, right)
        if not step.status.running():
            break
        q = q + step.dq * settings.dt
    assert step.status.converged(), step.status
    np.testing.assert_allclose(q, q_goal, atol=1e-3)


def test_a_bad_model_file_is_a_value_error_naming_it(tmp_path):
    bad = tmp_path / "model.json"
    bad.write_text('{"format": "something else"}')
    with pytest.raises(ValueError, match="model.json"):
        uvs.load_projective_model(str(bad))
