"""viewer.camera: matrices checked against their geometric meaning (no OpenGL needed)."""

from __future__ import annotations

import doctest
from types import SimpleNamespace

import numpy as np
import pytest

from viewer import camera as cam


def camera_2d(bounds):
    return SimpleNamespace(mode="2d", bounds=bounds)


def camera_3d(eye, target=(0, 0, 0), up=(0, 0, 1), fov=45.0):
    return SimpleNamespace(mode="3d", eye=eye, target=target, up=up, fov=fov)


def test_doctests():
    failures, _ = doctest.testmod(cam, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0


def test_2d_shows_exactly_the_bounds_when_aspect_matches():
    bounds = (10.0, -20.0, 410.0, 280.0)  # 400 x 300, aspect 4:3
    mvp = cam.view_projection(camera_2d(bounds), (800, 600))
    corners = np.array([[10.0, -20.0], [410.0, 280.0], [210.0, 130.0]])
    pixels, w = cam.project_to_pixels(corners, mvp, (800, 600))
    np.testing.assert_allclose(pixels, [[0, 0], [800, 600], [400, 300]], atol=1e-9)
    np.testing.assert_array_equal(w, 1.0)


@pytest.mark.parametrize("viewport", [(1000, 300), (300, 1000), (640, 480)])
def test_2d_widens_bounds_centred_to_keep_aspect(viewport):
    bounds = (0.0, 0.0, 400.0, 300.0)
    x0, y0, x1, y1 = cam.fit_bounds(bounds, viewport)
    # Aspect of the shown rectangle equals the viewport's, it contains the bounds, and one
    # pair of sides is untouched.
    assert (x1 - x0) / (y1 - y0) == pytest.approx(viewport[0] / viewport[1])
    assert x0 <= 0 and y0 <= 0 and x1 >= 400 and y1 >= 300
    assert (x0, x1) == pytest.approx((0, 400)) or (y0, y1) == pytest.approx((0, 300))
    assert ((x0 + x1) / 2, (y0 + y1) / 2) == pytest.approx((200, 150))
    # Scene units per pixel are the same in x and y: circles stay round.
    mvp = cam.view_projection(camera_2d(bounds), viewport)
    pixels, _ = cam.project_to_pixels(np.array([[0, 0], [100, 0], [0, 100]]), mvp, viewport)
    assert np.linalg.norm(pixels[1] - pixels[0]) == pytest.approx(
        np.linalg.norm(pixels[2] - pixels[0])
    )


def test_look_at_is_a_rigid_motion_with_the_target_straight_ahead():
    eye, target, up = np.array([3.0, -4.0, 2.0]), np.array([0.5, 1.0, -1.0]), (0, 0, 1)
    view = cam.look_at(eye, target, up)
    rotation = view[:3, :3]
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    np.testing.assert_allclose(view @ [*eye, 1], [0, 0, 0, 1], atol=1e-12)
    distance = np.linalg.norm(target - eye)
    np.testing.assert_allclose(view @ [*target, 1], [0, 0, -distance, 1], atol=1e-12)
    # The world up vector maps into the upper half of the camera's y-z plane.
    up_in_camera = rotation @ np.array(up, dtype=float)
    assert up_in_camera[0] == pytest.approx(0, abs=1e-12) and up_in_camera[1] > 0


def test_perspective_maps_the_frustum_to_the_clip_cube():
    fov, aspect, near, far = 60.0, 1.5, 0.5, 50.0
    proj = cam.perspective(fov, aspect, near, far)
    half_height = np.tan(np.radians(fov / 2))
    # Top-right corners of the near and far planes in camera space (looking down -z).
    for depth, z_ndc in ((near, -1.0), (far, 1.0)):
        corner = np.array([half_height * aspect * depth, half_height * depth, -depth, 1.0])
        clip = proj @ corner
        np.testing.assert_allclose(clip[:3] / clip[3], [1, 1, z_ndc], atol=1e-12)
        assert clip[3] == pytest.approx(depth)


def test_3d_camera_puts_the_target_at_the_viewport_centre():
    camera = camera_3d(eye=(4.0, 3.0, 2.0), target=(1.0, 1.0, 0.0), fov=40)
    mvp = cam.view_projection(camera, (640, 360))
    pixels, w = cam.project_to_pixels(np.array([[1.0, 1.0, 0.0]]), mvp, (640, 360))
    np.testing.assert_allclose(pixels, [[320, 180]], atol=1e-9)
    assert w[0] == pytest.approx(np.linalg.norm([3.0, 2.0, 2.0]))


def test_gl_matrix_is_column_major_float32():
    m = np.arange(16.0).reshape(4, 4)
    values = np.frombuffer(cam.gl_matrix(m), dtype=np.float32)
    # GLSL reads a mat4 column by column: element (row r, column c) sits at 4 c + r.
    np.testing.assert_array_equal(values.reshape(4, 4).T, m)


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: cam.fit_bounds((0, 0, 0, 10), (10, 10)), "camera.bounds"),
        (lambda: cam.fit_bounds((0, 0, 10, float("nan")), (10, 10)), "camera.bounds"),
        (lambda: cam.fit_bounds((0, 0, 10, 10), (0, 10)), "viewport_size"),
        (lambda: cam.look_at((1, 1, 1), (1, 1, 1), (0, 0, 1)), "camera.target"),
        (lambda: cam.look_at((0, 0, 5), (0, 0, 0), (0, 0, 2)), "camera.up"),
        (lambda: cam.look_at((0, 0), (0, 0, 0), (0, 0, 1)), "camera.eye"),
        (lambda: cam.perspective(180, 1, 1, 2), "camera.fov"),
        (lambda: cam.view_matrix(SimpleNamespace(mode="4d")), "camera.mode"),
        (lambda: cam.gl_matrix(np.eye(3)), "matrix"),
    ],
)
def test_bad_input_names_the_field(call, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        call()


def test_2d_view_keeps_3d_points_at_any_depth():
    from types import SimpleNamespace

    from viewer.camera import view_projection

    camera = SimpleNamespace(mode="2d", bounds=(0, 0, 800, 600))
    clip = (
        view_projection(camera, (800, 600))
        @ np.array([[400, 300, z, 1.0] for z in (-5e3, 0, 7e5)]).T
    )
    assert np.all(np.abs(clip[2] / clip[3]) < 1.0)  # inside the clip volume: nothing is cut
    np.testing.assert_allclose(clip[:2, 1], [0.0, 0.0], atol=1e-12)
