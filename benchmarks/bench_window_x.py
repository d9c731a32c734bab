"""Frames per second of the window users run, driven by real X events (xdotool): a key
dragged while the marker plays, with points and control graph shown and autosave on.

The scene: a random-walk Catmull-Rom curve of ``--keys`` keys (dense, self-crossing) in an
800×600 window, or ``--curves N`` curves × 8 keys (the ``page`` of bench_peers.py). The
window runs as users run it (``python -m viewer.app.window scene.json``: its own event
loop, the ImGui panel, the recovery copy written within a second of an edit); its debug
log (``SPLINEVIEW_WINDOW_LOG``) reports its frame count every 30 frames, and frames per
second are counted from those records over the drag's wall time. Where the frames' time
went is the log's per-frame records (:mod:`viewer.app.frame_times`, code that has them),
printed as the mean milliseconds of each phase over the drag's frames. ``--floor`` adds two
runs without a drag: the same scene with only the marker moving (nothing edited), and an
empty scene (no curves): what a frame costs with nothing to rebuild. ``--busy`` keeps one
core busy meanwhile (``bench_peers.busy_core``). ``--root`` runs another tree of the code
(an A/B against the code before).

Needs a display and xdotool:

    Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp -noreset 3>display &
    DISPLAY=:$(cat display) LP_NUM_THREADS=2 .venv/bin/python benchmarks/bench_window_x.py
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def walk_scene(keys: int) -> dict:
    steps = np.random.default_rng(18).normal(0, 6.0, (keys, 2))
    points = np.cumsum(steps, axis=0)
    points = (300, 100) + 450 * (points - points.min(0)) / np.ptp(points, axis=0).max()
    return {"version": 1, "size": [800, 600], "camera": {"mode": "2d",
            "bounds": [0, 0, 800, 600]},
            "curves": [{"kind": "catmull-rom", "points": points.tolist(), "width": 2.0}]}


def page_scene(count: int) -> dict:
    """``count`` curves in grid cells right of the panel (x from 300: nothing under the
    panel, so the window keeps the scene's own view and the keys' window positions)."""
    rng = np.random.default_rng(7)
    columns = int(np.ceil(np.sqrt(count * 480 / 580)))
    cell = np.array([480 / columns, 580 / int(np.ceil(count / columns))])
    curves = [{"kind": "catmull-rom", "width": 1.0, "points": ((300, 10) + (
        np.array([i % columns, i // columns]) + rng.uniform(0.1, 0.9, (8, 2))) * cell).tolist()}
        for i in range(count)]
    return {"version": 1, "size": [800, 600], "camera": {"mode": "2d",
            "bounds": [0, 0, 800, 600]}, "curves": curves}


class Log:
    """The window's log, read as it grows (only the new lines parsed: the window writes one
    a frame, and parsing all of it every poll would take the window's CPU)."""

    def __init__(self, path: Path) -> None:
        self.path, self.offset, self.records, self.stats = path, 0, [], []

    def __call__(self) -> list[dict]:
        if self.path.exists():
            with open(self.path, "rb") as file:
                file.seek(self.offset)
                data = file.read()
            complete = data[:data.rfind(b"\n") + 1]
            self.offset += len(complete)
            new = [json.loads(line) for line in complete.splitlines() if line.strip()]
            self.records += new
            self.stats += [record for record in new if record["event"] == "stats"]
        return self.records


def xdotool(*args: str) -> str:
    return subprocess.run(["xdotool", *args], capture_output=True, text=True, check=True,
                          timeout=60).stdout


