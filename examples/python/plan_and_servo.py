#!/usr/bin/env python3
"""The main job from Python: two measured images of the paper's scene (the pips of five dice seen by a fisheye
camera, xi = 1, +-1 px of noise), a plan certified under the estimate's uncertainty, and a simulated camera
tracking it by IBVS; the planned and the executed image trajectories drawn (matplotlib, Agg).

    PYTHONPATH=build/python python3 examples/python/plan_and_servo.py [OUT_DIR]      (writes plan_and_servo.png)
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import uvs  # noqa: E402

PIPS = np.array([[-0.1, 0.06, 0.335], [0.0683, 0.056, 0.3213], [0.0946, 0.084, 0.3117], [0.0032, -0.059, 0.4098],
                 [0.0139, -0.045, 0.4008], [0.0247, -0.031, 0.3918], [-0.1087, -0.104, 0.4796],
                 [-0.0947, -0.104, 0.4554], [-0.1087, -0.076, 0.4796], [-0.0947, -0.076, 0.4554],
                 [0.0729, -0.074, 0.4594], [0.0778, -0.074, 0.4319], [0.0754, -0.06, 0.4457],
                 [0.0729, -0.046, 0.4594], [0.0778, -0.046, 0.4319]])


def goal_pose():
    """wMc at the goal: [-0.22, 0, 0.60] m, rotated 2.1991 rad about y."""
    a = 2.1991
    T = np.eye(4)
    T[:3, :3] = [[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]]
    T[:3, 3] = [-0.22, 0.0, 0.60]
    return T


def main(out):
    real = uvs.UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600)       # the camera (only the simulation knows it)
    estimated = uvs.UnifiedCamera(412, 390, 405, 302, 1.0, 800, 600)  # your calibration of it (eq. 33)
    # 1. Two measured images: now, and at the goal (taught by showing; the robot measured its motion).
    start = uvs.SimulatedCameraRobot(np.eye(4), 0.02)
    at_goal = uvs.SimulatedCameraRobot(goal_pose(), 0.02)
    now = uvs.ProjectedPoints(real, PIPS, start, noise_px=1.0, seed=1).measure().pixels
    goal = uvs.ProjectedPoints(real, PIPS, at_goal, noise_px=1.0, seed=2).measure().pixels
    # 2. Plan or decline, with an obstacle (a 5 cm sphere) on the straight path.
    constraints = uvs.TwoViewPlanConstraints()
    constraints.obstacles = [uvs.Obstacle(np.array([-0.11, 0.0, 0.30]), 0.05)]
    options = uvs.TwoViewPlannerOptions()
    options.pixel_sigma_px = 1 / np.sqrt(3)
    plan = uvs.plan_from_images(estimated, now, goal, uvs.ScaleSource.robot_motion(np.linalg.norm(goal_pose()[:3, 3]), 0.01),
                                constraints, options)
    print("plan:", plan.status, "|", plan.uncertainty)
    if not plan.planned():
        return 1
    # 3. Track the planned image trajectory for 8 s on a simulated camera.
    reference = plan.reference(8.0)
    control = uvs.IbvsControllerOptions()
    control.law.gain = 5.0
    control.convergence_px = 0.5 + 1.25 * np.sqrt(2 / 3)
    control.dt = 0.02
    controller = uvs.IbvsController(estimated, reference, control)
    robot = uvs.SimulatedCameraRobot(np.eye(4), 0.02)
    source = uvs.ProjectedPoints(real, PIPS, robot, noise_px=1.0, seed=3)
    executed = []
    end = uvs.run_eye_in_hand_loop(robot, source, controller, uvs.EyeInHandLoopLimits(max_time_s=14.0),
                                   observer=lambda period: executed.append(source.truth))
    print(f"loop: {end.stop} after {end.iterations} commands; {1000 * np.linalg.norm(robot.pose[:3, 3] - goal_pose()[:3, 3]):.1f} mm "
          "from the goal")
    # 4. The figure: the planned image trajectories and the executed ones.
    planned = np.array([reference.at(t)["pixels"] for t in np.linspace(0, 8, 200)])
    executed = np.array(executed)
    fig, ax = plt.subplots(figsize=(8, 6))
    for i in range(len(PIPS)):
        ax.plot(planned[:, i, 0], planned[:, i, 1], "b-", lw=1, label="planned" if i == 0 else None)
        ax.plot(executed[:, i, 0], executed[:, i, 1], "g:", lw=1.5, label="executed (truth)" if i == 0 else None)
    ax.plot(now[:, 0], now[:, 1], "ko", ms=3, label="measured now")
    ax.plot(goal[:, 0], goal[:, 1], "r+", ms=6, label="measured goal")
    ax.set(xlim=(0, 800), ylim=(600, 0), aspect="equal", xlabel="u (px)", ylabel="v (px)",
           title="the main job from Python: planned and executed image trajectories")
    ax.legend(loc="lower right", fontsize=8)
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "plan_and_servo.png", dpi=100, bbox_inches="tight")
    return 0 if end.stop == uvs.LoopStop.converged else 1


if __name__ == "__main__":
    sys.exit(main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")))
