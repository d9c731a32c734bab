"""The line stage's shortcuts draw the same pixels as the long way round.

Three shortcuts of the 2D frame, each against the path it replaces, on the same strokes
(overlapping zig-zags, slanted lines, dashes, discs; widths from 0.5 to 12 px):

- one-pass strokes over the freshly cleared background (``StrokeCompositor.stroke(...,
  over=)``, MIN/MAX blending of the composited colour) against the coverage pass plus the
  whole-view resolve;
- quads with a 1/32 px margin where fragments are shaded at pixel centres against the
  0.5 px margin multisampled targets keep;
- resolves scissored to a stroke's pixel box against whole-view ones.

"The same" is every channel of every pixel within 1/255 (the one-pass colour is rounded
once, the two passes round the coverage to 8 bits first). A failure writes both images
and their difference to ``tests/_failures/``.
"""

from __future__ import annotations

import os
from pathlib import Path

import moderngl
import numpy as np
import pytest

os.environ.setdefault("LP_NUM_THREADS", "2")

from PIL import Image

from viewer.camera import orthographic
from viewer.gl.lines import LineRenderer, StrokeCompositor, aa_margin_px, direct_blend_equation

pytestmark = pytest.mark.gpu

SIZE = (160, 120)
MVP_PIXELS = orthographic(0, SIZE[0], 0, SIZE[1])
FAILURES = Path(__file__).resolve().parents[1] / "_failures"
TOLERANCE = 1.0 / 255.0 + 1e-9


@pytest.fixture(scope="module")
def lines(gl_ctx):
    renderer = LineRenderer(gl_ctx)
    compositor = StrokeCompositor(gl_ctx)
    fbo = gl_ctx.simple_framebuffer(SIZE, components=4)
    yield gl_ctx, renderer, compositor, fbo
    gl_ctx.detect_framebuffer(0).use()
    for obj in (renderer, compositor, fbo):
        obj.release()


def zigzag(width):
    x = np.linspace(20, 140, 31)
    return lambda r, **kw: r.polyline(np.c_[x, 60 + 30 * (np.arange(31) % 2)], mvp=MVP_PIXELS,
                                      viewport_size=SIZE, width=width, **kw)


def slanted(width):
    def draw(r, **kw):
        angles = np.radians([7.0, 33.0, 61.0, 89.0])
        starts = np.c_[20 + 30 * np.arange(4), np.full(4, 20.3)]
        ends = starts + 80 * np.c_[np.cos(angles), np.sin(angles)]
        r.segments(starts, ends, mvp=MVP_PIXELS, viewport_size=SIZE, width=width, **kw)
    return draw


def dashed(width):
    t = np.linspace(0, 2 * np.pi, 90)
    return lambda r, **kw: r.polyline(np.c_[80 + 55 * np.cos(t), 60 + 40 * np.sin(t)],
                                      mvp=MVP_PIXELS, viewport_size=SIZE, width=width,
                                      dash=(7.0, 4.0), **kw)


def discs(width):
    centres = np.c_[np.linspace(15, 145, 12), 60 + 8 * np.sin(np.arange(12))]
    return lambda r, **kw: r.discs(centres, mvp=MVP_PIXELS, viewport_size=SIZE,
                                   diameter=4 * width, **kw)


SHAPES = {"zigzag": zigzag, "slanted": slanted, "dashed": dashed, "discs": discs}
WIDTHS = (0.5, 1.0, 2.5, 12.0)


def stroke_image(lines, color, background, draw, *, over=None, margin=0.5, bounds=None):
    ctx, renderer, compositor, fbo = lines
    fbo.use()
    ctx.viewport = (0, 0, *SIZE)
    ctx.clear(*background, 0.0)
    renderer.aa_margin_px = margin

    def passes(min_coverage, composite_over=None):
        draw(renderer, color=color, min_coverage=min_coverage, composite_over=composite_over)

    try:
        compositor.stroke(color, passes, over=over, bounds=bounds)
    finally:
        renderer.aa_margin_px = 0.5
    assert ctx.error == "GL_NO_ERROR"
    pixels = np.frombuffer(fbo.read(components=4), dtype=np.uint8).reshape(SIZE[1], SIZE[0], 4)
    return pixels / 255.0


