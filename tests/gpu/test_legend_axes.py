"""Legend, 2D axes, aspect fill, text and key-marker level of detail (issue 10 items 3, 4),
in the PNG (GL) and the SVG, by property.

- The legend lists the named curves with swatches of their own colour, in the corner the
  curves leave emptiest, and its text is drawn (GL through the FreeType atlas, SVG as
  ``<text>``) in the same place in both.
- 2D axes: ticks at nice values where those values project, labels the numbers.
- ``camera.aspect: "fill"``: the bounds fill the picture in x and y.
- Level of detail: a dense real contour (skimage's horse, about 2,600 keys) renders with
  the curve visible under its markers, and the SVG has exactly the markers the PNG has.

Reference images: ``legend-2d`` and ``axes-2d-fill`` in test_render_reference.py.
"""

from __future__ import annotations

import io
import re
import xml.etree.ElementTree as ET
from dataclasses import replace

import numpy as np
import pytest
from overlay_scenes import NOTHING, SIZE, axes_scene, legend_scene, series
from PIL import Image

from tests.conftest import require
from viewer import fonts
from viewer.camera import fit_bounds, project_to_pixels, view_projection
from viewer.export.svg import scene_to_svg
from viewer.gl.renderer import Renderer
from viewer.gl.text import rasterize
from viewer.layers import (
    Discs,
    Layer,
    OverlayStyle,
    Rect,
    Segments,
    Text,
    build_layers,
    nice_ticks,
    tick_labels,
)
from viewer.scene import Camera, CurveSpec, Overlays, Scene, parse_color

SVG = "{http://www.w3.org/2000/svg}"

try:
    import cairosvg
except (ImportError, OSError):  # OSError: the package is there but libcairo is not
    cairosvg = None


@pytest.fixture(scope="module")
def renderer(gl_ctx):
    renderer = Renderer(gl_ctx)
    yield renderer
    renderer.release()


def layer(scene: Scene, name: str) -> Layer | None:
    return next((x for x in build_layers(scene, scene.size) if x.name == name), None)


def image_of(renderer, scene: Scene) -> np.ndarray:
    return np.asarray(renderer.render_image(scene), dtype=np.int32)


def at(image: np.ndarray, pixel) -> np.ndarray:
    """The colour at window pixel (x right, y up)."""
    x, y = (int(np.floor(v)) for v in pixel)
    return image[image.shape[0] - 1 - y, x]


def svg_raster(scene: Scene) -> np.ndarray:
    require(cairosvg is not None, "cairosvg (pip install cairosvg; needs libcairo2) is missing")
    png = cairosvg.svg2png(bytestring=scene_to_svg(scene).encode("utf-8"))
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int32)


def svg_group(scene: Scene, name: str) -> ET.Element | None:
    root = ET.fromstring(scene_to_svg(scene))
    return next((g for g in root.iter(f"{SVG}g") if g.get("id") == name), None)


# ------------------------------------------------------------------------- legend


def test_legend_is_automatic_with_names():
    assert layer(legend_scene(), "legend") is not None
    unnamed = legend_scene()
    unnamed.curves = [replace(c, name="") for c in unnamed.curves]
    assert layer(unnamed, "legend") is None
    assert layer(legend_scene(legend=False), "legend") is None
    # Asked for, every curve is listed; an unnamed one by its kind.
    texts = [p.text for p in layer(replace(unnamed, overlays=replace(
        unnamed.overlays, legend=True)), "legend").primitives if isinstance(p, Text)]
    assert texts == ["natural"] * 3


def test_legend_swatches_have_the_curves_colours(renderer):
    scene = legend_scene()
    legend = layer(scene, "legend")
    assert legend.space == "pixels"
    swatches = [p for p in legend.primitives if isinstance(p, Segments)]
    texts = [p.text for p in legend.primitives if isinstance(p, Text)]
    assert texts == [c.name for c in scene.curves]
    image = image_of(renderer, scene)
    for swatch, spec in zip(swatches, scene.curves, strict=True):
        middle = 0.5 * (swatch.starts[0] + swatch.ends[0])
        expected = np.array(parse_color(spec.color)[:3]) * 255
        drawn = at(image, middle)
        tolerance = 30 if spec.width >= 2 else 90   # the 1.5 px curve: a 2 px swatch
        assert np.abs(drawn - expected).max() < tolerance, (spec.name, drawn, expected)
        assert swatch.style.color == parse_color(spec.color)


