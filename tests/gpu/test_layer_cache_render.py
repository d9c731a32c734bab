"""Pictures through the per-curve layer cache: ``viewer.render`` of a scene with every
overlay shown, edited between calls, equals a fresh renderer's picture, 2D and 3D."""

from __future__ import annotations

import numpy as np
import pytest

import viewer
from viewer.gl.renderer import Renderer
from viewer.scene import Camera, CurveSpec, Overlays, Scene

SIZE = (200, 150)


def _scene(three_d: bool) -> Scene:
    rng = np.random.default_rng(8)
    dim = 3 if three_d else 2
    curves = [
        CurveSpec("catmull-rom", rng.uniform(10, 140, (7, dim)), alpha=0.5, name="walk"),
        CurveSpec("hermite", rng.uniform(10, 140, (5, dim)),
                  tangents=rng.uniform(-30, 30, (5, dim)), color="#d62728"),
        CurveSpec("bezier", rng.uniform(10, 140, (7, dim)), color="#9467bd", width=2.0),
        CurveSpec("kochanek-bartels", rng.uniform(10, 140, (6, dim)), closed=True, bias=0.3),
    ]
    overlays = Overlays(control_points=True, control_graph=True, convex_hull=True,
                        tangents=True, curvature_comb=True, continuity_markers=True,
                        legend=True, axes=True)
    camera = Camera(mode="3d", eye=(400, -300, 250), target=(75, 75, 75), up=(0, 0, 1),
                    fov=45.0) if three_d else Camera(bounds=(0, 0, 150, 150))
    return Scene(size=SIZE, camera=camera, overlays=overlays, curves=curves)


@pytest.mark.parametrize("three_d", [False, True])
def test_edits_through_the_layer_cache_draw_what_a_fresh_renderer_draws(gl_ctx, three_d):
    scene = _scene(three_d)
    viewer.render(scene)

    def move() -> None:
        scene.curves[2].points[3] += 9.0

    edits = [("a key", move), ("a colour", lambda: setattr(scene.curves[0], "color", "#111111")),
             ("a curve removed", lambda: scene.curves.pop(1)), ("nothing", lambda: None)]
    for what, edit in edits:
        edit()
        ours = np.asarray(viewer.render(scene))
        fresh = Renderer(gl_ctx)
        try:
            expected = np.asarray(fresh.render_image(scene))
        finally:
            fresh.release()
        # As tests/gpu/test_document_render.py: exact but for a kept upload origin.
        differ = np.abs(ours.astype(int) - expected).max(axis=2)
        assert np.count_nonzero(differ) <= 4 and differ.max(initial=0) <= 2, \
            f"{what}: {np.count_nonzero(differ)} px, up to {differ.max()}"
