"""The :class:`Session`: one scene as a file — its document, undo history, where it
saves, the recovery copy (:mod:`.recovery`), the status line and the questions for the
user.

The session knows nothing of events or the view: the
:class:`~viewer.app.editor.controller.Controller` turns events into edits, which the
session records (:meth:`Session.replace_curve`, :meth:`Session.commit`). The selection
each undo step restores is the shared :class:`~viewer.app.editor.state.EditState`.
Nothing here raises out of the window's calls: a failed save becomes :attr:`Session.error`
and :attr:`Session.status`; questions (save as, open, overwrite, restore a recovery copy,
close) are :attr:`Session.prompt`, answered with :meth:`Session.answer`.
"""

from __future__ import annotations

import copy
import dataclasses
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from viewer.scene import CurveSpec, Scene
from viewer.scene.opening import error_line, load_scene

from . import files
from .cache import CurveCache
from .files import Prompt
from .history import History, Snapshot
from .recovery import Recovery
from .state import EditState

__all__ = ["Session"]


class Session:
    """The document, history and files of one edited scene.

    Parameters
    ----------
    scene : viewer.scene.Scene
        Edited in place (:meth:`open` and :meth:`restore_recovery` replace its fields).
    path : str or os.PathLike, optional
        Where the scene came from. A ``.json`` file is the scene file Ctrl+S writes
        (atomically); a points file or drawing (``horse.csv``) saves to ``horse.json``
        beside it (asking before overwriting one it did not write). Unsaved edits go to
        ``<stem>.recovery.json`` beside it (:class:`~.recovery.Recovery`).
    state : EditState, optional
        The selection the undo steps record (shared with the editor's other parts).

    Attributes
    ----------
    cache : CurveCache
        The scene's :class:`viewer.document.Document`, told of every edit.
    history : History
        Undo and redo.
    recovery : Recovery
        The recovery copy: autosave, close, the offer of a newer one.
    status, error : str
        The last message, and the last failure (shown until dismissed or a success).
    prompt : Prompt or None
        A question for the user, answered with :meth:`answer`.
    notices : list of dict
        What happened to files, for the window's log (the window empties it).
    close_requested : bool
        The window should close (it resets this).
    on_new_scene : callable (opened: bool) -> None
        Called when :meth:`open` (True) or :meth:`restore_recovery` (False) replaced the
        scene: the view's parts forget what they held of the old one.

    Examples
    --------
    >>> session = Session(Scene.demo())
    >>> spec = session.scene.curves[0]
    >>> session.replace_curve(0, CurveSpec("b-spline", spec.points)), session.modified
    (True, True)
    >>> session.undo(), session.scene.curves[0].kind, session.modified
    (True, 'natural', False)
    """

    def __init__(self, scene: Scene, path: str | os.PathLike[str] | None = None,
                 state: EditState | None = None) -> None:
        self.scene = scene
        self.state = state if state is not None else EditState()
        self.source = None if path is None else Path(path)
        self.path = files.save_target(path)
        # Files Ctrl+S may write without asking: the scene file it was opened from.
        self._own_files: set[Path] = set()
        if self.path is not None and self.path == self.source:
            self._own_files.add(self._key(self.path))
        self.cache = CurveCache(scene)
        self.history = History(self._capture, self._apply)
        self.status = ""
        self.error = ""
        self.prompt: Prompt | None = None
        self.notices: list[dict[str, Any]] = []
        self.close_requested = False
        self.on_new_scene: Callable[[bool], None] = lambda opened: None
        self._close_after_save = False     # the close question's "save": close once saved
        self.discard_on_close = False      # its "discard": keep no recovery copy
        #: (scene, the file's camera, the camera framing beside the panel made): that is a
        #: view, not an edit, so a save keeps the file's camera until the user moves it.
        self._framed_on_open: tuple[Scene, Any, Any] | None = None
        self.recovery = Recovery(self)

    @property
    def modified(self) -> bool:
        """True when the scene differs from the last saved (or loaded) state."""
        return self.history.modified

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
        if self.state.selection is not None:
            return self.state.selection.curve
        return min(self.state.current_curve, len(self.scene.curves) - 1)

    # ------------------------------------------------------------------ undo

    def _capture(self) -> Any:
        # NB: the specs themselves, not copies: an edit replaces the spec it changes (a
        # drag first replaces it by a copy, then moves keys in that), so the ones held
        # here stay as they were; an undo step costs a reference per curve. Surfaces are
        # copied: a net drag moves points in place (surface_edit).
        return (tuple(self.scene.curves), copy.copy(self.scene.overlays),
                self.state.selection, self.state.current_curve,
                copy.deepcopy(self.scene.surfaces))

    def _apply(self, state: Any) -> None:
        curves, overlays_, selection, current, surfaces = state
        self.scene.surfaces[:] = copy.deepcopy(surfaces)
        self.scene.curves[:] = curves
        self.scene.overlays = copy.copy(overlays_)
        self.state.selection, self.state.current_curve = selection, current
        self.cache.reset()
        self.state.hover = None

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

    def commit(self) -> None:
        """An edit follows: record the state before it as one undo step."""
        self.history.commit(self.history.snapshot())

    def replace_curve(self, index: int, spec: CurveSpec, snapshot: Snapshot | None = None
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

    def own_spec(self, index: int) -> CurveSpec:
        """Curve ``index``'s spec, first replaced by a copy of itself (once per edit
        step): the undo history holds the one it had, which must stay as it is."""
        spec = copy.deepcopy(self.scene.curves[index])
        self.scene.curves[index] = spec
        return spec

    # ------------------------------------------------------------------ files

    @staticmethod
    def _key(path: Path) -> Path:
        """``path`` as compared with the files the editor owns (absolute, links followed)."""
        return Path(os.path.realpath(path))

    def notice(self, **record: Any) -> None:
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
            self.write_scene(target)
        except (OSError, ValueError) as error:
            self.report_error(f"NOT saved: {error}")
            self.notice(event="save", path=str(target), ok=False, status=self.status)
            self._close_after_save = False
            raise
        self._saved(target)
        if self._close_after_save:             # the close question's "save" was answered
            self.close_requested = True
        return target

    def _saved(self, target: Path) -> None:
        stale = self.recovery.path()
        self.path = target
        self._own_files.add(self._key(target))
        self.history.mark_saved()
        self.error = ""
        self.status = f"saved {target}"
        for recovery in {stale, self.recovery.path()}:
            self.recovery.remove(recovery)
        self.recovery.saw(self.revision())
        self.notice(event="save", path=str(target), ok=True, status=self.status)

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
            self.restore_recovery(prompt.path) if yes else self.recovery.discard(prompt.path)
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
            self.discard_on_close = True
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
        kept = self.recovery.close()
        self.source, self.path = path, files.save_target(path)
        self._own_files = {self._key(path)} if self.path == path else set()
        self.history = History(self._capture, self._apply)
        self._take_scene(scene, opened=True)
        self.recovery.saw(self.revision())
        self.recovery.written = False
        self.error = ""
        self.status = f"opened {path}" + (" (unsaved edits of the last scene are in its "
                                          "recovery file)" if kept else "")
        self.recovery.check()
        self.notice(event="open", path=str(path))
        return True

    def restore_recovery(self, path: str | os.PathLike[str] | None = None) -> bool:
        """Put the recovery copy's scene in place of this one (an undoable edit; the
        scene file itself is unchanged until saved)."""
        recovery = Path(path) if path is not None else self.recovery.path()
        try:
            restored = Scene.load(recovery)
        except (OSError, ValueError) as error:
            self.report_error(f"NOT restored: {error}")
            return False
        self.commit()
        self._take_scene(restored, opened=False)
        self.recovery.written = True     # it is this session's recovery copy now
        self.status = f"restored the edits of {recovery.name} (not saved yet)"
        return True

    def _take_scene(self, scene: Scene, opened: bool) -> None:
        """Put ``scene``'s fields in the edited scene (which the window's parts hold)."""
        for name in (f.name for f in dataclasses.fields(Scene)):
            setattr(self.scene, name, getattr(scene, name))
        self.cache.reset()
        self.state.forget()
        self.on_new_scene(opened)

    def revision(self) -> tuple[int, int]:
        """Changes whenever the curves or overlays do (what autosave compares)."""
        return (self.history.state_id, self.cache.revision)

    def framed(self, original: Any) -> None:
        """The view framed the scene beside the panel (the camera was ``original``): the
        first such framing of this scene is a view, saved with the file's camera."""
        if self._framed_on_open is None or self._framed_on_open[0] is not self.scene:
            self._framed_on_open = (self.scene, original, copy.deepcopy(self.scene.camera))

    def write_scene(self, target: Path) -> None:
        """Write the scene file; a camera only the framing beside the panel moved
        (:meth:`framed`) is written as the file had it."""
        framed = self._framed_on_open
        if framed is None or framed[0] is not self.scene or self.scene.camera != framed[2]:
            self.cache.save(target)
            return
        shown, self.scene.camera = self.scene.camera, framed[1]
        try:
            self.cache.save(target)
        finally:
            self.scene.camera = shown