def test_legend_text_is_drawn_where_the_layer_puts_it(renderer):
    scene = legend_scene()
    legend = layer(scene, "legend")
    image = image_of(renderer, scene)
    for text in (p for p in legend.primitives if isinstance(p, Text)):
        coverage, left, top = rasterize(text.text, text.size)
        x0, y0 = round(text.position[0]) + left, round(text.position[1]) + top
        height, width = coverage.shape
        box = image[y0: y0 + height, x0: x0 + width]          # rows top-down
        inked = coverage > 128
        # Where the glyphs are, the picture is dark; the box holds the whole label.
        assert box[inked].max(axis=-1).mean() < 110, text.text
        assert abs(width - 2 - fonts.text_width(text.text, text.size)) <= 3


def test_legend_goes_to_the_emptiest_corner():
    scene = legend_scene()                 # curves along the bottom left: top right is free
    frame = next(p for p in layer(scene, "legend").primitives if isinstance(p, Rect))
    assert frame.corner[0] > SIZE[0] / 2 and frame.corner[1] > SIZE[1] / 2
    moved = legend_scene()
    moved.curves = [replace(c, points=c.points + [80.0, 100.0]) for c in moved.curves]
    frame = next(p for p in layer(moved, "legend").primitives if isinstance(p, Rect))
    assert frame.corner[1] < SIZE[1] / 2        # the curves took the top
    mvp = view_projection(moved.camera, SIZE)
    (x0, y0), (w, h) = frame.corner, frame.size
    for spec in moved.curves:
        pixels, _ = project_to_pixels(spec.to_curve().sample(16), mvp, SIZE)
        inside = ((pixels[:, 0] > x0) & (pixels[:, 0] < x0 + w) & (pixels[:, 1] > y0)
                  & (pixels[:, 1] < y0 + h))
        assert not inside.any(), spec.name


def test_legend_in_the_svg_matches_the_png():
    scene = legend_scene()
    group = svg_group(scene, "legend")
    names = [t.text for t in group.iter(f"{SVG}text")]
    assert names == [c.name for c in scene.curves]
    assert all(t.get("font-family").startswith(fonts.FAMILY) for t in group.iter(f"{SVG}text"))
    legend = layer(scene, "legend")
    for element, text in zip(group.iter(f"{SVG}text"),
                             (p for p in legend.primitives if isinstance(p, Text)), strict=True):
        assert float(element.get("x")) == pytest.approx(text.position[0], abs=0.01)
        assert float(element.get("y")) == pytest.approx(text.position[1] + text.size, abs=0.01)


def test_legend_rasterized_from_svg_matches_our_render(renderer):
    scene = legend_scene()
    ours, theirs = image_of(renderer, scene), svg_raster(scene)
    legend = next(p for p in layer(scene, "legend").primitives if isinstance(p, Rect))
    x0, y0 = (int(v) for v in legend.corner)
    x1, y1 = x0 + int(legend.size[0]), y0 + int(legend.size[1])
    rows = slice(SIZE[1] - y1, SIZE[1] - y0)
    region = np.abs(ours[rows, x0:x1] - theirs[rows, x0:x1]).max(axis=-1)
    # Two rasterizers of the same glyphs: edges differ, the text does not move.
    assert region.mean() < 8.0, region.mean()
    assert (region > 128).mean() < 0.03


# ------------------------------------------------------------------------- axes


def test_nice_ticks_and_labels():
    assert nice_ticks(0.0, 1.0, 5)[1] == 0.2
    assert tick_labels(*nice_ticks(0.0, 1.0, 5)) == ["0", "0.2", "0.4", "0.6", "0.8", "1.0"]
    assert tick_labels(*nice_ticks(-3.0, 3.0, 3)) == ["-2", "0", "2"]
    assert tick_labels(*nice_ticks(2004.6, 2008.8, 4)) == ["2005", "2006", "2007", "2008"]
    values, step = nice_ticks(1e9, 1e9 + 10, 5)
    assert step == 2.0 and len(values) == 6


