"""The cameras from Python: every model's projection against OpenCV's Python (cv2.omnidir, cv2.fisheye,
cv2.projectPoints) and the equations, lift-project round trips, Jacobians against finite differences, the
domain as a mask (never a silent NaN), calibration files, bad input as ValueError."""
import cv2
import numpy as np
import pytest

import uvs
from conftest import EXAMPLES

rng = np.random.default_rng(3)


def directions(n, max_deg):
    t = np.radians(max_deg) * np.sqrt(rng.uniform(0, 1, n))
    a = rng.uniform(0, 2 * np.pi, n)
    return np.stack([np.sin(t) * np.cos(a), np.sin(t) * np.sin(a), np.cos(t)], axis=1)


def models():
    return [uvs.PinholeCamera(520.5, 519.0, 325.1, 249.7, 640, 480),
            uvs.UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600),
            uvs.UnifiedRadTanCamera(560, 555, 640, 480, 1.1, -0.28, 0.07, 1e-4, -2e-4, 0.3, 1280, 960),
            uvs.KannalaBrandtCamera(190.98, 190.97, 254.93, 256.90, 0.00348, 0.000715, -0.00205, 0.000203, 512, 512),
            uvs.DoubleSphereCamera(158.29, 158.27, 254.96, 256.89, -0.172, 0.593, 512, 512),
            uvs.EnhancedUnifiedCamera(191.15, 191.13, 254.96, 256.88, 0.629, 1.042, 512, 512),
            uvs.OpenCvPinholeCamera(535.916, 535.916, 342.283, 235.571, LEFT_D, 640, 480)]


# OpenCV's sample calibration of its left stereo camera (samples/data/left_intrinsics.yml).
LEFT_D = [-0.26637, -0.038589, 0.0017832, -0.00028122, 0.23839]


def test_unified_radtan_agrees_with_cv2_omnidir():
    cam = uvs.UnifiedRadTanCamera(669.9, 669.1, 377.9, 279.6, 1.99, -0.04, 0.15, 1.8e-4, -1.2e-3, 0.0, 720, 540)
    X = directions(500, 80) * rng.uniform(0.5, 3, (500, 1))
    K = np.array([[669.9, 0, 377.9], [0, 669.1, 279.6], [0, 0, 1]])
    ref, _ = cv2.omnidir.projectPoints(X.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, 1.99,
                                       np.array([-0.04, 0.15, 1.8e-4, -1.2e-3]))
    p, valid = cam.project(X)
    assert valid.all()
    np.testing.assert_allclose(p, ref.reshape(-1, 2), atol=1e-9)


def test_kannala_brandt_agrees_with_cv2_fisheye():
    k = [0.00348, 0.000715, -0.00205, 0.000203]
    cam = uvs.KannalaBrandtCamera(190.98, 190.97, 254.93, 256.90, *k, 512, 512)
    X = directions(500, 89) * 2.0
    K = np.array([[190.98, 0, 254.93], [0, 190.97, 256.90], [0, 0, 1]])
    ref, _ = cv2.fisheye.projectPoints(X.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, np.array(k))
    p, valid = cam.project(X)
    assert valid.all()
    np.testing.assert_allclose(p, ref.reshape(-1, 2), atol=1e-9)


def test_pinhole_agrees_with_cv2_project_points():
    cam = uvs.PinholeCamera(520.5, 519.0, 325.1, 249.7, 640, 480)
    X = directions(300, 70) * 3.0
    K = np.array([[520.5, 0, 325.1], [0, 519.0, 249.7], [0, 0, 1]])
    ref, _ = cv2.projectPoints(X.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, None)
    p, valid = cam.project(X)
    assert valid.all()
    np.testing.assert_allclose(p, ref.reshape(-1, 2), atol=1e-9)


