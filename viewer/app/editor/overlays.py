"""What the window draws over the scene for the editor, in framebuffer pixels (y up).

Ghost handles, hover and selection rings, the animation marker and the stroke being
sketched, as :class:`Primitive`\\ s: polylines, segments and discs with a colour and a
width. Everything here reads an :class:`OverlayState` (the few values the editor hands
over); nothing edits it. Curvature combs and continuity markers are scene layers
(:func:`viewer.layers.curvature_comb_layer`, :func:`viewer.layers.continuity_markers_layer`),
drawn by every backend alike.

The window draws them through the shared layer model: :func:`overlay_layer` turns them
into one :class:`viewer.layers.Layer` in pixel space, drawn by the same renderer code as
the scene's own layers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from viewer.camera import project_to_pixels
from viewer.layers import Discs, Layer, OverlayStyle, Polylines, Segments, Style

from .constants import GHOST_KINDS
from .viewport import pad3

if TYPE_CHECKING:
    from viewer.scene import Scene

    from .picking import Pick, Picker
    from .sketch import Stroke

__all__ = ["OverlayState", "Primitive", "overlay_primitives", "overlay_layer",
           "CONTINUITY_COLORS", "HOVER_COLOR", "SELECTION_COLOR", "GHOST_COLOR", "COMB_COLOR",
           "MARKER_COLOR", "STROKE_COLOR"]

#: Continuity marker colours (RGBA), by joint order: the scene layer's (the panel's key).
CONTINUITY_COLORS = OverlayStyle.continuity_colors
HOVER_COLOR = (1.0, 0.55, 0.0, 0.55)
SELECTION_COLOR = (0.95, 0.30, 0.0, 1.0)
GHOST_COLOR = (0.55, 0.55, 0.85, 1.0)
COMB_COLOR = OverlayStyle.comb_color
MARKER_COLOR = (0.85, 0.1, 0.45, 1.0)
STROKE_COLOR = (0.15, 0.15, 0.15, 0.8)


@dataclass
class Primitive:
    """Something the window draws over the scene, in framebuffer pixels (y up).

    ``shape`` is ``"polyline"`` (``points`` (n, 2), ``closed``), ``"segments"``
    (``points`` and ``ends``, each (n, 2)) or ``"discs"`` (centres ``points``, diameter
    ``width``).
    """

    shape: str
    points: np.ndarray
    color: tuple[float, float, float, float]
    width: float = 1.5
    ends: np.ndarray | None = None
    closed: bool = False


@dataclass(frozen=True)
class OverlayState:
    """What the overlays are drawn from: the editor hands these values over.

    ``mvp`` is scene → clip space (4, 4) for a framebuffer of ``framebuffer_size``
    pixels; ``picker`` gives the tangent handles; ``marker`` is (position, tangent,
    normal) or None; ``pixels_per_unit`` turns the marker's size
    (``scene.animation.size``) into pixels.
    """

    scene: Scene
    mvp: np.ndarray
    framebuffer_size: tuple[int, ...]
    picker: Picker
    hover: Pick | None
    selection: Pick | None
    stroke: Stroke | None
    marker: tuple[np.ndarray, np.ndarray, np.ndarray] | None
    pixels_per_unit: float


def overlay_primitives(editor: OverlayState) -> list[Primitive]:
    """The editor's overlays, in framebuffer pixels (see :meth:`Editor.overlay_primitives`)."""
    primitives: list[Primitive] = []
    mvp, viewport = editor.mvp, editor.framebuffer_size
    scene = editor.scene
    overlays = scene.overlays

    def px(points: np.ndarray) -> np.ndarray:
        return project_to_pixels(pad3(np.asarray(points, float)), mvp, viewport)[0]

    for index, spec in enumerate(scene.curves):
        if overlays.tangents and spec.kind in GHOST_KINDS:
            _, out_tips, _, in_tips = editor.picker.handles(index)
            tips = px(np.concatenate([out_tips, in_tips]))
            primitives.append(Primitive("discs", tips, GHOST_COLOR, 7.0))
    for pick, color, diameter in ((editor.hover, HOVER_COLOR, 17.0),
                                  (editor.selection, SELECTION_COLOR, 13.0)):
        if pick is not None and pick.curve < len(scene.curves) and \
                pick.key < len(scene.curves[pick.curve].points):
            position = scene.curves[pick.curve].points[pick.key]
            if pick.handle is not None:
                position = editor.picker.handle_tip(pick)
                if position is None:
                    continue
            primitives.append(Primitive("discs", px(position[None]), color, diameter))
    stroke = editor.stroke
    if stroke is not None and len(stroke.pixels) >= 2:
        primitives.append(Primitive("polyline", stroke.array(), STROKE_COLOR, 2.0))
    if editor.marker is not None:
        primitives += _marker(editor.marker, px, float(scene.animation.size)
                              * editor.pixels_per_unit)
    return [p for p in primitives if np.isfinite(p.points).all() and
            (p.ends is None or np.isfinite(p.ends).all())]


def overlay_layer(editor: OverlayState) -> Layer:
    """The editor's overlays as one layer of the layer model, in window pixels."""
    layer = Layer("editor", space="pixels")
    for p in overlay_primitives(editor):
        style = Style(p.color, p.width)
        if p.shape == "discs":
            layer.primitives.append(Discs(p.points, p.color, p.width))
        elif p.shape == "segments":
            layer.primitives.append(Segments(p.points, p.ends, style))
        else:
            layer.primitives.append(Polylines([p.points], [p.closed], style))
    return layer


def _marker(marker: tuple[np.ndarray, np.ndarray, np.ndarray], px: Any, size: float
            ) -> list[Primitive]:
    """The marker's arrow along the tangent, ``size`` pixels, and a tick along the normal."""
    position, tangent, normal = marker
    centre = px(position[None])[0]
    step = 1e-3 * max(1.0, float(np.abs(position).max()))
    direction = px((position + tangent * step)[None])[0] - centre
    if not np.linalg.norm(direction) > 0:
        return []
    d = direction / np.linalg.norm(direction)
    side = np.array([-d[1], d[0]])
    arrow = np.array([centre + d * size, centre - d * size * 0.5 + side * size * 0.5,
                      centre - d * size * 0.2, centre - d * size * 0.5 - side * size * 0.5])
    primitives = [Primitive("polyline", arrow, MARKER_COLOR, 2.5, closed=True)]
    normal_px = px((position + normal * step)[None])[0] - centre
    if np.linalg.norm(normal_px) > 0:
        tick = centre + normal_px / np.linalg.norm(normal_px) * size * 0.6
        primitives.append(Primitive("segments", centre[None], MARKER_COLOR, 1.5,
                                    ends=tick[None]))
    return primitives
