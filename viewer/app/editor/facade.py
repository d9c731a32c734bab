"""The :class:`Editor`: the one object the window (and the tests) talk to.

It holds the scene and the editing state (selection, hover, status, requests for the
window) and turns events into calls on its parts, one per concern:

- :mod:`.viewport` — window units ↔ framebuffer pixels ↔ scene points;
- :mod:`.picking` — hit tests of keys, handles and curves;
- :mod:`.camera_control` — orbit, pan, zoom to the cursor, frame all, 2D/3D;
- :mod:`.dragging` — where a dragged key or handle goes;
- :mod:`.operations` — the curve edits (keys, kind, closed, parameters, handles);
- :mod:`.history` — undo and redo;
- :mod:`.cache` — the ``splines`` curves of the specs, per edit;
- :mod:`.keymap` — the key bindings and the help made from them;
- :mod:`.files` — where the scene saves, its recovery copy (autosave), read-only checks;
- :mod:`.sketch` — freehand strokes fitted as Bezier curves;
- :mod:`.panel`, :mod:`.marker`, :mod:`.overlays` — what the window shows.

Nothing here raises out of an event: a refused edit, a failed save or a failed screenshot
becomes :attr:`Editor.status` and :attr:`Editor.error` (the panel shows both); questions
for the user (save as, open, overwrite, restore a recovery copy) are :attr:`Editor.prompt`,
which the panel answers through :meth:`Editor.answer`.
"""

from __future__ import annotations

import copy
import dataclasses
import os
import time as _time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from splines.registry import kind_info
from viewer.scene import KINDS, CurveSpec, Scene
from viewer.scene.opening import error_line, load_scene

from . import files, keymap, operations, overlays, panel, surface_edit
from .cache import CurveCache
from .camera_control import CameraController
from .constants import APPEND_RADIUS, DOUBLE_CLICK_SECONDS, LEFT, MIDDLE, PARAMETER_STEP
from .dragging import Drag, drag_target
from .files import AUTOSAVE_SECONDS, Prompt
from .history import Gesture, History, Snapshot
from .keymap import DRAG_PAN, DRAG_SKETCH
from .marker import AnimationMarker
from .operations import Refused
from .overlays import Primitive
from .panel import PanelRow
from .picking import Pick, Picker
from .posed import timeline_curve
from .sketch import SKETCH_COLORS, SKETCH_TOLERANCE_PX, SKETCH_TOLERANCE_RANGE, Stroke, fit_stroke
from .viewport import Viewport, pad3

__all__ = ["Editor"]


