"""Scene surfaces through the layers, the renderer and the command line.

The scene's surfaces (``viewer.scene.SurfaceSpec``) become SurfacePrimitives of their Bezier
patches with their style; the curvature modes get a range from the numpy reference
(checked against the paraboloid's closed form) and a colour bar; ``splineview render
--shading`` changes every surface's mode.
"""

from __future__ import annotations

import numpy as np
import pytest

import viewer.scene
from tests.gpu import surface_models as models
from viewer.layers import SurfacePrimitive, SurfaceStyle, build_layers

needs_spec = pytest.mark.skipif(not hasattr(viewer.scene, "SurfaceSpec"),
                                reason="SurfaceSpec lands with issue 19's scene format")


def _scene(shading="lit", patches=None):
    from viewer.scene import Camera, Overlays, Scene, SurfaceSpec

    patches = models.paraboloid() if patches is None else patches
    return Scene(size=(240, 180),
                 camera=Camera(mode="3d", eye=(2.5, -3.0, 3.0), target=(0.0, 0.0, 0.6),
                               up=(0.0, 0.0, 1.0), fov=40.0),
                 overlays=Overlays(control_points=False, control_graph=False, grid=False,
                                   axes=False),
                 surfaces=[SurfaceSpec(kind="bezier", patches=patches, color="#3366cc",
                                       shading=shading)])


@needs_spec
def test_surfaces_become_primitives_with_their_style():
    layers = {layer.name: layer for layer in build_layers(_scene("zebra"), (240, 180))}
    [primitive] = layers["surfaces"].primitives
    assert isinstance(primitive, SurfacePrimitive)
    assert primitive.style.shading == "zebra"
    np.testing.assert_allclose(primitive.style.color[:3], (0x33 / 255, 0x66 / 255, 0xcc / 255))
    np.testing.assert_array_equal(primitive.patches, models.paraboloid())
    assert "colorbar" not in layers


@needs_spec
def test_automatic_curvature_range_and_colour_bar():
    layers = {layer.name: layer for layer in build_layers(_scene("gaussian"), (240, 180))}
    low, high = layers["surfaces"].primitives[0].style.curvature_range
    # K = 4 / (1 + 4x² + 4y²)² over [-1, 1]², sampled 8 × 8 a patch: its 1st and 99th
    # percentiles (from 4/81 at the corners to 4 at the centre).
    x, y = np.meshgrid(np.linspace(-1, 1, 9), np.linspace(-1, 1, 9))
    expected = np.percentile(4 / (1 + 4 * x**2 + 4 * y**2) ** 2, [1, 99])
    assert (low, high) == pytest.approx(tuple(expected), rel=1e-9)
    texts = [p.text for p in layers["colorbar"].primitives if hasattr(p, "text")]
    assert texts == [f"{low:.3g}", f"{(low + high) / 2:.3g}", f"{high:.3g}", "K"]


@needs_spec
def test_render_shows_the_surface_in_each_mode(tmp_path):
    from viewer.gl.renderer import render

    pictures = {mode: np.asarray(render(_scene(mode))) for mode in ("lit", "normals", "mean")}
    for mode, picture in pictures.items():
        covered = (picture != 255).any(axis=2).mean()
        assert covered > 0.15, f"{mode}: only {covered:.2f} of the picture"
    assert np.abs(pictures["lit"].astype(int) - pictures["normals"]).max() > 100


@needs_spec
def test_cli_shading_flag(tmp_path):
    from PIL import Image

    from viewer.app.cli import main

    path = tmp_path / "scene.json"
    _scene("lit").save(path)
    for mode in ("lit", "zebra"):
        assert main(["render", str(path), "-o", str(tmp_path / f"{mode}.png"),
                     "--shading", mode]) == 0
    lit, zebra = (np.asarray(Image.open(tmp_path / f"{m}.png").convert("RGB"), dtype=int)
                  for m in ("lit", "zebra"))
    assert np.abs(lit - zebra).max() > 100
    with pytest.raises(SystemExit) as refused:
        main(["render", str(path), "--shading", "plaid"])
    assert refused.value.code == 2


def test_surface_style_refuses_bad_values():
    with pytest.raises(ValueError, match="shading"):
        SurfaceStyle(shading="plaid")
    with pytest.raises(ValueError, match="curvature_range"):
        SurfaceStyle(curvature_range=(1.0, 1.0))


@needs_spec
def test_svg_export_leaves_surfaces_out():
    from viewer.export.svg import scene_to_svg

    text = scene_to_svg(_scene("zebra"))
    assert '<g id="surfaces"></g>' in text


@needs_spec
def test_control_net_overlay_dashed_with_points():
    from viewer.layers import Discs, Polylines

    scene = _scene("lit")
    assert "surface-nets" not in {layer.name for layer in build_layers(scene, (240, 180))}
    scene.surfaces[0].show_net = True     # read by the layer as the spec's or overlays'
    layers = {layer.name: layer for layer in build_layers(scene, (240, 180))}
    lines, points = layers["surface-nets"].primitives
    assert isinstance(lines, Polylines) and lines.style.dash is not None
    # The patch's 4 rows and 4 columns, through its 16 points.
    assert len(lines.paths) == 8
    net = models.paraboloid()[0]
    np.testing.assert_array_equal(np.sort(np.concatenate(lines.paths), axis=0),
                                  np.sort(np.concatenate([net.reshape(-1, 3)] * 2), axis=0))
    assert isinstance(points, Discs) and len(points.centers) == 16
    names = [layer.name for layer in build_layers(scene, (240, 180))]
    assert names.index("surfaces") < names.index("surface-nets")
