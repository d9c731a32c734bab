"""SVG import: hand-computed geometry for every command and shape, our own export read
back, and real SVG files from installed packages rendered by us and by cairosvg.

Picture tolerance (stated here, used below). Both pictures come from the same file with
every element's fill forced to none and its stroke to black, round caps and joins, no
clipping or opacity: ours through ``scene_from_svg`` and :func:`viewer.render` (EGL,
llvmpipe), theirs through cairosvg. Per pixel the largest channel difference; the mean
over the image must stay under 2.0 grey levels (of 255) and at most 1 % of the pixels may
differ by more than 96 (the two rasterizers anti-alias edges differently; a drawing moved
by 2 px breaks both bounds, the negative control). On failure the three images (ours,
cairo's, the difference ×4) are written to ``tests/_failures/svg_import/``.
"""

from __future__ import annotations

import io
import math
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import splines as sp
from tests.conftest import require
from viewer.camera import project_to_pixels, view_projection
from viewer.export.svg import scene_to_svg
from viewer.scene import Camera, CurveSpec, Overlays, Scene, SceneError
from viewer.scene.svg_import import ARC_TOLERANCE_PX, scene_from_svg

DATA = Path(__file__).parent / "data" / "svg"
FAILURES = Path(__file__).parent / "_failures" / "svg_import"
NS = "http://www.w3.org/2000/svg"
MEAN_TOLERANCE = 2.0
OUTLIER_LEVEL, OUTLIER_FRACTION = 96, 0.01

try:
    import cairosvg
except (ImportError, OSError):  # OSError: the package is there but libcairo is not
    cairosvg = None

try:
    import matplotlib

    MPL_IMAGES = Path(matplotlib.get_data_path()) / "images"
except ImportError:
    MPL_IMAGES = None


def svg(body: str, width: float = 100, height: float = 100, extra: str = "") -> str:
    return (
        f'<svg xmlns="{NS}" xmlns:xlink="http://www.w3.org/1999/xlink" '
        f'width="{width}" height="{height}" {extra}>{body}</svg>'
    )


def one_curve(text: str, **options) -> CurveSpec:
    (spec,) = scene_from_svg(text, **options).curves
    return spec


def pieces(spec: CurveSpec) -> np.ndarray:
    """The spec's cubic pieces in SVG pixels again (y down), (k, 4, 2)."""
    return spec.to_curve().to_bezier() * [1, -1] + [0, 100]


def dense(spec: CurveSpec, per: int = 200) -> np.ndarray:
    points = spec.to_curve().sample(per)
    return points * [1, -1] + [0, 100]  # back to SVG pixels of a 100-high picture


# -- path commands, against hand-computed control points ------------------------------------


def test_lines_and_their_shorthands_are_straight_cubics():
    spec = one_curve(svg('<path d="M10,10 L30,10 H40 V20 l-10,5 h-5 v5 Z" stroke="#000"/>'))
    corners = pieces(spec)[:, 0]
    np.testing.assert_allclose(
        corners, [[10, 10], [30, 10], [40, 10], [40, 20], [30, 25], [25, 25], [25, 30]]
    )
    # Each piece is straight: handles at thirds of the chord.
    p = pieces(spec)
    np.testing.assert_allclose(p[:, 1], p[:, 0] + (p[:, 3] - p[:, 0]) / 3, atol=1e-12)
    assert spec.closed  # Z: the closing line from (25, 30) back to (10, 10) is a piece too
    np.testing.assert_allclose(p[-1, 3], [10, 10])