class Editor:
    """The editing state of one scene, driven by events.

    Parameters
    ----------
    scene : viewer.scene.Scene
        Edited in place.
    path : str or os.PathLike, optional
        Where the scene came from. A ``.json`` file is the scene file Ctrl+S writes
        (atomically); a points file or drawing (``horse.csv``) saves to ``horse.json``
        beside it (asking before overwriting one it did not write). Unsaved edits go to
        ``<stem>.recovery.json`` beside it (:meth:`autosave`, :meth:`close`).
    window_size, framebuffer_size : (int, int), optional
        Defaults to ``scene.size`` for both.

    Attributes
    ----------
    selection : Pick or None
        The selected key (and the curve that number keys and parameters act on).
    current_curve : int
        The curve edits act on when no key is selected.
    hover : Pick or None
        What a click at the cursor would pick.
    status : str
        The last message (saved, refused edits ...), shown in the panel.
    error : str
        The last failure (a save or screenshot that did not happen), shown in the panel
        until :meth:`dismiss_error` or the next success.
    prompt : Prompt or None
        A question for the user (:mod:`.files`), answered with :meth:`answer`.
    sketch_tolerance : float
        Fitting tolerance of sketched curves, in window units (pixels).
    notices : list of dict
        What happened to files (``{"event": "save", ...}``), for the window's log; the
        window empties it.
    screenshot_requested, close_requested : bool
        Requests for the window, which resets them.
    view, picker, camera_control, history, cache, animation
        The parts (:class:`Viewport`, :class:`Picker`, :class:`CameraController`,
        :class:`History`, :class:`CurveCache`, :class:`AnimationMarker`).

    Examples
    --------
    >>> from viewer.app.editor import CTRL
    >>> editor = Editor(Scene.demo())
    >>> editor.key("2"); editor.scene.curves[0].kind      # number keys switch the kind
    'hermite'
    >>> editor.key("z", CTRL); editor.scene.curves[0].kind
    'natural'
    """

    def __init__(
        self,
        scene: Scene,
        path: str | os.PathLike[str] | None = None,
        window_size: Sequence[int] | None = None,
        framebuffer_size: Sequence[int] | None = None,
    ) -> None:
        self.scene = scene
        self.source = None if path is None else Path(path)
        self.path = files.save_target(path)
        # Files Ctrl+S may write without asking: the scene file it was opened from.
        self._own_files: set[Path] = set()
        if self.path is not None and self.path == self.source:
            self._own_files.add(self._key(self.path))
        window = tuple(int(v) for v in (window_size or scene.size))
        self.view = Viewport(scene, window, tuple(int(v) for v in (framebuffer_size or window)))
        self.cache = CurveCache(scene)
        self.picker = Picker(scene, self.view, self.cache)
        self.camera_control = CameraController(scene, self.view)
        self.history = History(self._capture, self._apply)
        self.animation = AnimationMarker(self.cache)
        self.selection: Pick | None = None
        #: The surface net point last grabbed (:mod:`.surface_edit`), for the panel.
        self.surface_selection: surface_edit.NetPick | None = None
        self.current_curve = 0
        self.hover: Pick | None = None
        self.status = ""
        self.show_help = False
        self.screenshot_requested = False
        self.close_requested = False
        self.cursor_px = np.zeros(2)
        self.view_changed = True
        self.error = ""
        self.prompt: Prompt | None = None
        self.notices: list[dict[str, Any]] = []
        self.sketch_tolerance = SKETCH_TOLERANCE_PX
        #: False while another panel (the window's ImGui) stands in for :meth:`panel`'s
        #: sliders: then a click there is no slider drag.
        self.panel_sliders = True
        self.stroke: Stroke | None = None
        #: Window units on the left covered by the window's panel: frame all (F, and the
        #: first switch to 3D) frames the keys right of it (ignored above half the width).
        self.covered_left = 0.0
        self._drag: Drag | None = None
        self._last_down: tuple[float, np.ndarray] | None = None
        self._autosaved: tuple[int, int] | None = self._revision()
        self._autosave_time = float("-inf")
        self._autosave_cost = 0.0          # seconds the last recovery write took
        self._seen_revision = self._autosaved
        self._last_edit_time = float("-inf")
        self._recovery_written = False
        self._close_after_save = False     # the close question's "save": close once saved
        self._discard_on_close = False     # its "discard": keep no recovery copy
        #: (scene, the file's camera, the camera uncover() framed): framing beside the
        #: panel is a view, not an edit, so a save keeps the file's camera until the user
        #: moves the view.
        self._framed_on_open: tuple[Scene, Any, Any] | None = None

    # ------------------------------------------------------------------ state out

    @property
    def window_size(self) -> tuple[int, ...]:
        return self.view.window_size

    @property
    def framebuffer_size(self) -> tuple[int, ...]:
        return self.view.framebuffer_size

    @property
    def modified(self) -> bool:
        """True when the scene differs from the last saved (or loaded) state."""
        return self.history.modified

    # The ids of the current and the saved state (a benchmark marks its edits saved).
    @property
    def _state_id(self) -> int:
        return self.history.state_id

    @property
    def _saved_state_id(self) -> int:
        return self.history.saved_state_id

    @_saved_state_id.setter
    def _saved_state_id(self, value: int) -> None:
        self.history.saved_state_id = value

    def curve(self, index: int) -> Any:
        """The ``splines`` curve of ``scene.curves[index]`` (cached until that curve changes)."""
        return self.cache.curve(index)

    def curves(self) -> list[Any]:
        """``spec.to_curve()`` of every curve, cached; pass to ``Renderer.draw(curves=...)``."""
        return self.cache.curves()

    @property
    def document(self) -> CurveCache:
        """The scene's :class:`viewer.document.Document` (what the window draws from)."""
        return self.cache

    def take_changes(self) -> set[int]:
        """Indices of the curves edited since the last call (the window re-uploads those)."""
        return self.cache.take_changes()

    @property
    def active_curve(self) -> int | None:
        """The curve that kind, parameter and closed edits act on (None without curves)."""
        if not self.scene.curves:
            return None
        if self.selection is not None:
            return self.selection.curve
        return min(self.current_curve, len(self.scene.curves) - 1)

    # The marker's state, kept by the animation part.
    playing = property(lambda self: self.animation.playing,
                       lambda self, value: setattr(self.animation, "playing", value))
    marker_visible = property(lambda self: self.animation.visible,
                              lambda self, value: setattr(self.animation, "visible", value))
    speed = property(lambda self: self.animation.speed,
                     lambda self, value: setattr(self.animation, "speed", value))
    phase = property(lambda self: self.animation.phase,
                     lambda self, value: setattr(self.animation, "phase", value))

    # ------------------------------------------------------------------ geometry

    def to_pixels(self, x: float, y: float) -> np.ndarray:
        """Window coordinates (y down) → framebuffer pixels (y up)."""
        return self.view.to_pixels(x, y)

    def mvp(self) -> np.ndarray:
        """Scene → clip space for the current framebuffer, (4, 4)."""
        return self.view.mvp()

    def _unproject(self, pixel: np.ndarray, ndc_z: float) -> np.ndarray:
        return self.view.unproject(pixel, ndc_z)

    def _ndc_depth(self, point: np.ndarray) -> float:
        return self.view.ndc_depth(point)

    def pick(self, x: float, y: float) -> Pick | None:
        """The key or handle nearest to window point ``(x, y)`` within the pick radius.

        Keys come before handles at equal distance. Handles are pickable while the
        tangents overlay is shown.

        Examples
        --------
        >>> from viewer.scene import Camera, CurveSpec
        >>> editor = Editor(Scene(size=(100, 100), camera=Camera(bounds=(0, 0, 100, 100)),
        ...     curves=[CurveSpec("natural", [[10, 10], [50, 90], [90, 10]])]))
        >>> editor.pick(52, 12)
        Pick(curve=0, key=1, handle=None, ghost=False)
        """
        return self.picker.pick(self.to_pixels(x, y))

    # ------------------------------------------------------------------ undo

    def _capture(self) -> Any:
        # NB: the specs themselves, not copies: an edit replaces the spec it changes (a
        # drag first replaces it by a copy, then moves keys in that), so the ones held
        # here stay as they were; an undo step costs a reference per curve. Surfaces are
        # copied: a net drag moves points in place (surface_edit).
        return (tuple(self.scene.curves), copy.copy(self.scene.overlays),
                self.selection, self.current_curve, copy.deepcopy(self.scene.surfaces))

    def _apply(self, state: Any) -> None:
        curves, overlays_, selection, current, surfaces = state
        self.scene.surfaces[:] = copy.deepcopy(surfaces)
        self.scene.curves[:] = curves
        self.scene.overlays = copy.copy(overlays_)
        self.selection, self.current_curve = selection, current
        self.cache.reset()
        self.hover = None

    def undo(self) -> bool:
        """Undo the last edit; False when there is none."""
        done = self.history.undo()
        self.status = "undone" if done else "nothing to undo"
        return done

    def redo(self) -> bool:
        """Redo the last undone edit; False when there is none."""
        done = self.history.redo()
        self.status = "redone" if done else "nothing to redo"
        return done

    def _replace_curve(self, index: int, spec: CurveSpec, snapshot: Snapshot | None = None
                       ) -> bool:
        """Put ``spec`` in place of curve ``index`` if it builds; record the undo step."""
        try:
            curve = spec.to_curve()
        except ValueError as error:
            self.status = f"refused: {error}"
            return False
        self.history.commit(snapshot if snapshot is not None else self.history.snapshot())
        self.scene.curves[index] = spec
        self.cache.set(index, curve)
        return True

    # ------------------------------------------------------------------ events

    def resize(self, window_size: Sequence[int], framebuffer_size: Sequence[int] | None = None
               ) -> None:
        """The window (screen units) or its framebuffer (pixels) changed size.

        A minimized window reports 0 × 0: it is ignored (nothing is drawn then).
        """
        if self.view.resize(window_size, framebuffer_size):
            self.view_changed = True

    def mouse_down(self, x: float, y: float, button: int, mods: int = 0,
                   time: float | None = None) -> None:
        """A button went down at window point ``(x, y)``; ``time`` in seconds detects
        double-clicks."""
        cursor = self.to_pixels(x, y)
        self.cursor_px = cursor
        double = False
        if time is not None:
            if self._last_down is not None:
                last_time, last_px = self._last_down
                double = (time - last_time <= DOUBLE_CLICK_SECONDS
                          and np.linalg.norm(cursor - last_px) <= self.view.pick_radius_px())
            self._last_down = None if double else (time, cursor)
        pick = self.pick(x, y) if button == LEFT else None
        # NB: curve keys come before net points, which come before sliders (as keys do).
        net = (surface_edit.pick_net_point(self.scene, self.view, cursor)
               if button == LEFT and pick is None else None)
        row = None
        if (button == LEFT and pick is None and net is None and not self.show_help
                and self.panel_sliders):
            row = panel.slider_at(self.panel(), x, y)
        if row is not None:
            self._drag = Drag("slider", cursor, cursor, snapshot=self.history.snapshot(),
                              parameter=row.parameter)
            self._slide(row, x)
            return
        if button == LEFT and double:
            self._double_click(cursor)
            return
        if pick is not None:
            self._grab(pick, cursor)
            return
        if net is not None:
            self._grab_net(net, cursor)
            return
        if button == LEFT and mods & DRAG_SKETCH:
            self._drag = Drag("sketch", cursor, cursor)
            self.stroke = Stroke()
            self.stroke.add(cursor)
            return
        if button == MIDDLE or (button == LEFT and mods & DRAG_PAN):
            self._drag = Drag("pan", cursor, cursor)
        elif button == LEFT:
            self._drag = Drag("orbit" if self.scene.camera.mode == "3d" else "pan",
                              cursor, cursor)

    def _grab(self, pick: Pick, cursor: np.ndarray) -> None:
        """Select what was picked and start dragging it."""
        self.selection = Pick(pick.curve, pick.key)
        self.current_curve = pick.curve
        spec = self.scene.curves[pick.curve]
        if pick.handle is None:
            position = spec.points[pick.key].copy()
        else:
            position = self.picker.handle_tip(pick)[: spec.points.shape[1]]
        key_px = self.view.project(position[None])[0][0]
        self._drag = Drag("key" if pick.handle is None else "handle", cursor, cursor,
                          pick=pick, snapshot=self.history.snapshot(),
                          grab_offset=key_px - cursor, depth=self.view.ndc_depth(position),
                          start_position=position)

    def mouse_move(self, x: float, y: float, mods: int = 0) -> None:
        """The cursor moved to window point ``(x, y)`` (buttons held or not)."""
        cursor = self.to_pixels(x, y)
        self.cursor_px = cursor
        drag = self._drag
        if drag is None:
            hover = self.pick(x, y)
            if hover != self.hover:
                self.hover = hover
                self.view_changed = True
            return
        if drag.mode == "slider":
            row = next((r for r in self.panel() if r.parameter == drag.parameter), None)
            if row is not None:
                self._slide(row, x)
        elif drag.mode in ("key", "handle"):
            self._drag_point(drag, cursor, mods)
        elif drag.mode == "net":
            self._drag_net_point(drag, cursor, mods)
        elif drag.mode == "sketch":
            if self.stroke is not None and self.stroke.add(cursor):
                self.view_changed = True
        elif drag.mode == "pan":
            self.camera_control.pan(drag.last_px, cursor)
            self.view_changed = True
        elif drag.mode == "orbit":
            self.camera_control.orbit(cursor - drag.last_px)
            self.view_changed = True
        drag.last_px = cursor

    def mouse_up(self, x: float, y: float, button: int, mods: int = 0) -> None:
        """A button went up: ends any drag (one undo step per drag)."""
        if self._drag is not None:
            self.mouse_move(x, y, mods)
            if self._drag.mode == "sketch":
                self._finish_sketch()
        self._drag = None

    def scroll(self, x: float, y: float, steps: float) -> None:
        """Wheel ``steps`` (positive: away from the user, zoom in) with the cursor at
        window point ``(x, y)``: zoom about the scene point under the cursor."""
        if not np.isfinite(steps) or steps == 0:
            return
        self.camera_control.zoom(self.to_pixels(x, y), steps)
        self.view_changed = True

    def tick(self, seconds: float) -> None:
        """Advance the animation by ``seconds`` of wall time (one lap: the active curve's
        pass, its times or ``animation.duration``; with ``animation.object``, the path's)."""
        index = self._timeline_curve()
        duration = (self.scene.animation.duration if index is None
                    else self.animation.duration(index))
        self.animation.tick(seconds, duration)

    def animation_time(self) -> str | None:
        """The marker's current time on the active curve, ``"1.25 s / 4.00 s"`` (None
        without an active curve); with ``animation.object``, on the path."""
        index = self._timeline_curve()
        return None if index is None else self.animation.time_text(index)

    def scrub(self, seconds: float) -> None:
        """Move the marker to ``seconds`` on the active curve's pass (with
        ``animation.object``: on the path's, where the object then stands)."""
        index = self._timeline_curve()
        if index is not None:
            self.animation.scrub(index, seconds)

    def _timeline_curve(self) -> int | None:
        return timeline_curve(self.scene, self.active_curve)

    def key(self, name: str, mods: int = 0) -> None:
        """A key was pressed: ``name`` is a lowercase letter or digit, or one of ``tab``,
        ``delete``, ``backspace``, ``escape``, ``space``, ``equal``, ``minus``,
        ``left_bracket``, ``right_bracket``; ``mods`` a combination of SHIFT, CTRL, ALT.

        What each key does is :data:`keymap.TABLE <viewer.app.editor.keymap.TABLE>`."""
        binding = keymap.lookup(name, mods)
        if binding is not None:
            getattr(self, binding.action)(*binding.args)
        self.view_changed = True

    # ------------------------------------------------------------------ camera

    def frame_all(self) -> None:
        """Fit the camera to every key (F), keeping the 3D view direction, in the part of
        the window right of :attr:`covered_left` (the window's panel)."""
        if self.camera_control.frame_all(self._covered_fraction()):
            self.view_changed = True

    def uncover(self, rect: Sequence[float]) -> bool:
        """If window rectangle ``rect`` ``(x0, y0, x1, y1)`` (the panel, y down) covers a
        key of the active curve, frame all beside it (:meth:`frame_all`, with
        :attr:`covered_left`); True when the camera moved. The window calls it when it
        opens, so the panel never hides the curve being edited.

        Examples
        --------
        >>> editor = Editor(Scene.demo())      # curve 0 sits in the top-left corner
        >>> editor.covered_left = 266.0
        >>> editor.uncover((8, 8, 258, 363)), editor.uncover((8, 8, 258, 363))
        (True, False)
        """
        index = self.active_curve
        if index is None:
            return False
        pixels, clip_w = self.view.project(self.scene.curves[index].points)
        scale = self.view.scale()
        x = pixels[:, 0] / scale[0]
        y = (self.framebuffer_size[1] - pixels[:, 1]) / scale[1]
        x0, y0, x1, y1 = (float(v) for v in rect)
        covered = (clip_w > 0) & (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
        if not covered.any():
            return False
        original = copy.deepcopy(self.scene.camera)
        self.frame_all()
        if self._framed_on_open is None or self._framed_on_open[0] is not self.scene:
            self._framed_on_open = (self.scene, original, copy.deepcopy(self.scene.camera))
        return True

    def _write_scene(self, target: Path) -> None:
        """Write the scene file; a camera only :meth:`uncover` moved is written as the
        file had it."""
        framed = self._framed_on_open
        if framed is None or framed[0] is not self.scene or self.scene.camera != framed[2]:
            self.cache.save(target)
            return
        shown, self.scene.camera = self.scene.camera, framed[1]
        try:
            self.cache.save(target)
        finally:
            self.scene.camera = shown

    def _covered_fraction(self) -> float:
        """:attr:`covered_left` as a fraction of the width; 0 when it is more than half."""
        fraction = float(self.covered_left) / max(float(self.window_size[0]), 1.0)
        return fraction if 0.0 <= fraction <= 0.5 else 0.0

    def toggle_view(self) -> None:
        """Switch between the 2D top view and the 3D perspective view (Tab).

        Each mode's last camera is kept, so switching back returns to the same view.
        """
        self.camera_control.toggle_view(self._covered_fraction())
        self.view_changed = True

    # ------------------------------------------------------------------ dragging

    def _drag_point(self, drag: Drag, cursor: np.ndarray, mods: int) -> None:
        # NB: a click is no edit: unprojecting the unmoved cursor can differ from the key
        # by a rounding error, which would mark the scene unsaved.
        if np.array_equal(cursor, drag.start_px):
            return
        spec = self.scene.curves[drag.pick.curve]
        try:
            position = drag_target(self.view, self.scene.camera, drag, cursor, mods,
                                   spec.points.shape[1])
        except Refused as why:
            self.status = str(why)
            return
        if not np.isfinite(position).all():
            return
        if drag.mode == "key":
            self._move_key(drag, position)
        else:
            self._move_handle(drag, position)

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
        >>> from viewer.scene import SurfaceSpec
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
        if gesture is None or not gesture.committed:
            self.history.commit(snapshot)
            if gesture is not None:
                gesture.committed = True
        self.cache.update()     # NB: the document finds the change (a new revision)
        self.view_changed = True
        return True

    def _grab_net(self, pick: surface_edit.NetPick, cursor: np.ndarray) -> None:
        """Select a surface's net point and start dragging it (with its copies)."""
        self.surface_selection = pick
        position = surface_edit.net_point(self.scene, pick)
        point_px = self.view.project(position[None])[0][0]
        self._drag = Drag("net", cursor, cursor, snapshot=self.history.snapshot(),
                          grab_offset=point_px - cursor, depth=self.view.ndc_depth(position),
                          start_position=position, net=pick,
                          copies=surface_edit.net_copies(self.scene, pick))

    def _drag_net_point(self, drag: Drag, cursor: np.ndarray, mods: int) -> None:
        """A net point follows the cursor by the curve keys' rules (:func:`drag_target`)."""
        if np.array_equal(cursor, drag.start_px):   # NB: a click is no edit (_drag_point)
            return
        try:
            position = drag_target(self.view, self.scene.camera, drag, cursor, mods, 3)
        except Refused as why:
            self.status = str(why)
            return
        if surface_edit.move_net_point(self.scene, drag.net, position, drag.copies):
            self._begin_drag_edit(drag)
            # NB: the document finds the moved points itself (a new revision: what
            # autosave and the renderer's layers compare).
            self.cache.update()
            self.view_changed = True

    def _begin_drag_edit(self, drag: Drag) -> None:
        if not drag.committed:
            self.history.commit(drag.snapshot)
            drag.committed = True

    def _own_spec(self, index: int) -> CurveSpec:
        """Curve ``index``'s spec, first replaced by a copy of itself (once per edit
        step): the undo history holds the one it had, which must stay as it is."""
        spec = copy.deepcopy(self.scene.curves[index])
        self.scene.curves[index] = spec
        return spec

    def _move_key(self, drag: Drag, position: np.ndarray) -> None:
        index, key = drag.pick.curve, drag.pick.key
        spec = self.scene.curves[index]
        if not drag.committed:
            spec = self._own_spec(index)
        try:
            curve = operations.move_key(spec, key, position)
        except Refused as why:
            self.status = str(why)
            curve = None
        if curve is not None:
            self._begin_drag_edit(drag)
            self.cache.set(index, curve, keys=[key])
        elif not drag.committed:
            self.scene.curves[index] = drag.snapshot.state[0][index]   # no edit after all

    def _move_handle(self, drag: Drag, tip: np.ndarray) -> None:
        index, pick = drag.pick.curve, drag.pick
        spec, converted = operations.with_handle(self.scene.curves[index], self.curve(index),
                                                 pick.key, pick.handle, tip)
        if converted:
            self.status = f"curve {index} is now an explicit Hermite curve"
        try:
            curve = spec.to_curve()
        except ValueError as error:
            self.status = f"refused: {error}"
            return
        self._begin_drag_edit(drag)
        self.scene.curves[index] = spec
        self.cache.set(index, curve)

    # ------------------------------------------------------------------ insert / delete

    def _double_click(self, cursor: np.ndarray) -> None:
        hit = self.picker.curve_hit(cursor)
        if hit is not None:
            self.insert_at(*hit)
        else:
            self.append_at(cursor)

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
        done = self._edit(index, operations.insert_key, self.curve(index), t)
        if done is None:
            return False
        new, position = done
        if self._replace_curve(index, new):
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
        if self._replace_curve(index, new):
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
        if new is not None and self._replace_curve(index, new):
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
        new = self._edit(index, operations.with_kind, self.curve(index), kind)
        if new is not None and self._replace_curve(index, new):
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
        ok = self._replace_curve(index, new)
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
        ok = self._replace_curve(index, new, snapshot)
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

        self.set_overlay(name, not overlay_shown(self.scene, name, self.framebuffer_size,
                                                 curves=self.curves()))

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

    # ------------------------------------------------------------------ selection, requests

    def cycle_curve(self, step: int) -> None:
        """Make the next (+1) or previous (-1) curve current, deselecting ([ and ])."""
        if self.scene.curves:
            self.current_curve = (self.active_curve + step) % len(self.scene.curves)
            self.selection = None

    def deselect(self) -> None:
        self.selection = None

    def toggle_playing(self) -> None:
        """Play or pause the marker (space)."""
        self.animation.toggle()

    def marker_faster(self) -> None:
        self.animation.faster()

    def marker_slower(self) -> None:
        self.animation.slower()

    def toggle_help(self) -> None:
        self.show_help = not self.show_help

    def request_screenshot(self) -> None:
        self.screenshot_requested = True

    def request_close(self) -> None:
        """Ctrl+Q (and the window's close button): close, asking first (:attr:`prompt`
        ``"close"``: save, discard or cancel) while there are unsaved edits. Until the
        answer the recovery copy stays and autosave goes on."""
        if not self.modified:
            self.close_requested = True
            return
        name = self.path.name if self.path else "this scene"
        self.prompt = Prompt("close", self.path or Path("untitled.json"),
                             f"{name} has unsaved edits. Save them before closing?")
        self.status = "close: save, discard or cancel in the panel"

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
            spec = self._own_spec(index)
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
            self.history.commit(snapshot)
            if gesture is not None:
                gesture.committed = True
        self.cache.set(index, curve, keys=[key])
        self.status = f"curve {index} key {key}: " + ", ".join(f"{v:.6g}" for v in position)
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
        if gesture is None or not gesture.committed:
            self.history.commit(snapshot)
            if gesture is not None:
                gesture.committed = True
        self.cache.update()     # NB: the document finds the change (a new revision)
        self.view_changed = True
        self.status = (f"surface {pick.surface} point {list(pick.index)}: "
                       + ", ".join(f"{v:.6g}" for v in position))
        return True

    def select_curve(self, index: int) -> None:
        """Make curve ``index`` current (the panel's curve list), deselecting keys."""
        if 0 <= index < len(self.scene.curves):
            self.current_curve = index
            if self.selection is not None and self.selection.curve != index:
                self.selection = None
            self.view_changed = True

    def set_speed(self, speed: float) -> None:
        """The marker's speed factor (1: one lap in ``scene.animation.duration``)."""
        if np.isfinite(speed):
            self.animation.speed = float(np.clip(speed, 1 / 64, 64.0))

    def set_phase(self, phase: float) -> None:
        """Put the marker at ``phase`` in [0, 1) of the active curve's length (shows it)."""
        if np.isfinite(phase):
            self.animation.phase = float(phase) % 1.0
            self.animation.visible = True
            self.view_changed = True

    def set_sketch_tolerance(self, pixels: float) -> None:
        """The fitting tolerance of sketched curves, in pixels (clamped to the slider's
        range)."""
        if np.isfinite(pixels):
            low, high = SKETCH_TOLERANCE_RANGE
            self.sketch_tolerance = float(np.clip(pixels, low, high))

    # ------------------------------------------------------------------ sketching

    def _finish_sketch(self) -> bool:
        """The button went up on a sketch: fit its stroke and append the curve."""
        stroke, self.stroke = self.stroke, None
        self.view_changed = True
        if stroke is None or len(stroke.pixels) < 2:
            return False
        index = self.active_curve
        if index is not None:
            dim = self.scene.curves[index].points.shape[1]
        else:
            dim = 2 if self.scene.camera.mode == "2d" else 3
        anchor = (np.array(self.scene.camera.target, float) if self.scene.camera.mode == "3d"
                  else np.zeros(3))
        tolerance_px = self.sketch_tolerance * float(self.view.scale().max())
        try:
            spec, deviation = fit_stroke(self.view, stroke, tolerance_px, dim, anchor)
            curve = spec.to_curve()
        except (Refused, ValueError) as why:
            self.status = str(why)
            return False
        number = len(self.scene.curves)
        spec.color = SKETCH_COLORS[number % len(SKETCH_COLORS)]
        spec.width = 3.0
        spec.name = f"sketch {number}"
        self.history.commit(self.history.snapshot())
        self.scene.curves.append(spec)
        self.cache.append(curve)
        self.current_curve, self.selection = number, None
        scale = float(self.view.scale().max())
        self.status = (f"sketched curves[{number}]: {len(spec.points)} keys, "
                       f"{curve.segments} segments, within {deviation / scale:.2f} px")
        return True

    # ------------------------------------------------------------------ files

    @staticmethod
    def _key(path: Path) -> Path:
        """``path`` as compared with the files the editor owns (absolute, links followed)."""
        return Path(os.path.realpath(path))

    def _notice(self, **record: Any) -> None:
        self.notices.append(record)

    def report_error(self, message: str) -> None:
        """A failure to show in the panel (until dismissed or the next success)."""
        self.error = message
        self.status = message

    def dismiss_error(self) -> None:
        self.error = ""

    def save(self, path: str | os.PathLike[str] | None = None) -> Path:
        """Write the scene (atomically, :meth:`Scene.save`) and mark it saved.

        Without a path it goes to :attr:`path` (``untitled.json`` for a scene from no
        file). For scripts: it asks nothing and raises what fails; the window's Ctrl+S
        is :meth:`save_scene`.

        Raises
        ------
        OSError, ValueError
            The file could not be written (also shown as :attr:`error`).
        """
        target = Path(path) if path is not None else (self.path or Path("untitled.json"))
        reason = files.unwritable(target)
        try:
            if reason is not None:
                raise PermissionError(f"cannot save scene: {reason}")
            self._write_scene(target)
        except (OSError, ValueError) as error:
            self.report_error(f"NOT saved: {error}")
            self._notice(event="save", path=str(target), ok=False, status=self.status)
            self._close_after_save = False
            raise
        self._saved(target)
        if self._close_after_save:             # the close question's "save" was answered
            self.close_requested = True
        return target

    def _saved(self, target: Path) -> None:
        stale = self.recovery_path()
        self.path = target
        self._own_files.add(self._key(target))
        self.history.mark_saved()
        self.error = ""
        self.status = f"saved {target}"
        for recovery in {stale, self.recovery_path()}:
            self._remove_recovery(recovery)
        self._autosaved = self._revision()
        self._notice(event="save", path=str(target), ok=True, status=self.status)

    def save_scene(self) -> bool:
        """Ctrl+S: save to :attr:`path`; a scene from no file asks for a name (Save As),
        and a file the editor did not open or write asks before being overwritten.
        A failure is shown in the panel; nothing raises."""
        if self.path is None:
            self.request_save_as()
            return False
        return self.save_as(self.path)

    def save_as(self, path: str | os.PathLike[str]) -> bool:
        """Save to ``path`` (``.json`` added when it has another suffix), asking first
        (:attr:`prompt` ``"overwrite"``) if it exists and is not the editor's own file."""
        text = os.fspath(path).strip()
        if not text:
            self.status = "save as: type a file name"
            return False
        target = Path(os.path.expanduser(text))
        if target.is_dir():       # a folder: the scene's own name in it
            target = target / (self.path.name if self.path else "untitled.json")
        if target.suffix.lower() != ".json":
            target = target.with_name(target.name + ".json")
        if target.exists() and self._key(target) not in self._own_files:
            self.prompt = Prompt("overwrite", target,
                                 f"{target} exists. Overwrite it with this scene?")
            self.status = f"{target.name} exists: overwrite it?"
            return False
        return self._try_save(target)

    def _try_save(self, target: Path) -> bool:
        try:
            self.save(target)
        except (OSError, ValueError):
            return False
        return True

    def request_save_as(self) -> None:
        """Ctrl+Shift+S: ask for a file name in the panel."""
        suggestion = self.path or Path.cwd() / "untitled.json"
        self.prompt = Prompt("save_as", suggestion, "Save the scene as")
        self.status = "save as: type a file name in the panel"

    def request_open(self) -> None:
        """Ctrl+O: ask for a scene, points file or drawing to open, in the panel."""
        folder = (self.source.parent if self.source else Path.cwd())
        self.prompt = Prompt("open", folder, "Open a scene, points file or drawing")
        self.status = "open: choose a file in the panel"

    def answer(self, yes: bool, path: str | os.PathLike[str] | None = None,
               choice: str | None = None) -> None:
        """Answer :attr:`prompt`: ``yes`` to save as / open ``path``, overwrite, restore
        the recovery copy; ``no`` to cancel (for a recovery copy: discard it).

        The ``"close"`` question has three answers, ``choice``: ``"save"`` (``yes``; the
        window closes once saved, after a Save As if the scene has no file),
        ``"discard"`` (close; the recovery copy is deleted) or ``"cancel"`` (``no``).
        """
        prompt, self.prompt = self.prompt, None
        if prompt is None:
            return
        if prompt.kind == "close":
            self._answer_close(choice or ("save" if yes else "cancel"))
            return
        if not yes and prompt.kind in ("save_as", "overwrite"):
            self._close_after_save = False
        if prompt.kind == "recovery":
            self.restore_recovery(prompt.path) if yes else self.discard_recovery(prompt.path)
        elif not yes:
            self.status = "cancelled"
        elif prompt.kind == "overwrite":
            self._try_save(prompt.path)
        elif prompt.kind == "save_as":
            self.save_as(path if path is not None else prompt.path)
        elif prompt.kind == "open":
            self.open(path if path is not None else prompt.path)

    def _answer_close(self, choice: str) -> None:
        if choice == "discard":
            self._discard_on_close = True
            self.close_requested = True
        elif choice == "save":
            self._close_after_save = True
            if self.save_scene():
                self.close_requested = True
            elif self.prompt is None:          # failed (shown as the error): stay open
                self._close_after_save = False
        else:
            self.status = "close cancelled"

    def open(self, path: str | os.PathLike[str]) -> bool:
        """Replace the scene by the one read from ``path`` (a scene file, points file or
        drawing, as ``splineview SCENE`` reads it). Unsaved edits of the current scene
        stay in its recovery copy. A file that does not load changes nothing."""

        path = Path(os.path.expanduser(os.fspath(path)))
        try:
            if path.is_dir():
                raise ValueError(f"{path} is a folder")
            scene = load_scene(os.fspath(path))
        except Exception as error:  # noqa: BLE001 -- any reader's failure: not opened
            self.report_error(f"NOT opened: {error_line(error)}")
            return False
        kept = self.close()
        for name in (f.name for f in dataclasses.fields(Scene)):
            setattr(self.scene, name, getattr(scene, name))
        self.source, self.path = path, files.save_target(path)
        self._own_files = {self._key(path)} if self.path == path else set()
        self.history = History(self._capture, self._apply)
        self.cache.reset()
        self.camera_control._cameras.clear()
        self.selection = self.hover = self.surface_selection = None
        self.current_curve = 0
        self.animation.phase = 0.0
        self._drag, self.stroke = None, None
        self._autosaved, self._recovery_written = self._revision(), False
        self.error = ""
        self.status = f"opened {path}" + (" (unsaved edits of the last scene are in its "
                                          "recovery file)" if kept else "")
        self.view_changed = True
        self.check_recovery()
        self._notice(event="open", path=str(path))
        return True

    def recovery_path(self) -> Path:
        """Where unsaved edits go: ``<stem>.recovery.json`` beside the scene file."""
        return files.recovery_path(self.path)

    def check_recovery(self) -> Path | None:
        """If the scene's recovery copy is newer than its file, offer it
        (:attr:`prompt` ``"recovery"``) and return its path."""
        recovery = files.newer_recovery(self.source)
        if recovery is None:
            return None
        stamp = _time.strftime("%Y-%m-%d %H:%M:%S",
                               _time.localtime(recovery.stat().st_mtime))
        self.prompt = Prompt("recovery", recovery,
                             f"{recovery.name} (written {stamp}) holds edits newer than "
                             f"{self.source.name if self.source else 'this scene'}. "
                             "Restore them?")
        self.status = f"unsaved edits found in {recovery.name}"
        return recovery

    def restore_recovery(self, path: str | os.PathLike[str] | None = None) -> bool:
        """Put the recovery copy's scene in place of this one (an undoable edit; the
        scene file itself is unchanged until saved)."""
        recovery = Path(path) if path is not None else self.recovery_path()
        try:
            restored = Scene.load(recovery)
        except (OSError, ValueError) as error:
            self.report_error(f"NOT restored: {error}")
            return False
        self.history.commit(self.history.snapshot())
        for name in (f.name for f in dataclasses.fields(Scene)):
            setattr(self.scene, name, getattr(restored, name))
        self.camera_control._cameras.clear()
        self.selection = self.hover = self.surface_selection = None
        self.current_curve = 0
        self.cache.reset()
        self._recovery_written = True     # it is this session's recovery copy now
        self.status = f"restored the edits of {recovery.name} (not saved yet)"
        self.view_changed = True
        return True

    def discard_recovery(self, path: str | os.PathLike[str] | None = None) -> None:
        """Delete the recovery copy offered (the scene stays as its file has it)."""
        recovery = Path(path) if path is not None else self.recovery_path()
        try:
            recovery.unlink()
        except FileNotFoundError:
            pass
        except OSError as error:
            self.report_error(f"could not delete {recovery}: {error}")
            return
        self.status = f"discarded {recovery.name}"

    def _revision(self) -> tuple[int, int]:
        """Changes whenever the curves or overlays do (what autosave compares)."""
        return (self.history.state_id, self.cache.revision)

    def _remove_recovery(self, recovery: Path) -> None:
        if self._recovery_written:
            try:
                recovery.unlink()
            except OSError:
                pass

    def autosave(self, now: float | None = None) -> Path | None:
        """Write the recovery copy if the scene changed since the last one; back at the
        saved state remove it. Returns the path written, if any.

        The window calls this every turn of its loop (at least 30 times a second). A
        copy is written at most every :data:`AUTOSAVE_SECONDS`; while edits go on (a drag)
        only if writing is cheap (the last write took under
        :data:`~viewer.app.editor.files.AUTOSAVE_BUSY_SECONDS`), else once the edits
        pause for :data:`~viewer.app.editor.files.AUTOSAVE_QUIET_SECONDS` — so a large
        scene does not stall a drag every second, and every edit is still on disk within
        about 1 s (a large scene: the pause plus one write) of the last one.

        ``now`` is a :func:`time.monotonic` reading (tests pass their own). Nothing is
        written while a recovery copy is being offered (:attr:`prompt`), so an unanswered
        offer is never overwritten. A failed write is shown as :attr:`error`.
        """
        now = _time.monotonic() if now is None else now
        if (self.prompt is not None and self.prompt.kind == "recovery") or self._discard_on_close:
            return None
        revision = self._revision()
        if revision != self._seen_revision:
            self._seen_revision, self._last_edit_time = revision, now
        if revision == self._autosaved:
            return None
        if not self.modified:
            self._remove_recovery(self.recovery_path())
            self._recovery_written = False
            self._autosaved = revision
            return None
        if now - self._autosave_time < AUTOSAVE_SECONDS:
            return None
        if (self._autosave_cost >= files.AUTOSAVE_BUSY_SECONDS
                and now - self._last_edit_time < files.AUTOSAVE_QUIET_SECONDS):
            return None
        target = self.recovery_path()
        self._autosave_time = now
        began = _time.perf_counter()
        try:
            self._write_scene(target)
        except (OSError, ValueError) as error:
            self.report_error(f"autosave failed: {error}")
            return None
        self._autosave_cost = _time.perf_counter() - began
        self._autosaved, self._recovery_written = revision, True
        self._notice(event="autosave", path=str(target),
                     milliseconds=round(1000 * self._autosave_cost, 1))
        return target

    def close(self) -> str | None:
        """The window is closing: with unsaved edits write a recovery copy and return a
        message saying where it is; None when there was nothing to keep (or the edits
        were discarded: the close question's answer)."""
        if not self.modified or self._discard_on_close:
            self._remove_recovery(self.recovery_path())
            return None
        target = self.recovery_path()
        try:
            self._write_scene(target)
        except (OSError, ValueError) as error:
            return f"splineview: unsaved edits could NOT be kept ({error})"
        self._recovery_written = True
        self._autosaved = self._revision()
        return (f"splineview: unsaved edits were written to {target} "
                f"(the scene file {self.path or '(none)'} is unchanged)")

    def screenshot_saved(self, path: Path) -> None:
        """The window wrote a screenshot to ``path``."""
        self.error = ""
        self.status = f"screenshot {path}"

    def screenshot_folder_problem(self, folder: Path) -> str | None:
        """Why no screenshot can be written in ``folder`` (None when it can)."""
        return files.unwritable(folder / "screenshot.png")

    # ------------------------------------------------------------------ what to draw

    def panel(self) -> list[PanelRow]:
        """The panel's rows (kind, parameters with sliders, selection, status).

        Examples
        --------
        >>> [row.text for row in Editor(Scene.demo()).panel()][:2]
        ['curves[0] of 6: natural (open)', '7 keys, 6 segments']
        """
        index = self.active_curve
        return panel.panel_rows(panel.PanelState(
            self.scene, index, self.curve(index).segments if index is not None else 0,
            self.selection, self.speed, self.marker_visible, self.modified, self.status))

    def help_lines(self) -> list[str]:
        """The help overlay's text (H): every key and gesture (:mod:`.keymap`)."""
        return keymap.help_lines()

    def _slide(self, row: PanelRow, x: float) -> None:
        self.slide_parameter(row.parameter, panel.slider_value(row, x), self._drag)

    def marker(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(position, tangent, normal) of the animation marker on the active curve.

        The marker runs the scene's animation timing (:mod:`splines.timing`: the curve's
        times, or constant speed by default) at ``phase`` of the pass, turned by
        ``animation.orientation`` (:mod:`splines.orientation`). Each is (3,).
        """
        index = self.active_curve
        # NB: a scene with a moving object shows the object itself (posed), not the marker.
        if index is None or not self.animation.visible or self.scene.animation.object is not None:
            return None
        return self.animation.frame(index)

    def overlay_layer(self) -> Any:
        """The overlays as a :class:`viewer.layers.Layer` in pixel space (what the window
        draws over the scene)."""
        return overlays.overlay_layer(self._overlay_state())

    def overlay_primitives(self) -> list[Primitive]:
        """What the window draws over the scene, in framebuffer pixels: ghost handles,
        curvature combs, continuity markers, hover and selection rings, the marker
        (:mod:`.overlays`)."""
        return overlays.overlay_primitives(self._overlay_state())

    def _overlay_state(self) -> overlays.OverlayState:
        return overlays.OverlayState(
            self.scene, self.mvp(), self.framebuffer_size, self.picker,
            self.hover, self.selection, self.stroke, self.marker(),
            float(self.view.scale().max()))
