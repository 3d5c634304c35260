"""Real photos from Python: OpenCV's sample chessboard photos and its calibration (tests/data/opencv-stereo)
through uvs.detect_chessboard (checked against cv2's own detector), uvs.match_by_id and the main job: the
estimated relative pose against OpenCV's calibration of the two views (cv2.Rodrigues of its extrinsics), and
a certified plan whose reference starts at the detected corners."""
import pathlib

import cv2
import numpy as np
import pytest

import uvs

DATA = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "opencv-stereo"


def extrinsics():
    fs = cv2.FileStorage(str(DATA / "left_intrinsics.yml"), cv2.FILE_STORAGE_READ)
    e = fs.getNode("extrinsic_parameters").mat()
    return [(cv2.Rodrigues(row[:3])[0], row[3:]) for row in e]


def test_the_detector_finds_what_cv2_finds_and_numbers_both_views_alike():
    a = uvs.detect_chessboard(str(DATA / "left01.jpg"), 9, 6, 0.025)
    gray = cv2.imread(str(DATA / "left03.jpg"), cv2.IMREAD_GRAYSCALE)
    b = uvs.detect_chessboard(gray, 9, 6, 0.025)  # an array works as a path does
    assert a is not None and b is not None and len(a.ids) == 54
    ok, c = cv2.findChessboardCorners(gray, (9, 6))
    assert ok
    c = cv2.cornerSubPix(gray, c, (11, 11), (-1, -1), (3, 100, 1e-3)).reshape(-1, 2)
    d = np.minimum(np.abs(b.pixels - c).max(), np.abs(b.pixels - c[::-1]).max())  # up to the board's turn
    assert d < 1e-3
    m = uvs.match_by_id(a, b)
    assert m.first.shape == (54, 2) and np.allclose(m.target_points[9], [0, 0.025, 0])
    assert uvs.detect_chessboard(gray, 7, 7, 0.025) is None
    with pytest.raises(ValueError, match="cannot be read as an image"):
        uvs.detect_chessboard(str(DATA / "left10.jpg"), 9, 6, 0.025)


def test_the_estimate_matches_opencvs_calibration_and_the_plan_starts_at_the_corners():
    camera = uvs.read_camera(str(DATA / "left_intrinsics.yml"))
    assert camera.model == "opencv-pinhole"
    a = uvs.detect_chessboard(str(DATA / "left01.jpg"), 9, 6, 0.025)
    b = uvs.detect_chessboard(str(DATA / "left03.jpg"), 9, 6, 0.025)
    m = uvs.match_by_id(a, b)
    options = uvs.TwoViewPlannerOptions()
    options.pixel_sigma_px = 0.4
    p = uvs.plan_from_images(camera, m.first, m.second, uvs.ScaleSource.known_object(m.target_points),
                             uvs.TwoViewPlanConstraints(), options)
    assert p.planned(), p.status
    # OpenCV's calibration of views 1 and 3 (its extrinsics 0 and 2): camera 3 in camera 1's frame, the
    # board frames made the same by the pixels (uvs numbers the board; OpenCV's view may be turned by 180 deg).
    (R1, t1), (R3, t3) = extrinsics()[0], extrinsics()[2]
    def angle(R):
        return np.degrees(np.arccos(np.clip((np.trace(p.camera_pose(1.0)[:3, :3].T @ R) - 1) / 2, -1, 1)))
    turn = np.diag([-1.0, -1.0, 1.0])
    assert min(angle(R1 @ R3.T), angle(R1 @ turn @ R3.T)) < 1.0
    ref = p.reference(10.0)
    assert np.abs(ref.at(0.0)["pixels"] - m.first).max() < 1.0  # the plan starts at the detected corners


APRILTAG = pathlib.Path("/usr/share/visp-images-data/ViSP-images/AprilTag")


def test_april_tags_in_a_real_photo_match_vispss_ground_truth():
    """ViSP's real AprilTag photo (visp-images-data, GPL-2, read in place: twelve 36h11 tags, ids 8-19) through
    uvs.detect_april_tags: every tag's corners within 0.5 px of ViSP's published ground truth (its (row,
    column) file, a pixel's centre at +1/2), each with its board point; a tag not in the photo is left out; a
    bad board is a ValueError."""
    photo = APRILTAG / "AprilTag.pgm"
    if not photo.exists():
        pytest.skip("install visp-images-data (scripts/install-deps.sh)")
    # The sheet's layout is not published: any board gives the same pixels; these centres and sizes give
    # each corner a distinct board point to check.
    tags = [(i, 0.04, (0.1 * (i % 4), 0.1 * (i // 4))) for i in range(8, 20)] + [(30, 0.04, (1.0, 1.0))]
    d = uvs.detect_april_tags(str(photo), tags)
    assert d is not None and len(d.ids) == 48 and d.pixels.shape == (48, 2)
    assert sorted(set(i // 4 for i in d.ids)) == list(range(8, 20))  # tag 30 is not in the photo
    truth = {}
    with open(APRILTAG / "ground_truth_detection.txt") as f:
        words = f.read().split()
    k = 0
    while k < len(words):
        tag = int(words[k].rsplit("_", 1)[1])
        rows_cols = np.array(words[k + 1:k + 9], float).reshape(4, 2)
        truth[tag] = rows_cols[:, ::-1] - 0.5  # (u, v), a pixel's centre at 0
        k += 9
    worst = 0.0
    for i, p in zip(d.ids, d.pixels):
        worst = max(worst, np.linalg.norm(truth[i // 4] - p, axis=1).min())
    assert worst < 0.5
    for i, X in zip(d.ids, d.target_points):
        tag, c = i // 4, i % 4
        centre = np.array([0.1 * (tag % 4), 0.1 * (tag // 4)])
        offset = 0.02 * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]][c])
        assert np.allclose(X, [*(centre + offset), 0.0])
    # The corners of one tag run clockwise in the image as printed (top-left, top-right, bottom-right, ...).
    q = d.pixels[:4]
    assert np.cross(q[1] - q[0], q[2] - q[1]) > 0
    assert uvs.detect_april_tags(np.zeros((50, 50), np.uint8), tags) is None
    with pytest.raises(ValueError, match="listed twice"):
        uvs.detect_april_tags(str(photo), [(8, 0.04, (0, 0)), (8, 0.04, (1, 0))])
    with pytest.raises(ValueError, match="size"):
        uvs.detect_april_tags(str(photo), [(8, 0.0, (0, 0)), (9, 0.04, (1, 0))])