def test_quadratics_are_exact_cubics_and_t_reflects_the_control_point():
    spec = one_curve(svg('<path d="M0,50 Q25,0 50,50 T100,50" stroke="#000"/>'))
    curve = spec.to_curve()
    # The quadratic (0,50) (25,0) (50,50) at u: (1-u)²p0 + 2u(1-u)c + u²p2.
    u = np.linspace(0, 1, 11)
    quadratic = np.outer((1 - u) ** 2, [0, 50]) + np.outer(2 * u * (1 - u), [25, 0])
    quadratic += np.outer(u**2, [50, 50])
    np.testing.assert_allclose(curve.evaluate(u) * [1, -1] + [0, 100], quadratic, atol=1e-12)
    # T: the reflected control point (75, 100).
    second = np.outer((1 - u) ** 2, [50, 50]) + np.outer(2 * u * (1 - u), [75, 100])
    second += np.outer(u**2, [100, 50])
    np.testing.assert_allclose(curve.evaluate(1 + u) * [1, -1] + [0, 100], second, atol=1e-12)


def test_smooth_cubics_reflect_the_previous_handle_absolute_and_relative():
    for d in ("M10,50 C20,10 40,10 50,50 S80,90 90,50", "m10,50 c10,-40 30,-40 40,0 s30,40 40,0"):
        p = pieces(one_curve(svg(f'<path d="{d}" stroke="#000"/>')))
        np.testing.assert_allclose(p[0], [[10, 50], [20, 10], [40, 10], [50, 50]])
        np.testing.assert_allclose(p[1], [[50, 50], [60, 90], [80, 90], [90, 50]])


def test_relative_commands_match_their_absolute_twins():
    absolute = scene_from_svg(DATA / "commands.svg").curves[0]
    relative = scene_from_svg(DATA / "commands.svg").curves[1]
    # The relative path is the absolute one moved down 30 user units (60 px).
    np.testing.assert_allclose(relative.points, absolute.points - [0, 60], atol=1e-9)


def test_arcs_stay_on_their_ellipse_within_the_stated_tolerance():
    rx, ry, phi = 30.0, 15.0, math.radians(30)
    spec = one_curve(svg(f'<path d="M20,60 A{rx},{ry} 30 1,1 80,40" stroke="#000"/>'))
    points = dense(spec)
    # Map back to the unit circle: un-rotate about the centre, divide by the radii. The
    # centre is where the end points sit on the same ellipse (SVG's centre parametrization).
    start, end = np.array([20.0, 60.0]), np.array([80.0, 40.0])
    rotation = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    half = rotation.T @ ((start - end) / 2)
    # Radii too small to reach both ends are scaled up (SVG 1.1, F.6.6).
    reach = math.sqrt(half[0] ** 2 / rx**2 + half[1] ** 2 / ry**2)
    rx, ry = rx * max(1.0, reach), ry * max(1.0, reach)
    factor = math.sqrt(
        max(0.0, (rx**2 * ry**2 - rx**2 * half[1] ** 2 - ry**2 * half[0] ** 2))
        / (rx**2 * half[1] ** 2 + ry**2 * half[0] ** 2)
    )
    centre_prime = -factor * np.array([rx * half[1] / ry, -ry * half[0] / rx])  # large=sweep
    centre = rotation @ centre_prime + (start + end) / 2
    local = (points - centre) @ rotation / [rx, ry]
    radial = np.abs(np.linalg.norm(local, axis=1) - 1.0)
    # A radial error e on the unit circle is at most e · max(rx, ry) pixels on the ellipse.
    assert radial.max() * max(rx, ry) <= ARC_TOLERANCE_PX
    np.testing.assert_allclose(points[[0, -1]], [start, end], atol=1e-9)
    fine = one_curve(
        svg(f'<path d="M20,60 A{rx},{ry} 30 1,1 80,40" stroke="#000"/>'), arc_tolerance=1e-6
    )
    assert fine.to_curve().segments > spec.to_curve().segments


# -- transforms, <use>, shapes, styles -------------------------------------------------------


def commands_scene() -> Scene:
    return scene_from_svg(DATA / "commands.svg")


def test_picture_size_camera_and_y_flip():
    scene = commands_scene()
    assert scene.size == (400, 300)
    assert scene.camera.mode == "2d" and scene.camera.bounds == (0.0, 0.0, 400.0, 300.0)
    assert not scene.overlays.control_points and not scene.overlays.control_graph
    # M10,10 in a 200 × 150 viewBox shown at 400 × 300: pixel (20, 20), scene y = 300 − 20.
    np.testing.assert_allclose(scene.curves[0].points[0], [20, 280])


