"""The panel as rows of text and sliders: the active curve's kind and parameters, the
selected key, the view and the last status message.

This is the editor's own, window-free panel (what :meth:`Editor.panel` returns, and what
scripts and tests read and click). The window draws a Dear ImGui panel instead
(:mod:`viewer.app.imgui_panel`) and turns these sliders off
(:attr:`Editor.panel_sliders`).

Rows are laid out in window units (y down) from :data:`PANEL_ORIGIN`; a parameter row
carries its slider bar's rectangle, which the editor hit-tests on mouse-down.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .operations import PARAMETER_RANGES, kind_parameters, parameter_value

if TYPE_CHECKING:
    from viewer.scene import Scene

    from .picking import Pick

__all__ = ["PanelRow", "PanelState", "panel_rows", "slider_at", "slider_value", "PANEL_ORIGIN",
           "PANEL_ROW_HEIGHT", "PANEL_WIDTH", "PANEL_SLIDER_X"]

PANEL_ORIGIN = (8.0, 8.0)
PANEL_ROW_HEIGHT = 18.0
PANEL_WIDTH = 300.0
PANEL_SLIDER_X = (120.0, 290.0)


@dataclass
class PanelRow:
    """One row of the on-screen panel: text, or a slider over ``[low, high]``.

    ``rect`` is the slider bar, ``(x0, y0, x1, y1)`` in window units (y down).
    """

    text: str
    parameter: str | None = None
    value: float = 0.0
    low: float = 0.0
    high: float = 1.0
    rect: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class PanelState:
    """What the panel shows, and nothing more: the editor hands these values over.

    ``segments`` is the active curve's segment count (0 with no active curve); ``speed``
    the marker's speed factor, shown while ``marker_visible``.
    """

    scene: Scene
    active_curve: int | None
    segments: int
    selection: Pick | None
    speed: float
    marker_visible: bool
    modified: bool
    status: str


def panel_rows(editor: PanelState) -> list[PanelRow]:
    """The panel's rows for the editor's current state (see :meth:`Editor.panel`)."""
    rows: list[PanelRow] = []
    scene, selection = editor.scene, editor.selection
    index = editor.active_curve
    if index is None:
        rows.append(PanelRow("no curves"))
    else:
        spec = scene.curves[index]
        # NB: numbered as in the scene file (curves[0] is the first), with the count.
        rows.append(PanelRow(f"curves[{index}] of {len(scene.curves)}: {spec.kind} "
                             f"({'closed' if spec.closed else 'open'})"))
        rows.append(PanelRow(f"{len(spec.points)} keys, {editor.segments} segments"))
        key = selection.key if selection is not None else 0
        for name in (*kind_parameters(spec.kind), "width"):
            low, high = PARAMETER_RANGES[name]
            rows.append(PanelRow(name, name, parameter_value(spec, name, key), low, high))
    if selection is not None:
        point = scene.curves[selection.curve].points[selection.key]
        rows.append(PanelRow(f"key {selection.key}: " + ", ".join(f"{v:.4g}" for v in point)))
    rows.append(PanelRow(f"{scene.camera.mode.upper()} view"
                         + (f"  marker x{editor.speed:.2f}" if editor.marker_visible else "")
                         + ("  (unsaved)" if editor.modified else "")))
    if editor.status:
        rows.append(PanelRow(editor.status[:60]))
    rows.append(PanelRow("H: help"))
    x0, y0 = PANEL_ORIGIN
    for i, row in enumerate(rows):
        top = y0 + i * PANEL_ROW_HEIGHT
        if row.parameter is not None:
            row.text = f"{row.parameter} {row.value:+.2f}"
            row.rect = (x0 + PANEL_SLIDER_X[0], top + 3, x0 + PANEL_SLIDER_X[1],
                        top + PANEL_ROW_HEIGHT - 3)
    return rows


def slider_at(rows: list[PanelRow], x: float, y: float) -> PanelRow | None:
    """The slider row whose bar (with a few units of slack) holds window point (x, y)."""
    for row in rows:
        x0, y0, x1, y1 = row.rect
        if row.parameter is not None and x0 - 4 <= x <= x1 + 4 and y0 - 3 <= y <= y1 + 3:
            return row
    return None


def slider_value(row: PanelRow, x: float) -> float:
    """The value of ``row``'s slider with the cursor at window x."""
    x0, _, x1, _ = row.rect
    fraction = float(np.clip((x - x0) / (x1 - x0), 0.0, 1.0))
    return row.low + fraction * (row.high - row.low)
