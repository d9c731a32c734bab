"""A real splineview window in a subprocess, driven with real X events (xdotool).

The window's debug log (``SPLINEVIEW_WINDOW_LOG``) says when it is ready, what it saved,
which question the panel asks, and where each panel widget was drawn (window units), so
a test clicks a widget by name: ``window.click("overlay:convex_hull")``.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from tests.conftest import ROOT, require


def need_display() -> None:
    require(bool(os.environ.get("DISPLAY")), "no DISPLAY (run under Xvfb: scripts/test.sh)")
    require(shutil.which("xdotool") is not None, "xdotool is not installed")


class XWindow:
    """``python -m viewer.app.window ARGS`` with its log, its X window id and helpers."""

    def __init__(self, tmp_path: Path, *args: str, env: dict[str, str] | None = None,
                 log_name: str = "window.log") -> None:
        self.tmp_path = tmp_path
        self.log_path = tmp_path / log_name
        if self.log_path.exists():
            self.log_path.unlink()
        environment = {**os.environ, "SPLINEVIEW_WINDOW_LOG": str(self.log_path),
                       "SPLINEVIEW_SCREENSHOT_DIR": str(tmp_path), **(env or {})}
        self.process = subprocess.Popen(
            [sys.executable, "-m", "viewer.app.window", *args], cwd=tmp_path,
            env={**environment, "PYTHONPATH": str(ROOT)}, stderr=subprocess.PIPE, text=True)
        self.wait_for(lambda r: r["event"] == "ready", 30)
        found = self.xdotool("search", "--sync", "--onlyvisible", "--pid",
                             str(self.process.pid))
        self.window = found.split()[0]
        self.xdotool("windowmove", self.window, "0", "0")
        self.xdotool("windowfocus", "--sync", self.window)
        self.wait_for(lambda r: r["event"] == "widgets" and "panel" in r["widgets"])
        time.sleep(0.3)

    # ------------------------------------------------------------------ X

    def xdotool(self, *args: str) -> str:
        done = subprocess.run(["xdotool", *args], capture_output=True, text=True, timeout=20)
        if done.returncode != 0 and self.process.poll() is not None:
            raise AssertionError(f"viewer died: {self.process.stderr.read()}")
        assert done.returncode == 0, done.stderr
        return done.stdout

    def move(self, x: float, y: float) -> None:
        self.xdotool("mousemove", "--window", self.window, str(int(x)), str(int(y)))

    def drag(self, points: list[tuple[float, float]], modifier: str | None = None,
             pause: float = 0.0) -> None:
        """Press at the first point, move through the others, release at the last.

        ``pause`` seconds between events, as a hand would take: ImGui's widgets see one
        button change per frame, so a slider dragged faster than frames are drawn would
        be let go before it saw the motion.
        """
        words: list[str] = []
        if modifier:
            words += ["keydown", modifier]
        words += ["mousemove", "--window", self.window, *map(str, map(int, points[0])),
                  "mousedown", "1"]
        for x, y in points[1:]:
            words += (["sleep", str(pause)] if pause else []) + [
                "mousemove", "--window", self.window, str(int(x)), str(int(y))]
        words += (["sleep", str(pause)] if pause else []) + ["mouseup", "1"]
        if modifier:
            words += ["keyup", modifier]
        self.xdotool(*words)

    def key(self, *keys: str) -> None:
        self.xdotool("key", "--delay", "40", *keys)

    def type(self, text: str) -> None:
        self.xdotool("type", "--delay", "30", text)

    # ------------------------------------------------------------------ the log

    def records(self) -> list[dict[str, Any]]:
        if not self.log_path.exists():
            return []
        return [json.loads(line) for line in self.log_path.read_text().splitlines() if line]

    def wait_for(self, test: Any, timeout: float = 15.0, after: int = 0) -> dict[str, Any]:
        """The first log record (from record number ``after`` on) that passes ``test``."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            assert self.process.poll() is None, f"viewer died: {self.process.stderr.read()}"
            for record in self.records()[after:]:
                if test(record):
                    return record
            time.sleep(0.05)
        raise AssertionError(f"viewer log never showed it; log: {self.records()[-6:]}")

    def mark(self) -> int:
        """The number of log records so far (wait for what comes after)."""
        return len(self.records())

    def widgets(self) -> dict[str, list[float]]:
        latest: dict[str, list[float]] = {}
        for record in self.records():
            if record["event"] == "widgets":
                latest = record["widgets"]
        return latest

    def widget(self, name: str, timeout: float = 10.0) -> list[float]:
        """``[x0, y0, x1, y1]`` of panel widget ``name`` once the panel shows it."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            found = self.widgets().get(name)
            if found is not None:
                return found
            assert self.process.poll() is None, f"viewer died: {self.process.stderr.read()}"
            time.sleep(0.05)
        raise AssertionError(f"no widget {name!r}; the panel has {sorted(self.widgets())}")

    def click(self, name: str, settle: float = 0.25) -> None:
        """Click the middle of panel widget ``name`` (real X button events)."""
        x0, y0, x1, y1 = self.widget(name)
        self.xdotool("mousemove", "--window", self.window, str(int((x0 + x1) / 2)),
                     str(int((y0 + y1) / 2)), "click", "1")
        time.sleep(settle)

    def prompt(self, kind: str, after: int = 0) -> dict[str, Any]:
        record = self.wait_for(lambda r: r["event"] == "prompt" and r["prompt"] is not None
                               and r["prompt"]["kind"] == kind, after=after)
        return record["prompt"]

    def screenshot(self) -> np.ndarray:
        count = sum(r["event"] == "screenshot" for r in self.records())
        self.key("p")
        record = self.wait_for(lambda r: r["event"] == "screenshot" and
                               r["path"].endswith(f"-{count + 1}.png"))
        return np.asarray(Image.open(record["path"]).convert("RGB"), dtype=np.int32)

    def save(self) -> dict[str, Any]:
        """Ctrl+S, and the log's record of what happened to the file."""
        after = self.mark()
        self.key("ctrl+s")
        return self.wait_for(lambda r: r["event"] == "save" or (
            r["event"] == "prompt" and r["prompt"] is not None), after=after)

    # ------------------------------------------------------------------ the end

    def close(self, answer: str = "discard") -> str:
        """Ctrl+Q; with unsaved edits the window asks, and ``answer`` is clicked."""
        if self.process.poll() is None:
            after = self.mark()
            self.key("ctrl+q")
            try:
                deadline = time.monotonic() + 15
                while self.process.poll() is None and time.monotonic() < deadline:
                    if after is not None and any(
                            r["event"] == "prompt" and r["prompt"] is not None
                            and r["prompt"]["kind"] == "close" for r in self.records()[after:]):
                        self.click(f"prompt:{answer}", settle=0.0)
                        after = None                  # once
                    time.sleep(0.05)
                self.process.wait(5)
            except (subprocess.TimeoutExpired, AssertionError):
                self.process.kill()
                raise
        return self.process.stderr.read()

    def close_button(self) -> None:
        """What the title bar's close button does: a WM_DELETE_WINDOW message (sent with
        Xlib itself: this xdotool has no windowclose that sends one)."""
        send_delete_window(int(self.window))

    def kill(self) -> None:
        """``kill -9``: no chance to write anything."""
        os.kill(self.process.pid, signal.SIGKILL)
        self.process.wait(10)
        self.process.stderr.read()


