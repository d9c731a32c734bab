"""The real window under Xvfb, driven by real X events (xdotool).

The viewer runs as a subprocess on a temporary scene file; its debug log
(SPLINEVIEW_WINDOW_LOG) says when it is ready, where screenshots went and how many GL
objects are alive. scripts/test.sh starts Xvfb and exports DISPLAY.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests.conftest import ROOT, require
from viewer.scene import Camera, CurveSpec, Overlays, Scene

pytestmark = pytest.mark.window

KEYS = [[420.0, 100.0], [500.0, 200.0], [600.0, 120.0], [660.0, 220.0]]


def _need_display() -> None:
    require(bool(os.environ.get("DISPLAY")), "no DISPLAY (run under Xvfb: scripts/test.sh)")
    require(shutil.which("xdotool") is not None, "xdotool is not installed")


class Viewer:
    """The window as a subprocess on ``scene``, with its log and an X window id."""

    def __init__(self, tmp_path: Path, scene: Scene) -> None:
        self.scene_path = tmp_path / "scene.json"
        scene.save(self.scene_path)
        self.log_path = tmp_path / "window.log"
        self.tmp_path = tmp_path
        environment = {**os.environ, "SPLINEVIEW_WINDOW_LOG": str(self.log_path),
                       "SPLINEVIEW_SCREENSHOT_DIR": str(tmp_path)}
        self.process = subprocess.Popen(
            [sys.executable, "-m", "viewer.app.window", str(self.scene_path)], cwd=ROOT,
            env=environment, stderr=subprocess.PIPE, text=True)
        self.wait_for(lambda r: r["event"] == "ready", 30)
        found = self.xdotool("search", "--sync", "--onlyvisible", "--pid",
                             str(self.process.pid))
        self.window = found.split()[0]
        self.xdotool("windowmove", self.window, "0", "0")
        self.xdotool("windowfocus", "--sync", self.window)
        time.sleep(0.3)

    def xdotool(self, *args: str) -> str:
        done = subprocess.run(["xdotool", *args], capture_output=True, text=True, timeout=20)
        if done.returncode != 0 and self.process.poll() is not None:
            raise AssertionError(f"viewer died: {self.process.stderr.read()}")
        assert done.returncode == 0, done.stderr
        return done.stdout

    def records(self) -> list[dict]:
        if not self.log_path.exists():
            return []
        return [json.loads(line) for line in self.log_path.read_text().splitlines() if line]

    def wait_for(self, test, timeout: float = 15.0) -> dict:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            assert self.process.poll() is None, f"viewer died: {self.process.stderr.read()}"
            for record in self.records():
                if test(record):
                    return record
            time.sleep(0.05)
        raise AssertionError(f"viewer log never showed it; log: {self.records()[-5:]}")

    def screenshot(self) -> np.ndarray:
        count = sum(r["event"] == "screenshot" for r in self.records())
        self.xdotool("key", "p")
        record = self.wait_for(lambda r: r["event"] == "screenshot" and
                               r["path"].endswith(f"-{count + 1}.png"))
        return np.asarray(Image.open(record["path"]).convert("RGB"), dtype=np.int32)

    def close(self) -> str:
        """Ctrl+Q; with unsaved edits the window asks, and Discard is clicked."""
        if self.process.poll() is None:
            self.xdotool("key", "ctrl+q")
            try:
                deadline = time.monotonic() + 15
                clicked = False
                while self.process.poll() is None and time.monotonic() < deadline:
                    widgets = [r["widgets"] for r in self.records() if r["event"] == "widgets"]
                    button = widgets[-1].get("prompt:discard") if widgets else None
                    if button is not None and not clicked:
                        x, y = (button[0] + button[2]) / 2, (button[1] + button[3]) / 2
                        self.xdotool("mousemove", "--window", self.window, str(int(x)),
                                     str(int(y)), "click", "1")
                        clicked = True
                    time.sleep(0.05)
                self.process.wait(5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                raise
        return self.process.stderr.read()


def scene() -> Scene:
    # 700 × 300 showing exactly (0, 0)–(700, 300): one window pixel is one scene unit,
    # scene y = 300 − window y. Keys stay clear of the panel (250 units wide, on the left).
    return Scene(size=(700, 300), camera=Camera(bounds=(0, 0, 700, 300)),
                 overlays=Overlays(control_points=True, control_graph=False),
                 curves=[CurveSpec("catmull-rom", KEYS, color="#d62728", width=4.0)])


def red_pixels(image: np.ndarray) -> np.ndarray:
    mask = (image[..., 0] > 160) & (image[..., 1] < 110) & (image[..., 2] < 110)
    return np.argwhere(mask)


def test_drag_a_key_with_x_events_then_save(tmp_path):
    _need_display()
    viewer = Viewer(tmp_path, scene())
    try:
        before = viewer.screenshot()
        # Key 3 at scene (660, 220) is window pixel (660, 80); drag it by (-40, +60).
        viewer.xdotool("mousemove", "--window", viewer.window, "660", "80")
        viewer.xdotool("mousedown", "1")
        for x, y in ((650, 95), (635, 120), (620, 140)):
            viewer.xdotool("mousemove", "--window", viewer.window, str(x), str(y))
        viewer.xdotool("mouseup", "1")
        after = viewer.screenshot()
        saved_before = viewer.scene_path.stat().st_mtime_ns
        viewer.xdotool("key", "ctrl+s")
        viewer.wait_for(lambda r: r["event"] == "save")
        assert viewer.scene_path.stat().st_mtime_ns != saved_before
        saved = Scene.load(viewer.scene_path)
        np.testing.assert_allclose(saved.curves[0].points[3], [620, 160], atol=1e-6)
        np.testing.assert_array_equal(saved.curves[0].points[:3], np.array(KEYS)[:3])
        # The curve moved on screen: red near the old key before, near the new one after
        # (image rows are top-down, so window y = row).
        def red_near(image, x, y, radius=6):
            rows_cols = red_pixels(image)
            return bool((np.hypot(rows_cols[:, 1] - x, rows_cols[:, 0] - y) < radius).any())
        assert red_near(before, 656, 82) and not red_near(before, 620, 140)
        assert red_near(after, 622, 139) and not red_near(after, 656, 82)
    finally:
        message = viewer.close()
    assert viewer.process.returncode == 0, message
    assert "unsaved" not in message      # everything was saved: no recovery copy
    assert not (tmp_path / "scene.recovery.json").exists()


def test_soak_random_x_events_and_resizes(tmp_path):
    _need_display()
    viewer = Viewer(tmp_path, scene())
    rng = np.random.default_rng(3)
    keys = ["1", "2", "3", "4", "5", "6", "7", "t", "shift+t", "b", "c", "o", "g", "x", "n",
            "m", "j", "f", "Tab", "space", "equal", "minus", "Delete", "ctrl+z", "ctrl+y",
            "h", "bracketright"]
    try:
        first = viewer.wait_for(lambda r: r["event"] == "stats")["gl_objects"]
        commands: list[list[str]] = []
        for _ in range(400):
            event = rng.integers(0, 6)
            x, y = (str(int(v)) for v in (rng.integers(0, 400), rng.integers(0, 300)))
            if event == 0:
                commands.append(["mousemove", "--window", viewer.window, x, y, "mousedown",
                                 "1", "mousemove", "--window", viewer.window,
                                 str(np.clip(int(x) + rng.integers(-40, 40), 0, 399)),
                                 str(np.clip(int(y) + rng.integers(-40, 40), 0, 299)),
                                 "mouseup", "1"])
            elif event == 1:
                commands.append(["mousemove", "--window", viewer.window, x, y, "click",
                                 "--repeat", "2", "--delay", "60", "1"])
            elif event == 2:
                commands.append(["key", str(rng.choice(keys))])
            elif event == 3:
                commands.append(["mousemove", "--window", viewer.window, x, y, "click",
                                 str(rng.choice([4, 5]))])
            elif event == 4:
                commands.append(["windowsize", viewer.window, str(int(rng.integers(120, 700))),
                                 str(int(rng.integers(90, 500)))])
            else:
                commands.append(["mousemove", "--window", viewer.window, x, y])
        for start in range(0, len(commands), 40):   # a few xdotool calls, many events each
            viewer.xdotool(*[word for command in commands[start:start + 40]
                             for word in command])
            assert viewer.process.poll() is None
        viewer.xdotool("windowsize", viewer.window, "400", "300")
        count = sum(r["event"] == "stats" for r in viewer.records())
        viewer.xdotool("key", "g", "g")                 # a few more frames: fresh stats
        for _ in range(40):
            viewer.xdotool("mousemove", "--window", viewer.window, str(10 + _), "290")
        last = viewer.wait_for(lambda r: r["event"] == "stats" and r["frame"] > 1 and
                               sum(s["event"] == "stats" for s in viewer.records()) > count)
        assert viewer.process.poll() is None
        assert last["gl_objects"] == first
        curves = json.loads(viewer.scene_path.read_text())["curves"]
        assert curves  # the file is untouched (never saved): recovery on close instead
    finally:
        message = viewer.close()
    assert viewer.process.returncode == 0, message
    recovery = tmp_path / "scene.recovery.json"
    if "unsaved" in message:
        recovered = Scene.load(recovery)
        for spec in recovered.curves:
            assert np.isfinite(spec.points).all()
