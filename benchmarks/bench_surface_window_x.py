"""Frames per second of the real window while a surface's net point is dragged with real X
events (xdotool), and where such a frame goes (issue 20's ≥ 60 and ≥ 30 frames/s).

Two scenes, 900 × 600, seen from straight above, right of the panel:

- **net 32**: a bicubic B-spline net of 32 × 32 points (31 × 31 patches), its net shown
  (and so draggable), lit;
- **all three**: the teapot and Gumbo (../shared/data, scaled into 8-unit boxes) and a
  64 × 64 B-spline net (63 × 63 patches), the big net's net shown.

For each: **drag** — point (16, 16) of the net grabbed and moved in circles, a motion every
5 ms (faster than any frame, so the window draws as fast as it can: it draws a frame per
batch of waiting events), frames counted from the window's debug log over the drag's wall
time; **idle** — the same window playing (space), nothing changed: the frame rate of the
raster alone (every frame draws everything again). Then, offscreen in this process
(EGL, the same size, no multisampling as the window), per frame: the layers alone
(``build_layers`` with a net point moved: the CPU side of an edit, ``surface_form``
included), a frame with nothing changed, a frame with a point moved (each ends with
``ctx.finish()``); medians of ``--frames``; and the conversion alone, the whole net
against ``splines.Surface.moved`` after one point moved, interleaved.

Needs a display and xdotool:

    Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp -noreset 3>display &
    DISPLAY=:$(cat display) LP_NUM_THREADS=2 .venv/bin/python benchmarks/bench_surface_window_x.py

``--root`` runs another tree of the code (an A/B against the code before).
"""

from __future__ import annotations

import argparse
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from bench_window_x import Log, close_window, frame_counts, start_window, xdotool

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT.parent / "shared" / "data"
SIZE = (900, 600)
FOV = 40.0
#: Window pixels right of this are clear of the panel.
PANEL = 300


def bspline_net(n: int, side: float) -> np.ndarray:
    t = np.linspace(0.0, side, n)
    x, y = np.meshgrid(t, t, indexing="ij")
    return np.stack([x, y, 0.08 * side * np.sin(9 * x / side) * np.cos(7 * y / side)], axis=-1)


def boxed_patches(name: str, size: float, centre: tuple[float, float]) -> np.ndarray:
    """A .bpt model's patches scaled to fit a ``size`` box, centred at ``centre`` (z ≤ 0)."""
    import splines as sp

    patches = np.stack([s.net for s in sp.read_bpt(DATA / f"{name}.bpt")])
    flat = patches.reshape(-1, 3)
    low, high = flat.min(axis=0), flat.max(axis=0)
    scaled = (patches - 0.5 * (low + high)) * (size / float((high - low).max()))
    scaled[..., :2] += centre
    scaled[..., 2] -= scaled[..., 2].max()
    return scaled


def scene_of(which: str):
    """``(scene, the dragged point)``: the camera sees the scene's box from straight above,
    its width right of the panel."""
    from viewer.scene import Camera, Overlays, Scene, SurfaceSpec

    if which == "net 32":
        surfaces = [SurfaceSpec("b-spline", bspline_net(32, 31.0), show_net=True,
                                color="#c9a66b")]
        low, high = np.array([0.0, 0.0]), np.array([31.0, 31.0])
    else:
        surfaces = [SurfaceSpec("b-spline", bspline_net(64, 16.0), show_net=True,
                                color="#c9a66b"),
                    SurfaceSpec(patches=boxed_patches("teapot", 7.0, (21.0, 12.0)),
                                color="#8fb0d9", name="teapot"),
                    SurfaceSpec(patches=boxed_patches("gumbo", 7.0, (21.0, 4.0)),
                                color="#b0d98f", name="gumbo")]
        low, high = np.array([0.0, 0.0]), np.array([25.0, 16.0])
    width_px = SIZE[0] - PANEL - 40
    per_px = max((high - low)[0] / width_px, (high - low)[1] / (SIZE[1] - 40))
    height = per_px * SIZE[1] / (2 * math.tan(math.radians(FOV / 2)))
    centre = 0.5 * (low + high)
    # NB: the box's centre at pixel PANEL + 20 + width_px / 2, not the window's centre.
    target_x = centre[0] - per_px * (PANEL + 20 + width_px / 2 - SIZE[0] / 2)
    camera = Camera(mode="3d", eye=(target_x, centre[1], height), target=(target_x,
                    centre[1], 0.0), up=(0.0, 1.0, 0.0), fov=FOV)
    scene = Scene(size=SIZE, camera=camera, surfaces=surfaces,
                  overlays=Overlays(grid=False, axes=False))
    return scene, (0, (16, 16))


def pixel_of(scene, point) -> tuple[int, int]:
    from viewer.camera import view_projection

    clip = view_projection(scene.camera, SIZE) @ np.append(point, 1.0)
    ndc = clip[:3] / clip[3]
    return int(round((ndc[0] + 1) / 2 * SIZE[0])), int(round((1 - ndc[1]) / 2 * SIZE[1]))


def _rate(records: Log, done) -> float:
    """Frames per second from the log's frame counts until ``done()``."""
    seen = frame_counts(records, done)
    if len(seen) < 2:
        return float("nan")
    (t0, f0), (t1, f1) = seen[0], seen[-1]
    return (f1 - f0) / (t1 - t0)