def test_nested_group_transforms_and_stroke_width():
    nested = commands_scene().curves[2]
    # translate(130,10) scale(2) rotate(90): (0,0) → (130,10), (10,0) → (130,30); ×2 px.
    np.testing.assert_allclose(nested.points[[0, -1]], [[260, 300 - 20], [260, 300 - 60]])
    assert nested.width == pytest.approx(1 * 2 * 2)  # 1 unit × scale(2) × viewBox
    assert nested.color == "#2ca02c"


def test_use_of_defs_places_the_definition():
    tick = commands_scene().curves[3]
    assert tick.closed and tick.color == "#9467bd"
    corners = tick.to_curve().to_bezier()[:, 0] * [1, -1] + [0, 300]
    np.testing.assert_allclose(corners / 2, [[150, 60], [156, 60], [153, 65]], atol=1e-9)


def test_basic_shapes():
    scene = commands_scene()
    by_order = scene.curves[4:]
    rounded, circle, ellipse, line, polyline, polygon, filled = by_order
    # Rounded rect: 4 straight sides and 4 quarter arcs of radius 5 units (10 px).
    pts = rounded.to_curve().sample(64) * [1, -1] + [0, 300]
    x, y = pts[:, 0] / 2, pts[:, 1] / 2
    assert x.min() == pytest.approx(10) and x.max() == pytest.approx(50)
    assert y.min() == pytest.approx(70) and y.max() == pytest.approx(100)
    corner = np.hypot(x - 15, y - 75)[(x < 15) & (y < 75)]
    assert np.abs(corner - 5).max() * 2 <= ARC_TOLERANCE_PX
    assert rounded.width == 4.0 and rounded.color == "#ff7f0e"
    # Circle and ellipse: on their curves within the arc tolerance.
    c = circle.to_curve().sample(64) * [1, -1] + [0, 300]
    assert np.abs(np.hypot(c[:, 0] - 160, c[:, 1] - 170) - 30).max() <= ARC_TOLERANCE_PX
    e = (ellipse.to_curve().sample(64) * [1, -1] + [0, 300] - [250, 170]) / [40, 20]
    assert np.abs(np.hypot(*e.T) - 1).max() * 40 <= ARC_TOLERANCE_PX
    assert circle.closed and ellipse.closed
    # Line (with stroke opacity), polyline (open), polygon (closed).
    np.testing.assert_allclose(line.points[[0, -1]], [[20, 60], [120, 20]])
    assert line.color == "#1f77b480" and not line.closed
    assert not polyline.closed and polyline.to_curve().segments == 3
    assert polygon.closed and polygon.to_curve().segments == 3
    # A filled shape without a stroke: its outline, in the fill colour, 1 px wide.
    assert filled.color == "#8c564b" and filled.width == 1.0
    assert len(scene.curves) == 11  # the hidden path and the text are left out


def test_size_scales_the_picture_and_the_widths():
    scene = scene_from_svg(DATA / "commands.svg", size=(800, 600))
    assert scene.size == (800, 600)
    assert scene.camera.bounds == (0.0, 0.0, 400.0, 300.0)  # the same drawing, larger
    assert [c.width for c in scene.curves] == [2 * c.width for c in commands_scene().curves]


def test_errors_name_the_file():
    with pytest.raises(SceneError, match=r"nowhere\.svg: cannot read"):
        scene_from_svg("nowhere.svg")
    with pytest.raises(SceneError, match=r"<svg text>: line 1, column \d+: not valid XML"):
        scene_from_svg("<svg><path></svg>")
    with pytest.raises(SceneError, match="no paths or shapes to draw"):
        scene_from_svg(svg('<text x="1" y="1">hi</text>'))


# -- our own export, read back ---------------------------------------------------------------


