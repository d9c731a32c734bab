"""Where each of the window's frames goes (:class:`FrameTimes`), for its debug log.

A frame's record, in milliseconds of wall time:

- ``events``: glfw's event poll of the loop turn before the frame, less ``drag`` (what
  the editor did with the pointer's events inside it: picks, drags, the document told);
- ``autosave``: the recovery copy check (and write), the log, the title;
- ``editor``: the keys handed on, the marker's clock, a resize;
- ``panel``: the ImGui panel built (and its undrawn catch-up frames);
- ``overlays``: the editor's overlay layer (hover, selection, the marker ...);
- ``layers``: the renderer building the scene's layers (or reusing the last frame's);
- ``draw``: the renderer's GL calls, less ``layers``;
- ``imgui``: ImGui's draw lists rendered;
- ``present``: our frame copied to the window (a textured quad): it reads the frame, so
  it waits for the GL to finish it — with llvmpipe, its rasterization (the GL calls
  before only queue the work);
- ``swap``: the buffer swap;
- ``total``: the frame, from its start to after the swap.

The marks only read the clock (nothing waits for the GL), and only with the log on
(``SPLINEVIEW_WINDOW_LOG``).
"""

from __future__ import annotations

import time
from typing import Any

__all__ = ["FrameTimes"]


class FrameTimes:
    """Per-frame marks of the window's loop, milliseconds by phase.

    Parameters
    ----------
    renderer : viewer.gl.renderer.Renderer or None
        Whose layer building is timed apart from its drawing.
    enabled : bool
        False: every call returns at once (no log, no timing).

    Examples
    --------
    >>> times = FrameTimes(None, True)
    >>> times.start(time.perf_counter()); times.mark("editor"); times.mark("swap")
    >>> sorted(times.record())[:3]
    ['autosave', 'drag', 'draw']
    """

    PHASES = ("events", "drag", "autosave", "editor", "panel", "overlays", "layers",
              "draw", "imgui", "present", "swap")

    def __init__(self, renderer: Any, enabled: bool) -> None:
        self.enabled = enabled
        self._ms = dict.fromkeys(self.PHASES, 0.0)
        self._began = self._last = self._wait = 0.0
        self._loop = {"events": 0.0, "drag": 0.0, "autosave": 0.0}
        self._layers = 0.0
        inner = getattr(renderer, "_scene_layers", None)
        if enabled and inner is not None:
            def timed(*args: Any, **kwargs: Any) -> Any:
                began = time.perf_counter()
                try:
                    return inner(*args, **kwargs)
                finally:
                    self._layers += time.perf_counter() - began

            # NB: the renderer's own method, timed on this instance only.
            renderer._scene_layers = timed

    def waiting(self) -> None:
        """The loop is about to poll (or wait for) events."""
        if self.enabled:
            self._wait = time.perf_counter()
            self._loop = {"events": 0.0, "drag": 0.0, "autosave": 0.0}

    def add(self, name: str, seconds: float) -> None:
        """``seconds`` more of loop phase ``name`` (``"drag"``: the editor's pointer work)."""
        if self.enabled:
            self._loop[name] += 1000.0 * seconds

    def events(self) -> None:
        """The poll returned."""
        if self.enabled:
            self._loop["events"] += 1000.0 * (time.perf_counter() - self._wait)
            self._wait = time.perf_counter()

    def autosaved(self) -> None:
        """The turn's autosave, log and title are done."""
        if self.enabled:
            self._loop["autosave"] += 1000.0 * (time.perf_counter() - self._wait)

    def start(self, began: float) -> None:
        """A frame begins at ``began`` (:func:`time.perf_counter`)."""
        if self.enabled:
            self._ms = dict.fromkeys(self.PHASES, 0.0)
            self._began = self._last = began
            self._layers = 0.0

    def mark(self, name: str) -> None:
        """Phase ``name`` ends now (it began at the previous mark)."""
        if self.enabled:
            now = time.perf_counter()
            self._ms[name] += 1000.0 * (now - self._last)
            self._last = now

    def record(self) -> dict[str, float]:
        """This frame's milliseconds by phase (and ``total``), rounded to 0.01 ms."""
        ms = dict(self._ms)
        layers = 1000.0 * self._layers
        ms["layers"], ms["draw"] = layers, max(ms["draw"] - layers, 0.0)
        ms["total"] = 1000.0 * (self._last - self._began)
        ms.update(self._loop)
        ms["events"] = max(ms["events"] - ms["drag"], 0.0)
        return {name: round(value, 2) for name, value in ms.items()}
