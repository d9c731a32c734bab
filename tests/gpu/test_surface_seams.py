"""Surface seams coloured by their continuity (issue 20): on pixels, a G2 seam takes the C2
markers' green and a G1 seam the G1 markers' orange, for a patch set (seams found by shared
coordinates) and inside one net; off without ``overlays.continuity_markers``.

The two patches of each pair are the zebra test's: z = 0.5x² + 0.4xy + 0.3y² on
[-1, 0] × [-1, 1] and, on [0, 1], the same with 0.5x² (G2 across x = 0: equal second
derivatives) or 1.5x² (only G1: equal values and slopes, second derivatives 1 and 3).
"""

from __future__ import annotations

import numpy as np

import splines as sp
from tests.gpu import surface_models as models
from viewer.camera import view_projection
from viewer.layers import OverlayStyle, build_layers
from viewer.scene import Camera, Overlays, Scene, SurfaceSpec

SIZE = (320, 240)
SHIFT = 2.6     # the net pair lies this far along y from the patch-set pair


def _pair(right_x2: float) -> np.ndarray:
    left = models.bezier_net_of(lambda X, Y: 0.5 * X**2 + 0.4 * X * Y + 0.3 * Y**2,
                                (-1.0, 0.0), (-1.0, 1.0))
    right = models.bezier_net_of(lambda X, Y: right_x2 * X**2 + 0.4 * X * Y + 0.3 * Y**2,
                                 (0.0, 1.0), (-1.0, 1.0))
    return np.array([left, right])


def _scene(markers: bool, g2_set: bool = True) -> Scene:
    """A patch set (G2 pair, or G1 when not ``g2_set``) and, SHIFT along y, one 7 × 4
    Bezier net of the other pair (its seam inside the net)."""
    patch_set = _pair(0.5 if g2_set else 1.5)
    left, right = _pair(1.5 if g2_set else 0.5)
    net = np.concatenate([left, right[1:]]) + [0.0, SHIFT, 0.0]
    return Scene(size=SIZE,
                 camera=Camera(mode="3d", eye=(0.0, SHIFT / 2, 9.0), target=(0.0, SHIFT / 2, 0.0),
                               up=(0.0, 1.0, 0.0), fov=40.0),
                 overlays=Overlays(control_points=False, control_graph=False, grid=False,
                                   axes=False, continuity_markers=markers),
                 surfaces=[SurfaceSpec("bezier", patches=patch_set, color="#a0a0a0"),
                           SurfaceSpec("bezier", net, color="#a0a0a0")])


def _pixels(points: np.ndarray, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    clip = np.c_[points, np.ones(len(points))] @ view_projection(scene.camera, SIZE).T
    ndc = clip[:, :2] / clip[:, 3:]
    col = np.floor((ndc[:, 0] + 1) / 2 * SIZE[0]).astype(int)
    row = np.floor((1 - ndc[:, 1]) / 2 * SIZE[1]).astype(int)
    return row, col


def _near(pixels: np.ndarray, rgba) -> np.ndarray:
    return np.abs(pixels / 255.0 - np.asarray(rgba[:3])).max(axis=-1) < 0.1


def _seam_hits(picture: np.ndarray, scene: Scene, y_offset: float, rgba) -> float:
    """The share of the seam x = 0 (|y| ≤ 0.9 from ``y_offset``) whose pixel, or one of its
    neighbours across the seam, has the colour."""
    y = np.linspace(-0.9, 0.9, 40)
    seam = np.c_[np.zeros_like(y), y + y_offset, 0.3 * y**2]
    row, col = _pixels(seam, scene)
    around = np.stack([picture[row, col + d] for d in (-1, 0, 1)], axis=1)
    return float(_near(around, rgba).any(axis=1).mean())


def test_the_library_finds_the_seams_the_scene_is_made_of():
    scene = _scene(True)
    [g2] = sp.patch_set_seams(scene.surfaces[0].to_surfaces())
    [g1] = scene.surfaces[1].to_surfaces()[0].continuity()
    assert (g2.geometric, g1.geometric) == (2, 1)
    np.testing.assert_allclose(sp.seam_curves([scene.surfaces[1].to_surfaces()[0]], [g1], 5),
                               [[[0.0, SHIFT + y, 0.3 * y * y] for y in np.linspace(-1, 1, 5)]],
                               atol=1e-14)


def test_seams_take_the_markers_colours_on_pixels():
    from viewer.gl.renderer import render

    colors = OverlayStyle().continuity_colors
    green, orange = colors["C2"], colors["G1"]
    for g2_set in (True, False):
        scene = _scene(True, g2_set)
        picture = np.asarray(render(scene, samples=0))
        set_color, net_color = (green, orange) if g2_set else (orange, green)
        assert _seam_hits(picture, scene, 0.0, set_color) > 0.9
        assert _seam_hits(picture, scene, SHIFT, net_color) > 0.9
        assert _seam_hits(picture, scene, 0.0, net_color) == 0.0
        assert _seam_hits(picture, scene, SHIFT, set_color) == 0.0
        # only the seams: the patches' outer edges are no seams
        for rgba in (green, orange):
            assert _near(picture, rgba).sum() < 40 * 3 * 3 * 2
    plain = _scene(False)
    assert "surface-seams" not in [layer.name for layer in build_layers(plain, SIZE)]
    picture = np.asarray(render(plain, samples=0))
    assert _near(picture, green).sum() == 0 and _near(picture, orange).sum() == 0


def test_an_edited_net_gets_its_new_seam_colour():
    """The layer keeps seams by the surface's contents: an edit is seen at once."""
    colors = OverlayStyle().continuity_colors

    def net_seam_color(scene):
        layer = {layer.name: layer for layer in build_layers(scene, SIZE)}["surface-seams"]
        found = [p.style.color for p in layer.primitives
                 if any(abs(path[:, 1].mean() - SHIFT) < 0.3 for path in p.paths)]
        return found

    scene = _scene(True, g2_set=False)             # the net's seam is G2
    assert net_seam_color(scene) == [colors["C2"]]
    left, right = _pair(1.5)
    scene.surfaces[1].net[:] = np.concatenate([left, right[1:]]) + [0.0, SHIFT, 0.0]
    assert net_seam_color(scene) == [colors["G1"]]
