"""Curvature combs and continuity markers reach every backend (issue 17): ``render`` and
``export`` used to ignore them (only the window drew its own copy). The pictures with each
overlay on differ from off exactly where the layer model says the comb and markers are.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from viewer.camera import project_to_pixels, view_projection
from viewer.export.svg import scene_to_svg
from viewer.gl.renderer import Renderer
from viewer.layers import OverlayStyle, build_layers
from viewer.scene import Camera, CurveSpec, Overlays, Scene

SIZE = (240, 180)
# A Bezier curve of known joints: key 3 C1, key 6 G1, key 9 C0.
BEZIER = np.array([[0, 0], [20, 40], [40, 40], [60, 40], [80, 40], [100, 0], [120, -40],
                   [130, -60], [150, -60], [160, -40], [170, 0], [180, 0], [200, 20]],
                  dtype=float) + [20, 100]


def scene(**overlays) -> Scene:
    return Scene(size=SIZE, background="#ffffff",
                 camera=Camera(mode="2d", bounds=(0.0, 0.0, 240.0, 180.0)),
                 overlays=Overlays(control_points=False, control_graph=False, **overlays),
                 curves=[CurveSpec("bezier", BEZIER, color="#000000", width=2.0)])


@pytest.fixture(scope="module")
def renderer(gl_ctx):
    renderer = Renderer(gl_ctx)
    yield renderer
    renderer.release()


def picture(renderer, scene) -> np.ndarray:
    return np.asarray(renderer.render_image(scene), dtype=np.int32)


def at(image: np.ndarray, pixel) -> np.ndarray:
    """The colour at window pixel (x right, y up)."""
    x, y = (int(np.floor(v)) for v in pixel)
    return image[image.shape[0] - 1 - y, x]


def test_render_draws_continuity_markers_on_the_joints(renderer):
    off, on = picture(renderer, scene()), picture(renderer, scene(continuity_markers=True))
    mvp = view_projection(scene().camera, SIZE)
    joints = project_to_pixels(BEZIER[[3, 6, 9]], mvp, SIZE)[0]
    colors = OverlayStyle.continuity_colors
    for pixel, order in zip(joints, ("C1", "G1", "C0"), strict=True):
        expected = np.array(colors[order][:3]) * 255
        assert np.abs(at(on, pixel) - expected).max() < 30, order
        assert np.abs(at(off, pixel) - expected).max() > 100, order
    # Nothing else changed: away from the three markers the pictures are the same.
    rows, cols = np.nonzero(np.abs(on - off).max(axis=2) > 0)
    window = np.c_[cols + 0.5, SIZE[1] - 0.5 - rows]
    distance = np.linalg.norm(window[:, None] - joints[None], axis=2).min(axis=1)
    assert distance.max() <= OverlayStyle.continuity_diameter / 2 + 1.5


def test_render_draws_the_curvature_comb_at_its_teeth(renderer):
    off, on = picture(renderer, scene()), picture(renderer, scene(curvature_comb=True))
    comb = next(lay for lay in build_layers(scene(curvature_comb=True), SIZE)
                if lay.name == "curvature-combs")
    teeth = comb.primitives[0]
    long = np.linalg.norm(teeth.ends - teeth.starts, axis=1) > 0.5 * OverlayStyle.comb_tooth
    tips = teeth.ends[long]
    inside = (tips > 2).all(axis=1) & (tips < np.array(SIZE) - 2).all(axis=1)
    changed = np.abs(on - off).max(axis=2) > 40
    # The comb's colour is on at the long teeth's tips (3 px around), off elsewhere in 'off'.
    hits = [changed[SIZE[1] - 1 - int(y) - 2: SIZE[1] - int(y) + 2,
                    int(x) - 2: int(x) + 3].any() for x, y in tips[inside]]
    assert len(hits) > 10 and np.mean(hits) > 0.95
    assert changed.sum() > 300
    purple = np.array(OverlayStyle.comb_color[:3]) * 255
    assert (np.abs(on - purple).max(axis=2) < 60).sum() > 50
    assert (np.abs(off - purple).max(axis=2) < 60).sum() == 0


def test_export_writes_the_comb_and_the_markers():
    plain = scene_to_svg(scene())
    assert 'id="curvature-combs"' not in plain and 'id="continuity-markers"' not in plain
    text = scene_to_svg(scene(curvature_comb=True, continuity_markers=True))
    markers = text[text.index('<g id="continuity-markers">'):]
    centres = np.array([[float(v) for v in m] for m in
                        re.findall(r'<circle cx="([\d.]+)" cy="([\d.]+)"', markers)])
    mvp = view_projection(scene().camera, SIZE)
    expected = project_to_pixels(BEZIER[[3, 6, 9]], mvp, SIZE)[0]
    expected[:, 1] = SIZE[1] - expected[:, 1]          # SVG: y down
    assert len(centres) == 3
    np.testing.assert_allclose(np.sort(centres, axis=0), np.sort(expected, axis=0), atol=1e-3)
    comb = text[text.index('<g id="curvature-combs">'):text.index('<g id="continuity-markers">')]
    assert comb.count("<path") >= 1 and len(comb) > 1000
