"""Drags: what a held button is doing, and where a dragged key or handle goes.

A key moves in the view plane through its own depth, so it stays under the cursor (with
the offset at which it was grabbed); with Alt it moves along the view direction instead
(cursor up: towards the eye); with Ctrl it snaps to a grid of "nice" steps about
:data:`~viewer.app.editor.constants.SNAP_PIXELS` on screen. A 2D curve stays in its plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from viewer.scene import Camera

from .constants import SNAP_PIXELS
from .keymap import DRAG_ALONG_VIEW, DRAG_SNAP
from .operations import Refused
from .picking import Pick
from .viewport import Viewport

__all__ = ["Drag", "nice_step", "drag_target"]


@dataclass
class Drag:
    """One drag, from mouse-down to mouse-up."""

    mode: str                    # "key", "handle", "net", "orbit", "pan", "slider"
    start_px: np.ndarray         # framebuffer pixels at mouse-down
    last_px: np.ndarray
    pick: Pick | None = None
    snapshot: Any = None         # taken at mouse-down, committed on the first change
    committed: bool = False
    grab_offset: np.ndarray = field(default_factory=lambda: np.zeros(2))
    depth: float = 0.0           # NDC z of the grabbed point
    start_position: np.ndarray | None = None
    parameter: str | None = None
    net: Any = None              # mode "net": the surface_edit.NetPick grabbed
    copies: Any = None           # and the mask of its points that move with it


def nice_step(value: float) -> float:
    """The number of the form 1, 2 or 5 × 10^k nearest (in ratio) to ``value`` > 0.

    Examples
    --------
    >>> nice_step(17.0), nice_step(0.0031)
    (20.0, 0.002)
    """
    exponent = math.floor(math.log10(value))
    candidates = np.array([1.0, 2.0, 5.0, 10.0]) * 10.0**exponent
    return float(candidates[np.argmin(np.abs(np.log(candidates / value)))])


def drag_target(view: Viewport, camera: Camera, drag: Drag, cursor: np.ndarray, mods: int,
                dim: int) -> np.ndarray:
    """Where the point grabbed by ``drag`` goes with the cursor at pixel ``cursor``.

    Returns ``dim`` coordinates (NaN where the cursor ray misses the curve's plane);
    :class:`~viewer.app.editor.operations.Refused` for Alt on a 2D curve.
    """
    start = drag.start_position
    if mods & DRAG_ALONG_VIEW:
        if dim == 2:
            raise Refused("a 2D curve cannot leave its plane")
        eye = (np.array(camera.eye, float) if camera.mode == "3d"
               else start + [0.0, 0.0, 1.0])
        direction = (start - eye) / np.linalg.norm(start - eye)
        amount = (cursor[1] - drag.start_px[1]) * view.world_per_pixel(start)
        position = start - direction * amount  # cursor up: towards the eye
    else:
        position = view.cursor_in_plane(cursor + drag.grab_offset, start, dim)
    if mods & DRAG_SNAP:
        step = nice_step(SNAP_PIXELS * view.world_per_pixel(start))
        position = np.round(position / step) * step
    return position