def exported_pixels(spec: CurveSpec, scene: Scene) -> np.ndarray:
    """The spec's Bezier control points as scene_to_svg places them, y flipped back up."""
    control = spec.to_curve().to_bezier().reshape(-1, 2)
    mvp = view_projection(scene.camera, scene.size)
    pixels, _ = project_to_pixels(control, mvp, scene.size)
    return pixels.reshape(-1, 4, 2)  # OpenGL window pixels: y up, as the import gives


def test_round_trip_of_our_own_svg_is_exact_for_bezier_curves():
    # Keys on a 1/8 grid, camera = picture: the export's 3 decimals hold them exactly.
    rng = np.random.default_rng(3)
    curves = [
        CurveSpec(
            "bezier", rng.integers(0, 3200, (7, 2)) / 8, color="#123456", width=2.5, name="open"
        ),
        CurveSpec("bezier", rng.integers(0, 3200, (9, 2)) / 8, closed=True, width=1.0),
    ]
    scene = Scene(
        size=(400, 300),
        background="#fafaf0",
        camera=Camera(bounds=(0, 0, 400, 300)),
        curves=curves,
        overlays=Overlays(control_points=True, control_graph=True, convex_hull=True),
    )
    back = scene_from_svg(scene_to_svg(scene))
    assert len(back.curves) == 2  # control points, graphs and hulls are not curves
    assert back.background == "#fafaf0" and back.size == scene.size
    for original, imported in zip(scene.curves, back.curves, strict=True):
        assert imported.kind == "bezier" and imported.closed == original.closed
        assert (imported.color, imported.width, imported.name) == (
            original.color,
            original.width,
            original.name,
        )
        np.testing.assert_allclose(imported.points, original.points, atol=1e-6)


@pytest.mark.parametrize("kind", sorted(sp.KINDS))
def test_round_trip_of_every_kind_through_a_camera(kind):
    keys = np.array(
        [[10.0, 20.0], [60, 140], [130, 90], [200, 170], [260, 30], [300, 120], [350, 60]]
    )
    extra = {"tangents": np.gradient(keys, axis=0)} if kind == "hermite" else {}
    scene = Scene(
        size=(500, 300),
        camera=Camera(bounds=(-20, 0, 380, 200)),
        curves=[CurveSpec(kind, keys, **extra)],
    )
    (imported,) = scene_from_svg(scene_to_svg(scene)).curves
    expected = exported_pixels(scene.curves[0], scene)
    got = imported.to_curve().to_bezier()
    assert got.shape == expected.shape
    # The export writes 3 decimals: the only loss, after the camera's transform.
    np.testing.assert_allclose(got, expected, atol=5e-4 + 1e-9)


# -- real files, rendered by us and by cairosvg ----------------------------------------------


def forced_strokes(text: str, size: int, stroke_width: float) -> str:
    """The drawing as outlines only: fill none, black strokes, round caps and joins, no
    styles, clipping, masks or opacity, at ``size`` × ``size`` pixels."""
    ET.register_namespace("", NS)
    ET.register_namespace("xlink", "http://www.w3.org/1999/xlink")
    root = ET.fromstring(text)
    root.set("width", f"{size}px")
    root.set("height", f"{size}px")
    for parent in root.iter():
        for child in list(parent):
            if child.tag in (f"{{{NS}}}style", f"{{{NS}}}text", f"{{{NS}}}image"):
                parent.remove(child)
    for element in root.iter():
        for name in ("style", "clip-path", "mask", "filter", "opacity", "class"):
            element.attrib.pop(name, None)
        element.set("fill", "none")
        element.set("stroke", "#000000")
        element.set("stroke-width", f"{stroke_width:g}")
        element.set("stroke-linecap", "round")
        element.set("stroke-linejoin", "round")
    return ET.tostring(root, encoding="unicode")


def rasterize(text: str) -> np.ndarray:
    require(cairosvg is not None, "cairosvg (pip install cairosvg; needs libcairo2) is missing")
    png = cairosvg.svg2png(bytestring=text.encode("utf-8"), background_color="white")
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.float64)


