"""The main job from Python: two measured images of the paper's scene (the pips of five dice seen by a
fisheye, K of eq. 32 and the planner's K of eq. 33, +-1 px of noise) give a certified plan whose reference
starts at the measured image and ends at the goal's; the planned camera pose at w = 1 is the goal's; an
obstacle on the camera's start is infeasible, said in the status; the reference keeps its plan alive; a
simulated camera tracking the plan reaches the goal clear of the obstacle."""
import gc

import numpy as np
import pytest

import uvs
from conftest import pose

PIPS = np.array([[-0.1, 0.06, 0.335], [0.0683, 0.056, 0.3213], [0.0946, 0.084, 0.3117], [0.0032, -0.059, 0.4098],
                 [0.0139, -0.045, 0.4008], [0.0247, -0.031, 0.3918], [-0.1087, -0.104, 0.4796],
                 [-0.0947, -0.104, 0.4554], [-0.1087, -0.076, 0.4796], [-0.0947, -0.076, 0.4554],
                 [0.0729, -0.074, 0.4594], [0.0778, -0.074, 0.4319], [0.0754, -0.06, 0.4457],
                 [0.0729, -0.046, 0.4594], [0.0778, -0.046, 0.4319]])
TRUE = uvs.UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600)
ESTIMATED = uvs.UnifiedCamera(412, 390, 405, 302, 1.0, 800, 600)
GOAL = pose(-0.22, 0.0, 0.60, 0.0, 2.1991, 0.0)
rng = np.random.default_rng(7)


def image(wMc):
    cMw = np.linalg.inv(wMc)
    p, valid = TRUE.project((cMw[:3, :3] @ PIPS.T).T + cMw[:3, 3])
    assert valid.all()
    return p + rng.uniform(-1, 1, p.shape)


def plan(obstacle=(-0.11, 0.0, 0.30)):
    now, goal = image(np.eye(4)), image(GOAL)
    constraints = uvs.TwoViewPlanConstraints()
    constraints.obstacles = [uvs.Obstacle(np.array(obstacle), 0.05)]
    options = uvs.TwoViewPlannerOptions()
    options.pixel_sigma_px = 1 / np.sqrt(3)
    baseline = np.linalg.norm(GOAL[:3, 3])
    return now, goal, uvs.plan_from_images(ESTIMATED, now, goal, uvs.ScaleSource.robot_motion(baseline, 0.01),
                                           constraints, options)


def test_two_images_give_a_certified_plan_and_its_reference():
    now, goal, p = plan()
    assert p.planned(), p.status
    assert p.estimate.ok() and p.estimate.covariance.shape == (5, 5) and p.estimate.covariance_ok
    assert p.hypotheses[0] and p.certificate.safe(0.01)
    ref = p.reference(8.0)
    assert ref.points == 15 and ref.end_time == 8.0
    np.testing.assert_allclose(ref.at(0.0)["pixels"], now, atol=1e-6)  # the plan starts at the measured image
    np.testing.assert_allclose(ref.at(8.0)["pixels"], goal, atol=1e-6)  # and ends at the measured goal image
    mid = ref.at(4.0)
    assert 0 < mid["w"] < 1 and np.abs(mid["s_dot"]).max() > 0  # moving, with its feed-forward
    np.testing.assert_allclose(p.camera_pose(0.0), np.eye(4), atol=1e-9)
    end = p.camera_pose(1.0)
    assert np.linalg.norm(end[:3, 3] - GOAL[:3, 3]) < 0.02  # the estimate's goal, within its error
    del p
    gc.collect()
    assert ref.at(2.0)["pixels"].shape == (15, 2)  # the reference kept its plan alive


def test_an_obstacle_on_the_start_is_infeasible_and_says_so():
    _, _, p = plan(obstacle=(0.0, 0.0, 0.0))
    assert not p.planned() and p.estimated()
    assert p.status.code in (uvs.StatusCode.infeasible, uvs.StatusCode.declined)
    assert "obstacle" in p.status.message
    with pytest.raises(ValueError, match="no plan"):
        p.reference(8.0)


def test_a_simulated_camera_tracks_the_plan_to_the_goal_clear_of_the_obstacle():
    _, _, p = plan()
    assert p.planned(), p.status
    ref = p.reference(8.0)
    options = uvs.IbvsControllerOptions()
    options.law.gain = 5.0
    options.convergence_px = 0.5 + 1.25 * np.sqrt(2 / 3)
    options.dt = 0.02
    ctrl = uvs.IbvsController(ESTIMATED, ref, options)
    robot = uvs.SimulatedCameraRobot(np.eye(4), 0.02)
    clearance = []
    end = uvs.run_eye_in_hand_loop(robot, uvs.ProjectedPoints(TRUE, PIPS, robot, noise_px=1.0, seed=7), ctrl,
                                   uvs.EyeInHandLoopLimits(max_time_s=14.0),
                                   observer=lambda period: clearance.append(
                                       np.linalg.norm(robot.pose[:3, 3] - [-0.11, 0.0, 0.30]) - 0.05))
    assert end.stop == uvs.LoopStop.converged, end.controller
    assert min(clearance) > 0
    assert np.linalg.norm(robot.pose[:3, 3] - GOAL[:3, 3]) < 0.01


def test_the_truths_likelihood_ratio_is_chi_square_over_draws_of_noise_and_calibration():
    """A user's own check of the region's level: 40 draws of the pixel noise (+-1 px) and of the planner's
    calibration from its prior (3 %, 5 px) around the true camera; the true goal and intrinsics placed in each
    estimate's region. The likelihood ratio is chi-square with the region's 9 dofs (the scale known): its mean
    within 3 standard errors of 9 (+-2.0), and never below the estimate's own (the estimate is the minimum)."""
    draws = np.random.default_rng(3)
    options = uvs.TwoViewPlannerOptions()
    options.pixel_sigma_px = 1 / np.sqrt(3)
    options.uncertainty.focal_sigma_rel = 0.03
    options.uncertainty.principal_sigma_px = 5.0
    baseline = np.linalg.norm(GOAL[:3, 3])
    truth = np.array([400.0, 400.0, 400.0, 300.0])
    ratios = []
    for _ in range(40):
        k = truth + draws.normal(size=4) * [12, 12, 5, 5]
        given = uvs.UnifiedCamera(k[0], k[1], k[2], k[3], 1.0, 800, 600)
        e = uvs.estimate_two_view(given, image(np.eye(4)), image(GOAL), uvs.ScaleSource.robot_motion(baseline, 0.0),
                                  options)
        assert e.ok() and e.covariance_ok, e.status
        assert uvs.region_dimensions(e, options) == 9
        ratio = uvs.likelihood_ratio(e, options, GOAL, truth)
        z = uvs.region_coordinates(e, options, GOAL, truth)
        assert ratio is not None and z is not None and z.shape == (9,)
        ratios.append(ratio)
    assert abs(np.mean(ratios) - 9) < 3 * np.sqrt(18 / 40)
    assert min(ratios) > -1e-3