def test_axes_ticks_are_at_their_values(renderer):
    scene = axes_scene()
    axes = layer(scene, "axes")
    assert axes.space == "pixels"
    labels = [p for p in axes.primitives if isinstance(p, Text)]
    values = [float(t.text) for t in labels]
    assert len(values) >= 3
    x0, y0, x1, y1 = fit_bounds(scene.camera.bounds, SIZE, "fill")
    marks = axes.primitives[1]
    image = image_of(renderer, scene)
    for text, value in zip(labels, values, strict=True):
        width = fonts.text_width(text.text, text.size)
        centre_x = text.position[0] + width / 2
        if value > 1000:  # an x label (years): centred under its tick, at the value's x
            x = (value - x0) / (x1 - x0) * SIZE[0]
            assert centre_x == pytest.approx(x, abs=0.5)
            assert np.isclose(marks.starts[:, 0], x).any()
            assert min(at(image, (x + d, 2.5)).max() for d in (-1, 0, 1)) < 160  # drawn
        else:             # a y label: left of the axis, at the value's height
            y = (value - y0) / (y1 - y0) * SIZE[1]
            assert np.isclose(marks.starts[:, 1], y).any()
            assert min(at(image, (2.5, y + d)).max() for d in (-1, 0, 1)) < 160


def test_axes_labels_in_the_svg():
    scene = axes_scene()
    texts = [t.text for t in svg_group(scene, "axes").iter(f"{SVG}text")]
    assert texts == [p.text for p in layer(scene, "axes").primitives if isinstance(p, Text)]
    assert "2006" in texts


def test_axes_are_off_in_2d_by_default():
    scene = axes_scene()
    scene.overlays.axes = None
    assert layer(scene, "axes") is None


# ------------------------------------------------------------------------- aspect


def test_aspect_fill_stretches_the_bounds_to_the_picture(renderer):
    def extent(aspect: str) -> np.ndarray:
        scene = axes_scene(aspect, axes=False)
        image = image_of(renderer, scene)
        inked = np.argwhere(image.max(axis=-1) < 200)
        return inked.max(axis=0) - inked.min(axis=0)
    filled, equal = extent("fill"), extent("equal")
    # Four years by hundreds of dollars: at equal aspect a vertical sliver (rows, columns);
    # filling, the picture.
    assert equal[1] <= 3
    assert filled[0] > 0.7 * SIZE[1] and filled[1] > 0.7 * SIZE[0]


def test_aspect_fill_shows_exactly_the_bounds():
    camera = Camera(bounds=(0.0, 0.0, 10.0, 1.0), aspect="fill")
    mvp = view_projection(camera, (200, 100))
    pixels, _ = project_to_pixels(np.array([[0.0, 0.0], [10.0, 1.0]]), mvp, (200, 100))
    np.testing.assert_allclose(pixels, [[0.0, 0.0], [200.0, 100.0]])
    assert series().shape == (60, 2)


# ------------------------------------------------------------------------- level of detail


@pytest.fixture(scope="module")
def horse() -> Scene:
    data = pytest.importorskip("skimage.data")
    measure = pytest.importorskip("skimage.measure")
    contours = measure.find_contours(data.horse().astype(float), 0.5)
    contour = max(contours, key=len)[:, ::-1] * [1.0, -1.0]   # (x, y up)
    assert len(contour) > 2000
    scene = Scene.from_points(contour, kind="catmull-rom", size=(400, 340))
    # Asked for (automatic ones leave a dense curve without markers): the thinning rule.
    scene.overlays.control_points = scene.overlays.control_graph = True
    return scene