def ours(text: str, shift: float = 0.0) -> np.ndarray:
    from viewer.gl.renderer import render

    scene = scene_from_svg(text)
    if shift:
        scene = replace(
            scene, curves=[replace(c, points=c.points + [shift, 0]) for c in scene.curves]
        )
    return np.asarray(render(scene).convert("RGB"), dtype=np.float64)


def compare(name: str, mine: np.ndarray, theirs: np.ndarray) -> tuple[float, float]:
    assert mine.shape == theirs.shape
    per_pixel = np.abs(mine - theirs).max(axis=2)
    mean, outliers = float(per_pixel.mean()), float((per_pixel > OUTLIER_LEVEL).mean())
    if mean >= MEAN_TOLERANCE or outliers >= OUTLIER_FRACTION:
        FAILURES.mkdir(parents=True, exist_ok=True)
        Image.fromarray(mine.astype(np.uint8)).save(FAILURES / f"{name}-ours.png")
        Image.fromarray(theirs.astype(np.uint8)).save(FAILURES / f"{name}-cairo.png")
        diff = np.clip(np.abs(mine - theirs) * 4, 0, 255).astype(np.uint8)
        Image.fromarray(diff).save(FAILURES / f"{name}-diff.png")
    return mean, outliers


def real_svgs() -> list[Path]:
    if MPL_IMAGES is None:
        return []
    return sorted(p for p in MPL_IMAGES.glob("*.svg") if "symbolic" not in p.name)


@pytest.mark.parametrize("path", real_svgs(), ids=lambda p: p.stem)
def test_real_svg_renders_like_cairosvg(path):
    text = forced_strokes(path.read_text(encoding="utf-8"), 288, 0.6)
    mean, outliers = compare(path.stem, ours(text), rasterize(text))
    assert mean < MEAN_TOLERANCE, f"mean difference {mean:.3f} grey levels (images in {FAILURES})"
    assert outliers < OUTLIER_FRACTION, f"{outliers:.2%} of pixels differ by > {OUTLIER_LEVEL}"


def test_commands_file_renders_like_cairosvg():
    text = forced_strokes((DATA / "commands.svg").read_text(encoding="utf-8"), 400, 0.6)
    mean, outliers = compare("commands", ours(text), rasterize(text))
    assert mean < MEAN_TOLERANCE and outliers < OUTLIER_FRACTION, (mean, outliers)


def test_a_drawing_moved_two_pixels_is_caught():
    require(MPL_IMAGES is not None, "matplotlib (its SVG icons) is missing")
    text = forced_strokes((MPL_IMAGES / "home.svg").read_text(encoding="utf-8"), 288, 0.6)
    per_pixel = np.abs(ours(text, shift=2.0) - rasterize(text)).max(axis=2)
    assert per_pixel.mean() >= MEAN_TOLERANCE or (
        (per_pixel > OUTLIER_LEVEL).mean() >= OUTLIER_FRACTION
    )


def test_there_are_real_files_to_test():
    require(MPL_IMAGES is not None, "matplotlib (its SVG icons) is missing")
    assert len(real_svgs()) >= 8


# -- matplotlib's own SVGs (issue 17) -----------------------------------------------------


