"""SVG export: exact Bezier paths, valid XML, and a real SVG renderer (cairosvg) against
our own GL render (viewer.gl.renderer, EGL llvmpipe) of the same scene.

Pixel tolerance (stated here, used below): per pixel the largest channel difference; the
mean over the image must stay under 1.0 grey level (of 255) and at most 0.5 % of the
pixels may differ by more than 64. Anti-aliasing differs between the two rasterizers only
along edges; a curve moved by 2 px already breaks both bounds (the negative control).
"""

from __future__ import annotations

import io
import re
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import splines
from tests.conftest import require
from viewer.camera import project_to_pixels, view_projection
from viewer.export.svg import PERSPECTIVE_TOLERANCE_PX, bezier_pixels, scene_to_svg, write_svg
from viewer.gl.renderer import render
from viewer.scene import Camera, CurveSpec, Overlays, Scene

DATA = Path(__file__).parent / "data"
SVG = "{http://www.w3.org/2000/svg}"
MEAN_TOLERANCE = 1.0
OUTLIER_LEVEL, OUTLIER_FRACTION = 64, 0.005

try:
    import cairosvg
except (ImportError, OSError):  # OSError: the package is there but libcairo is not
    cairosvg = None


def rasterize(svg_text: str) -> np.ndarray:
    require(cairosvg is not None, "cairosvg (pip install cairosvg; needs libcairo2) is missing")
    png = cairosvg.svg2png(bytestring=svg_text.encode("utf-8"))
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.float64)


def difference(scene: Scene, svg_scene: Scene | None = None) -> tuple[float, float]:
    ours = np.asarray(render(scene), dtype=np.float64)
    theirs = rasterize(scene_to_svg(svg_scene or scene))
    assert ours.shape == theirs.shape
    per_pixel = np.abs(ours - theirs).max(axis=2)
    return float(per_pixel.mean()), float((per_pixel > OUTLIER_LEVEL).mean())


def every_kind_scene() -> Scene:
    """The demo's six kinds plus a closed Hermite circle, hull and tangents shown."""
    demo = Scene.demo()
    hermite = Scene.load(DATA / "hermite.json").curves[0]
    circle = replace(hermite, points=hermite.points * 80 + [1000, 650],
                     tangents=hermite.tangents * 80)
    demo.curves[0] = replace(demo.curves[0], color="#1f77b480")  # translucent stroke
    return replace(demo, curves=[*demo.curves, circle],
                   overlays=Overlays(control_points=True, control_graph=True,
                                     convex_hull=True, tangents=True))


def single_3d_scene() -> Scene:
    scene = Scene.load(DATA / "path_3d.json")
    return replace(scene, curves=scene.curves[:1])


@pytest.mark.parametrize("make", [Scene.demo, every_kind_scene, single_3d_scene],
                         ids=["demo", "every-kind-overlays", "3d"])
def test_rasterized_svg_matches_our_render(make):
    mean, outliers = difference(make())
    assert mean < MEAN_TOLERANCE, f"mean difference {mean:.3f} grey levels"
    assert outliers < OUTLIER_FRACTION, f"{outliers:.2%} of pixels differ by > {OUTLIER_LEVEL}"


def test_a_curve_moved_two_pixels_is_caught():
    scene = Scene.from_points([[0, 0], [60, 120], [160, 40], [240, 150]], kind="natural",
                              size=(320, 240))
    moved = replace(scene, curves=[replace(scene.curves[0], points=scene.curves[0].points
                                           + [0, 2 * (scene.camera.bounds[3]
                                                      - scene.camera.bounds[1]) / 240])])
    mean, outliers = difference(scene, moved)
    assert mean >= MEAN_TOLERANCE or outliers >= OUTLIER_FRACTION


def curve_paths(svg_text: str) -> list[ET.Element]:
    root = ET.fromstring(svg_text)
    group = next(g for g in root.iter(f"{SVG}g") if g.get("id") == "curves")
    return group.findall(f"{SVG}path")


