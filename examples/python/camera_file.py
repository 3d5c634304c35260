#!/usr/bin/env python3
"""A calibration file read from Python, and its projection: the Kannala-Brandt fisheye of the examples (a kalibr
camchain), directions up to 100 deg off its axis projected, lifted back (the round trip), the field of view the
image shows, and the projected grid of directions drawn.

    PYTHONPATH=build/python python3 examples/python/camera_file.py [CALIBRATION] [OUT_DIR]   (writes camera_file.png)
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import uvs  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent


def main(calibration, out):
    cam = uvs.read_camera(str(calibration))  # CamOdoCal, kalibr, OpenCV, ROS camera_info, ViSP XML
    print(cam)
    # Directions on circles of incidence 10, 20, ..., 100 deg.
    incidence = np.radians(np.arange(10, 101, 10))
    azimuth = np.linspace(0, 2 * np.pi, 73)
    t, a = np.meshgrid(incidence, azimuth, indexing="ij")
    X = np.stack([np.sin(t) * np.cos(a), np.sin(t) * np.sin(a), np.cos(t)], axis=-1).reshape(-1, 3)
    pixels, valid, J = cam.project(X, jacobians=True)
    back, lifted = cam.lift(pixels[valid])
    print(f"{valid.sum()} of {len(X)} directions projected (up to {np.degrees(cam.max_incidence):.1f} deg); "
          f"lift-project round trip {np.abs(back - X[valid]).max():.2e}")
    inside = valid & np.array([cam.is_inside_image(p) if v else False for p, v in zip(pixels, valid)])
    print(f"{inside.sum()} inside the {cam.width}x{cam.height} image")
    fig, ax = plt.subplots(figsize=(6, 4.5))
    grid = pixels.reshape(len(incidence), len(azimuth), 2)
    for k, deg in enumerate(np.degrees(incidence)):
        ax.plot(grid[k, :, 0], grid[k, :, 1], lw=1, label=f"{deg:.0f} deg")
    ax.add_patch(plt.Rectangle((0, 0), cam.width, cam.height, fill=False, ec="k"))
    ax.set(xlim=(-150, cam.width + 150), ylim=(cam.height + 150, -150), aspect="equal", xlabel="u (px)",
           ylabel="v (px)", title=f"{cam.model}: circles of incidence")
    ax.legend(fontsize=6, ncol=2, loc="upper right")
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "camera_file.png", dpi=100, bbox_inches="tight")
    return 0


if __name__ == "__main__":
    calibration = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else HERE.parent / "cameras" / "kannala_brandt_800x600.yaml"
    sys.exit(main(calibration, pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else ".")))