def assert_same_pixels(got, expected, name, background):
    difference = np.abs(got[..., :3] - expected[..., :3])
    if difference.max() > TOLERANCE:
        FAILURES.mkdir(exist_ok=True)
        for label, image in (("got", got[..., :3]), ("expected", expected[..., :3]),
                             ("diff", np.clip(difference * 32, 0, 1))):
            Image.fromarray((image[::-1] * 255).round().astype(np.uint8)).save(
                FAILURES / f"{name}-{label}.png")
        worst = np.unravel_index(difference.max(axis=-1).argmax(), difference.shape[:2])
        pytest.fail(f"{name}: {int((difference.max(axis=-1) > TOLERANCE).sum())} pixels "
                    f"differ by more than 1/255, worst {difference.max() * 255:.1f}/255 at "
                    f"row {worst[0]}, column {worst[1]} (images in {FAILURES})")
    # Something was drawn: the comparison is not between two blank images.
    assert (np.abs(expected[..., :3] - background).max(axis=-1) > 0.25).sum() > 20, name
    assert (got[..., 3] == 0).all(), f"{name}: the alpha channel must stay 0 for the next stroke"


COLOURS = [
    ("black-on-white", (0.0, 0.0, 0.0, 1.0), (1.0, 1.0, 1.0)),
    ("translucent-blue-on-white", (0.12, 0.47, 0.71, 0.5), (1.0, 1.0, 1.0)),
    ("white-on-black", (1.0, 1.0, 1.0, 1.0), (0.0, 0.0, 0.0)),
    ("translucent-yellow-on-grey", (0.9, 0.8, 0.3, 0.7), (0.2, 0.2, 0.25)),
    ("red-on-grey-mixed-channels", (1.0, 0.1, 0.1, 0.8), (0.5, 0.5, 0.5)),
]


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("label, color, background", COLOURS, ids=[c[0] for c in COLOURS])
def test_one_pass_strokes_over_the_background_equal_the_two_passes(lines, shape, label, color,
                                                                   background):
    for width in WIDTHS:
        draw = SHAPES[shape](width)
        expected = stroke_image(lines, color, background, draw)
        got = stroke_image(lines, color, background, draw, over=background)
        assert_same_pixels(got, expected, f"one-pass-{label}-{shape}-{width}", background)


def test_the_one_pass_equation_follows_the_colour_against_the_background():
    assert direct_blend_equation((0.0, 0.0, 0.0, 1.0), (1.0, 1.0, 1.0)) == moderngl.MIN
    assert direct_blend_equation((1.0, 1.0, 1.0, 0.3), (0.0, 0.1, 0.0)) == moderngl.MAX
    assert direct_blend_equation((0.5, 0.5, 0.5), (0.5, 0.5, 0.5)) is not None
    # Lighter in red, darker in green and blue: no single equation, the two passes.
    assert direct_blend_equation((1.0, 0.1, 0.1, 0.8), (0.5, 0.5, 0.5)) is None


def test_a_one_pass_translucent_zigzag_is_blended_once(lines):
    """As test_lines' zig-zag: the overlaps of a translucent stroke darken nothing."""
    color = (0.2, 0.4, 0.8, 0.5)
    image = stroke_image(lines, color, (1.0, 1.0, 1.0), zigzag(9.0), over=(1.0, 1.0, 1.0))
    expected = np.array(color[:3]) * 0.5 + 0.5
    assert (np.abs(image[..., :3] - expected).max(axis=-1) < 1.5 / 255).sum() > 1000
    assert not (image[..., :3].sum(axis=-1) < expected.sum() - 3 / 255).any()


@pytest.mark.parametrize("shape", SHAPES)
def test_thin_quads_without_multisampling_draw_what_wide_ones_draw(lines, shape):
    color, background = (0.1, 0.2, 0.3, 0.9), (1.0, 1.0, 1.0)
    for width in WIDTHS:
        draw = SHAPES[shape](width)
        wide = stroke_image(lines, color, background, draw, margin=0.5)
        thin = stroke_image(lines, color, background, draw, margin=1.0 / 32.0)
        assert_same_pixels(thin, wide, f"margin-{shape}-{width}", background)


def test_multisampled_targets_keep_the_wide_margin(gl_ctx):
    plain = gl_ctx.simple_framebuffer((8, 8), components=4)
    colour = gl_ctx.renderbuffer((8, 8), components=4, samples=4)
    multisampled = gl_ctx.framebuffer([colour])
    try:
        plain.use()
        assert aa_margin_px(gl_ctx) == 1.0 / 32.0
        multisampled.use()
        assert aa_margin_px(gl_ctx) == 0.5
    finally:
        gl_ctx.detect_framebuffer(0).use()
        for obj in (plain, multisampled, colour):
            obj.release()


