"""uvs: visual servoing for unified-model cameras, from Python.

The C++ library's public API, NumPy-first: points are float64 arrays of shape (N, 3), pixels (N, 2); a
model's domain gives a boolean mask with its outputs (the refused rows hold NaN); bad input raises
ValueError with the library's message.

    import numpy as np, uvs
    cam = uvs.UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600)      # fx, fy, cx, cy, xi, width, height
    pixels, valid = cam.project(np.array([[0.1, -0.2, 1.0]]))
    plan = uvs.plan_from_images(cam, now, goal, uvs.ScaleSource.robot_motion(0.62, 0.02), constraints, options)

A robot of your own subclasses uvs.EyeInHandRobot (apply_twist(v, dt)); a tracker uvs.PointSource
(measure() -> uvs.PointMeasurement); uvs.run_eye_in_hand_loop joins them to a controller. Studies run through
the uvs program: uvs.run_study(...).
"""
import json
import os
import pathlib
import shutil
import subprocess
import tempfile

from ._uvs import *  # noqa: F401,F403  (the bindings)
from ._uvs import __doc__ as _bindings_doc  # noqa: F401

__all__ = [name for name in dir() if not name.startswith("_")]


def uvs_program():
    """The path of the uvs program: $UVS_EXE, the build tree's or the install prefix's beside this package,
    else the one on PATH."""
    if os.environ.get("UVS_EXE"):
        return os.environ["UVS_EXE"]
    here = pathlib.Path(__file__).resolve().parent
    for candidate in (here.parent.parent / "apps" / "uvs",  # build/python/uvs -> build/apps/uvs
                      here.parents[3] / "bin" / "uvs" if len(here.parents) > 3 else None):  # lib/pythonX.Y/dist-packages/uvs
        if candidate is not None and candidate.is_file():
            return str(candidate)
    found = shutil.which("uvs")
    if not found:
        raise FileNotFoundError("the uvs program was not found (set UVS_EXE)")
    return found


def run_study(method, scenario=None, trials=100, jobs=1, seed=None, out=None, extra=()):
    """Runs `uvs <method> study` (method: plan, homography, projective) and returns its summary as a dict.

    scenario: a scenario file's path, or a dict written to a temporary JSON file; out: the run folder (a
    temporary one by default, removed after). Raises RuntimeError with the program's message when it fails
    (exit 2: bad input)."""
    with tempfile.TemporaryDirectory() as tmp:
        args = [uvs_program(), method, "study"]
        if isinstance(scenario, dict):
            path = pathlib.Path(tmp) / "scenario.json"
            path.write_text(json.dumps(scenario))
            args.append(str(path))
        elif scenario is not None:
            args.append(str(scenario))
        folder = pathlib.Path(out) if out else pathlib.Path(tmp) / "study"
        args += ["--trials", str(trials), "--jobs", str(jobs), "--out", str(folder), "--quiet"]
        if seed is not None:
            args += ["--seed", str(seed)]
        args += list(extra)
        done = subprocess.run(args, capture_output=True, text=True)
        if done.returncode == 2 or not (folder / "summary.json").is_file():
            raise RuntimeError((done.stderr or done.stdout).strip() or f"uvs {method} study failed ({done.returncode})")
        return json.loads((folder / "summary.json").read_text())
