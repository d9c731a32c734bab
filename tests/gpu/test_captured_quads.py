"""Captured stroke quads (viewer/gl/pieces.py) redraw exactly what the tessellation drew.

A renderer draws a run through the tessellation and geometry stages the first time it sees
it, captures its quads the second time, and draws them from the capture after that. Every
picture here is rendered three times on one renderer and the three must be identical, bit
for bit: 2D and 3D (multisampled, halos, depth fade, tubes), dashed and translucent curves,
curves crossing the picture's edges, many runs, many curves. The capture must also follow
every change: an edited key, a new view, a new style, a new viewport.
"""

from __future__ import annotations

import os

import numpy as np
import overlay_scenes
import pytest

os.environ.setdefault("LP_NUM_THREADS", "2")

from viewer.gl import pieces as pieces_module
from viewer.gl.renderer import Renderer
from viewer.scene import Camera, CurveSpec, Overlays, Scene

pytestmark = pytest.mark.gpu

SIZE = (240, 180)


def page(count: int = 60, *, spanning: bool = False, color="#1f77b4") -> Scene:
    rng = np.random.default_rng(3)
    columns = 10
    curves = []
    for index in range(count):
        if spanning:   # keys beyond the edges: quads the clipper must cut
            keys = rng.uniform([-30, -30], [270, 210], size=(8, 2))
        else:
            corner = np.array([index % columns, index // columns]) * [24.0, 30.0]
            keys = corner + rng.uniform([2, 2], [22, 28], size=(8, 2))
        curves.append(CurveSpec("catmull-rom", keys, alpha=0.5, width=1.0 + index % 3,
                                color=color))
    return Scene(size=SIZE, camera=Camera(mode="2d", bounds=(0.0, 0.0, 240.0, 180.0)),
                 overlays=Overlays(control_points=False, control_graph=False), curves=curves)


def mixed() -> Scene:
    """Several runs: colours and a translucent curve, with the overlays (dashed hulls) on."""
    x = np.linspace(15, 225, 10)
    curves = [CurveSpec(kind, np.c_[x, 25 + 35 * i + 15 * np.sin(x / 17 + i)], color=color,
                        width=width)
              for i, (kind, color, width) in enumerate((
                  ("natural", "#d62728", 3.0),
                  ("bezier", "#2ca02c80", 6.0),
                  ("b-spline", "#9467bd", 2.0),
                  ("kochanek-bartels", "#1f77b4", 1.0)))]
    return Scene(size=SIZE, camera=Camera(mode="2d", bounds=(0.0, 0.0, 240.0, 180.0)),
                 overlays=Overlays(convex_hull=True, tangents=True), curves=curves)


SCENES = {
    "demo": lambda: Scene.demo(),
    "page": page,
    "page-translucent": lambda: page(color="#1f77b460"),
    "spanning": lambda: page(40, spanning=True),
    "mixed-runs": mixed,
    "trefoil-3d": lambda: overlay_scenes.trefoil_scene(),
    "trefoil-3d-halos-fade": lambda: overlay_scenes.trefoil_scene(halo=True, depth_fade=True),
    "tubes-3d": lambda: overlay_scenes.tubes_scene(),
}


@pytest.fixture
def renderer(gl_ctx):
    renderer = Renderer(gl_ctx)
    yield renderer
    renderer.release()


def pictures(renderer, scene, times=3, size=SIZE):
    return [np.asarray(renderer.render_image(scene, size)) for _ in range(times)]


@pytest.mark.parametrize("name", sorted(SCENES))
def test_captured_quads_draw_the_tessellated_picture_bit_for_bit(renderer, name):
    scene = SCENES[name]()
    first, second, third = pictures(renderer, scene)
    captures = renderer.batch.pieces.captures
    if name == "tubes-3d":
        # Tubes are shaded surfaces, drawn through their own geometry stage every frame.
        assert captures == 0
    else:
        assert captures > 0, "the second frame should have captured its runs"
    for later, label in ((second, "captured"), (third, "redrawn from the capture")):
        differ = np.any(later != first, axis=-1)
        assert not differ.any(), (f"{name}: {int(differ.sum())} pixels of the {label} frame "
                                  f"differ from the tessellated one, first at "
                                  f"{np.argwhere(differ)[0].tolist()}")
    assert (np.abs(first.astype(int) - 255).max(axis=-1) > 64).sum() > 50, "a blank picture"
    pictures(renderer, scene, times=2)
    assert renderer.batch.pieces.captures == captures, "an unchanged scene captured again"


def test_a_run_changing_every_frame_is_never_captured(renderer):
    """A dragged key: each frame tessellates once; capturing would be wasted work."""
    scene = page(20)
    spec = scene.curves[7]
    for _step in range(6):
        points = np.array(spec.points, dtype=np.float64)
        points[3] += (0.7, -0.4)
        spec.points = points
        renderer.render_image(scene)
    assert renderer.batch.pieces.captures == 0


@pytest.mark.parametrize("change", ["key", "view", "style", "viewport"])
def test_the_capture_follows_every_change(gl_ctx, renderer, change):
    scene = page(30)
    size = SIZE
    pictures(renderer, scene, times=3)            # captured
    if change == "key":
        points = np.array(scene.curves[4].points, dtype=np.float64)
        points[2] += (5.0, 3.0)
        scene.curves[4].points = points
    elif change == "view":
        scene.camera = Camera(mode="2d", bounds=(20.0, 10.0, 200.0, 150.0))
    elif change == "style":
        scene.curves[4].width = 7.0
        scene.curves[9].color = "#ff7f0e"
    else:
        size = (200, 150)
    edited = pictures(renderer, scene, times=3, size=size)
    fresh = Renderer(gl_ctx)
    try:
        expected = np.asarray(fresh.render_image(scene, size))
    finally:
        fresh.release()
    for index, picture in enumerate(edited):
        differ = np.any(picture != expected, axis=-1)
        assert not differ.any(), (f"after a {change} change, frame {index} differs from a "
                                  f"fresh renderer's picture in {int(differ.sum())} pixels")


def test_beyond_the_capture_budget_runs_are_drawn_directly(gl_ctx, renderer, monkeypatch):
    scene = page(60)
    unlimited = Renderer(gl_ctx)
    try:
        pictures(unlimited, scene)
        everything = unlimited.batch.pieces.used
    finally:
        unlimited.release()
    monkeypatch.setattr(pieces_module, "MAX_PIECES", 10)
    first, *later = pictures(renderer, scene, times=4)
    assert 0 < renderer.batch.pieces.used < everything
    for picture in later:
        assert np.array_equal(picture, first)


def test_a_dragged_key_re_tessellates_its_own_chunk_only(gl_ctx, renderer):
    """A 2000-key curve: the chunk of the moving key is drawn directly every frame, the
    rest stays captured; every frame is the picture a fresh renderer makes."""
    x = np.linspace(5, 235, 2000)
    scene = Scene(size=SIZE, camera=Camera(mode="2d", bounds=(0.0, 0.0, 240.0, 180.0)),
                  overlays=Overlays(control_points=False, control_graph=False),
                  curves=[CurveSpec("catmull-rom", np.c_[x, 90 + 60 * np.sin(x / 9.0)],
                                    width=2.0)])
    pictures(renderer, scene, times=2)       # captured
    pieces = renderer.batch.pieces
    captured = pieces.captures
    chunks = -(-1999 // pieces_module.CHUNK_PATCHES)
    assert captured == chunks
    spec = scene.curves[0]
    for step in range(4):
        points = np.array(spec.points, dtype=np.float64)
        points[1000] += (0.0, 3.0 * (step + 1))
        spec.points = points
        got = np.asarray(renderer.render_image(scene))
        fresh = Renderer(gl_ctx)
        try:
            expected = np.asarray(fresh.render_image(scene))
        finally:
            fresh.release()
        assert np.array_equal(got, expected), f"drag frame {step} differs"
    assert pieces.captures == captured, "the dragged chunk was captured while it moved"
    pictures(renderer, scene, times=2)       # the drag ended: its chunk is captured too
    assert pieces.captures == captured + 1


def test_the_buffer_grows_for_long_runs_and_keeps_earlier_captures(renderer):
    """A 2·10⁴-key curve after a small one: the capture outgrows the first buffer."""
    x = np.linspace(5, 235, 20_000)
    long = CurveSpec("catmull-rom", np.c_[x, 90 + 70 * np.sin(x / 3.0)], color="#d62728")
    short = CurveSpec("natural", [[10, 10], [60, 40], [120, 20]], color="#2ca02c", width=3)
    scene = Scene(size=SIZE, camera=Camera(mode="2d", bounds=(0.0, 0.0, 240.0, 180.0)),
                  overlays=Overlays(control_points=False, control_graph=False),
                  curves=[short, long])
    first, second, third = pictures(renderer, scene)
    assert renderer.batch.pieces.capacity > 1024
    assert np.array_equal(second, first) and np.array_equal(third, first)


def test_dashed_runs_are_captured_with_their_dashes(gl_ctx):
    """Scenes draw their curves solid; the pipeline also draws dashed runs (its API)."""
    import splines as sp
    from viewer.camera import orthographic
    from viewer.gl.batch import CurveBatch
    from viewer.gl.lines import StrokeCompositor
    from viewer.gl.pipeline import CurvePipeline
    from viewer.layers import Style

    pipeline, batch = CurvePipeline(gl_ctx), CurveBatch(gl_ctx)
    compositor = StrokeCompositor(gl_ctx)
    fbo = gl_ctx.simple_framebuffer(SIZE, components=4)
    rng = np.random.default_rng(5)
    curves = [sp.CatmullRomSpline(rng.uniform([10, 10], [230, 170], size=(9, 2)))
              for _ in range(6)]
    styles = [Style((0.1 * i, 0.2, 0.5, 1.0), 1.0 + i, (3.0 + i, 2.0) if i % 2 else None)
              for i in range(6)]
    mvp = orthographic(0, SIZE[0], 0, SIZE[1])
    frames = []
    try:
        batch.sync(curves, styles)
        for _ in range(3):
            fbo.use()
            gl_ctx.viewport = (0, 0, *SIZE)
            fbo.clear(1.0, 1.0, 1.0, 0.0)
            for run in batch.runs:
                compositor.stroke(run.color, lambda m, run=run: pipeline.draw_run(
                    batch, run, mvp=mvp, viewport=SIZE, uniforms={"min_coverage": m}))
            frames.append(np.frombuffer(fbo.read(components=3), dtype=np.uint8).copy())
        assert batch.pieces.captures == len(batch.runs)
        assert any(run.dash is not None for run in batch.runs)
        assert np.array_equal(frames[1], frames[0]) and np.array_equal(frames[2], frames[0])
    finally:
        gl_ctx.detect_framebuffer(0).use()
        for obj in (fbo, compositor, batch, pipeline):
            obj.release()


def test_runs_no_longer_drawn_are_forgotten_and_their_space_reused(renderer):
    """Scene after scene on one renderer (a window opening files): the buffer does not fill
    up with the quads of scenes gone, and each new scene is still captured."""
    used = []
    for seed in range(8):
        rng = np.random.default_rng(seed)
        x = np.linspace(5, 235, 3000)
        scene = Scene(size=SIZE, camera=Camera(mode="2d", bounds=(0.0, 0.0, 240.0, 180.0)),
                      overlays=Overlays(control_points=False, control_graph=False),
                      curves=[CurveSpec("catmull-rom",
                                        np.c_[x, 90 + 60 * np.sin(x / rng.uniform(3, 9))])])
        first, second, third = pictures(renderer, scene)
        assert np.array_equal(third, first) and np.array_equal(second, first)
        pieces = renderer.batch.pieces
        assert pieces.live == 2999               # this scene's pieces, all valid
        used.append(pieces.used)
    # Pieces of scenes gone are reclaimed once they outnumber half the buffer (+ 4096).
    assert max(used) <= 2 * (2999 + 4096) + 2999 and min(used[3:]) < max(used), used


def test_without_a_gl_library_to_call_runs_are_drawn_directly(renderer, monkeypatch):
    """Where neither libOpenGL.so.0 nor libGL.so.1 loads, nothing is captured and the
    pictures are the same."""
    monkeypatch.setattr(pieces_module, "_gl", False)
    scene = page(30)
    first, second, third = pictures(renderer, scene)
    assert renderer.batch.pieces.captures == 0
    assert np.array_equal(second, first) and np.array_equal(third, first)
