"""The animation marker: play, pause, scrub, and where the marker is at the current time.

The marker runs the scene's animation timing (:func:`viewer.export.animate.scene_motion`:
the path's ``times`` and per-key eases, or ``animation.duration`` at constant speed by
default, with ``animation.easing``) and turns with ``animation.orientation``, exactly as
``splineview animate`` does. ``phase`` in [0, 1) is the fraction of the pass played;
:meth:`AnimationMarker.time` the current time in seconds, which the panel shows and its
timeline scrubs (:meth:`AnimationMarker.scrub`). The motion of a curve is built once per
version of the curve and of the animation settings.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .cache import CurveCache
from .viewport import pad3

__all__ = ["AnimationMarker"]

MAX_SPEED, SPEED_STEP = 64.0, 1.25


class AnimationMarker:
    """Play state, speed and phase of the marker, and where it is on a curve.

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> marker = AnimationMarker(CurveCache(Scene.demo()))
    >>> marker.toggle(); marker.tick(0.5, duration=2.0); marker.phase
    0.25
    >>> [v.shape for v in marker.frame(0)]
    [(3,), (3,), (3,)]
    >>> marker.scrub(0, 3.0); marker.phase, marker.time(0), marker.time_text(0)
    (0.75, 3.0, '3.00 s / 4.00 s')
    """

    def __init__(self, cache: CurveCache) -> None:
        self.cache = cache
        self.playing = False
        self.visible = False
        self.speed = 1.0
        self.phase = 0.0
        self._last: dict[int, Any] = {}     # curve index → its last motion

    def toggle(self) -> None:
        """Play or pause; the marker shows from the first play on."""
        self.playing = not self.playing
        self.visible = True

    def faster(self) -> None:
        self.speed = min(self.speed * SPEED_STEP, MAX_SPEED)

    def slower(self) -> None:
        self.speed = max(self.speed / SPEED_STEP, 1 / MAX_SPEED)

    def tick(self, seconds: float, duration: float) -> None:
        """Advance by ``seconds`` of wall time; one lap takes ``duration`` / ``speed``."""
        if self.playing and seconds > 0:
            duration = max(float(duration), 1e-6)
            self.phase = (self.phase + seconds * self.speed / duration) % 1.0

    def motion(self, index: int):
        """The :class:`splines.timing.Motion` of curve ``index`` as the scene animates it.

        A curve whose ``times`` no longer fit its keys (a key was added or removed in the
        editor) runs at constant speed over ``animation.duration`` until they are fixed.
        """
        from splines.timing import Motion
        from viewer.export.animate import scene_motion

        scene = self.cache.scene
        settings = scene.animation

        def build():
            # NB: the motion before this edit keeps the arc lengths of what it left alone.
            curve, previous = self.cache.curve(index), self._last.get(index)
            try:
                motion = scene_motion(scene, index, curve=curve, previous=previous)
            except ValueError:
                motion = Motion(curve, duration=settings.duration, speed="constant",
                                previous=previous)
            self._last[index] = motion
            return motion

        key = f"motion:{settings.duration!r}:{settings.speed}:{settings.easing}"
        return self.cache.memo(index, key, build)

    def duration(self, index: int) -> float:
        """Seconds of one pass along curve ``index`` (its times, or the scene's duration)."""
        return self.motion(index).duration

    def time(self, index: int) -> float:
        """The current time on curve ``index``, seconds (its ``times[0]`` at phase 0)."""
        motion = self.motion(index)
        return motion.start + self.phase * motion.duration

    def scrub(self, index: int, seconds: float) -> None:
        """Go to ``seconds`` on curve ``index`` (clamped to its pass); shows the marker."""
        motion = self.motion(index)
        fraction = (float(seconds) - motion.start) / motion.duration
        self.phase = float(np.clip(fraction, 0.0, 1.0)) % 1.0 if fraction < 1.0 else 0.999999
        self.visible = True

    def time_text(self, index: int) -> str:
        """The current time as the panel shows it: ``"1.25 s / 4.00 s"``."""
        motion = self.motion(index)
        return f"{self.time(index):.2f} s / {motion.end:.2f} s"

    def frame(self, index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position, tangent, normal) of the marker on curve ``index``, each (3,)."""
        from splines.orientation import orientation

        motion = self.motion(index)
        t, _ = motion.parameter(self.time(index))
        position = pad3(motion.path.evaluate(t))[0]
        settings = self.cache.scene.animation
        mode = "rmf" if settings.orientation == "none" else settings.orientation
        rotation = orientation(motion.path, t, mode, up=settings.up,
                               size=motion.geometry_scale)[0]
        return position, rotation[:, 0], rotation[:, 1]
