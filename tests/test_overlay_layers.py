"""Curvature combs and continuity markers as scene layers (issue 17): what every backend
draws, checked against independent references — finite-difference curvature, hand-built
Bezier joints of known order, and camera.project_to_pixels for where things are.
"""

from __future__ import annotations

import numpy as np
import pytest

from viewer.camera import project_to_pixels, view_projection
from viewer.layers import (
    Discs,
    OverlayStyle,
    Polylines,
    Segments,
    build_layers,
    joint_order,
)
from viewer.scene import Camera, CurveSpec, Overlays, Scene

KEYS = [[100.0, 150.0], [200.0, 220.0], [300.0, 120.0], [360.0, 200.0]]
COLORS = OverlayStyle.continuity_colors


def scene_2d(kind: str = "natural", points=KEYS, **overlays) -> Scene:
    # 400 × 300 showing exactly (0, 0)–(400, 300): one scene unit = one pixel.
    return Scene(size=(400, 300), camera=Camera(bounds=(0, 0, 400, 300)),
                 overlays=Overlays(control_points=False, control_graph=False, **overlays),
                 curves=[CurveSpec(kind, points)])


def layer(scene: Scene, name: str):
    found = [lay for lay in build_layers(scene, scene.size) if lay.name == name]
    return found[0] if found else None


def test_continuity_markers_sit_on_the_joints_coloured_by_order():
    # Bezier joints of known order by construction: key 3 C1 (mirrored handles), key 6 G1
    # (collinear, half as long), key 9 C0 (a corner).
    points = [[0, 0], [20, 40], [40, 40], [60, 40], [80, 40], [100, 0], [120, -40],
              [130, -60], [150, -60], [160, -40], [170, 0], [180, 0], [200, 20]]
    points = np.array(points, float) + [100, 100]
    scene = scene_2d("bezier", points, continuity_markers=True)
    markers = layer(scene, "continuity-markers")
    discs = {p.color: p.centers for p in markers.primitives}
    assert all(isinstance(p, Discs) for p in markers.primitives)
    assert set(discs) == {COLORS["C1"], COLORS["G1"], COLORS["C0"]}
    for order, key in (("C1", 3), ("G1", 6), ("C0", 9)):
        np.testing.assert_allclose(discs[COLORS[order]], points[key][None], atol=1e-9)
    natural = layer(scene_2d("natural", continuity_markers=True), "continuity-markers")
    assert {p.color for p in natural.primitives} == {COLORS["C2"]}
    assert layer(scene_2d("natural"), "continuity-markers") is None


def test_joint_order_classes():
    class Joint:
        def __init__(self, parametric, geometric):
            self.parametric, self.geometric = parametric, geometric

    assert [joint_order(Joint(p, g)) for p, g in ((2, 2), (1, 2), (0, 1), (0, 0))] == \
        ["C2", "C1", "G1", "C0"]


def test_curvature_comb_teeth_follow_curvature():
    scene = scene_2d("natural", curvature_comb=True)
    comb = layer(scene, "curvature-combs")
    assert comb.space == "pixels"
    teeth = next(p for p in comb.primitives if isinstance(p, Segments))
    outline = next(p for p in comb.primitives if isinstance(p, Polylines))
    np.testing.assert_array_equal(outline.paths[0], teeth.ends)
    lengths = np.linalg.norm(teeth.ends - teeth.starts, axis=1)
    curve = scene.curves[0].to_curve()
    t = np.linspace(0, curve.segments, len(lengths))
    h = 1e-5
    t_inner = np.clip(t, h, curve.segments - h)
    d1 = (curve(t_inner + h) - curve(t_inner - h)) / (2 * h)
    d2 = (curve(t_inner + h) - 2 * curve(t_inner) + curve(t_inner - h)) / h**2
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    kappa = np.abs(cross) / np.linalg.norm(d1, axis=1) ** 3
    np.testing.assert_allclose(lengths / lengths.max(), kappa / kappa.max(), atol=2e-3)
    assert lengths.max() == pytest.approx(OverlayStyle.comb_tooth)
    # Each tooth starts on the curve, is normal to it, and points out of the bend.
    mvp = view_projection(scene.camera, scene.size)
    np.testing.assert_allclose(teeth.starts, project_to_pixels(curve(t), mvp, scene.size)[0],
                               atol=1e-9)
    tangent = d1 / np.linalg.norm(d1, axis=1)[:, None]
    direction = (teeth.ends - teeth.starts) / np.maximum(lengths, 1e-12)[:, None]
    big = lengths > 1
    assert np.abs(np.einsum("ij,ij->i", tangent, direction)[big]).max() < 1e-3
    left_turn = np.sign(cross)        # +: the centre of curvature is on the left
    side = np.sign(tangent[:, 0] * direction[:, 1] - tangent[:, 1] * direction[:, 0])
    assert (side[big] == -left_turn[big]).all()


def test_comb_and_markers_in_3d_are_drawn_where_the_curve_projects():
    points = [[-1.0, 0.0, 0.5], [0.0, 1.0, -0.5], [1.0, 0.2, 0.3], [1.5, -0.8, 0.0]]
    scene = Scene(size=(400, 300), camera=Camera(mode="3d", eye=(0.5, 1.0, 6.0),
                                                 target=(0.2, 0.1, 0.0), fov=45.0),
                  overlays=Overlays(curvature_comb=True, continuity_markers=True),
                  curves=[CurveSpec("catmull-rom", points)])
    curve = scene.curves[0].to_curve()
    teeth = next(p for p in layer(scene, "curvature-combs").primitives
                 if isinstance(p, Segments))
    mvp = view_projection(scene.camera, scene.size)
    t = np.linspace(0, curve.segments, len(teeth.starts))
    np.testing.assert_allclose(teeth.starts, project_to_pixels(curve(t), mvp, scene.size)[0],
                               atol=1e-9)
    markers = layer(scene, "continuity-markers")
    np.testing.assert_allclose(np.concatenate([p.centers for p in markers.primitives]),
                               np.array(points)[1:3], atol=1e-9)


def test_the_window_draws_them_once_through_the_scene_layers():
    # The editor's own overlay layer used to draw a second comb and second markers.
    from viewer.app.editor import Editor

    scene = scene_2d("natural", curvature_comb=True, continuity_markers=True)
    editor = Editor(scene)
    assert editor.overlay_primitives() == []
    names = [lay.name for lay in build_layers(scene, scene.size)]
    assert names.count("curvature-combs") == names.count("continuity-markers") == 1