def test_dense_contour_shows_its_curve(renderer, horse):
    markers = layer(horse, "control-points").primitives[0]
    assert isinstance(markers, Discs)
    keys = len(horse.curves[0].points)
    assert len(markers.centers) < keys / 2     # thinned out: one marker per cell
    curve = horse.curves[0].to_curve()
    pixels, _ = project_to_pixels(curve.sample(4), view_projection(horse.camera, horse.size),
                                  horse.size)
    blue = np.array(parse_color(horse.curves[0].color)[:3]) * 255

    def visible(image: np.ndarray) -> float:
        colours = np.array([at(image, p) for p in pixels])
        return float((np.abs(colours - blue).max(axis=-1) < 60).mean())

    shown = visible(image_of(renderer, horse))
    assert shown > 0.35, f"only {shown:.0%} of the curve is visible under its markers"
    assert len(markers.centers) > 50
    # The check can fail: one marker per half-marker cell only (no rule for dense curves)
    # leaves a chain of rings over the curve.
    chained = OverlayStyle()
    chained.point_dense_ratio = float("inf")
    other = Renderer(renderer.ctx, style=chained)
    try:
        assert visible(np.asarray(other.render_image(horse), dtype=np.int32)) < 0.15
    finally:
        other.release()


def test_dense_contour_has_the_same_markers_in_png_and_svg(renderer, horse):
    markers = layer(horse, "control-points").primitives[0]
    group = svg_group(horse, "control-points")
    circles = [list(g) for g in group]
    assert [len(c) for c in circles] == [len(markers.centers)] * 2   # rim and fill
    svg_centres = np.array([[float(c.get("cx")), float(c.get("cy"))] for c in circles[0]])
    expected, _ = project_to_pixels(markers.centers, view_projection(horse.camera, horse.size),
                                    horse.size)
    expected[:, 1] = horse.size[1] - expected[:, 1]
    np.testing.assert_allclose(svg_centres, expected, atol=1e-3)
    ours, theirs = image_of(renderer, horse), svg_raster(horse)
    per_pixel = np.abs(ours - theirs).max(axis=-1)
    assert per_pixel.mean() < 2.0 and (per_pixel > 64).mean() < 0.01


# ------------------------------------------------------------------------- text in GL


def test_gl_text_follows_the_svg_convention(renderer, gl_ctx):
    """Text.position is the top-left corner (y down) with the baseline ``size`` below."""
    scene = Scene(size=SIZE, overlays=Overlays(**NOTHING), curves=[])
    label = Text((40.0, 50.0), "Hxg", (0.0, 0.0, 0.0, 1.0), 20.0)
    fbo = gl_ctx.simple_framebuffer(SIZE, components=4)
    try:
        fbo.use()
        renderer.draw(scene, SIZE, overlays=[Layer("label", [label], space="pixels")])
        image = np.asarray(Image.frombytes("RGB", SIZE, fbo.read(components=3, alignment=1))
                           .transpose(Image.Transpose.FLIP_TOP_BOTTOM), dtype=np.int32)
    finally:
        gl_ctx.detect_framebuffer(0).use()
        fbo.release()
    inked = np.argwhere(image.max(axis=-1) < 128)
    top, left = inked.min(axis=0)
    bottom, right = inked.max(axis=0)
    baseline = 50 + 20
    assert left == pytest.approx(40, abs=3)
    assert top == pytest.approx(baseline - 0.73 * 20, abs=2)      # cap height of H
    assert bottom > baseline + 2                                   # the g's descender
    # Exactly Pillow's FreeType coverage, pixel for pixel (black over white).
    coverage, dx, dy = rasterize("Hxg", 20.0)
    height, width = coverage.shape
    drawn = image[50 + dy: 50 + dy + height, 40 + dx: 40 + dx + width, 0]
    np.testing.assert_allclose(drawn, 255 - coverage.astype(int), atol=2)
    columns = np.flatnonzero((coverage > 127).any(axis=0))
    assert right - left == columns[-1] - columns[0]
    assert re.fullmatch(r".*DejaVuSans\.ttf", fonts.font_path() or "DejaVuSans.ttf")


def test_the_text_atlas_starts_over_when_full(renderer):
    texts = renderer.texts
    before = texts.atlas
    for number in range(3000):
        texts._label(f"label {number} " * 3, 14.0)
    assert texts.atlas is before          # the same texture, filled again from the top
    assert len(texts._labels) < 3000