def test_opencv_pinhole_agrees_with_cv2_project_and_undistort_points():
    K = np.array([[410.0, 0, 322], [0, 405, 241], [0, 0, 1]])
    D = [0.61, -0.12, 8e-4, -5e-4, 0.021, 0.93, 0.08, 0.012, 1.2e-3, -2e-4, -9e-4, 1e-4]
    cam = uvs.OpenCvPinholeCamera(410, 405, 322, 241, D, 640, 480)
    X = directions(500, 50) * rng.uniform(0.5, 3, (500, 1))
    ref, _ = cv2.projectPoints(X.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, np.array(D))
    p, valid = cam.project(X)
    assert valid.all()
    np.testing.assert_allclose(p, ref.reshape(-1, 2), atol=1e-9)
    uv = np.stack(np.meshgrid(np.arange(0, 641, 32.0), np.arange(0, 481, 32.0)), -1).reshape(-1, 2)
    rays = cv2.undistortPointsIter(uv.reshape(-1, 1, 2), K, np.array(D), None, None,
                                   (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 2000, 1e-13)).reshape(-1, 2)
    s, valid = cam.lift(uv)
    assert valid.all()
    np.testing.assert_allclose(s[:, :2] / s[:, 2:], rays, atol=1e-9)


@pytest.mark.parametrize("cam", models(), ids=lambda c: c.model)
def test_lift_then_project_round_trips_and_jacobians_match_finite_differences(cam):
    X = directions(200, np.degrees(0.95 * cam.max_incidence)) * 2.0
    p, valid, J = cam.project(X, jacobians=True)
    assert valid.all() and J.shape == (200, 2, 3)
    s, lifted, Js = cam.lift(p, jacobians=True)
    assert lifted.all()
    np.testing.assert_allclose(s, X / np.linalg.norm(X, axis=1, keepdims=True), atol=1e-9)
    h = 1e-6
    for k in range(3):
        d = np.zeros(3)
        d[k] = h
        numeric = (cam.project(X + d)[0] - cam.project(X - d)[0]) / (2 * h)
        np.testing.assert_allclose(J[:, :, k], numeric, atol=1e-5, rtol=1e-6)
    for k in range(2):
        d = np.zeros(2)
        d[k] = 1e-4
        numeric = (cam.lift(p + d)[0] - cam.lift(p - d)[0]) / 2e-4
        np.testing.assert_allclose(Js[:, :, k], numeric, atol=1e-7)


@pytest.mark.parametrize("cam", models(), ids=lambda c: c.model)
def test_outside_the_domain_is_a_mask_with_nan_rows_never_a_silent_nan(cam):
    X = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [0.0, 0.0, 0.0]])  # on the axis, straight behind, the centre
    p, valid = cam.project(X)
    assert list(valid) == [True, False, False]
    assert np.isfinite(p[0]).all() and np.isnan(p[1:]).all()
    pixel, ok = cam.project(np.array([0.1, 0.0, 1.0]))  # one point (3,): one pixel (2,)
    assert ok and pixel.shape == (2,)


def test_one_factory_for_every_model_and_the_files():
    for cam in models():
        again = uvs.make_camera(cam.model, cam.parameters, cam.width, cam.height)
        assert again.model == cam.model and np.array_equal(again.parameters, cam.parameters)
    assert set(uvs.camera_models()) == {"pinhole", "unified", "unified-radtan", "kannala-brandt", "double-sphere", "eucm",
                                         "opencv-pinhole"}
    ds = uvs.read_camera(str(EXAMPLES / "cameras" / "double_sphere_800x600.yaml"))
    assert ds.model == "double-sphere" and (ds.width, ds.height) == (800, 600)
    np.testing.assert_allclose(ds.parameters, [205, 205, 400, 300, -0.17213086034353243, 0.5931177593944744])


def test_bad_input_raises_value_error_with_the_librarys_message():
    with pytest.raises(ValueError, match="fx"):
        uvs.UnifiedCamera(-1, 400, 400, 300, 1.0, 800, 600)
    with pytest.raises(ValueError, match="unknown camera model 'scaramuzza'"):
        uvs.make_camera("scaramuzza", np.ones(4), 10, 10)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        uvs.UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600).project(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="cannot open"):
        uvs.read_camera("/nonexistent/calibration.yaml")


def test_project_reads_a_c_contiguous_array_without_copying_and_converts_others():
    cam = uvs.UnifiedCamera(400, 400, 400, 300, 1.0, 800, 600)
    X = directions(10, 60)
    a = cam.project(X)[0]
    b = cam.project(np.asfortranarray(X))[0]  # not C-contiguous: converted
    c = cam.project(X.astype(np.float32))[0]  # float32: converted
    np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(a, c, atol=1e-3)
