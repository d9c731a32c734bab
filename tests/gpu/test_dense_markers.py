"""Dense curves read as curves (issue 17): automatic control points and control graph
(the scene's default) are drawn only for curves whose keys are sparse on screen, so a traced
contour or a price series of about a key per pixel shows its own colour along its length
instead of a band of markers. Measured on real data: the horse's outline and the GOOG
series (tests/data/real), along the curve sampled by arc length.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from viewer.camera import project_to_pixels, view_projection
from viewer.export.plots import compare_image
from viewer.gl.renderer import Renderer
from viewer.layers import OverlayStyle, build_layers
from viewer.scene import Scene, parse_color
from viewer.scene.points import load_points

REAL = Path(__file__).resolve().parent.parent / "data" / "real"
COLOR = "#d62728"
#: The share of the curve's length that must show its own colour (it was 59 % for a
#: traced contour with markers).
VISIBLE = 0.9


@pytest.fixture(scope="module")
def renderer(gl_ctx):
    renderer = Renderer(gl_ctx)
    yield renderer
    renderer.release()


def horse(**fields) -> Scene:
    document = json.loads((REAL / "horse-silhouette.json").read_text())
    spec = document["curves"][0]
    return Scene.from_points(spec["points"], kind=spec["kind"], closed=True, size=(400, 328),
                             color=COLOR, width=2.0, **fields)


def goog(**fields) -> Scene:
    return Scene.from_points(load_points(REAL / "goog-close.csv"), kind="catmull-rom",
                             size=(800, 400), color=COLOR, width=2.0, **fields)


def visible_share(renderer, scene: Scene) -> float:
    """Share of samples equally spaced along the curve whose pixel (or a neighbour) has
    the curve's colour."""
    image = np.asarray(renderer.render_image(scene), dtype=np.int32)
    curve = scene.curves[0].to_curve()
    samples = curve.sample_by_arc_length(4000)
    pixels = project_to_pixels(samples, view_projection(scene.camera, scene.size),
                               scene.size)[0]
    target = np.array(parse_color(COLOR)[:3]) * 255
    near = np.abs(image - target).max(axis=2) < 60
    height, width = near.shape
    cols = np.clip(np.floor(pixels[:, 0]).astype(int), 1, width - 2)
    rows = np.clip(height - 1 - np.floor(pixels[:, 1]).astype(int), 1, height - 2)
    hit = np.zeros(len(pixels), dtype=bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            hit |= near[rows + dy, cols + dx]
    return float(hit.mean())


@pytest.mark.parametrize("make", [horse, goog], ids=["horse-outline", "goog-series"])
def test_dense_real_curves_show_their_colour_along_their_length(renderer, make):
    automatic = make()
    assert automatic.overlays.control_points is None     # the default: automatic
    share = visible_share(renderer, automatic)
    assert share >= VISIBLE
    names = [layer.name for layer in build_layers(automatic, automatic.size)]
    assert "control-points" not in names and "control-graphs" not in names
    # Asked for explicitly, they are drawn (and bury the curve, as the user asked).
    forced = make()
    forced.overlays.control_points = forced.overlays.control_graph = True
    assert visible_share(renderer, forced) < VISIBLE
    names = [layer.name for layer in build_layers(forced, forced.size)]
    assert "control-points" in names and "control-graphs" in names


def test_sparse_keys_keep_their_markers_automatically(renderer):
    demo = Scene.demo()
    demo.overlays.control_points = demo.overlays.control_graph = None
    layers = {layer.name: layer for layer in build_layers(demo, demo.size)}
    discs = layers["control-points"].primitives[0]
    assert len(discs.centers) == sum(len(spec.points) for spec in demo.curves)
    # A dense and a sparse curve in one scene: markers on the sparse one's keys only.
    mixed = goog()
    keys = np.array([[100.0, 200.0], [700.0, 650.0], [1400.0, 150.0]])   # days, dollars
    mixed.curves.append(type(mixed.curves[0])("natural", keys))
    layers = {layer.name: layer for layer in build_layers(mixed, mixed.size)}
    np.testing.assert_array_equal(layers["control-points"].primitives[0].centers,
                                  mixed.curves[1].points)
    assert OverlayStyle.auto_key_spacing >= 2 * OverlayStyle.point_diameter


def test_compare_on_a_contour_draws_no_markers():
    document = json.loads((REAL / "horse-silhouette.json").read_text())
    points = np.array(document["curves"][0]["points"])
    sheet = np.asarray(compare_image(points, kinds=["catmull-rom", "b-spline"],
                                     panel_size=(300, 260)), dtype=np.int32)
    rim = np.array(OverlayStyle.point_rim_color[:3]) * 255
    # The markers' dark rims: none (the curves are coloured, the labels are few pixels).
    assert (np.abs(sheet[44:] - rim).max(axis=2) < 20).sum() < 200