def path_numbers(d: str) -> np.ndarray:
    return np.array([float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", d)]).reshape(-1, 2)


@pytest.mark.parametrize("kind", splines.KINDS)
def test_2d_paths_are_the_exact_bezier_control_points(kind):
    keys = np.array([[10.0, 20.0], [60, 140], [130, 90], [200, 170], [260, 30], [300, 120],
                     [350, 60]])
    extra = {"tangents": np.gradient(keys, axis=0)} if kind == "hermite" else {}
    scene = Scene(size=(400, 200), camera=Camera(bounds=(0, 0, 400, 200)),
                  curves=[CurveSpec(kind, keys, **extra)])
    (path,) = curve_paths(scene_to_svg(scene))
    assert path.get("data-kind") == kind
    d = path.get("d")
    curve = scene.curves[0].to_curve()
    assert d.count("C") == curve.segments and d.count("M") == 1
    control = curve.to_bezier().reshape(-1, 2)
    expected, _ = project_to_pixels(control, view_projection(scene.camera, (400, 200)), (400, 200))
    expected[:, 1] = 200 - expected[:, 1]
    # M p0, then C p1 p2 p3 per segment: the start point of each later segment is implied.
    keep = np.ones(len(expected), dtype=bool)
    keep[4::4] = False
    np.testing.assert_allclose(path_numbers(d), expected[keep], atol=5e-4)  # 3 decimals


def test_document_is_valid_svg_with_styles():
    scene = every_kind_scene()
    text = scene_to_svg(scene, size=(600, 400))
    root = ET.fromstring(text)
    assert root.tag == f"{SVG}svg"
    assert (root.get("width"), root.get("height"), root.get("viewBox")) == (
        "600px", "400px", "0 0 600 400")
    paths = curve_paths(text)
    assert [p.get("stroke-width") for p in paths] == [f"{s.width:g}" for s in scene.curves]
    assert paths[0].get("stroke-opacity") == "0.502"
    assert paths[-1].get("d").endswith("Z")           # the closed Hermite circle
    hulls = next(g for g in root.iter(f"{SVG}g") if g.get("id") == "convex-hulls")
    assert all(p.get("stroke-dasharray") == "6 4" for p in hulls)
    assert len(hulls) == len(scene.curves)
    points = next(g for g in root.iter(f"{SVG}g") if g.get("id") == "control-points")
    total_keys = sum(len(s.points) for s in scene.curves)
    assert [len(g) for g in points] == [total_keys, total_keys]


def test_3d_pieces_stay_within_tolerance_of_the_perspective_projection():
    scene = single_3d_scene()
    curve = scene.curves[0].to_curve()
    size = scene.size
    pieces = bezier_pixels(curve, scene.camera, size)
    per_segment = len(pieces) // curve.segments
    assert per_segment > 1 and len(pieces) == per_segment * curve.segments
    v = np.linspace(0, 1, 11)
    svg_points = np.einsum("uk,pkd->pud", splines.blending_functions("bezier", v), pieces)
    t = (np.arange(len(pieces))[:, None] + v[None, :]) / per_segment
    truth, _ = project_to_pixels(curve.evaluate(t.ravel()),
                                 view_projection(scene.camera, size), size)
    truth[:, 1] = size[1] - truth[:, 1]
    error = np.linalg.norm(svg_points.reshape(-1, 2) - truth, axis=1)
    assert error.max() <= 2 * PERSPECTIVE_TOLERANCE_PX


def test_write_svg_writes_the_same_text(tmp_path):
    target = tmp_path / "out.svg"
    write_svg(Scene.demo(), target)
    assert target.read_text(encoding="utf-8") == scene_to_svg(Scene.demo())


def test_a_scene_of_surfaces_only_exports_with_automatic_overlays(tmp_path, shared_data):
    """`splineview export teacup.bpt -o cup.svg`: no curves, control points and graph left
    automatic — the size estimate must not multiply by an unresolved None (it raised a
    TypeError), and the surface's net reaches the SVG as lines."""
    import subprocess
    import sys

    out = tmp_path / "cup.svg"
    done = subprocess.run([sys.executable, "-m", "viewer", "export",
                           str(shared_data / "teacup.bpt"), "-o", str(out)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    root = ET.fromstring(out.read_text())
    assert root.tag.endswith("svg")
    assert len(re.findall(r"<(?:path|polyline|line)\b", out.read_text())) > 0
