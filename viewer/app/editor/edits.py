"""The :class:`Edits`: what a key, a click or a panel widget does to the scene — insert,
append and delete keys, switch kinds, open or close, set parameters and overlays, move
the selected key or net point to typed coordinates.

Each edit is checked before it lands: a refused one changes nothing and says why in the
status line (:class:`~viewer.app.editor.operations.Refused`); one that lands is one undo
step, recorded by the :class:`~viewer.app.editor.session.Session`, which also tells the
document what changed. The curve math is :mod:`.operations`'.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from splines.registry import kind_info
from viewer.scene import KINDS, CurveSpec

from . import operations, surface_edit
from .constants import APPEND_RADIUS, PARAMETER_STEP
from .history import Gesture, Snapshot
from .operations import Refused
from .picking import Pick
from .session import Session
from .state import EditState, Shared
from .viewport import Viewport, pad3

__all__ = ["Edits"]


class Edits:
    """The scene edits of an editor, on its session's scene.

    Parameters
    ----------
    session : Session
        Holds the scene, its document and history, and the status line.
    view : Viewport
        Where the cursor is in the scene (appending at a double-click).

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> session = Session(Scene.demo())
    >>> edits = Edits(session, Viewport(session.scene, (640, 480), (640, 480)))
    >>> edits.set_kind("bezier"), session.scene.curves[0].kind, session.status.split(" (")[0]
    (True, 'bezier', 'curve 0: bezier')
    """

    scene = Shared("session")
    status = Shared("session")
    history = Shared("session")
    cache = Shared("session")
    active_curve = Shared("session")
    selection = Shared("state")
    surface_selection = Shared("state")
    current_curve = Shared("state")
    view_changed = Shared("state")

    def __init__(self, session: Session, view: Viewport) -> None:
        self.session = session
        self.state: EditState = session.state
        self.view = view

    # ------------------------------------------------------------------ insert / delete

    def _edit(self, index: int, edit: Any, *args: Any) -> Any:
        """``edit(spec of curve index, *args)``; None (with the reason as status) if refused."""
        try:
            return edit(self.scene.curves[index], *args)
        except Refused as why:
            self.status = str(why)
            return None

    def insert_at(self, index: int, t: float) -> bool:
        """Insert a key on curve ``index`` at parameter ``t`` (double-click on the curve).

        Bezier segments are split exactly (de Casteljau) and Hermite tangents rescaled, so
        neither curve changes shape; other kinds get a key at ``curve.evaluate(t)``
        (:func:`operations.insert_key <viewer.app.editor.operations.insert_key>`).
        """
        done = self._edit(index, operations.insert_key, self.session.curve(index), t)
        if done is None:
            return False
        new, position = done
        if self.session.replace_curve(index, new):
            self.selection = Pick(index, position)
            self.status = f"inserted key {position} on curve {index}"
            return True
        return False

    def append_at(self, cursor: np.ndarray) -> bool:
        """Extend the active curve with a key under framebuffer pixel ``cursor``
        (double-click on empty space), if that is within :data:`APPEND_RADIUS` window
        units of one of its end keys or of its selected key: after the last key, before
        the first (open curves) or after the selected key, whichever is nearest.
        Elsewhere it is refused with a status message (Ctrl+drag sketches a new curve)."""
        index = self.active_curve
        if index is None:
            self.status = "no curve to append to: ctrl+drag to sketch one"
            return False
        spec = self.scene.curves[index]
        n, dim = spec.points.shape
        # (key the new one goes next to, the key it goes after: -1 is before the first)
        ends = [(n - 1, n - 1)]
        if not spec.closed:
            ends.append((0, -1))
        selected = self.selection
        if selected is not None and selected.curve == index and not kind_info(
                spec.kind).handles:
            ends.append((selected.key, selected.key))
        keys = np.array([key for key, _ in ends])
        pixels, clip_w = self.view.project(spec.points[keys])
        distance = np.linalg.norm(pixels - cursor, axis=1) / float(self.view.scale().max())
        distance = np.where(clip_w > 0, distance, np.inf)
        nearest = int(np.argmin(distance))
        if not distance[nearest] <= APPEND_RADIUS:
            self.status = (f"double-click within {APPEND_RADIUS:.0f} px of an end of "
                           f"curves[{index}] to extend it (ctrl+drag sketches a new curve)")
            return False
        key, after = ends[nearest]
        point = self.view.cursor_in_plane(cursor, pad3(spec.points[key:key + 1])[0], dim)
        if not np.isfinite(point).all():
            return False
        new, position = operations.append_key(spec, point, after)
        if self.session.replace_curve(index, new):
            self.selection = Pick(index, position)
            self.status = f"{'prepended' if after < 0 else 'appended'} key {position} to " \
                f"curve {index}"
            return True
        return False

    def delete_selected(self) -> bool:
        """Delete the selected key; refused (with a status message) when the curve would
        have too few keys. A Bezier joint goes with its two handles."""
        if self.selection is None:
            self.status = "select a key to delete"
            return False
        index, key = self.selection.curve, self.selection.key
        new = self._edit(index, operations.delete_key, key)
        if new is not None and self.session.replace_curve(index, new):
            self.selection = None
            self.status = f"deleted key {key} of curve {index}"
            return True
        return False

    # ------------------------------------------------------------------ curve edits

    def set_kind(self, kind: str) -> bool:
        """Switch the active curve to ``kind`` (number keys 1-7).

        To Bezier the curve keeps its exact shape; to Hermite from an interpolating kind
        too (:func:`operations.with_kind <viewer.app.editor.operations.with_kind>`). Other
        switches keep the keys and re-fit them.
        """
        index = self.active_curve
        if index is None or kind not in KINDS:
            return False
        if self.scene.curves[index].kind == kind:
            return False
        count = len(self.scene.curves[index].points)
        new = self._edit(index, operations.with_kind, self.session.curve(index), kind)
        if new is not None and self.session.replace_curve(index, new):
            if self.selection is not None and self.selection.key >= len(new.points):
                self.selection = None
            self.status = f"curve {index}: {kind}"
            if len(new.points) != count:     # Bezier: 3 control points a segment
                noun = "control points" if kind_info(kind).handles else "keys"
                self.status += (f" ({count} keys -> {len(new.points)} {noun}, same shape; "
                                "ctrl+z undoes)")
            return True
        return False

    def toggle_closed(self) -> bool:
        """Open or close the active curve (O). A Bezier curve drops or repeats its last
        point to keep 3k (closed) or 3k + 1 (open) control points."""
        index = self.active_curve
        if index is None:
            return False
        new = operations.toggled_closed(self.scene.curves[index])
        ok = self.session.replace_curve(index, new)
        if ok:
            # NB: closing a Bezier curve drops its last point, which may be the selected one.
            if self.selection is not None and self.selection.key >= len(new.points):
                self.selection = None
            self.status = f"curve {index}: {'closed' if new.closed else 'open'}"
        return ok

    def _parameter_value(self, spec: CurveSpec, name: str) -> float:
        key = self.selection.key if self.selection is not None else 0
        return operations.parameter_value(spec, name, key)

    def set_parameter(self, name: str, value: float, snapshot: Snapshot | None = None) -> bool:
        """Set ``tension``, ``bias``, ``continuity``, ``alpha`` or ``width`` of the active
        curve; for Kochanek-Bartels with a selected key, of that key only.

        Values are clamped to their range (``operations.PARAMETER_RANGES``).
        """
        index = self.active_curve
        if index is None or not np.isfinite(value):
            return False
        spec = self.scene.curves[index]
        selected = self.selection is not None and self.selection.curve == index
        done = self._edit(index, operations.with_parameter, name, value,
                          self.selection.key if selected else None)
        if done is None:
            return False
        new, value, per_key = done
        if new == spec:
            return False
        if snapshot is not None:
            snapshot = self.history.reopen(snapshot) or snapshot  # a slider: one undo step
        ok = self.session.replace_curve(index, new, snapshot)
        if ok:
            where = f" key {self.selection.key}" if per_key else ""
            self.status = f"curve {index}{where}: {name} = {value:.2f}"
        return ok

    def step_parameter(self, name: str, direction: float) -> None:
        """One step (0.1, width 0.5) of a parameter up (+1) or down (-1): T, B, C, W keys."""
        index = self.active_curve
        if index is None:
            return
        spec = self.scene.curves[index]
        step = 0.5 if name == "width" else PARAMETER_STEP
        self.set_parameter(name, round(self._parameter_value(spec, name) + direction * step, 6))

    def cycle_alpha(self) -> None:
        """Catmull-Rom parametrization: uniform → centripetal → chordal → uniform (A)."""
        index = self.active_curve
        if index is not None and kind_info(self.scene.curves[index].kind).takes("alpha"):
            alpha = self.scene.curves[index].alpha
            self.set_parameter("alpha", {0.0: 0.5, 0.5: 1.0}.get(alpha, 0.0))
        else:
            self.status = "alpha: select a catmull-rom curve"

    def toggle_overlay(self, name: str) -> None:
        """Show or hide one of ``scene.overlays``' fields (undoable, saved with the scene);
        an automatic one (None) turns to the opposite of what is drawn now."""
        from viewer.layers import overlay_shown

        self.set_overlay(name, not overlay_shown(self.scene, name, self.view.framebuffer_size,
                                                 curves=self.session.curves()))

    def set_overlay(self, name: str, value: bool | None) -> bool:
        """Set one of ``scene.overlays``' fields (None: automatic, where the field allows
        it); undoable. False when it already had that value."""
        if getattr(self.scene.overlays, name) == value:
            return False
        snapshot = self.history.snapshot()
        setattr(self.scene.overlays, name, value)
        self.history.commit(snapshot)
        self.view_changed = True
        return True

    # ------------------------------------------------------------------ selection

    def cycle_curve(self, step: int) -> None:
        """Make the next (+1) or previous (-1) curve current, deselecting ([ and ])."""
        if self.scene.curves:
            self.current_curve = (self.active_curve + step) % len(self.scene.curves)
            self.selection = None

    def deselect(self) -> None:
        self.selection = None

    def select_curve(self, index: int) -> None:
        """Make curve ``index`` current (the panel's curve list), deselecting keys."""
        if 0 <= index < len(self.scene.curves):
            self.current_curve = index
            if self.selection is not None and self.selection.curve != index:
                self.selection = None
            self.view_changed = True

    # ------------------------------------------------------------------ panel edits

    def begin_gesture(self) -> Gesture:
        """Start a continuous edit from a widget: what :meth:`slide_parameter` and
        :meth:`move_selected_key` make of it is one undo step."""
        return self.history.begin()

    def slide_parameter(self, name: str, value: float, gesture: Any = None) -> bool:
        """:meth:`set_parameter` as part of ``gesture`` (a :class:`Gesture` or a slider
        drag): one undo step however often it changes."""
        if gesture is None:
            return self.set_parameter(name, value)
        if not gesture.committed:
            if self.set_parameter(name, value):
                # set_parameter recorded a fresh snapshot; keep the gesture's first one
                self.history.replace_last(gesture.snapshot)
                gesture.committed = True
                return True
            return False
        return self.set_parameter(name, value, gesture.snapshot)

    def move_selected_key(self, position: Sequence[float], gesture: Gesture | None = None
                          ) -> bool:
        """Move the selected key to ``position`` (its coordinates, typed in the panel)."""
        if self.selection is None or self.selection.curve >= len(self.scene.curves):
            self.status = "select a key first"
            return False
        index, key = self.selection.curve, self.selection.key
        spec = self.scene.curves[index]
        position = np.asarray(position, float)
        if position.shape != spec.points[key].shape or not np.isfinite(position).all():
            return False
        snapshot = gesture.snapshot if gesture is not None else self.history.snapshot()
        first = gesture is None or not gesture.committed
        if first:
            spec = self.session.own_spec(index)
        try:
            curve = operations.move_key(spec, key, position)
        except Refused as why:
            self.status = str(why)
            curve = None
        if curve is None:
            if first:
                self.scene.curves[index] = snapshot.state[0][index]
            return False
        if first:
            self._commit_once(snapshot, gesture)
        self.cache.set(index, curve, keys=[key])
        self.status = f"curve {index} key {key}: " + ", ".join(f"{v:.6g}" for v in position)
        return True

    def _commit_once(self, snapshot: Any, gesture: Gesture | None) -> None:
        """Record ``snapshot`` as this edit's undo step, unless ``gesture`` (one continuous
        edit from a widget) already recorded its own: one undo step per gesture."""
        if gesture is None or not gesture.committed:
            self.history.commit(snapshot)
            if gesture is not None:
                gesture.committed = True

    # ---------------------------------------------- surfaces (the panel's Surface section)

    @property
    def active_surface(self) -> int | None:
        """The surface the panel shows: the one whose net point was grabbed last, else the
        first (None without surfaces)."""
        if not self.scene.surfaces:
            return None
        pick = self.surface_selection
        return pick.surface if pick is not None and pick.surface < len(self.scene.surfaces) else 0

    def set_surface_field(self, index: int, name: str, value: Any,
                          gesture: Gesture | None = None) -> bool:
        """Set ``shading``, ``show_net``, ``show_normals``, ``isocurves`` or a kind
        parameter (``tension``, ``bias``, ``continuity``: clamped to their range; ``ends``;
        one value or a pair (u, v)) of ``scene.surfaces[index]``: one undo step (per
        ``gesture``, a slider held);
        False when it already has that value or the value is refused (status says why).

        Examples
        --------
        >>> from viewer.app.editor import Editor
        >>> from viewer.scene import Scene, SurfaceSpec
        >>> x, y = np.mgrid[0:4, 0:4].astype(float)
        >>> editor = Editor(Scene(surfaces=[SurfaceSpec(net=np.dstack([x, y, x * y]))]))
        >>> editor.set_surface_field(0, "shading", "zebra"), editor.scene.surfaces[0].shading
        (True, 'zebra')
        """
        from viewer.scene.schema import SHADINGS

        spec = self.scene.surfaces[index]
        if name == "shading" and value not in SHADINGS:
            self.status = f"refused: unknown shading {value!r}"
            return False
        if name == "isocurves":
            from viewer.scene.schema import MAX_ISOCURVES

            value = tuple(int(n) for n in value)
            if len(value) != 2 or not all(0 <= n <= MAX_ISOCURVES for n in value):
                self.status = f"refused: isocurves are two counts in [0, {MAX_ISOCURVES}]"
                return False
        elif name in ("tension", "bias", "continuity"):
            # NB: one value, or a pair (u, v): each direction its own.
            low, high = operations.PARAMETER_RANGES[name]
            values = np.atleast_1d(np.asarray(value, dtype=float))
            if not np.isfinite(values).all():
                return False
            clamped = tuple(min(max(float(v), low), high) for v in values)
            value = clamped[0] if len(clamped) == 1 or clamped[0] == clamped[1] else clamped
        elif name == "ends" and not isinstance(value, str):
            value = tuple(value)
            value = value[0] if value[0] == value[1] else value
        elif name not in ("shading", "show_net", "show_normals", "ends"):
            raise ValueError(f"{name}: not a surface field the panel sets")
        if getattr(spec, name) == value:
            return False
        snapshot = gesture.snapshot if gesture is not None else self.history.snapshot()
        before = getattr(spec, name)
        setattr(spec, name, value)
        if name in ("tension", "bias", "continuity", "ends"):
            try:
                spec.to_surfaces(self.scene)
            except ValueError as why:
                setattr(spec, name, before)
                self.status = f"refused: {why}"
                return False
        self._commit_once(snapshot, gesture)
        self.cache.update()     # NB: the document finds the change (a new revision)
        self.view_changed = True
        return True

    def move_selected_net_point(self, position: Sequence[float],
                                gesture: Gesture | None = None) -> bool:
        """Move the grabbed surface net point (and its patch-set copies) to ``position``
        (its coordinates, typed in the panel); one undo step per ``gesture``."""
        pick = self.surface_selection
        if pick is None or pick.surface >= len(self.scene.surfaces):
            self.status = "grab a net point first"
            return False
        position = np.asarray(position, float)
        if position.shape != (3,) or not np.isfinite(position).all():
            return False
        snapshot = gesture.snapshot if gesture is not None else self.history.snapshot()
        if not surface_edit.move_net_point(self.scene, pick, position):
            return False
        self._commit_once(snapshot, gesture)
        self.cache.update()     # NB: the document finds the change (a new revision)
        self.view_changed = True
        self.status = (f"surface {pick.surface} point {list(pick.index)}: "
                       + ", ".join(f"{v:.6g}" for v in position))
        return True

