"""The normals overlay (issue 20 part 2, ``show_normals``): the segments' feet lie on the
surface and their directions are the analytic normals of an exact sphere and torus (closed
forms, not our evaluator); the PNG shows them (in their colour, beyond the sphere's
silhouette as far as they reach and no farther), the SVG strokes them, files keep the field.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.gpu import surface_models as models
from viewer.layers import NORMAL_COLOR, Segments, build_layers, surface_normals
from viewer.scene import Camera, Overlays, Scene, SurfaceSpec

SIZE = (240, 240)


def _scene(patches, weights, show=True, eye=(0.0, -8.0, 0.0)) -> Scene:
    return Scene(size=SIZE,
                 camera=Camera(mode="3d", eye=eye, target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0),
                               fov=30.0),
                 overlays=Overlays(grid=False, axes=False, control_points=False,
                                   control_graph=False),
                 surfaces=[SurfaceSpec(patches=patches, weights=weights, show_normals=show,
                                       color="#808080")])


def test_sphere_normals_are_radial_and_one_size():
    scene = _scene(*models.sphere(1.5))
    starts, ends = surface_normals(scene, scene.surfaces[0])
    assert len(starts) == 8 * 9                          # 3 × 3 per patch
    np.testing.assert_allclose(np.linalg.norm(starts, axis=1), 1.5, rtol=1e-12)
    direction = ends - starts
    np.testing.assert_allclose(np.linalg.norm(direction, axis=1), 3.0 / 25, rtol=1e-12)
    radial = starts / 1.5
    cosine = np.einsum("ij,ij->i", direction / (3.0 / 25), radial)
    # Su × Sv is the outward or the inward normal, one of them everywhere.
    assert np.allclose(np.abs(cosine), 1.0, atol=1e-12)
    assert len(np.unique(np.sign(cosine))) == 1


def test_torus_normals_point_away_from_the_core_circle():
    major, minor = 2.0, 0.5
    scene = _scene(*models.torus(major, minor))
    starts, ends = surface_normals(scene, scene.surfaces[0])
    core = starts.copy()
    core[:, 2] = 0.0
    core *= major / np.linalg.norm(core, axis=1, keepdims=True)
    np.testing.assert_allclose(np.linalg.norm(starts - core, axis=1), minor, rtol=1e-12)
    expected = (starts - core) / minor
    direction = (ends - starts) / np.linalg.norm(ends - starts, axis=1, keepdims=True)
    cosine = np.einsum("ij,ij->i", direction, expected)
    assert np.allclose(np.abs(cosine), 1.0, atol=1e-12)
    assert len(np.unique(np.sign(cosine))) == 1


def test_big_surfaces_get_fewer_normals_per_patch():
    x, y = np.mgrid[0:64, 0:64].astype(float)
    scene = Scene(surfaces=[SurfaceSpec("b-spline", np.dstack([x, y, 0 * x]),
                                        show_normals=True)])
    starts, ends = surface_normals(scene, scene.surfaces[0])
    assert len(starts) == 63 * 63                      # one per patch: 9 each is too many
    np.testing.assert_allclose(ends - starts, np.tile([0.0, 0.0, 63 / 25], (len(starts), 1)),
                               atol=1e-12)


def test_the_layer_is_there_only_when_asked():
    shown = {layer.name: layer for layer in build_layers(_scene(*models.sphere()), SIZE)}
    [segments] = shown["surface-normals"].primitives
    assert isinstance(segments, Segments) and len(segments.starts) == 72
    assert segments.style.color == NORMAL_COLOR
    hidden = build_layers(_scene(*models.sphere(), show=False), SIZE)
    assert "surface-normals" not in {layer.name for layer in hidden}


def _normal_pixels(picture: np.ndarray) -> np.ndarray:
    ink = np.asarray(NORMAL_COLOR[:3]) * 255
    return np.abs(picture[..., :3].astype(float) - ink).max(axis=2) < 40


def _outward_sphere(radius: float = 1.0):
    """The model's sphere has Su × Sv inward; with u and v swapped, outward."""
    patches, weights = models.sphere(radius)
    return patches.transpose(0, 2, 1, 3), weights.transpose(0, 2, 1)


def test_png_shows_them_up_to_their_reach():
    from viewer.gl.renderer import render

    # Seen from afar (8 units, 30°): the sphere's disc and the normals' reach around it.
    radius = 1.0
    per_unit = SIZE[1] / 2 / (8.0 * np.tan(np.radians(15.0)))
    rows, cols = np.mgrid[0:SIZE[1], 0:SIZE[0]]
    distance = np.hypot(cols + 0.5 - SIZE[0] / 2, rows + 0.5 - SIZE[1] / 2) / per_unit
    silhouette = radius * 8.0 / np.sqrt(8.0**2 - radius**2)
    outward = _outward_sphere(radius)
    assert not _normal_pixels(np.asarray(render(_scene(*outward, show=False)))).any()
    drawn = _normal_pixels(np.asarray(render(_scene(*outward))))
    # The normals at the silhouette stick out of the disc, none farther than they reach
    # (1/25 of the size, 2r; 2.5 px of stroke and antialiasing).
    reach = silhouette * (1 + 2 / 25) + 2.5 / per_unit
    assert (drawn & (distance > silhouette + 1.5 / per_unit)).sum() > 40
    assert distance[drawn].max() <= reach
    # Inward normals (the model's own orientation) stay inside the sphere: depth-tested,
    # none shows beyond the silhouette.
    inward = _normal_pixels(np.asarray(render(_scene(*models.sphere(radius)))))
    assert not (inward & (distance > silhouette + 1.5 / per_unit)).any()


def test_svg_strokes_them():
    from viewer.export.svg import scene_to_svg

    with_normals = scene_to_svg(_scene(*_outward_sphere()))
    without = scene_to_svg(_scene(*_outward_sphere(), show=False))
    color = "#{:02x}{:02x}{:02x}".format(*(round(c * 255) for c in NORMAL_COLOR[:3]))
    assert color in with_normals.lower() and color not in without.lower()


def test_files_keep_the_field(tmp_path):
    path = tmp_path / "scene.json"
    _scene(*models.sphere()).save(path)
    [surface] = json.loads(path.read_text())["surfaces"]
    assert surface["show_normals"] is True
    assert Scene.load(path).surfaces[0].show_normals is True
    _scene(*models.sphere(), show=False).save(path)
    assert "show_normals" not in json.loads(path.read_text())["surfaces"][0]
    path.write_text(path.read_text().replace('"color"', '"show_normals": 1, "color"'))
    with pytest.raises(Exception, match="show_normals"):
        Scene.load(path)
