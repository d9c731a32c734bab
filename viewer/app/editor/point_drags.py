"""The :class:`PointDrags`: a key, a tangent handle or a surface net point grabbed and
dragged — where it goes is :func:`~viewer.app.editor.dragging.drag_target`'s rule, what
changes is :mod:`.operations`' (keys, handles) and :mod:`.surface_edit`'s (net points).

A drag is one undo step, committed on its first change (a click is no edit); a key drag
first replaces the curve's spec by a copy, then moves keys in it and tells the document
which key moved, so nothing is compared or rebuilt but that curve.
"""

from __future__ import annotations

import numpy as np

from . import operations, surface_edit
from .dragging import Drag, drag_target
from .operations import Refused
from .picking import Pick, Picker
from .session import Session
from .state import Shared
from .viewport import Viewport

__all__ = ["PointDrags"]


class PointDrags:
    """Grab and drag the points of a session's scene in a view.

    Parameters
    ----------
    session : Session
        The scene, its history and document.
    view : Viewport
        Window ↔ scene.
    picker : Picker
        Where a picked handle's tip is.

    Examples
    --------
    >>> from viewer.scene import Camera, CurveSpec, Scene
    >>> session = Session(Scene(size=(100, 100), camera=Camera(bounds=(0, 0, 100, 100)),
    ...     curves=[CurveSpec("natural", [[10, 10], [50, 90], [90, 10]])]))
    >>> view = Viewport(session.scene, (100, 100), (100, 100))
    >>> drags = PointDrags(session, view, Picker(session.scene, view, session.cache))
    >>> drag = drags.grab(Pick(0, 1), view.to_pixels(50, 10))
    >>> drags.drag_point(drag, view.to_pixels(60, 20), 0)
    >>> session.scene.curves[0].points[1].round(6).tolist(), session.modified
    ([60.0, 80.0], True)
    """

    scene = Shared("session")
    status = Shared("session")
    history = Shared("session")
    cache = Shared("session")
    selection = Shared("state")
    surface_selection = Shared("state")
    current_curve = Shared("state")
    view_changed = Shared("state")

    def __init__(self, session: Session, view: Viewport, picker: Picker) -> None:
        self.session = session
        self.state = session.state
        self.view = view
        self.picker = picker

    def grab(self, pick: Pick, cursor: np.ndarray) -> Drag:
        """Select what was picked and start dragging it."""
        self.selection = Pick(pick.curve, pick.key)
        self.current_curve = pick.curve
        spec = self.scene.curves[pick.curve]
        if pick.handle is None:
            position = spec.points[pick.key].copy()
        else:
            position = self.picker.handle_tip(pick)[: spec.points.shape[1]]
        key_px = self.view.project(position[None])[0][0]
        return Drag("key" if pick.handle is None else "handle", cursor, cursor,
                    pick=pick, snapshot=self.history.snapshot(),
                    grab_offset=key_px - cursor, depth=self.view.ndc_depth(position),
                    start_position=position)

    def grab_net(self, pick: surface_edit.NetPick, cursor: np.ndarray) -> Drag:
        """Select a surface's net point and start dragging it (with its copies)."""
        self.surface_selection = pick
        position = surface_edit.net_point(self.scene, pick)
        point_px = self.view.project(position[None])[0][0]
        return Drag("net", cursor, cursor, snapshot=self.history.snapshot(),
                    grab_offset=point_px - cursor, depth=self.view.ndc_depth(position),
                    start_position=position, net=pick,
                    copies=surface_edit.net_copies(self.scene, pick))

    def drag_point(self, drag: Drag, cursor: np.ndarray, mods: int) -> None:
        """The dragged key or handle follows the cursor (:func:`drag_target`)."""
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

    def _move_key(self, drag: Drag, position: np.ndarray) -> None:
        index, key = drag.pick.curve, drag.pick.key
        spec = self.scene.curves[index]
        if not drag.committed:
            spec = self.session.own_spec(index)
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
        spec, converted = operations.with_handle(self.scene.curves[index],
                                                 self.session.curve(index),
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

    def drag_net_point(self, drag: Drag, cursor: np.ndarray, mods: int) -> None:
        """A net point follows the cursor by the curve keys' rules (:func:`drag_target`)."""
        if np.array_equal(cursor, drag.start_px):   # NB: a click is no edit (drag_point)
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

