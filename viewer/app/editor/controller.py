"""The :class:`Controller`: events in (mouse, wheel, keys through the keymap, the clock),
picks, drags, sketches, the camera and the marker out.

Button down picks a key or handle (:mod:`.picking`), else a surface net point, else a
slider of the built-in panel; a drag of what was picked moves it (:mod:`.point_drags`),
a drag of nothing orbits (3D) or pans, Ctrl+drag sketches a curve (:mod:`.sketch`),
a double-click inserts or appends a key (:class:`~viewer.app.editor.edits.Edits`). The
wheel zooms about the cursor (:mod:`.camera_control`). Nothing here raises out of an
event: a refused edit is the session's status.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence

import numpy as np

from . import panel, surface_edit
from .camera_control import CameraController
from .constants import DOUBLE_CLICK_SECONDS, LEFT, MIDDLE
from .dragging import Drag
from .edits import Edits
from .keymap import DRAG_PAN, DRAG_SKETCH
from .marker import AnimationMarker
from .operations import Refused
from .panel import PanelRow
from .picking import Pick, Picker
from .point_drags import PointDrags
from .session import Session
from .sketch import SKETCH_COLORS, SKETCH_TOLERANCE_PX, SKETCH_TOLERANCE_RANGE, Stroke, fit_stroke
from .state import Shared
from .viewport import Viewport

__all__ = ["Controller"]


class Controller:
    """What the pointer, the wheel and the clock do to a session's scene and its view.

    Parameters
    ----------
    session : Session
        The scene edited, its history, document and status.
    window_size, framebuffer_size : (int, int)
        The window in screen units and its framebuffer in pixels.

    Attributes
    ----------
    view, picker, camera_control, animation, drags, edits
        The parts (:class:`Viewport`, :class:`Picker`, :class:`CameraController`,
        :class:`AnimationMarker`, :class:`PointDrags`, :class:`Edits`).
    sketch_tolerance : float
        Fitting tolerance of sketched curves, in window units (pixels).
    panel_sliders : bool
        False while another panel (the window's ImGui) stands in for :meth:`panel`'s
        sliders: then a click there is no slider drag.
    covered_left : float
        Window units on the left covered by the window's panel: frame all (F, and the
        first switch to 3D) frames the keys right of it (ignored above half the width).
    show_help, screenshot_requested : bool
        The help overlay is shown; a screenshot is asked for (the window resets it).

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> controller = Controller(Session(Scene.demo()), (640, 480), (640, 480))
    >>> controller.scroll(320, 240, 1.0); controller.session.modified   # a view, no edit
    False
    """

    scene = Shared("session")
    status = Shared("session")
    history = Shared("session")
    cache = Shared("session")
    active_curve = Shared("session")
    selection = Shared("state")
    current_curve = Shared("state")
    hover = Shared("state")
    view_changed = Shared("state")

    def __init__(self, session: Session, window_size: Sequence[int],
                 framebuffer_size: Sequence[int]) -> None:
        self.session = session
        self.state = session.state
        scene = session.scene
        self.view = Viewport(scene, tuple(int(v) for v in window_size),
                             tuple(int(v) for v in framebuffer_size))
        self.picker = Picker(scene, self.view, session.cache)
        self.camera_control = CameraController(scene, self.view)
        self.animation = AnimationMarker(session.cache)
        self.drags = PointDrags(session, self.view, self.picker)
        self.edits = Edits(session, self.view)
        self.show_help = False
        self.screenshot_requested = False
        self.cursor_px = np.zeros(2)
        self.sketch_tolerance = SKETCH_TOLERANCE_PX
        self.panel_sliders = True
        self.stroke: Stroke | None = None
        self.covered_left = 0.0
        self._drag: Drag | None = None
        self._last_down: tuple[float, np.ndarray] | None = None
        session.on_new_scene = self._new_scene

    def _new_scene(self, opened: bool) -> None:
        """The session replaced the scene: the cameras of each mode are the old scene's;
        a scene opened starts its marker at the beginning, with no drag in flight."""
        self.camera_control.forget_cameras()
        if opened:
            self.animation.phase = 0.0
            self._drag, self.stroke = None, None

    def pick(self, x: float, y: float) -> Pick | None:
        """The key or handle nearest to window point ``(x, y)`` within the pick radius.

        Keys come before handles at equal distance. Handles are pickable while the
        tangents overlay is shown.

        Examples
        --------
        >>> from viewer.app.editor import Editor
        >>> from viewer.scene import Camera, CurveSpec, Scene
        >>> editor = Editor(Scene(size=(100, 100), camera=Camera(bounds=(0, 0, 100, 100)),
        ...     curves=[CurveSpec("natural", [[10, 10], [50, 90], [90, 10]])]))
        >>> editor.pick(52, 12)
        Pick(curve=0, key=1, handle=None, ghost=False)
        """
        return self.picker.pick(self.view.to_pixels(x, y))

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
        cursor = self.view.to_pixels(x, y)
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
            self._drag = self.drags.grab(pick, cursor)
            return
        if net is not None:
            self._drag = self.drags.grab_net(net, cursor)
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

    def _double_click(self, cursor: np.ndarray) -> None:
        hit = self.picker.curve_hit(cursor)
        if hit is not None:
            self.edits.insert_at(*hit)
        else:
            self.edits.append_at(cursor)

    def mouse_move(self, x: float, y: float, mods: int = 0) -> None:
        """The cursor moved to window point ``(x, y)`` (buttons held or not)."""
        cursor = self.view.to_pixels(x, y)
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
            self.drags.drag_point(drag, cursor, mods)
        elif drag.mode == "net":
            self.drags.drag_net_point(drag, cursor, mods)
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
        self.camera_control.zoom(self.view.to_pixels(x, y), steps)
        self.view_changed = True

    # ------------------------------------------------------------------ sketching

    def set_sketch_tolerance(self, pixels: float) -> None:
        """The fitting tolerance of sketched curves, in pixels (clamped to the slider's
        range)."""
        if np.isfinite(pixels):
            low, high = SKETCH_TOLERANCE_RANGE
            self.sketch_tolerance = float(np.clip(pixels, low, high))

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
        self.session.commit()
        self.scene.curves.append(spec)
        self.session.cache.append(curve)
        self.current_curve, self.selection = number, None
        scale = float(self.view.scale().max())
        self.status = (f"sketched curves[{number}]: {len(spec.points)} keys, "
                       f"{curve.segments} segments, within {deviation / scale:.2f} px")
        return True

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
        >>> from viewer.app.editor import Editor
        >>> from viewer.scene import Scene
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
        y = (self.view.framebuffer_size[1] - pixels[:, 1]) / scale[1]
        x0, y0, x1, y1 = (float(v) for v in rect)
        covered = (clip_w > 0) & (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
        if not covered.any():
            return False
        original = copy.deepcopy(self.scene.camera)
        self.frame_all()
        self.session.framed(original)
        return True

    def _covered_fraction(self) -> float:
        """:attr:`covered_left` as a fraction of the width; 0 when it is more than half."""
        fraction = float(self.covered_left) / max(float(self.view.window_size[0]), 1.0)
        return fraction if 0.0 <= fraction <= 0.5 else 0.0

    def toggle_view(self) -> None:
        """Switch between the 2D top view and the 3D perspective view (Tab).

        Each mode's last camera is kept, so switching back returns to the same view.
        """
        self.camera_control.toggle_view(self._covered_fraction())
        self.view_changed = True

    # ------------------------------------------------------------------ the built-in panel

    def panel(self) -> list[PanelRow]:
        """The panel's rows (kind, parameters with sliders, selection, status).

        Examples
        --------
        >>> from viewer.app.editor import Editor
        >>> from viewer.scene import Scene
        >>> [row.text for row in Editor(Scene.demo()).panel()][:2]
        ['curves[0] of 6: natural (open)', '7 keys, 6 segments']
        """
        index = self.active_curve
        return panel.panel_rows(panel.PanelState(
            self.scene, index, self.session.curve(index).segments if index is not None else 0,
            self.selection, self.animation.speed, self.animation.visible, self.session.modified,
            self.status))

    def _slide(self, row: PanelRow, x: float) -> None:
        self.edits.slide_parameter(row.parameter, panel.slider_value(row, x), self._drag)

