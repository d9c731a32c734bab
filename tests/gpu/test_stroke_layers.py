"""A colour per curve in one draw (viewer.gl.stroke_layers) paints what one stroke at a time
does.

The reference is the same :class:`viewer.gl.renderer.Renderer` with its stroke layers
turned off: every run of a colour through :class:`viewer.gl.lines.StrokeCompositor`, a
coverage pass and a resolve each, in the scene's order. Pages with heavy overlap: curves of
a colour each crossing one another (and apart, like glyphs: those take one pass over the
background instead), translucent colours (where painter's order and "a
stroke blends once" both show), runs of one translucent colour whose curves cross (one
stroke, blended once), mixed widths up to 9 px. No pixel is covered by more strokes than
the layers keep, so the two agree everywhere to the framebuffer's rounding: the reference
rounds to 8 bits after each stroke, the layers once, so a channel may differ by
:data:`TOLERANCE` (2/255). A failure writes both pictures and their difference to
``tests/_failures/``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("LP_NUM_THREADS", "2")

from PIL import Image

from viewer.document import Document
from viewer.gl.renderer import Renderer
from viewer.gl.stroke_layers import StrokeLayers
from viewer.scene import Camera, CurveSpec, Overlays, Scene

pytestmark = pytest.mark.gpu

SIZE = (240, 180)
FAILURES = Path(__file__).resolve().parents[1] / "_failures"
#: In 8-bit levels: the reference rounds after each of the strokes over a pixel.
TOLERANCE = 2


def page(curves: list[tuple[np.ndarray, str, float]]) -> Scene:
    specs = [CurveSpec(kind="catmull-rom", points=points, alpha=0.5, color=color, width=width)
             for points, color, width in curves]
    return Scene(size=SIZE, camera=Camera(mode="2d", bounds=(0, 0, *SIZE)),
                 overlays=Overlays(control_points=False, control_graph=False), curves=specs)


def lattice(colors: list[str], widths=(1.0, 2.5, 6.0)) -> list[tuple[np.ndarray, str, float]]:
    """Wavy curves across the view, half of them mostly horizontal, half vertical: every
    one crosses every one of the other half (at most 4 strokes over any pixel)."""
    curves = []
    count = len(colors)
    for i, color in enumerate(colors):
        t = np.linspace(0.0, 1.0, 9)
        offset = (i // 2 + 0.5) / ((count + 1) // 2)
        wave = 0.06 * np.sin(9.0 * t + i)
        points = np.c_[t, offset + wave] if i % 2 == 0 else np.c_[offset + wave, t]
        curves.append((points * SIZE, color, widths[i % len(widths)]))
    return curves


def rainbow(count: int, alpha: str = "") -> list[str]:
    rng = np.random.default_rng(count)
    return [f"#{int(c):06x}{alpha}" for c in rng.integers(0, 1 << 24, count)]


def glyphs(colors: list[str]) -> list[tuple[np.ndarray, str, float]]:
    """Small curves in cells of a grid, apart like glyphs on a page (the one-pass path)."""
    columns = 8
    cell = np.array([SIZE[0] / columns, SIZE[1] / (-(-len(colors) // columns))])
    rng = np.random.default_rng(len(colors))
    return [((np.array([i % columns, i // columns]) + rng.uniform(0.2, 0.8, (6, 2))) * cell,
             color, 1.5) for i, color in enumerate(colors)]


PAGES = {
    "glyphs": lambda: page(glyphs(rainbow(48))),
    "translucent glyphs": lambda: page(glyphs(rainbow(48, "90"))),
    "a colour each": lambda: page(lattice(rainbow(16))),
    "translucent colours": lambda: page(lattice(rainbow(16, "80"))),
    "translucent runs": lambda: page(lattice(
        [c for c in rainbow(4, "66") for _ in range(4)])),
    "wide strokes": lambda: page(lattice(rainbow(12, "b0"), widths=(1.5, 4.0, 9.0))),
}


@pytest.fixture(scope="module")
def renderer(gl_ctx):
    renderer = Renderer(gl_ctx)
    assert renderer.stroke_layers is not None, "llvmpipe has image load/store (GL 4.5)"
    yield renderer
    renderer.release()


def pictures(renderer: Renderer, scene: Scene, samples: int = 0
             ) -> tuple[np.ndarray, np.ndarray]:
    """(the stroke layers', one stroke at a time) pictures of ``scene``, each the second
    frame (the first captures the quads)."""
    layers = renderer.stroke_layers
    result = []
    try:
        for used in (layers, None):
            renderer.stroke_layers = used
            document = Document(scene)
            renderer.render_image(scene, document=document, samples=samples)
            result.append(np.asarray(renderer.render_image(scene, document=document,
                                                           samples=samples),
                                     dtype=np.int16))
    finally:
        renderer.stroke_layers = layers
    return result[0], result[1]


def assert_same(name: str, ours: np.ndarray, reference: np.ndarray) -> None:
    difference = np.abs(ours - reference).max(axis=2)
    if difference.max() > TOLERANCE:
        FAILURES.mkdir(exist_ok=True)
        stem = FAILURES / f"stroke_layers_{name.replace(' ', '_')}"
        Image.fromarray(ours.astype(np.uint8)).save(f"{stem}_layers.png")
        Image.fromarray(reference.astype(np.uint8)).save(f"{stem}_reference.png")
        Image.fromarray(np.clip(difference * 32, 0, 255).astype(np.uint8)).save(
            f"{stem}_difference.png")
        worst = np.unravel_index(difference.argmax(), difference.shape)
        raise AssertionError(
            f"{name}: {(difference > TOLERANCE).sum()} pixels differ by more than "
            f"{TOLERANCE}/255, worst {difference.max()} at (row, column) {worst}; "
            f"pictures in {stem}_*.png")


@pytest.mark.parametrize("name", list(PAGES))
def test_layers_paint_what_one_stroke_at_a_time_does(renderer, name):
    ours, reference = pictures(renderer, PAGES[name]())
    # The page is drawn at all: most of it background, thousands of pixels inked.
    inked = (np.abs(reference - 255).max(axis=2) > 8).sum()
    assert 3000 < inked < 0.8 * SIZE[0] * SIZE[1]
    assert_same(name, ours, reference)


def test_multisampled_pages_are_painted_one_stroke_at_a_time(renderer):
    """The layers are per pixel, a multisampled target's coverage per sample: there the
    strokes go one at a time (through the layers this page had 57 pixels off by up to
    189/255)."""
    ours, reference = pictures(renderer, PAGES["a colour each"](), samples=4)
    assert_same("a colour each, 4 samples", ours, reference)


def test_the_order_between_strokes_shows(renderer):
    """Painter's order matters on these pages: drawn in reverse the picture is another
    (so agreeing with the reference above is not agreeing by accident)."""
    scene = PAGES["translucent colours"]()
    reversed_scene = page([(np.asarray(s.points), s.color, s.width)
                           for s in reversed(scene.curves)])
    ours, _ = pictures(renderer, scene)
    flipped, _ = pictures(renderer, reversed_scene)
    assert (np.abs(ours - flipped).max(axis=2) > 16).sum() > 50


def test_a_translucent_run_blends_once_where_its_curves_cross(renderer):
    """Curves of one colour in a row are one stroke: where two of them cross, the pixel
    is no darker than where one passes (one blend, the larger coverage)."""
    crossing = page([(np.array([[20, 20], [120, 90], [220, 160]], float), "#0000ff80", 6.0),
                     (np.array([[20, 160], [120, 90], [220, 20]], float), "#0000ff80", 6.0),
                     (np.array([[20, 90], [120, 10], [220, 90]], float), "#ff000080", 6.0)])
    ours, reference = pictures(renderer, crossing)
    assert_same("crossing run", ours, reference)
    # SIZE's rows run top-down: scene y 90 is row 89.
    single = ours[89 - 35, 120 - 50]      # on the first curve only, away from the crossing
    both = ours[89, 120]
    assert abs(int(both[2]) - int(single[2])) <= TOLERANCE
    assert abs(int(both[0]) - int(single[0])) <= 8


def test_more_strokes_than_layers_keep_the_top_ones(gl_ctx):
    """Over a pixel covered by more strokes than the layers hold, the ones drawn last stay;
    with opaque strokes that is the whole picture there."""
    renderer = Renderer(gl_ctx)
    try:
        renderer.stroke_layers.release()
        renderer.stroke_layers = StrokeLayers(gl_ctx, layers=2)
        centre = np.array([[100.0, 90.0], [140.0, 90.0]])
        curves = [(centre + [0.0, 0.5 * i], color, 8.0)
                  for i, color in enumerate(["#ff0000", "#00ff00", "#0000ff", "#000000"])]
        picture, _ = pictures(renderer, page(curves))
        assert tuple(picture[89, 120]) == (0, 0, 0)
    finally:
        renderer.release()

