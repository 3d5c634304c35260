"""The controllers and the robot seam from Python: the IBVS twist against the law computed in NumPy from the
camera's interaction matrices, a robot and a tracker written in Python driving the loop to convergence (and
the same loop on the library's simulated camera), the fault handling's options, references kept alive, bad
options as ValueError."""
import gc

import numpy as np
import pytest

import uvs
from conftest import Projector, PythonCamera, pose

CAM = uvs.UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600)


def desired(square, goal):
    cMw = np.linalg.inv(goal)
    X = (cMw[:3, :3] @ square.T).T + cMw[:3, 3]
    p, valid = CAM.project(X)
    assert valid.all()
    return p, np.linalg.norm(X, axis=1)


def test_the_ibvs_twist_is_the_law_computed_in_numpy(square):
    p_star, rho = desired(square, pose(0, 0, -0.5))
    ref = uvs.FixedImageReference(CAM, p_star, rho)
    options = uvs.IbvsControllerOptions()
    options.law.gain = 0.8
    ctrl = uvs.IbvsController(CAM, ref, options)
    p = p_star + np.array([[3.0, -2.0], [1.5, 4.0], [-2.5, 1.0], [0.5, -3.5]])
    status, v = ctrl.update(0.0, uvs.PointMeasurement(p, ranges=rho))
    assert status.running()
    # e = s - s*, L at the measured features with the measured ranges, v = -lambda L+ e.
    s = np.array([CAM.pixel_to_normalized(x) for x in p])
    s_star = np.array([CAM.pixel_to_normalized(x) for x in p_star])
    L = np.vstack([CAM.interaction_matrix(si, r) for si, r in zip(s, rho)])
    expected = -0.8 * np.linalg.pinv(L) @ (s - s_star).reshape(-1)
    np.testing.assert_allclose(v, expected, atol=1e-12, rtol=1e-9)
    status, v = ctrl.update(0.04, p_star)  # on the desired image: converged, zero twist
    assert status.converged() and not v.any()


def test_a_robot_and_a_tracker_written_in_python_drive_the_loop_to_convergence(square):
    goal = pose(0, 0, -0.5)
    p_star, rho = desired(square, goal)
    ref = uvs.FixedImageReference(CAM, p_star, rho)
    options = uvs.IbvsControllerOptions()
    options.law.gain = 1.0
    options.convergence_px = 0.01
    options.dt = 0.025  # the loop runs at the controller's period
    ctrl = uvs.IbvsController(CAM, ref, options)
    robot = PythonCamera(pose(0.05, -0.04, -0.65, 0.1, -0.15, 0.3))
    source = Projector(CAM, square, robot)
    times = []
    end = uvs.run_eye_in_hand_loop(robot, source, ctrl, uvs.EyeInHandLoopLimits(max_iterations=3000),
                                   observer=lambda period: times.append(period.t))
    assert end.stop == uvs.LoopStop.converged, end.controller
    assert robot.twists == end.iterations + 1  # every command, and the zero twist at the end
    assert times[2] == pytest.approx(2 * 0.025)
    error = np.linalg.inv(goal) @ robot.wMc
    assert np.linalg.norm(error[:3, 3]) < 1e-3
    # The same loop on the library's simulated camera: the same motion, up to the two integrators.
    sim = uvs.SimulatedCameraRobot(pose(0.05, -0.04, -0.65, 0.1, -0.15, 0.3), 0.025)
    ctrl2 = uvs.IbvsController(CAM, ref, options)
    end2 = uvs.run_eye_in_hand_loop(sim, uvs.ProjectedPoints(CAM, square, sim), ctrl2,
                                    uvs.EyeInHandLoopLimits(max_iterations=3000))
    assert end2.stop == uvs.LoopStop.converged
    assert abs(end2.iterations - end.iterations) <= 2
    np.testing.assert_allclose(sim.pose, robot.wMc, atol=1e-6)


def test_a_stop_is_a_step_status_naming_the_points(square):
    p_star, rho = desired(square, pose(0, 0, -0.5))
    ctrl = uvs.IbvsController(CAM, uvs.FixedImageReference(CAM, p_star, rho))
    lost = p_star.copy()
    lost[1:] = np.nan  # three points not measured: fewer than four
    status, v = ctrl.update(0.0, lost)
    assert status.stop == uvs.Stop.rank_lost and "not measured: points 2, 3, 4" in status.message
    assert not v.any() and ctrl.failed_point == 1


def test_fault_handling_options_are_checked_and_reach_the_controller(square):
    p_star, rho = desired(square, pose(0, 0, -0.5))
    ref = uvs.FixedImageReference(CAM, p_star, rho)
    options = uvs.IbvsControllerOptions()
    options.faults.actuation_delay_periods = 70
    with pytest.raises(ValueError, match="actuation_delay_periods"):
        uvs.IbvsController(CAM, ref, options)
    options.faults.actuation_delay_periods = 2
    options.dt = -1
    with pytest.raises(ValueError, match="'dt'"):
        uvs.IbvsController(CAM, ref, options)


def test_the_controller_keeps_its_reference_alive(square):
    p_star, rho = desired(square, pose(0, 0, -0.5))
    ctrl = uvs.IbvsController(CAM, uvs.FixedImageReference(CAM, p_star, rho))  # the reference is a temporary
    gc.collect()
    status, _ = ctrl.update(0.0, p_star)
    assert status.converged()


def test_a_python_source_through_the_librarys_faults_converges_with_the_delay_compensated(square):
    goal = pose(0, 0, -0.5)
    p_star, rho = desired(square, goal)
    ref = uvs.FixedImageReference(CAM, p_star, rho)
    options = uvs.IbvsControllerOptions()
    # lambda dt = 0.5: beyond 2 sin(pi / 14) = 0.445, the stability bound of e(k+1) = e(k) - lambda dt e(k-3),
    # so three periods of latency used as measured make the loop unstable; compensated, it converges.
    options.law.gain = 12.5
    options.convergence_px = 0.01
    robot = PythonCamera(pose(0.05, -0.04, -0.65, 0.1, -0.15, 0.3))
    faults = uvs.MeasurementFaults()
    faults.latency_periods = 3
    source = uvs.FaultyPointSource(Projector(CAM, square, robot), faults, dt=options.dt, seed=3)
    end = uvs.run_eye_in_hand_loop(robot, source, uvs.IbvsController(CAM, ref, options),
                                   uvs.EyeInHandLoopLimits(max_iterations=3000))
    assert end.stop == uvs.LoopStop.converged, end.controller
    options.faults.compensate_delay = False  # the same latency, the features used as measured
    robot2 = PythonCamera(pose(0.05, -0.04, -0.65, 0.1, -0.15, 0.3))
    plain = uvs.FaultyPointSource(Projector(CAM, square, robot2), faults, dt=options.dt, seed=3)
    end2 = uvs.run_eye_in_hand_loop(robot2, plain, uvs.IbvsController(CAM, ref, options),
                                    uvs.EyeInHandLoopLimits(max_iterations=3000))
    assert end2.stop != uvs.LoopStop.converged
