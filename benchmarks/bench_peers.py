"""splineview against matplotlib Agg, side by side in one run (issue 9's figures).

The peer a user would pick to draw many curves is matplotlib: sampled curves in one
``LineCollection`` (or one ``Line2D``), drawn by ``canvas.draw()`` on an 800×600 Agg
canvas. Both draw anti-aliased lines of the same width in pixels; matplotlib gets the
curves sampled by our own ``curve.sample(16)`` (16 chords per segment), splineview
tessellates on the GPU to its default quarter-pixel tolerance.

Figures (milliseconds, min and median of ``--repeat`` interleaved runs):

- **warm frame**: the scene drawn again with nothing changed. splineview:
  ``Renderer.draw`` into an offscreen framebuffer + ``ctx.finish()`` (a window frame,
  no read-back); matplotlib: ``canvas.draw()``. Also splineview with the pixels read back
  (``fbo.read``), the like-for-like of Agg's in-memory buffer. From the second repeat on,
  splineview redraws the stroke quads it captured (viewer/gl/pieces.py), as a window does
  while its curves and view stay the same.
- **first image in a fresh process**: ``python -c`` that imports, builds the scene and
  writes a PNG, timed as a whole process (includes interpreter start, imports, EGL
  context and shader compilation for splineview; imports, figure and ``savefig`` for
  matplotlib).
- **one key moved** in a 10⁴-key curve: splineview rebuilds the curve, draws with the
  changed curve named (one key record written, the 256-patch chunk holding it tessellated
  again, the rest redrawn from its capture) and finishes; matplotlib resamples
  (``curve.sample(16)``), ``set_data`` and ``canvas.draw()``.

- **the public API** (issue 18): ``np.asarray(viewer.render(scene))`` called again on a
  scene already rendered, and with one key of the middle curve moved in place between
  calls, against ``canvas.draw()`` + ``np.asarray(canvas.buffer_rgba())``: 100, 1000 and
  10⁴ curves × 8 keys (one colour, and a colour each), one curve of 10³, 10⁴, 10⁵ keys at
  3 px. With ``--many N``: N curves × 8 keys loaded from a file (``Scene.load``) and
  rendered, against ``np.load`` of the same keys, ``curve.sample(16)`` of each and a first
  draw; then the warm frame, and one key moved in a 10⁴-key curve beside 200 small ones
  with the per-curve overlays shown (the layers' pieces made are printed). ``--api`` runs
  only these, splits the warm call into its steps (and clear + read back alone, the
  floor), and counts the pixels of the pages of a colour per curve that more strokes cover
  than the stroke layers keep; ``--only-many`` only the ``--many`` ones. ``--stages N``: a
  cProfile of a load + first picture and a warm frame of N curves, stage by stage
  (:data:`STAGES`).

Scenes: N curves × 8 keys (centripetal Catmull-Rom, 1 px), each inside its own cell of a
grid over the view like glyphs on a page ("page"; also with a colour per curve), or
spanning the whole view ("spanning", the stress case: every curve crosses the picture);
single curves of 10³, 10⁴ and 10⁵ keys (3 px).

    .venv/bin/python benchmarks/bench_peers.py [--repeat 7] [--busy] [--api] [--many 100000]
        [--only-many] [--stages 100000]

``--busy`` runs everything a second time with another process spinning on one core.
"""

from __future__ import annotations

import argparse
import contextlib
import multiprocessing
import os
import statistics
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable, Iterator

import numpy as np

SIZE = (800, 600)


def _spin() -> None:
    while True:
        pass


@contextlib.contextmanager
def busy_core(enabled: bool) -> Iterator[None]:
    if not enabled:
        yield
        return
    process = multiprocessing.Process(target=_spin, daemon=True)
    process.start()
    try:
        yield
    finally:
        process.terminate()
        process.join()