def test_a_scissored_resolve_changes_no_pixel_but_a_wrong_box_would(lines):
    color, background = (0.8, 0.1, 0.1, 0.6), (1.0, 1.0, 1.0)
    draw = zigzag(4.0)                   # x 20..140, y 60..90, 4 px wide
    full = stroke_image(lines, color, background, draw)
    tight = stroke_image(lines, color, background, draw, bounds=lambda: (16, 56, 128, 38))
    assert_same_pixels(tight, full, "scissored-resolve", background)
    cut = stroke_image(lines, color, background, draw, bounds=lambda: (0, 0, 80, 120))
    assert np.abs(cut[:, 90:, :3] - full[:, 90:, :3]).max() > 0.2   # the box is applied


@pytest.mark.parametrize("overlays", [
    {"convex_hull": True, "tangents": True},
    {"curvature_comb": True, "continuity_markers": True},
])
def test_the_renderer_boxes_hold_every_pixel_of_their_strokes(gl_ctx, monkeypatch, overlays):
    """Small strokes (tangent handles, hulls, combs) get scissored resolves: the picture is
    the one with whole-view resolves, bit for bit."""
    import viewer.gl.renderer as renderer_module
    from viewer.gl.renderer import Renderer
    from viewer.scene import Camera, CurveSpec, Overlays, Scene

    x = np.linspace(30, 130, 6)
    curves = [CurveSpec(kind, np.c_[x + 10 * i, 30 + 25 * i + 12 * np.sin(x / 9)],
                        color=color, width=2.0 + i)
              for i, (kind, color) in enumerate((("hermite", "#d62728"), ("natural", "#2ca02c"),
                                                 ("kochanek-bartels", "#9467bd")))]
    curves[0].tangents = np.tile([[25.0, 10.0]], (6, 1))
    scene = Scene(size=SIZE, camera=Camera(mode="2d", bounds=(0.0, 0.0, 160.0, 120.0)),
                  overlays=Overlays(**overlays), curves=curves)
    pictures = []
    for boxed in (True, False):
        if not boxed:
            monkeypatch.setattr(renderer_module, "_pixel_bounds", lambda *args: None)
        renderer = Renderer(gl_ctx)
        try:
            pictures.append(np.asarray(renderer.render_image(scene)))
        finally:
            renderer.release()
    differ = np.any(pictures[0] != pictures[1], axis=-1)
    assert not differ.any(), f"{int(differ.sum())} pixels differ with scissored resolves"


@pytest.mark.parametrize("mode", ["2d", "3d"])
def test_curve_runs_of_many_colours_resolve_in_their_boxes_bit_for_bit(gl_ctx, monkeypatch,
                                                                       mode):
    """Each colour is a stroke of its own with its own resolve, scissored to the box of its
    curves' Bezier points: the picture is the one with whole-view resolves."""
    from viewer.gl.renderer import Renderer
    from viewer.scene import Camera, CurveSpec, Overlays, Scene

    rng = np.random.default_rng(11)
    kinds = ["natural", "catmull-rom", "b-spline", "kochanek-bartels", "cardinal"]
    curves = []
    for i in range(25):
        keys = rng.uniform([5, 5], [55, 45], size=(6, 2)) + [30.0 * (i % 5), 22.0 * (i // 5)]
        if mode == "3d":
            keys = np.c_[keys - [80, 60], rng.uniform(-20, 20, 6)] / 20.0
        curves.append(CurveSpec(kinds[i % 5], keys, width=1.0 + (i % 4) * 1.5,
                                color=f"#{int(rng.integers(0, 1 << 24)):06x}"))
    camera = (Camera(mode="2d", bounds=(0.0, 0.0, 160.0, 120.0)) if mode == "2d" else
              Camera(mode="3d", eye=(0.0, -6.0, 5.0), target=(0.0, 0.0, 0.0),
                     up=(0.0, 0.0, 1.0), fov=40.0))
    scene = Scene(size=SIZE, camera=camera, curves=curves,
                  overlays=Overlays(control_points=False, control_graph=False))
    pictures = []
    for boxed in (True, False):
        if not boxed:
            monkeypatch.setattr(Renderer, "_curve_pixel_boxes",
                                lambda self, primitives, *args: np.full((len(primitives), 4),
                                                                        np.nan))
        renderer = Renderer(gl_ctx)
        try:
            pictures.append(np.asarray(renderer.render_image(scene)))
        finally:
            renderer.release()
    differ = np.any(pictures[0] != pictures[1], axis=-1)
    assert not differ.any(), f"{int(differ.sum())} pixels differ with scissored resolves"
    assert (np.abs(pictures[0].astype(int) - 255).max(axis=-1) > 64).sum() > 500
