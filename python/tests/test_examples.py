"""The Python examples run headless (matplotlib's Agg) and write their figures: each exits 0 (the plan made and
tracked, the robot converged, the file read) and its PNG is a real image."""
import os
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(os.environ.get("UVS_EXAMPLES", pathlib.Path(__file__).resolve().parents[2] / "examples"))


@pytest.mark.parametrize("script, figure", [("plan_and_servo.py", "plan_and_servo.png"), ("my_robot.py", "my_robot.png"),
                                            ("camera_file.py", "camera_file.png")])
def test_the_example_runs_and_writes_its_figure(tmp_path, script, figure):
    args = [sys.executable, str(EXAMPLES / "python" / script)]
    if script == "camera_file.py":
        args.append(str(EXAMPLES / "cameras" / "kannala_brandt_800x600.yaml"))
    done = subprocess.run(args + [str(tmp_path)], capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert done.returncode == 0, done.stdout + done.stderr
    png = tmp_path / figure
    assert png.is_file() and png.stat().st_size > 10000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