def measure_window(scene, grab, root: Path, seconds: float) -> tuple[float, float]:
    """``(frames/s dragging, frames/s idle playing)`` in the real window."""
    folder = Path(tempfile.mkdtemp())
    scene.save(folder / "scene.json")
    process, window, log = start_window(folder, root, timeout=180)
    try:
        time.sleep(2.0)
        surface, index = grab
        x, y = pixel_of(scene, scene.surfaces[surface].net[index])
        steps = max(int(seconds / 0.005), 2)
        words = ["mousemove", "--window", window, str(x), str(y), "mousedown", "1"]
        for step in range(1, steps):
            words += ["sleep", "0.005", "mousemove", "--window", window,
                      str(x + int(30 * math.sin(step / 40))),
                      str(y + int(25 * math.cos(step / 29)))]
        words += ["mouseup", "1"]
        drag = subprocess.Popen(["xdotool", *words])
        dragging = _rate(log, lambda: drag.poll() is not None)
        saved = [r for r in log() if r["event"] == "autosave"]
        xdotool("key", "--window", window, "space")
        began = time.monotonic()
        idle = _rate(log, lambda: time.monotonic() - began > seconds)
        xdotool("key", "--window", window, "space")
        if not saved:
            print("  (no autosave seen: did the drag grab the point?)")
        return dragging, idle
    finally:
        close_window(process)


def measure_offscreen(scene, grab, frames: int) -> dict[str, float]:
    """Medians in ms: layers alone after a move, a frame unchanged, a frame after a move."""
    from viewer.gl.context import create_offscreen_context
    from viewer.gl.renderer import Renderer
    from viewer.layers import build_layers

    ctx = create_offscreen_context()
    target = ctx.framebuffer([ctx.texture(SIZE, 4)], ctx.depth_renderbuffer(SIZE))
    renderer = Renderer(ctx)
    surface, index = grab
    net = scene.surfaces[surface].net

    def frame() -> None:
        target.use()
        renderer.draw(scene, SIZE)
        ctx.finish()

    def timed(step) -> float:
        times = []
        for k in range(frames):
            start = time.perf_counter()
            step(k)
            times.append(time.perf_counter() - start)
        return 1e3 * statistics.median(times)

    def nudge(k: int) -> None:
        net[index] += (0.0, 0.0, 0.05 if k % 2 else -0.05)

    def shown(flag: bool) -> None:
        for spec in scene.surfaces:
            spec.show_net = flag and spec.net is not None

    frame()
    try:
        found = {"layers after a move": timed(lambda k: (nudge(k), build_layers(scene, SIZE))),
                 "frame, nothing changed": timed(lambda k: frame()),
                 "frame after a move": timed(lambda k: (nudge(k), frame()))}
        shown(False)
        frame()
        found["frame, nothing changed, no net overlay"] = timed(lambda k: frame())
        # NB: what the raster costs at the tessellation's density: ¼ px (the renderer's)
        # against 1 px and 4 px, the same frame.
        for tolerance in (1.0, 4.0):
            renderer.surfaces.tolerance_px = tolerance
            frame()
            found[f"the same at {tolerance:g} px tolerance"] = timed(lambda k: frame())
        return found
    finally:
        renderer.release()
        ctx.release()


def measure_conversion(size: int, repeat: int = 200) -> tuple[float, float]:
    """Medians in µs, interleaved: a ``size`` × ``size`` B-spline net converted whole
    (``splines.Surface``) and after one point moved (``Surface.moved``)."""
    import splines as sp

    net = bspline_net(size, float(size - 1))
    surface = sp.Surface("b-spline", net)
    whole, moved = [], []
    for k in range(repeat):
        net[size // 2, size // 2, 2] += 0.01 if k % 2 else -0.01
        start = time.perf_counter()
        sp.Surface("b-spline", net)
        middle = time.perf_counter()
        surface.moved(net, [[size // 2, size // 2]])
        whole.append(middle - start)
        moved.append(time.perf_counter() - middle)
    return 1e6 * statistics.median(whole), 1e6 * statistics.median(moved)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=15.0)
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--root", type=Path, default=ROOT)
    parser.add_argument("--only", choices=("net 32", "all three"))
    parser.add_argument("--no-window", action="store_true")
    args = parser.parse_args()
    sys.path.insert(0, str(args.root))
    for which in ("net 32", "all three"):
        if args.only and which != args.only:
            continue
        scene, grab = scene_of(which)
        patches = sum(len(s.bezier_patches()[0]) for s in scene.surfaces)
        print(f"{which} ({patches} patches), code from {args.root}:")
        if not args.no_window:
            dragging, idle = measure_window(scene, grab, args.root, args.seconds)
            print(f"  window: {dragging:.1f} frames/s dragging net point {list(grab[1])}, "
                  f"{idle:.1f} frames/s playing with nothing changed")
        scene, grab = scene_of(which)
        for label, ms in measure_offscreen(scene, grab, args.frames).items():
            print(f"  offscreen: {label}: {ms:.1f} ms")
        try:
            size = 32 if which == "net 32" else 64
            whole, moved = measure_conversion(size)
            print(f"  conversion of the {size} × {size} net: whole {whole:.0f} µs, "
                  f"after one point moved {moved:.0f} µs")
        except AttributeError:
            pass                # NB: code from before Surface.moved (--root)


if __name__ == "__main__":
    main()