def _matplotlib_svg(path, *, text="a title with spaces", dashed=True, hatch=True):
    """A figure written by matplotlib's SVG backend: text with spaces (a `<path>` with no
    `d` for the space glyph), a dashed translucent line, a hatched translucent fill."""
    import matplotlib

    matplotlib.use("svg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1, 2], [0, 1, 0], "--" if dashed else "-", alpha=0.5, color="#1f77b4")
    if hatch:
        ax.fill_between([0, 1, 2], [0, 0.5, 0], alpha=0.3, hatch="//")
    ax.set_title(text)
    fig.savefig(path)
    plt.close(fig)


def _count_in_xml(path):
    """Independently of the importer: the drawn shapes' fills, dashes and pattern fills the
    file declares, from its XML and CSS ``style`` attributes, inherited down the groups
    (``<use>`` of a glyph counts as the shape it draws)."""
    import xml.etree.ElementTree as ET

    ns = "{http://www.w3.org/2000/svg}"
    inherited_keys = ("fill", "stroke", "stroke-dasharray")

    def looks(element, parent):
        found = {k: v for k, v in parent.items()}
        found.update({k: v for k, v in element.attrib.items() if k in inherited_keys})
        for item in element.attrib.get("style", "").split(";"):
            if ":" in item:
                key, value = (part.strip() for part in item.split(":", 1))
                if key in inherited_keys:
                    found[key] = value
        return found

    counts = {"fill": 0, "hatch": 0, "dash pattern": 0}
    root = ET.parse(path).getroot()
    empty = {f"#{e.get('id')}" for e in root.iter(f"{ns}path") if not e.get("d")}
    href = ("{http://www.w3.org/1999/xlink}href", "href")

    def walk(element, parent):
        if element.tag in (f"{ns}defs", f"{ns}clipPath", f"{ns}pattern"):
            return
        mine = looks(element, parent)
        draws = element.tag in (f"{ns}path", f"{ns}rect") and element.get("d", "x") or (
            element.tag == f"{ns}use" and not any(element.get(h) in empty for h in href))
        if draws:
            fill = mine.get("fill", "black")  # SVG's initial fill is black
            if fill.startswith("url("):
                counts["hatch"] += 1
            elif fill != "none":
                counts["fill"] += 1
            if mine.get("stroke-dasharray", "none") != "none" and (
                    mine.get("stroke", "none") != "none"):
                counts["dash pattern"] += 1
        for child in element:
            walk(child, mine)

    walk(root, {})
    return counts, None


def test_a_matplotlib_svg_with_spaced_text_imports(tmp_path):
    path = tmp_path / "figure.svg"
    _matplotlib_svg(path)
    assert re.search(rb"<path [^>]*id=\"[^\"]+\"[^>]*/>", path.read_bytes())  # a path without d
    dropped: dict[str, int] = {}
    scene = scene_from_svg(path, dropped=dropped)
    assert scene.curves
    # The dashed line comes in with its colour and its stroke-opacity (alpha 0.5).
    assert any(spec.color == "#1f77b47f" or spec.color == "#1f77b480" for spec in scene.curves)
    expected, _ = _count_in_xml(path)
    assert dropped == {k: v for k, v in expected.items() if v}
    assert dropped["hatch"] == 1 and dropped["dash pattern"] == 1


def test_import_says_what_it_dropped_in_one_line(tmp_path):
    path = tmp_path / "figure.svg"
    _matplotlib_svg(path)
    result = subprocess.run([sys.executable, "-m", "viewer", "import", str(path)], cwd=tmp_path,
                            capture_output=True, text=True, check=False, timeout=120)
    assert result.returncode == 0, result.stderr
    expected, _ = _count_in_xml(path)
    words = {"fill": "fills", "hatch": "hatches", "dash pattern": "dash patterns"}
    summary = ", ".join(f"{n} {k if n == 1 else words[k]}" for k, n in expected.items() if n)
    assert result.stderr.splitlines() == [
        f"splineview: note: {path}: dropped (curves show strokes only): {summary}"]
    assert Scene.load(tmp_path / "figure.json").curves


def test_a_plain_drawing_drops_nothing(tmp_path):
    path = tmp_path / "plain.svg"
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40">'
                    '<path d="M 0 0 L 30 30" stroke="red" stroke-opacity="0.5" fill="none"/>'
                    '<path id="space"/></svg>')
    dropped: dict[str, int] = {}
    (spec,) = scene_from_svg(path, dropped=dropped).curves
    assert dropped == {} and spec.color in ("#ff00007f", "#ff000080")
    group = ('<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40">'
             '<g opacity="0.5"><path d="M 0 0 L 30 30" stroke="red" fill="none"/></g></svg>')
    scene_from_svg(group, dropped=dropped)
    assert dropped == {"opacity": 1}
