"""The scene as the window shows it while ``animation.object`` plays: the object posed.

With ``animation.object`` set, the window draws the moving curve (or surface) itself,
placed rigidly on the path at the timeline's time exactly as ``splineview animate`` places
it (:func:`viewer.export.animate.scene_at`), through the GPU pipeline in 3D with depth,
and with ``animation.camera_path`` the camera on that path. The pose is a *view* of the
scene, never an edit: the editor's scene, its document, undo history, autosave and file
are untouched. :class:`PosedView` keeps a second :class:`viewer.document.Document` over a
shallow copy of the scene that shares every other spec; each new time replaces only the
moving object's spec there and says which keys moved (:meth:`Document.set`), so the
renderer's batch repacks that one curve and nothing else. It is rebuilt from the
editor's scene only when the editor's document changes (an edit).

Example
-------
>>> import numpy as np
>>> from viewer.app.editor import Editor
>>> from viewer.scene import Animation, CurveSpec, Scene
>>> scene = Scene(curves=[CurveSpec("catmull-rom", [[0, 0], [4, 2], [8, 0]]),
...                       CurveSpec("b-spline", [[0, 0], [1, 0], [1, 1], [0, 1]], closed=True)],
...               animation=Animation(curve=0, object={"curve": 1}))
>>> editor = Editor(scene)
>>> view = PosedView()
>>> view.shown(editor) is None            # until the timeline is played or scrubbed
True
>>> editor.scrub(0.0)
>>> shown, document = view.shown(editor)
>>> np.abs(shown.curves[1].points.mean(axis=0)).round(6).tolist()  # centre: path start
[0.0, 0.0]
>>> scene.curves[1].points.mean(axis=0).tolist()            # the scene itself: as it was
[0.5, 0.5]
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from viewer.document import Document

__all__ = ["PosedView", "timeline_curve"]

_TANGENT_FIELDS = ("start_tangent", "end_tangent", "tangents", "tangents_in", "tangents_out")


def timeline_curve(scene: Any, active: int | None) -> int | None:
    """The curve whose pass the timeline runs: the path ``animation.curve`` when the scene
    moves an object (and that curve exists), else the ``active`` curve (the marker's)."""
    animation = scene.animation
    if animation.object is not None and 0 <= animation.curve < len(scene.curves):
        return int(animation.curve)
    return active


class PosedView:
    """What the window draws: the editor's scene, or its posed view while an object moves.

    Attributes
    ----------
    document : viewer.document.Document or None
        The posed view's document (None until the object was first shown).
    """

    def __init__(self) -> None:
        self.document: Document | None = None
        self._source: tuple | None = None     # (document, revision) the view was made from
        self._origin: np.ndarray | None = None
        self._time: float | None = None

    def shown(self, editor: Any) -> tuple[Any, Document] | None:
        """``(scene, document)`` to draw for ``editor`` now, or None to draw the editor's
        own (no moving object, the timeline not played or scrubbed yet, or an object the
        scene no longer has)."""
        from viewer.export.animate import object_origin, poses, scene_at

        scene, source = editor.scene, editor.document
        index = timeline_curve(scene, None)
        if index is None or not editor.animation.visible:
            return None
        kind, which = next(iter(scene.animation.object.items()))
        items = scene.curves if kind == "curve" else getattr(scene, "surfaces", [])
        if not 0 <= which < len(items):
            return None
        if self._source != (source, source.revision) or self.document is None:
            self._rebuild(scene, source)
            self._origin = object_origin(scene)
        seconds = float(editor.animation.time(index))
        if seconds == self._time:          # paused: the last pose stands, nothing to repack
            return self.document.scene, self.document
        self._time = seconds
        motion = editor.animation.motion(index)
        posed = scene_at(scene, 0, poses(scene, np.array([seconds]), motion), self._origin)
        view = self.document.scene
        if kind == "curve":
            self._place_curve(view, which, posed.curves[which])
        else:
            view.surfaces = posed.surfaces
            self.document.reset()
        view.camera = posed.camera
        self.document.take_changes()
        return view, self.document

    def _place_curve(self, view: Any, index: int, placed: Any) -> None:
        """Write the placed keys (and turned tangents) into the view's own copy of the
        moving spec, and tell the document all its keys moved: the batch's moved-keys
        path repacks that one curve. A spec whose arrays change shape (a 2D object lifted
        into a 3D scene) is replaced instead, and rebuilt whole."""
        own = view.curves[index]
        fields = [name for name in ("points", *_TANGENT_FIELDS)
                  if getattr(placed, name, None) is not None]
        if all(np.shape(getattr(own, name, None)) == np.shape(getattr(placed, name))
               for name in fields):
            for name in fields:
                getattr(own, name)[...] = getattr(placed, name)
            self.document.set(index, keys=range(len(own.points)))
        else:
            view.curves[index] = placed
            self.document.set(index)

    def _rebuild(self, scene: Any, source: Any) -> None:
        """The view made again from the editor's scene (after an edit): the same document
        when there is one, so the renderer's batch compares only what changed."""
        curves = list(scene.curves)
        kind, index = next(iter(scene.animation.object.items()))
        if kind == "curve":
            # NB: the view's own arrays for the moving curve: the pose is written into
            # them in place, never into the editor's spec.
            spec = curves[index]
            curves[index] = replace(spec, **{
                name: np.array(getattr(spec, name), dtype=np.float64, copy=True)
                for name in ("points", *_TANGENT_FIELDS) if getattr(spec, name) is not None})
        view = replace(scene, curves=curves,
                       **({"surfaces": list(scene.surfaces)} if hasattr(scene, "surfaces")
                          else {}))
        if self.document is None:
            self.document = Document(view)
        else:
            self.document.scene = view
            self.document.reset()
        self._source = (source, source.revision)
        self._time = None