class _ClientMessage(ctypes.Structure):
    _fields_ = [("type", ctypes.c_int), ("serial", ctypes.c_ulong),
                ("send_event", ctypes.c_int), ("display", ctypes.c_void_p),
                ("window", ctypes.c_ulong), ("message_type", ctypes.c_ulong),
                ("format", ctypes.c_int), ("data", ctypes.c_long * 5)]


class _Event(ctypes.Union):
    _fields_ = [("client", _ClientMessage), ("pad", ctypes.c_long * 24)]


def send_delete_window(window: int) -> None:
    """Ask X window ``window`` to close as a window manager's close button does."""
    xlib = ctypes.CDLL(ctypes.util.find_library("X11"))
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XInternAtom.restype = ctypes.c_ulong
    xlib.XInternAtom.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int]
    xlib.XSendEvent.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_int, ctypes.c_long,
                                ctypes.POINTER(_Event)]
    xlib.XFlush.argtypes = xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    display = xlib.XOpenDisplay(None)
    assert display, "no X display"
    try:
        event = _Event()
        event.client.type = 33                                 # ClientMessage
        event.client.window = window
        event.client.message_type = xlib.XInternAtom(display, b"WM_PROTOCOLS", False)
        event.client.format = 32
        event.client.data[0] = xlib.XInternAtom(display, b"WM_DELETE_WINDOW", False)
        event.client.data[1] = 0                               # CurrentTime
        assert xlib.XSendEvent(display, window, False, 0, ctypes.byref(event))
        xlib.XFlush(display)
    finally:
        xlib.XCloseDisplay(display)