def page_keys(count: int, rng: np.random.Generator, spanning: bool) -> list[np.ndarray]:
    """``count`` curves of 8 keys: in grid cells ("page") or across the whole view."""
    if spanning:
        return [rng.uniform([0, 0], SIZE, size=(8, 2)) for _ in range(count)]
    columns = int(np.ceil(np.sqrt(count * SIZE[0] / SIZE[1])))
    rows = int(np.ceil(count / columns))
    cell = np.array([SIZE[0] / columns, SIZE[1] / rows])
    keys = []
    for index in range(count):
        corner = np.array([index % columns, index // columns]) * cell
        keys.append(corner + cell * rng.uniform(0.1, 0.9, size=(8, 2)))
    return keys


def long_keys(count: int) -> list[np.ndarray]:
    x = np.linspace(20, SIZE[0] - 20, count)
    return [np.stack([x, SIZE[1] / 2 + 200 * np.sin(x / 7.0)], axis=1)]


class Splineview:
    """A persistent renderer and framebuffer: what the window keeps from frame to frame."""

    def __init__(self) -> None:
        from viewer.gl.context import create_offscreen_context
        from viewer.gl.renderer import Renderer

        self.ctx = create_offscreen_context()
        self.renderer = Renderer(self.ctx)
        color = self.ctx.renderbuffer(SIZE, components=4)
        depth = self.ctx.depth_renderbuffer(SIZE)
        self.fbo = self.ctx.framebuffer([color], depth)

    @staticmethod
    def scene(keys: list[np.ndarray], width: float, colors: list[str] | None = None):
        from viewer.scene import Camera, CurveSpec, Overlays, Scene

        colors = colors or ["#1f77b4"] * len(keys)
        specs = [CurveSpec(kind="catmull-rom", points=k, alpha=0.5, color=c, width=width)
                 for k, c in zip(keys, colors, strict=True)]
        return Scene(size=SIZE, camera=Camera(mode="2d", bounds=(0, 0, *SIZE)),
                     overlays=Overlays(control_points=False, control_graph=False),
                     curves=specs)

    def frame(self, scene, curves, changed=(), read: bool = False) -> None:
        self.fbo.use()
        self.renderer.draw(scene, SIZE, curves=curves, changed=changed)
        if read:
            self.fbo.read(components=3)
        self.ctx.finish()


class Matplotlib:
    def __init__(self) -> None:
        import matplotlib

        matplotlib.use("Agg")
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection
        from matplotlib.figure import Figure

        self.Figure, self.Canvas, self.LineCollection = Figure, FigureCanvasAgg, LineCollection

    def scene(self, samples: list[np.ndarray], width_px: float,
              colors: list[str] | None = None):
        figure = self.Figure(figsize=(SIZE[0] / 100, SIZE[1] / 100), dpi=100)
        canvas = self.Canvas(figure)
        axes = figure.add_axes((0, 0, 1, 1))
        axes.set_xlim(0, SIZE[0])
        axes.set_ylim(0, SIZE[1])
        axes.set_axis_off()
        # NB: linewidths are in points; at 100 dpi one pixel is 0.72 pt.
        collection = self.LineCollection(samples, linewidths=width_px * 0.72,
                                         colors=colors or "#1f77b4", antialiaseds=True)
        axes.add_collection(collection)
        canvas.draw()
        return canvas, collection


def timed(function: Callable[[], None]) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def interleaved(repeat: int, functions: dict[str, Callable[[], None]]) -> dict[str, list[float]]:
    times: dict[str, list[float]] = {name: [] for name in functions}
    for _ in range(repeat):
        for name, function in functions.items():
            times[name].append(timed(function) * 1e3)
    return times


def row(label: str, ours: list[float], peer: list[float]) -> str:
    ratio = statistics.median(ours) / statistics.median(peer)
    return (f"| {label} | {min(ours):.1f} / {statistics.median(ours):.1f} | "
            f"{min(peer):.1f} / {statistics.median(peer):.1f} | {ratio:.2f}× |")


def warm_frames(repeat: int, sv: Splineview, mpl: Matplotlib) -> list[str]:

    rng = np.random.default_rng(7)
    lines = []
    cases = [(f"{n} curves × 8 keys, page", page_keys(n, rng, False), 1.0, None)
             for n in (100, 1000, 5000)]
    # Every curve its own colour: one stroke (and resolve pass) per curve for us. NB: an
    # rng of its own, so the other scenes stay those measured before this case existed.
    colour_rng = np.random.default_rng(8)
    cases += [(f"{n} curves × 8 keys, page, a colour each", page_keys(n, colour_rng, False),
               1.0, [f"#{int(c):06x}" for c in colour_rng.integers(0, 1 << 24, n)])
              for n in (100, 1000)]
    cases += [(f"{n} curves × 8 keys, spanning", page_keys(n, rng, True), 1.0, None)
              for n in (100, 1000, 5000)]
    cases += [(f"1 curve of {n} keys", long_keys(n), 3.0, None)
              for n in (1000, 10_000, 100_000)]
    for label, keys, width, colors in cases:
        scene = sv.scene(keys, width, colors)
        curves = [spec.to_curve() for spec in scene.curves]
        sv.frame(scene, curves, changed=None)
        canvas, _ = mpl.scene([c.sample(16) for c in curves], width, colors)
        times = interleaved(repeat, {
            "ours": lambda scene=scene, curves=curves: sv.frame(scene, curves),
            "ours+read": lambda scene=scene, curves=curves: sv.frame(scene, curves, read=True),
            "peer": canvas.draw,
        })
        lines.append(row(f"warm frame, {label}", times["ours"], times["peer"]))
        lines.append(row(f"warm frame + read-back, {label}", times["ours+read"], times["peer"]))
    return lines


FIRST_OURS = """
import numpy as np, viewer
from viewer.scene import Camera, CurveSpec, Overlays, Scene
rng = np.random.default_rng(7)
specs = [CurveSpec(kind="catmull-rom", points=rng.uniform([0, 0], [800, 600], (8, 2)),
                   alpha=0.5, width=1.0) for _ in range({n})]
scene = Scene(size=(800, 600), camera=Camera(mode="2d", bounds=(0, 0, 800, 600)),
              overlays=Overlays(control_points=False, control_graph=False), curves=specs)
viewer.render(scene).save({path!r})
"""

FIRST_PEER = """
import numpy as np, splines as sp, matplotlib
matplotlib.use("Agg")
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
rng = np.random.default_rng(7)
samples = [sp.CatmullRomSpline(rng.uniform([0, 0], [800, 600], (8, 2)), alpha=0.5).sample(16)
           for _ in range({n})]
figure = Figure(figsize=(8, 6), dpi=100)
axes = figure.add_axes((0, 0, 1, 1)); axes.set_xlim(0, 800); axes.set_ylim(0, 600)
axes.set_axis_off()
axes.add_collection(LineCollection(samples, linewidths=0.72, colors="#1f77b4"))
figure.savefig({path!r})
"""


def first_images(repeat: int) -> list[str]:
    lines = []
    for n in (100, 1000):
        ours = ["-c", textwrap.dedent(FIRST_OURS.format(n=n, path="/tmp/bench_ours.png"))]
        peer = ["-c", textwrap.dedent(FIRST_PEER.format(n=n, path="/tmp/bench_peer.png"))]
        times = interleaved(max(3, repeat // 2), {
            "ours": lambda a=ours: subprocess.run([sys.executable, *a], check=True),
            "peer": lambda a=peer: subprocess.run([sys.executable, *a], check=True),
        })
        lines.append(row(f"first image in a fresh process, {n} curves", times["ours"],
                         times["peer"]))
    return lines


def moved_key(repeat: int, sv: Splineview, mpl: Matplotlib) -> list[str]:
    import splines as sp

    keys = long_keys(10_000)[0]
    scene = sv.scene([keys], 3.0)
    curve = scene.curves[0].to_curve()
    sv.frame(scene, [curve], changed=None)
    canvas, collection = mpl.scene([curve.sample(16)], 3.0)
    state = {"step": 0}

    def ours() -> None:
        state["step"] += 1
        points = scene.curves[0].points
        points[5000, 1] += 0.25 if state["step"] % 2 else -0.25
        sv.frame(scene, [sp.CatmullRomSpline(points, alpha=0.5)], changed={0})

    def peer() -> None:
        points = scene.curves[0].points.copy()
        points[5000, 1] += 0.25
        collection.set_segments([sp.CatmullRomSpline(points, alpha=0.5).sample(16)])
        canvas.draw()

    times = interleaved(repeat, {"ours": ours, "peer": peer})
    return [row("one key moved in a 10⁴-key curve", times["ours"], times["peer"])]


def api_cases(sizes: tuple[int, ...]) -> list[tuple[str, list[np.ndarray], float, list | None]]:
    """Issue 18's cases: pages of ``sizes`` curves × 8 keys (one colour and a colour each),
    then one curve of 10³, 10⁴ and 10⁵ keys at 3 px."""
    rng = np.random.default_rng(18)
    cases = []
    for n in sizes:
        keys = page_keys(n, rng, False)
        cases.append((f"{n} curves × 8 keys", keys, 1.0, None))
        cases.append((f"{n} curves × 8 keys, a colour each", keys, 1.0,
                      [f"#{int(c):06x}" for c in rng.integers(0, 1 << 24, n)]))
    cases += [(f"1 curve of {n} keys, 3 px", long_keys(n), 3.0, None)
              for n in (1000, 10_000, 100_000)]
    return cases


def public_api(repeat: int, sv: Splineview, mpl: Matplotlib,
               sizes: tuple[int, ...] = (100, 1000, 10_000)) -> list[str]:
    """What a user's script gets: ``np.asarray(viewer.render(scene))`` on a scene already
    rendered, and with one key moved between calls, against matplotlib's ``canvas.draw()``
    + ``np.asarray(canvas.buffer_rgba())`` of the same curves (same size and widths)."""
    import viewer

    lines = []
    for label, keys, width, colors in api_cases(sizes):
        scene = sv.scene(keys, width, colors)
        np.asarray(viewer.render(scene))
        canvas, collection = mpl.scene([spec.to_curve().sample(16) for spec in scene.curves],
                                       width, colors)
        step = {"n": 0}
        middle = len(scene.curves) // 2
        key = len(scene.curves[middle].points) // 2

        def moved(scene=scene, middle=middle, key=key, step=step) -> None:
            step["n"] += 1
            scene.curves[middle].points[key, 1] += 0.25 if step["n"] % 2 else -0.25
            np.asarray(viewer.render(scene))

        def peer(canvas=canvas) -> None:
            canvas.draw()
            np.asarray(canvas.buffer_rgba())

        times = interleaved(repeat, {
            "ours": lambda scene=scene: np.asarray(viewer.render(scene)),
            "moved": moved,
            "peer": peer,
        })
        lines.append(row(f"viewer.render again, {label}", times["ours"], times["peer"]))
        lines.append(row(f"viewer.render, one key moved, {label}", times["moved"],
                         times["peer"]))
    return lines


def api_split(repeat: int, sizes: tuple[int, ...] = (100, 1000, 10_000)) -> list[str]:
    """Where a warm ``np.asarray(viewer.render(scene))`` spends its time (medians, ms): the
    same steps as ``render`` one by one — EGL binding, the document's check, the draw's
    CPU side, ``ctx.finish()`` (llvmpipe's raster), the read-back, the PIL image and
    ``np.asarray`` — and the floor of clearing and reading back alone."""
    from PIL import Image

    import viewer
    from viewer.gl.context import current_egl_binding
    from viewer.gl.renderer import _Offscreen

    parts = ("whole call", "EGL", "document", "draw (CPU)", "finish (raster)", "read",
             "PIL + asarray")
    lines = [f"| case | {' | '.join(parts)} |", "|---" * (len(parts) + 1) + "|"]
    offscreen = None
    for label, keys, width, colors in api_cases(sizes):
        scene = Splineview.scene(keys, width, colors)
        np.asarray(viewer.render(scene))
        offscreen = _Offscreen.get()
        renderer, ctx = offscreen.renderer, offscreen.ctx
        times: dict[str, list[float]] = {part: [] for part in parts}
        for _ in range(max(repeat, 5)):
            times["whole call"].append(timed(lambda scene=scene: np.asarray(
                viewer.render(scene))) * 1e3)
            steps = [time.perf_counter()]
            restore = current_egl_binding()
            with ctx:
                steps.append(time.perf_counter())
                document = offscreen.document(scene)
                steps.append(time.perf_counter())
                previous, target = ctx.detect_framebuffer(), renderer._target[1]
                target.use()
                renderer.draw(scene, scene.size, document=document, curves=document.curves())
                steps.append(time.perf_counter())
                ctx.finish()
                steps.append(time.perf_counter())
                data = target.read(components=4)
                steps.append(time.perf_counter())
                previous.use()
            restore()
            steps.append(time.perf_counter())
            np.asarray(Image.frombytes("RGB", scene.size, data, "raw", "RGBX", 0, -1))
            steps.append(time.perf_counter())
            gaps = np.diff(steps) * 1e3
            for part, value in zip(parts[1:], (gaps[0] + gaps[5], *gaps[1:5], gaps[6]),
                                   strict=True):
                times[part].append(value)
        lines.append(f"| {label} | " + " | ".join(
            f"{statistics.median(times[part]):.2f}" for part in parts) + " |")
    ctx = offscreen.ctx
    with ctx:
        fbo = offscreen.renderer._target[1]
        fbo.use()

        def clear_read() -> None:
            ctx.clear(1.0, 1.0, 1.0, 0.0, depth=1.0)
            fbo.read(components=4)
        clear_read()
        floor = [timed(clear_read) * 1e3 for _ in range(max(repeat, 5) * 4)]
        ctx.detect_framebuffer(0).use()
    lines.append(f"| clear + read back alone, {SIZE[0]}×{SIZE[1]} | "
                 f"{statistics.median(floor):.2f} | | | | | | |")
    return lines


def stroke_overlaps(sizes: tuple[int, ...] = (100, 1000, 10_000), deepest: int = 32
                    ) -> list[str]:
    """Issue 18 part 2's check of the stroke layers (viewer/gl/stroke_layers.py): on each
    page of a colour per curve (and two of curves spanning the view), the pixels covered
    by more strokes than the layers keep (``LAYERS``), counted with ``deepest`` layers (a
    pixel with that many is counted as that many), and how far the picture with
    ``LAYERS`` layers is from one stroke at a time's there."""
    from viewer.document import Document
    from viewer.gl.renderer import Renderer
    from viewer.gl.stroke_layers import LAYERS, StrokeLayers

    class Counting(StrokeLayers):
        """Reads the layers back between the strokes and the resolve."""

        depth: np.ndarray | None = None

        def paint(self, runs, curves, viewport, draw) -> None:
            def counted(uniforms) -> None:
                draw(uniforms)
                self.ctx.memory_barrier()
                width, height = self._image.size[:2]
                keys = np.frombuffer(self._image.read(), dtype=np.uint32).reshape(
                    self.layers, height, width)[:, :viewport[1], :viewport[0]]
                self.depth = (keys != 0).sum(axis=0)
            super().paint(runs, curves, viewport, counted)

    sv = Splineview()
    renderer = Renderer(sv.ctx)
    renderer.stroke_layers.release()
    renderer.stroke_layers = counting = Counting(sv.ctx, layers=deepest)
    lines = [f"| page, a colour per curve | pixels inked | most strokes over a pixel | "
             f"pixels over {LAYERS} strokes | {LAYERS} layers against one stroke at a time: "
             f"largest difference, pixels over 2/255 |", "|---|---|---|---|---|"]
    pages = [case for case in api_cases(sizes) if case[3] is not None]
    rng = np.random.default_rng(18)
    for n in (100, 1000):     # the stress case: every curve across the whole view
        pages.append((f"{n} curves × 8 keys spanning the view, a colour each",
                      page_keys(n, rng, True), 1.0,
                      [f"#{int(c):06x}" for c in rng.integers(0, 1 << 24, n)]))
    for label, keys, width, colors in pages:
        scene = sv.scene(keys, width, colors)
        counting.depth = None
        renderer.render_image(scene, document=Document(scene))
        depth = counting.depth
        if depth is None:
            lines.append(f"| {label} | | runs apart: one pass, no layers | 0 | |")
            continue
        pictures = []
        for layers in (StrokeLayers(sv.ctx), None):
            renderer.stroke_layers = layers
            pictures.append(np.asarray(renderer.render_image(scene), dtype=np.int16))
            if layers is not None:
                layers.release()
        renderer.stroke_layers = counting
        difference = np.abs(pictures[0] - pictures[1]).max(axis=2)
        lines.append(f"| {label} | {(depth > 0).sum()} | {depth.max()} | "
                     f"{(depth > LAYERS).sum()} | {difference.max()}/255, "
                     f"{(difference > 2).sum()} |")
    renderer.release()
    return lines


def many_curves(repeat: int, mpl: Matplotlib, count: int = 100_000) -> list[str]:
    """Issue 18 part 3: ``count`` curves × 8 keys, load + first picture (Scene.load of the
    file and viewer.render, against reading the same keys with np.load, sampling them with
    ``curve.sample(16)`` and a first ``canvas.draw()``), and the warm frame."""
    import tempfile
    from pathlib import Path

    import splines as sp
    import viewer
    from viewer.scene import Scene

    folder = Path(tempfile.mkdtemp())
    keys = page_keys(count, np.random.default_rng(19), False)
    sv_scene = Splineview.scene(keys, 1.0)
    sv_scene.save(folder / "many.json")
    np.save(folder / "many.npy", np.stack(keys))
    state: dict = {}

    def ours_first() -> None:
        scene = Scene.load(folder / "many.json")
        np.asarray(viewer.render(scene))
        state["scene"] = scene

    def peer_first() -> None:
        loaded = np.load(folder / "many.npy")
        samples = [sp.CatmullRomSpline(k, alpha=0.5).sample(16) for k in loaded]
        canvas, _ = mpl.scene(samples, 1.0)
        np.asarray(canvas.buffer_rgba())
        state["canvas"] = canvas

    first = interleaved(max(1, repeat // 3), {"ours": ours_first, "peer": peer_first})
    warm = interleaved(repeat, {
        "ours": lambda: np.asarray(viewer.render(state["scene"])),
        "peer": lambda: (state["canvas"].draw(), np.asarray(state["canvas"].buffer_rgba())),
    })
    return [row(f"load + first picture, {count} curves × 8 keys", first["ours"], first["peer"]),
            row(f"viewer.render again, {count} curves × 8 keys", warm["ours"], warm["peer"])]


#: The stages of a load and a picture: (label, file, function) whose cumulative time in a
#: cProfile is the stage's; a file "builtin" names a C function by a part of its name.
STAGES = [
    ("JSON parse + schema (msgspec)", "builtin", "json_decode"),
    ("the repeated-key check", "schema.py", "_may_repeat_a_key"),
    ("CurveSpecs and spline objects (the scene built)", "model.py", "_build"),
    ("document (made, or brought up to date)", "renderer.py", "document"),
    ("layers", "layers.py", "build_layers"),
    ("CurveBatch pack + upload", "batch.py", "sync"),
    ("strokes: tessellate, capture, draw (pieces.draw_run)", "pieces.py", "draw_run"),
    ("of which GL draw calls", "builtin", "'render' of 'mgl.VertexArray'"),
    ("read-back (waits for the raster)", "builtin", "'read_into' of 'mgl.Framebuffer'"),
]


def _stage_seconds(stats: dict, file: str, function: str) -> float:
    return sum(entry[3] for (where, _, name), entry in stats.items()
               if (function in name if file == "builtin"
                   else name == function and where.endswith(file)))


def stage_profile(count: int) -> list[str]:
    """Where a load + first picture and a warm frame of ``count`` curves × 8 keys go: the
    cumulative time (cProfile) of each of :data:`STAGES`."""
    import cProfile
    import pstats
    import tempfile
    from pathlib import Path

    import viewer
    from viewer.scene import Scene

    folder = Path(tempfile.mkdtemp())
    Splineview.scene(page_keys(count, np.random.default_rng(19), False), 1.0).save(
        folder / "many.json")
    np.asarray(viewer.render(Scene.demo()))
    columns, state = [], {}
    for step in ("first", "warm"):
        profile = cProfile.Profile()
        start = time.perf_counter()
        profile.enable()
        if step == "first":
            state["scene"] = Scene.load(folder / "many.json")
        np.asarray(viewer.render(state["scene"]))
        profile.disable()
        wall = time.perf_counter() - start
        stats = pstats.Stats(profile).stats
        columns.append([_stage_seconds(stats, f, n) for _, f, n in STAGES] + [wall])
    lines = [f"| stage, {count} curves × 8 keys (cProfile, cumulative) | load + first picture, s"
             " | warm frame, s |", "|---|---|---|"]
    for row, label in enumerate([label for label, _, _ in STAGES] + ["all, under the profiler"]):
        lines.append(f"| {label} | {columns[0][row]:.3f} | {columns[1][row]:.3f} |")
    return lines


def edited_long_curve(repeat: int, others: int = 200) -> list[str]:
    """One key moved in a 10⁴-key curve between ``viewer.render`` calls, with ``others``
    small curves beside it and the per-curve overlays shown (hulls, combs, continuity
    markers, control points and graphs): what a script editing one object pays. Prints
    the time per render, and (where the layers keep a cache) the pieces each layer made
    for the last render: the moved curve's only, and the layers that read every curve."""
    import viewer
    from viewer.scene import Overlays

    rng = np.random.default_rng(21)
    keys = long_keys(10_000) + page_keys(others, rng, False)
    scene = Splineview.scene(keys, 1.0)
    scene.overlays = Overlays(control_points=True, control_graph=True, convex_hull=True,
                              curvature_comb=True, continuity_markers=True)
    np.asarray(viewer.render(scene))
    step = {"n": 0}

    def moved() -> None:
        step["n"] += 1
        scene.curves[0].points[5000, 1] += 0.25 if step["n"] % 2 else -0.25
        np.asarray(viewer.render(scene))

    times = interleaved(repeat, {"moved": moved})["moved"]
    line = (f"| one key of a 10⁴-key curve moved, {others} other curves, overlays shown | "
            f"{min(times):.1f} / {statistics.median(times):.1f} | | |")
    from viewer.gl import renderer

    made = None
    with contextlib.suppress(Exception):    # the code before the layer cache has none
        made = renderer._Offscreen.get().document(scene).layer_cache.made
    if made is not None:
        line += f"\n\npieces made by the last render: {made}"
    return [line]


def run(repeat: int, only_api: bool = False, many: int = 0, only_many: bool = False
        ) -> list[str]:
    sv, mpl = Splineview(), Matplotlib()
    lines = ["| case | splineview ms (min / median) | matplotlib Agg ms (min / median) | "
             "ratio of medians |", "|---|---|---|---|"]
    if not only_many:
        lines += public_api(repeat, sv, mpl)
        lines += ["", *api_split(repeat), "", *stroke_overlaps()]
    if many:
        lines += many_curves(repeat, mpl, many)
        lines += edited_long_curve(repeat)
    if only_many:
        return lines
    if only_api:
        return lines
    lines += warm_frames(repeat, sv, mpl)
    lines += moved_key(repeat, sv, mpl)
    lines += first_images(repeat)
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--busy", action="store_true",
                        help="also run with a second process spinning on one core")
    parser.add_argument("--api", action="store_true",
                        help="only the public API's cases (viewer.render against Agg)")
    parser.add_argument("--many", type=int, default=0, metavar="N",
                        help="also N curves × 8 keys: load + first picture, warm frame; "
                             "and one key moved in a 10⁴-key curve beside 200 others")
    parser.add_argument("--only-many", action="store_true",
                        help="with --many: only those cases")
    parser.add_argument("--stages", type=int, default=0, metavar="N",
                        help="only a cProfile of a load + first picture and a warm frame "
                             "of N curves × 8 keys, stage by stage")
    args = parser.parse_args()
    os.environ.setdefault("LP_NUM_THREADS", "2")
    from viewer.gl.context import create_offscreen_context

    if args.stages:
        print("\n".join(stage_profile(args.stages)))
        return
    info = create_offscreen_context().info
    print(f"{info['GL_RENDERER']}, {os.cpu_count()} cores, {SIZE[0]}×{SIZE[1]}\n")
    for busy in ([False, True] if args.busy else [False]):
        print("with one core busy" if busy else "quiet machine")
        with busy_core(busy):
            print("\n".join(run(args.repeat, args.api, args.many, args.only_many)))
        print()


if __name__ == "__main__":
    main()
