"""The control points and control graphs built from per-curve pieces (viewer.layers.CurveKeys,
kept by a LayerCache per curve revision): each curve's keys projected on their own, so a kept
piece equals a fresh one to the bit; a drag makes the moved curve's pieces only, and the
layers are those of a fresh build."""

from __future__ import annotations

import numpy as np
import pytest

from viewer.camera import project_to_pixels, view_projection
from viewer.layers import LayerCache, View, build_layers, key_pixels
from viewer.scene import Camera, CurveSpec, Overlays, Scene

VIEWPORT = (400, 300)


def _page(three_d: bool) -> Scene:
    """Sparse curves of 8 keys, a dense traced one and one coinciding with its neighbour
    (markers shared across curves), keys behind a perspective eye in 3D."""
    rng = np.random.default_rng(11)
    dim = 3 if three_d else 2
    curves = [CurveSpec("catmull-rom", rng.uniform(10, 290, (8, dim))) for _ in range(40)]
    dense = np.c_[np.linspace(20, 280, 600), 150 + 40 * np.sin(np.linspace(0, 9, 600))]
    curves.append(CurveSpec("catmull-rom", dense if dim == 2 else np.c_[dense, np.zeros(600)]))
    curves.append(CurveSpec("natural", curves[3].points.copy() + 0.2))
    if three_d:
        curves.append(CurveSpec("catmull-rom", rng.uniform(-900, 900, (9, 3))))
    camera = Camera(mode="3d", eye=(150, -200, 250), target=(150, 150, 0), up=(0, 0, 1),
                    fov=60.0) if three_d else Camera(bounds=(0, 0, 300, 300))
    return Scene(size=VIEWPORT, camera=camera, curves=curves,
                 overlays=Overlays(control_points=None, control_graph=None))


def _picked(layers) -> dict:
    """The control points' centres and the control graphs' paths, by layer name."""
    out = {}
    for layer in layers:
        if layer.name == "control-points":
            out[layer.name] = layer.primitives[0].centers.copy()
        if layer.name == "control-graphs":
            out[layer.name] = [np.array(p) for p in layer.primitives[0].paths]
    return out


def _assert_same(kept: dict, fresh: dict) -> None:
    assert kept.keys() == fresh.keys() == {"control-points", "control-graphs"}
    assert np.array_equal(kept["control-points"], fresh["control-points"])
    assert len(kept["control-graphs"]) == len(fresh["control-graphs"])
    for a, b in zip(kept["control-graphs"], fresh["control-graphs"], strict=True):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("three_d", [False, True])
def test_a_drag_through_the_cache_gives_the_fresh_build(three_d: bool) -> None:
    scene = _page(three_d)
    cache, revisions = LayerCache(), np.zeros(len(scene.curves), dtype=np.int64)
    curves = [spec.to_curve() for spec in scene.curves]
    build_layers(scene, VIEWPORT, curves=curves, cache=cache, revisions=revisions)
    # a sparse curve dragged onto the dense one and back out, a key of the dense one moved
    for index, key, offset in [(5, 2, (60.0, 0.0)), (5, 2, (-140.0, 90.0)), (40, 300, (0, 25)),
                               (41, 0, (35.0, -20.0)), (3, 7, (0.4, 0.4))]:
        scene.curves[index].points[key, :2] += offset
        curves[index] = scene.curves[index].to_curve()
        revisions[index] += 1
        kept = build_layers(scene, VIEWPORT, curves=curves, cache=cache, revisions=revisions)
        assert cache.made["key-pixels"] == 1 and cache.made["key-markers"] == 1
        _assert_same(_picked(kept), _picked(build_layers(scene, VIEWPORT)))


def test_a_curves_key_pixels_do_not_depend_on_the_others() -> None:
    scene = _page(True)
    view = View(view_projection(scene.camera, VIEWPORT), VIEWPORT, True)
    keys = [spec.points for spec in scene.curves]
    every = key_pixels(keys, view)
    for subset in ([3], [40], [0, 41, 42], list(range(7, 30))):
        for index, pixels in zip(subset, key_pixels([keys[i] for i in subset], view),
                                 strict=True):
            assert np.array_equal(pixels, every[index], equal_nan=True)
    # against the window's projection (one matrix product), NaN where it is behind the eye
    reference, clip_w = project_to_pixels(np.concatenate(keys), view.mvp, VIEWPORT)
    reference[~(clip_w > 0)] = np.nan
    assert np.isnan(reference).any()
    np.testing.assert_allclose(np.concatenate(every), reference, rtol=1e-12, atol=1e-9)
