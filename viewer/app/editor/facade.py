"""The :class:`Editor`: the one object the window (and the tests) talk to.

It is a composition of two halves that share one :class:`~.state.EditState` (the
selection, the redraw flag):

- the **session** (:mod:`.session`): the scene as a file — its document
  (:mod:`.cache`), undo history (:mod:`.history`), where it saves (:mod:`.files`), the
  recovery copy and autosave (:mod:`.recovery`), the status line and the questions for
  the user;
- the **controller** (:mod:`.controller`): events in — picks (:mod:`.picking`), drags
  (:mod:`.point_drags`, :mod:`.dragging`), sketches (:mod:`.sketch`), the camera
  (:mod:`.camera_control`), the built-in panel's sliders — and the scene edits they make
  (:mod:`.edits`, on :mod:`.operations`), in a view (:mod:`.viewport`).

The editor keeps the names the window, the panel and the tests use, each read from the
part that holds it (:class:`~.state.Shared`), and builds what the window shows from a
narrow state each: the panel's rows (:mod:`.panel`), the overlays (:mod:`.overlays`), the
marker (:mod:`.marker`), the key bindings and their help (:mod:`.keymap`).

Nothing here raises out of an event: a refused edit, a failed save or a failed screenshot
becomes :attr:`Editor.status` and :attr:`Editor.error` (the panel shows both); questions
for the user (save as, open, overwrite, restore a recovery copy) are :attr:`Editor.prompt`,
which the panel answers through :meth:`Editor.answer`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from viewer.scene import Scene

from . import files, keymap, overlays
from .controller import Controller
from .overlays import Primitive
from .posed import timeline_curve
from .session import Session
from .state import EditState, Shared

__all__ = ["Editor"]


class Editor:
    """The editing state of one scene, driven by events.

    Parameters
    ----------
    scene : viewer.scene.Scene
        Edited in place.
    path : str or os.PathLike, optional
        Where the scene came from (:class:`~.session.Session`): a ``.json`` file is the
        scene file Ctrl+S writes; a points file or drawing saves to a ``.json`` beside it;
        unsaved edits go to ``<stem>.recovery.json`` beside it.
    window_size, framebuffer_size : (int, int), optional
        Defaults to ``scene.size`` for both.

    Attributes
    ----------
    session : Session
        The document, history, files and status (``scene``, ``path``, ``history``,
        ``cache``, ``status``, ``error``, ``prompt``, ``notices``, ``close_requested``
        and the file commands are the session's).
    controller : Controller
        Events, drags, sketches, the camera and the edits (``view``, ``picker``,
        ``camera_control``, ``animation``, ``edits``, ``sketch_tolerance``,
        ``covered_left``, ``panel_sliders``, ``show_help``, ``screenshot_requested``
        and the event methods are the controller's, the edits its :class:`~.edits.Edits`').
    state : EditState
        ``selection``, ``surface_selection``, ``current_curve``, ``hover``,
        ``view_changed``.

    Examples
    --------
    >>> from viewer.app.editor import CTRL
    >>> editor = Editor(Scene.demo())
    >>> editor.key("2"); editor.scene.curves[0].kind      # number keys switch the kind
    'hermite'
    >>> editor.key("z", CTRL); editor.scene.curves[0].kind
    'natural'
    """

    # the session's: the scene as a file
    scene = Shared("session")
    source = Shared("session")
    path = Shared("session")
    cache = Shared("session")
    document = Shared("session")
    history = Shared("session")
    status = Shared("session")
    error = Shared("session")
    prompt = Shared("session")
    notices = Shared("session")
    close_requested = Shared("session")
    modified = Shared("session")
    active_curve = Shared("session")
    curve = Shared("session")
    curves = Shared("session")
    take_changes = Shared("session")
    undo = Shared("session")
    redo = Shared("session")
    report_error = Shared("session")
    dismiss_error = Shared("session")
    save = Shared("session")
    save_scene = Shared("session")
    save_as = Shared("session")
    request_save_as = Shared("session")
    request_open = Shared("session")
    request_close = Shared("session")
    answer = Shared("session")
    open = Shared("session")
    restore_recovery = Shared("session")
    # shared by both halves
    selection = Shared("state")
    surface_selection = Shared("state")
    current_curve = Shared("state")
    hover = Shared("state")
    view_changed = Shared("state")
    # the controller's: events, the view, the camera
    view = Shared("controller")
    picker = Shared("controller")
    camera_control = Shared("controller")
    animation = Shared("controller")
    edits = Shared("controller")
    cursor_px = Shared("controller")
    show_help = Shared("controller")
    screenshot_requested = Shared("controller")
    panel_sliders = Shared("controller")
    stroke = Shared("controller")
    covered_left = Shared("controller")
    sketch_tolerance = Shared("controller")
    pick = Shared("controller")
    resize = Shared("controller")
    mouse_down = Shared("controller")
    mouse_move = Shared("controller")
    mouse_up = Shared("controller")
    scroll = Shared("controller")
    frame_all = Shared("controller")
    uncover = Shared("controller")
    toggle_view = Shared("controller")
    set_sketch_tolerance = Shared("controller")
    panel = Shared("controller")
    # the edits (keys, the panel's widgets)
    insert_at = Shared("edits")
    append_at = Shared("edits")
    delete_selected = Shared("edits")
    set_kind = Shared("edits")
    toggle_closed = Shared("edits")
    set_parameter = Shared("edits")
    step_parameter = Shared("edits")
    cycle_alpha = Shared("edits")
    toggle_overlay = Shared("edits")
    set_overlay = Shared("edits")
    cycle_curve = Shared("edits")
    deselect = Shared("edits")
    select_curve = Shared("edits")
    begin_gesture = Shared("edits")
    slide_parameter = Shared("edits")
    move_selected_key = Shared("edits")
    active_surface = Shared("edits")
    set_surface_field = Shared("edits")
    move_selected_net_point = Shared("edits")
    # the view's
    window_size = Shared("view")
    framebuffer_size = Shared("view")
    to_pixels = Shared("view")
    mvp = Shared("view")

    def __init__(
        self,
        scene: Scene,
        path: str | os.PathLike[str] | None = None,
        window_size: Sequence[int] | None = None,
        framebuffer_size: Sequence[int] | None = None,
    ) -> None:
        self.state = EditState()
        self.session = Session(scene, path, self.state)
        window = tuple(int(v) for v in (window_size or scene.size))
        self.controller = Controller(self.session, window, framebuffer_size or window)

    # The marker's state, kept by the animation part.
    playing = property(lambda self: self.animation.playing,
                       lambda self, value: setattr(self.animation, "playing", value))
    marker_visible = property(lambda self: self.animation.visible,
                              lambda self, value: setattr(self.animation, "visible", value))
    speed = property(lambda self: self.animation.speed,
                     lambda self, value: setattr(self.animation, "speed", value))
    phase = property(lambda self: self.animation.phase,
                     lambda self, value: setattr(self.animation, "phase", value))

    # ------------------------------------------------------------------ the recovery copy

    def recovery_path(self) -> Path:
        """Where unsaved edits go: ``<stem>.recovery.json`` beside the scene file."""
        return self.session.recovery.path()

    def check_recovery(self) -> Path | None:
        """If the scene's recovery copy is newer than its file, offer it (:attr:`prompt`
        ``"recovery"``) and return its path."""
        return self.session.recovery.check()

    def discard_recovery(self, path: str | os.PathLike[str] | None = None) -> None:
        """Delete the recovery copy offered (the scene stays as its file has it)."""
        self.session.recovery.discard(path)

    def autosave(self, now: float | None = None) -> Path | None:
        """Write the recovery copy if due (:meth:`Recovery.autosave
        <viewer.app.editor.recovery.Recovery.autosave>`); the path written, if any."""
        return self.session.recovery.autosave(now)

    def close(self) -> str | None:
        """The window is closing: keep unsaved edits in the recovery copy; a message
        saying where, or None when there was nothing to keep."""
        return self.session.recovery.close()

    # ------------------------------------------------------------------ keys, the marker

    def key(self, name: str, mods: int = 0) -> None:
        """A key was pressed: ``name`` is a lowercase letter or digit, or one of ``tab``,
        ``delete``, ``backspace``, ``escape``, ``space``, ``equal``, ``minus``,
        ``left_bracket``, ``right_bracket``; ``mods`` a combination of SHIFT, CTRL, ALT.

        What each key does is :data:`keymap.TABLE <viewer.app.editor.keymap.TABLE>`."""
        binding = keymap.lookup(name, mods)
        if binding is not None:
            getattr(self, binding.action)(*binding.args)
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

    def toggle_playing(self) -> None:
        """Play or pause the marker (space)."""
        self.animation.toggle()

    def marker_faster(self) -> None:
        self.animation.faster()

    def marker_slower(self) -> None:
        self.animation.slower()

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

    # ------------------------------------------------------------------ what to draw

    def toggle_help(self) -> None:
        self.show_help = not self.show_help

    def request_screenshot(self) -> None:
        self.screenshot_requested = True

    def screenshot_saved(self, path: Path) -> None:
        """The window wrote a screenshot to ``path``."""
        self.error = ""
        self.status = f"screenshot {path}"

    def screenshot_folder_problem(self, folder: Path) -> str | None:
        """Why no screenshot can be written in ``folder`` (None when it can)."""
        return files.unwritable(folder / "screenshot.png")

    def help_lines(self) -> list[str]:
        """The help overlay's text (H): every key and gesture (:mod:`.keymap`)."""
        return keymap.help_lines()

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
