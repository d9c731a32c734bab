"""Where a shown control net's GPU time goes (issue 20): the net overlay's passes, each
timed with ``ctx.finish()`` around it, and the frame with the overlay's parts dropped in
turn, interleaved in one process.

The scenes are ``bench_surface_window_x.py``'s ("net 32", "all three"), offscreen (EGL,
900 × 600, one sample a pixel as the window), nothing changed between frames:

    LP_NUM_THREADS=2 .venv/bin/python benchmarks/bench_net_passes.py --frames 9 [--root TREE]

Per pass (medians, ms; "cpu" is the Python side and the draw call, "gpu" the
``ctx.finish()`` after it): the net's rows and columns (coverage pass, resolve, depth
pass: the 3D ``StrokeCompositor.stroke``), its points (rim-and-fill discs), the surfaces.
Per variant (median frame, ms): as drawn; the rows and columns undashed; without depth
test; without the rows and columns; without the points; the net hidden.
"""

from __future__ import annotations

import argparse
import collections
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_surface_window_x import SIZE, scene_of  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=9)
    parser.add_argument("--root", type=Path, default=Path(__file__).resolve().parent.parent,
                        help="the tree of the code to time (an A/B against the code before)")
    args = parser.parse_args()
    sys.path.insert(0, str(args.root))
    from viewer.gl.context import create_offscreen_context

    ctx = create_offscreen_context()
    target = ctx.framebuffer([ctx.texture(SIZE, 4)], ctx.depth_renderbuffer(SIZE))
    for which in ("net 32", "all three"):
        measure(ctx, target, which, args.frames)
    ctx.release()


def measure(ctx, target, which: str, frames: int) -> None:
    """Print the per-pass and per-variant medians of one scene."""
    import viewer.gl.lines as lines_module
    from viewer.gl.renderer import Renderer
    from viewer.layers import Discs, Polylines, Style

    scene, _ = scene_of(which)
    renderer = Renderer(ctx)
    times: dict[str, list[float]] = collections.defaultdict(list)
    stroke = lines_module.StrokeCompositor.stroke

    def timed(label, call, *a, **k):
        ctx.finish()
        start = time.perf_counter()
        out = call(*a, **k)
        middle = time.perf_counter()
        ctx.finish()
        times[label + " cpu"].append(middle - start)
        times[label + " gpu"].append(time.perf_counter() - middle)
        return out

    def passes(self, color, draw, *, depth_test=False, **kw):
        if not depth_test:
            return stroke(self, color, draw, depth_test=depth_test, **kw)
        vao = self._vao

        class Timed:
            def render(self_, *a, **k):
                timed("rows and columns: resolve", vao.render, *a, **k)

        def each(m, **k):
            timed("rows and columns: " + ("coverage" if m == 0 else "depth pass"),
                  draw, m, **k)
        self._vao = Timed()
        try:
            return stroke(self, color, each, depth_test=depth_test, **kw)
        finally:
            self._vao = vao

    def frame() -> float:
        target.use()
        start = time.perf_counter()
        renderer.draw(scene, SIZE)
        ctx.finish()
        return time.perf_counter() - start

    filled, draw_primitive = renderer._filled_discs, renderer.surfaces.draw_primitive
    renderer._filled_discs = lambda *a, **k: timed("points (discs)", filled, *a, **k)
    renderer.surfaces.draw_primitive = lambda *a, **k: timed("surfaces", draw_primitive,
                                                              *a, **k)
    lines_module.StrokeCompositor.stroke = passes
    try:
        frame()
        for _ in range(frames):
            times["frame"].append(frame())
    finally:
        lines_module.StrokeCompositor.stroke = stroke
        renderer._filled_discs, renderer.surfaces.draw_primitive = filled, draw_primitive
    print(f"{which}, per pass (code from {lines_module.__file__}):")
    for label, values in times.items():
        print(f"  {label}: {1e3 * statistics.median(values):.1f} ms")

    build = renderer._scene_layers

    def variant(change):
        def layers(*a, **k):
            out = build(*a, **k)
            return [change(layer) if layer.name == "surface-nets" else layer
                    for layer in out]
        return layers

    def undashed(layer):
        return type(layer)(layer.name, [Polylines(p.paths, p.closed, Style(
            p.style.color, p.style.width)) if isinstance(p, Polylines) else p
            for p in layer.primitives], depth_test=layer.depth_test)

    def flat(layer):
        return type(layer)(layer.name, list(layer.primitives), depth_test=False)

    def only(kind):
        return lambda layer: type(layer)(layer.name, [p for p in layer.primitives
                                                      if isinstance(p, kind)],
                                         depth_test=layer.depth_test)

    variants = {"as drawn": None, "rows and columns undashed": undashed,
                "no depth test": flat, "points only": only(Discs),
                "rows and columns only": only(Polylines),
                "net hidden": lambda layer: type(layer)(layer.name, [])}
    found: dict[str, list[float]] = collections.defaultdict(list)
    for _ in range(frames):
        for label, change in variants.items():
            renderer._layers_key = None
            renderer._scene_layers = build if change is None else variant(change)
            frame()
            found[label].append(frame())
    renderer._scene_layers = build
    print(f"{which}, the frame (interleaved):")
    for label, values in found.items():
        print(f"  {label}: {1e3 * statistics.median(values):.1f} ms")
    renderer.release()


if __name__ == "__main__":
    main()