def test_a_long_legend_fits_the_picture():
    scene = Scene(size=(300, 200), overlays=Overlays(**NOTHING),
                  curves=[CurveSpec("natural", [[i, 0.0], [i + 1.0, 1.0]],
                                    name=f"curve {i} with a really very long name indeed")
                          for i in range(40)])
    legend = layer(scene, "legend")
    panel = next(p for p in legend.primitives if isinstance(p, Rect))
    texts = [p.text for p in legend.primitives if isinstance(p, Text)]
    assert 0 <= panel.corner[0] and panel.corner[0] + panel.size[0] <= 300
    assert 0 <= panel.corner[1] and panel.corner[1] + panel.size[1] <= 200
    assert texts[-1] == f"and {40 - len(texts) + 1} more"
    assert all(t.endswith("…") for t in texts[:-1])
    swatches = [p for p in legend.primitives if isinstance(p, Segments)]
    assert len(swatches) == len(texts) - 1


# ------------------------------------------------------------------ legend placement


def _legend_box(scene: Scene) -> tuple[int, int, int, int]:
    """The legend panel's (left, top, right, bottom) in image rows and columns (y down)."""
    frame = next(p for p in layer(scene, "legend").primitives if isinstance(p, Rect))
    (x, y), (w, h) = frame.corner, frame.size
    height = scene.size[1]
    return (int(np.floor(x)), int(np.floor(height - y - h)), int(np.ceil(x + w)),
            int(np.ceil(height - y)))


def _data_under_legend(renderer, scene: Scene) -> int:
    """Pixels of the picture without its legend, inside where the legend goes, that are
    not the background: the data the legend would hide."""
    left, top, right, bottom = _legend_box(scene)
    bare = image_of(renderer, replace(scene, overlays=replace(scene.overlays, legend=False)))
    background = np.array(parse_color(scene.background)[:3]) * 255
    under = bare[max(top, 0): bottom + 1, max(left, 0): right + 1]
    return int((np.abs(under - background).max(axis=2) > 24).sum())


def test_the_demo_legend_covers_no_data(renderer):
    # Issue 17: the README's demo legend hid the Kochanek-Bartels curve's first key (the
    # bottom-left corner had the fewest curve samples, not no data).
    scene = Scene.demo()
    assert _data_under_legend(renderer, scene) == 0
    left, top, right, bottom = _legend_box(scene)
    first_key = scene.curves[3].points[0]
    x, y = first_key[0], scene.size[1] - first_key[1]       # bounds = the picture
    assert not (left - 6 <= x <= right + 6 and top - 6 <= y <= bottom + 6)


def test_with_every_corner_taken_the_legend_finds_a_free_place(renderer):
    # A frame through all four corners, two named curves: no corner is free, the middle is.
    square = np.array([[8.0, 8.0], [232.0, 8.0], [232.0, 172.0], [8.0, 172.0], [8.0, 8.0]])
    curves = [CurveSpec("bezier", np.array([square[i], *(square[i] + (square[i + 1] - square[i])
                                                         * f for f in (1 / 3, 2 / 3)),
                                            square[i + 1]]), color="#d62728", width=3.0,
                        name=f"side {i}") for i in range(4)]
    scene = Scene(size=SIZE, background="#ffffff",
                  camera=Camera(mode="2d", bounds=(0.0, 0.0, 240.0, 180.0)),
                  overlays=Overlays(**NOTHING), curves=curves)
    assert _data_under_legend(renderer, scene) == 0
    # Filled everywhere but a gap too small for the full-size legend: it shrinks into it.
    x = np.linspace(8, 232, 12)
    rows = [CurveSpec("natural", np.c_[x, np.full(12, y)], color="#2ca02c", width=2.0,
                      name=f"row at {y:g}") for y in (10.0, 20.0, 30.0, 150.0, 160.0, 170.0)]
    crowded = replace(scene, curves=rows)
    style = OverlayStyle()
    full = 5 * style.legend_row + 2 * style.legend_padding + style.legend_text_size
    assert full > 150 - 30 - 6          # the six-row legend does not fit the gap
    assert _data_under_legend(renderer, crowded) == 0
    texts = [p for p in layer(crowded, "legend").primitives if isinstance(p, Text)]
    assert texts[0].size < OverlayStyle.legend_text_size
