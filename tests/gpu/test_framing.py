"""A scene file without a camera shows its keys framed (issue 17): with only ``version``
and ``curves`` the curve used to be drawn 2 px large in a corner of the default 800 × 600
pixel bounds. One framing rule (viewer.camera.frame_bounds / frame_eye) for the loader
and the window's ``f``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from viewer.camera import FRAME_MARGIN, frame_bounds, project_to_pixels, view_projection
from viewer.gl.renderer import Renderer
from viewer.scene import Scene


@pytest.fixture(scope="module")
def renderer(gl_ctx):
    renderer = Renderer(gl_ctx)
    yield renderer
    renderer.release()


def ink_box(image) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) corners (x, y down) of the pixels darker than the background."""
    dark = np.asarray(image, dtype=np.int32).min(axis=2) < 200
    rows, cols = np.nonzero(dark)
    assert rows.size, "nothing drawn"
    return np.array([cols.min(), rows.min()]), np.array([cols.max(), rows.max()])


@pytest.mark.parametrize("keys", [
    [[0, 0], [1, 2], [2, 1], [3, 2.5]],                   # a few units across
    [[5000, -3000], [5100, -2900], [5200, -3050]],         # far from the default bounds
])
def test_a_file_without_a_camera_frames_its_keys(renderer, keys):
    text = json.dumps({"version": 1, "curves": [{"kind": "catmull-rom", "points": keys}]})
    scene = Scene.loads(text)
    image = renderer.render_image(scene)
    low, high = ink_box(image)
    width, height = image.size
    spread = (high - low) / [width, height]
    assert spread.max() > 0.75, spread           # large, not a dot
    assert (low > 0).all() and (high < [width - 1, height - 1]).all()   # and all inside
    # Centred: the keys' box centre is the picture's.
    keys = np.asarray(keys, dtype=float)
    centre = project_to_pixels(((keys.min(0) + keys.max(0)) / 2)[None],
                               view_projection(scene.camera, scene.size), scene.size)[0][0]
    np.testing.assert_allclose(centre, [width / 2, height / 2], atol=1e-6)


def test_a_3d_file_without_a_camera_gets_a_3d_view_of_its_keys(renderer):
    t = np.linspace(0, 4 * np.pi, 30)
    keys = np.c_[np.cos(t), np.sin(t), t / 6].round(4).tolist()
    scene = Scene.loads(json.dumps({"version": 1, "size": [300, 200],
                                    "curves": [{"kind": "natural", "points": keys}]}))
    assert scene.camera.mode == "3d"
    pixels, w = project_to_pixels(np.array(keys), view_projection(scene.camera, scene.size),
                                  scene.size)
    assert (w > 0).all() and (pixels > 0).all() and (pixels < [300, 200]).all()
    low, high = ink_box(renderer.render_image(scene))
    assert ((high - low) / [300, 200]).max() > 0.5


def test_the_window_frames_with_the_loaders_rule():
    from viewer.app.editor import Editor

    keys = [[10, 10], [40, 80], [90, 30], [120, 60]]
    scene = Scene.loads(json.dumps({"version": 1, "size": [400, 300],
                                    "curves": [{"kind": "natural", "points": keys}]}))
    loaded = scene.camera.bounds
    np.testing.assert_allclose(loaded, frame_bounds(np.array(keys, float), (400, 300)))
    editor = Editor(scene)
    scene.camera.bounds = (0.0, 0.0, 1000.0, 1000.0)
    editor.frame_all()
    np.testing.assert_allclose(scene.camera.bounds, loaded, rtol=1e-12)
    # The margin: the keys' box plus FRAME_MARGIN of its size on the tighter side.
    x0, y0, x1, y1 = loaded
    assert x1 - x0 == pytest.approx((120 - 10) * (1 + 2 * FRAME_MARGIN))


def test_a_surface_without_a_camera_is_framed():
    u, v = np.meshgrid(np.linspace(0, 30, 4), np.linspace(100, 130, 4), indexing="ij")
    net = np.dstack([u, v, 0.1 * u * v]).tolist()
    scene = Scene.loads(json.dumps({"version": 1, "curves": [],
                                    "surfaces": [{"kind": "bezier", "net": net}]}))
    assert scene.camera.mode == "3d"
    corners = np.array(net).reshape(-1, 3)
    pixels, w = project_to_pixels(corners, view_projection(scene.camera, scene.size),
                                  scene.size)
    assert (w > 0).all() and (pixels > 0).all() and (pixels < scene.size).all()
    assert np.ptp(pixels, axis=0).max() > 0.3 * min(scene.size)   # large: not a dot
