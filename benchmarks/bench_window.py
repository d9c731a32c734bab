"""Frames per second of the real glfw window while dragging one key: of a 10⁴-key curve,
and of one curve among 1000 on screen (8 keys each, the ``page`` scene of
benchmarks/bench_peers.py).

Needs a display (run under Xvfb: ``Xvfb :97 -noreset & DISPLAY=:97 .venv/bin/python
benchmarks/bench_window.py``; without ``-noreset`` the display closes when the first
window does and the second run cannot open it). The drag goes through the editor's event
methods, as the window's glfw callbacks would send it; each frame re-solves/updates the
curve, updates the GPU buffer (only the changed key bytes for local kinds) and draws and swaps.
The view is the one a user gets: the scenes' keys run under the panel, so the window frames
them beside it when it opens (figures before that change were of the full 800 × 600 view).
``--split`` prints where the frames' time went (:mod:`viewer.app.frame_times`: the drag's
editor calls, then the frame's phases), means over the frames.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import tempfile
import time

import numpy as np

from viewer.app.editor import LEFT
from viewer.app.window import Window
from viewer.scene import Camera, CurveSpec, Scene


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--keys", type=int, default=10_000)
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--kinds", default="catmull-rom,natural")
    parser.add_argument("--curves", type=int, default=1000,
                        help="curves of 8 keys in the many-curves run (0: skip it)")
    parser.add_argument("--walk", action="store_true",
                        help="issue 18's case: a random-walk Catmull-Rom curve (dense, "
                             "self-crossing) instead of the sine, with the marker playing and "
                             "autosave on (the loop's own call each frame)")
    parser.add_argument("--profile", action="store_true",
                        help="print where the frames' time goes (cProfile, top entries)")
    parser.add_argument("--split", action="store_true",
                        help="print the mean milliseconds of each phase of a frame")
    args = parser.parse_args()
    x = np.linspace(0, 800, args.keys)
    points = np.stack([x, 300 + 200 * np.sin(x / 7.0)], axis=1)
    if args.walk:
        steps = np.random.default_rng(18).normal(0, 6.0, (args.keys, 2))
        points = np.cumsum(steps, axis=0)
        points = 100 + 600 * (points - points.min(0)) / np.ptp(points, axis=0).max()
    runs = [(kind, [CurveSpec(kind, points)], 0, args.keys // 2)
            for kind in args.kinds.split(",")]
    if args.curves:
        rng = np.random.default_rng(7)
        columns = int(np.ceil(np.sqrt(args.curves * 800 / 600)))
        cell = np.array([800 / columns, 600 / int(np.ceil(args.curves / columns))])
        page = [CurveSpec("catmull-rom", (np.array([i % columns, i // columns]) + rng.uniform(
            0.1, 0.9, size=(8, 2))) * cell, width=1.0) for i in range(args.curves)]
        runs.append((f"{args.curves} curves", page, args.curves // 2, 3))
    for kind, curves, curve_index, key in runs:
        scene = Scene(size=(800, 600), camera=Camera(bounds=(0, 0, 800, 600)), curves=curves)
        folder = tempfile.mkdtemp()
        scene.save(f"{folder}/scene.json")
        window = Window(scene, f"{folder}/scene.json", visible=True)
        editor = window.editor
        if args.split:
            from viewer.app.frame_times import FrameTimes

            window.times = FrameTimes(window.renderer, True)
        splits = []
        if args.walk:
            editor.toggle_playing()
        for _ in range(3):      # the panel takes its size; a curve under it is framed beside
            window.frame()
        start = editor.scene.curves[curve_index].points[key]
        pixel = editor.view.project(start[None])[0][0] / editor.view.scale()
        wx, wy = float(pixel[0]), float(editor.window_size[1] - pixel[1])
        editor.mouse_down(wx, wy, LEFT, time=0.0)
        bytes_before = window.bytes_uploaded
        profile = cProfile.Profile() if args.profile else None
        if profile is not None:
            profile.enable()
        began = time.perf_counter()
        for frame in range(args.frames):
            moved = time.perf_counter()
            editor.mouse_move(wx + 0.5 * frame, wy - 0.3 * frame)
            moved = time.perf_counter() - moved
            if args.walk:
                window._after_events()      # autosave, as the loop calls it every turn
            window.frame()
            if args.split:
                splits.append({**window.times.record(), "drag": 1000 * moved})
        window.ctx.finish()
        elapsed = time.perf_counter() - began
        if profile is not None:
            profile.disable()
            pstats.Stats(profile).sort_stats("cumulative").print_stats(18)
        editor.mouse_up(wx, wy, LEFT)
        per_frame = (window.bytes_uploaded - bytes_before) / args.frames
        what = kind if curve_index else f"{kind} {args.keys} keys"
        print(f"{what:24s}: {args.frames / elapsed:6.1f} frames/s while "
              f"dragging ({1000 * elapsed / args.frames:.1f} ms/frame), "
              f"{per_frame:.0f} bytes uploaded per frame; {window.ctx.info['GL_RENDERER']}")
        if splits:
            mean = {name: float(np.mean([s[name] for s in splits])) for name in splits[0]}
            print("  ms/frame: " + ", ".join(f"{name} {value:.1f}" for name, value in
                                             mean.items() if value >= 0.05))
        editor.history.mark_saved()  # a benchmark: no recovery copy
        window.close()


if __name__ == "__main__":
    main()