def start_window(folder: Path, root: Path, timeout: float) -> tuple[subprocess.Popen, str, Log]:
    """The window as users run it (``python -m viewer.app.window scene.json`` in ``folder``,
    the code of ``root``, its debug log on), once it says it is ready, moved to the
    screen's corner and focused: ``(process, X window id, its log)``."""
    log = folder / "window.log"
    records = Log(log)
    env = {**os.environ, "SPLINEVIEW_WINDOW_LOG": str(log), "PYTHONPATH": str(root)}
    process = subprocess.Popen([sys.executable, "-m", "viewer.app.window", "scene.json"],
                               cwd=folder, env=env, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + timeout
    while not any(r["event"] == "ready" for r in records()):
        if time.monotonic() > deadline or process.poll() is not None:
            process.kill()
            raise SystemExit(f"the window did not start: {process.stderr.read()}")
        time.sleep(0.1)
    window = xdotool("search", "--sync", "--onlyvisible", "--pid", str(process.pid)).split()[0]
    xdotool("windowmove", window, "0", "0")
    xdotool("windowfocus", "--sync", window)
    return process, window, records


def frame_counts(records: Log, done) -> list[tuple[float, int]]:
    """``(time, frame number)`` of each frame count the window logs until ``done()``
    (and at least two). NB: the log counts frames by 30: from the first count seen to the
    last, which may come just after ``done()`` (the window drains its events first)."""
    records()
    count = len(records.stats)
    seen: list[tuple[float, int]] = []
    while not done() or len(seen) < 2:
        records()
        found = records.stats
        if len(found) > count:
            count = len(found)
            seen.append((time.monotonic(), found[-1]["frame"]))
        if done() and seen and time.monotonic() - seen[-1][0] > 60:
            break
        time.sleep(0.02)
    return seen


def close_window(process: subprocess.Popen) -> None:
    """Quit the window (ctrl+q) and wait for it, or kill it."""
    xdotool("key", "ctrl+q")
    try:
        process.wait(30)
    except subprocess.TimeoutExpired:
        process.kill()


def split(found: list[dict], first: int, last: int) -> dict[str, float]:
    """Mean milliseconds of each phase over the window's frames ``first..last``."""
    frames = [r["ms"] for r in found if r["event"] == "frame" and first <= r["frame"] <= last]
    if not frames:
        return {}
    return {name: float(np.mean([f.get(name, 0.0) for f in frames])) for name in frames[-1]}


def split_text(ms: dict[str, float]) -> str:
    if not ms:
        return "(no per-frame records: code before the frame log)"
    shown = [f"{name} {value:.1f}" for name, value in ms.items()
             if name != "total" and value >= 0.05]
    return f"ms/frame: total {ms['total']:.1f} = " + ", ".join(shown)


def measure(data: dict, key: tuple[int, int] | None, root: Path, seconds: float
            ) -> tuple[float, int, dict[str, float]]:
    """Frames per second while ``key`` (curve, index) is dragged (None: no drag, the
    pointer still), autosaves written, and the mean split of those frames."""
    folder = Path(tempfile.mkdtemp())
    (folder / "scene.json").write_text(json.dumps(data))
    process, window, records = start_window(folder, root, timeout=120)
    try:
        time.sleep(1.0)
        xdotool("key", "--window", window, "space")        # the marker plays
        if key is None:
            words = ["mousemove", "--window", window, "700", "300", "sleep", str(seconds)]
        else:
            curve, index = key
            point = data["curves"][curve]["points"][index]
            x, y = int(point[0]), int(600 - point[1])
            steps = max(int(seconds / 0.02), 2)
            words = ["mousemove", "--window", window, str(x), str(y), "mousedown", "1"]
            for step in range(1, steps):
                words += ["sleep", "0.02", "mousemove", "--window", window,
                          str(max(x + int(40 * np.sin(step / 15)), 0)),
                          str(max(y + int(30 * np.cos(step / 11)), 0))]
            words += ["mouseup", "1"]
        drag = subprocess.Popen(["xdotool", *words])
        seen = frame_counts(records, lambda: drag.poll() is not None)
        found = records()
        saves = sum(r["event"] == "autosave" for r in found)
        if len(seen) < 2:
            return float("nan"), saves, {}
        (t0, f0), (t1, f1) = seen[0], seen[-1]
        return (f1 - f0) / (t1 - t0), saves, split(found, f0, f1)
    finally:
        close_window(process)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keys", type=int, default=10_000)
    parser.add_argument("--curves", type=int, default=1000, help="0: skip the page")
    parser.add_argument("--seconds", type=float, default=25.0)
    parser.add_argument("--root", type=Path, default=ROOT)
    parser.add_argument("--floor", action="store_true",
                        help="also the frames with nothing edited, and an empty scene")
    parser.add_argument("--busy", action="store_true", help="one core kept busy meanwhile")
    args = parser.parse_args()
    runs = []
    if args.keys:
        walk = walk_scene(args.keys)
        runs.append((f"random walk of {args.keys} keys", walk, (0, args.keys // 2)))
        if args.floor:
            runs.append((f"random walk of {args.keys} keys, no drag", walk, None))
    if args.curves:
        page = page_scene(args.curves)
        runs.append((f"{args.curves} curves × 8 keys", page, (args.curves - 1, 3)))
        if args.floor:
            runs.append((f"{args.curves} curves × 8 keys, no drag", page, None))
    if args.floor:
        runs.append(("empty scene, no drag", {**walk_scene(4), "curves": []}, None))
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_peers import busy_core

    with busy_core(args.busy):
        for label, data, key in runs:
            rate, saves, ms = measure(data, key, args.root, args.seconds)
            what = "while dragging a key" if key is not None else "with the pointer still"
            print(f"{label}: {rate:.1f} frames/s {what} (marker playing, {saves} autosaves"
                  f"{', one core busy' if args.busy else ''}), code from {args.root}\n  "
                  + split_text(ms), flush=True)


if __name__ == "__main__":
    main()
