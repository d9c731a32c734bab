"""The recovery copy of a :class:`~viewer.app.editor.session.Session`: autosave, the copy
kept at close, the offer of a newer one when a scene opens.

Unsaved edits go to ``<stem>.recovery.json`` beside the scene file
(:func:`files.recovery_path <viewer.app.editor.files.recovery_path>`), written within about
:data:`~viewer.app.editor.files.AUTOSAVE_SECONDS` of every edit and removed once the scene
is saved (or undone back to its saved state).
"""

from __future__ import annotations

import os
import time as _time
from pathlib import Path
from typing import Any

from . import files
from .files import AUTOSAVE_SECONDS, Prompt
from .state import Shared

__all__ = ["Recovery"]


class Recovery:
    """When a session's recovery copy is written, and whether this session wrote it.

    Parameters
    ----------
    session : Session
        Whose scene is kept (its path, prompt, status and revision are read there).

    Attributes
    ----------
    written : bool
        This session wrote the copy (only then is it removed on save or close).
    cost : float
        Seconds the last write took: a slow one waits for the edits to pause.

    Examples
    --------
    >>> from viewer.app.editor import Editor
    >>> from viewer.scene import Scene
    >>> recovery = Editor(Scene.demo()).session.recovery
    >>> recovery.path().name, recovery.autosave(now=0.0)   # nothing edited: nothing written
    ('untitled.recovery.json', None)
    """

    prompt = Shared("session")
    status = Shared("session")

    def __init__(self, session: Any) -> None:
        self.session = session
        self.written = False
        self.cost = 0.0
        self._time = float("-inf")            # when the last copy was written (monotonic)
        self._last_edit_time = float("-inf")
        self._written_revision = self._seen_revision = session.revision()

    def saw(self, revision: tuple[int, int]) -> None:
        """The scene at ``revision`` is on disk (saved, opened or kept): nothing to write."""
        self._written_revision = revision

    def path(self) -> Path:
        """Where unsaved edits go: ``<stem>.recovery.json`` beside the scene file."""
        return files.recovery_path(self.session.path)

    def check(self) -> Path | None:
        """If the scene's recovery copy is newer than its file, offer it
        (:attr:`Session.prompt` ``"recovery"``) and return its path."""
        source = self.session.source
        recovery = files.newer_recovery(source)
        if recovery is None:
            return None
        stamp = _time.strftime("%Y-%m-%d %H:%M:%S",
                               _time.localtime(recovery.stat().st_mtime))
        self.prompt = Prompt("recovery", recovery,
                             f"{recovery.name} (written {stamp}) holds edits newer than "
                             f"{source.name if source else 'this scene'}. "
                             "Restore them?")
        self.status = f"unsaved edits found in {recovery.name}"
        return recovery

    def discard(self, path: str | os.PathLike[str] | None = None) -> None:
        """Delete the recovery copy offered (the scene stays as its file has it)."""
        recovery = Path(path) if path is not None else self.path()
        try:
            recovery.unlink()
        except FileNotFoundError:
            pass
        except OSError as error:
            self.session.report_error(f"could not delete {recovery}: {error}")
            return
        self.status = f"discarded {recovery.name}"

    def remove(self, recovery: Path) -> None:
        """Delete ``recovery`` if this session wrote it."""
        if self.written:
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
        written while a recovery copy is being offered (:attr:`Session.prompt`), so an
        unanswered offer is never overwritten. A failed write is shown as the error.
        """
        session = self.session
        now = _time.monotonic() if now is None else now
        if (self.prompt is not None and self.prompt.kind == "recovery") or \
                session.discard_on_close:
            return None
        revision = session.revision()
        if revision != self._seen_revision:
            self._seen_revision, self._last_edit_time = revision, now
        if revision == self._written_revision:
            return None
        if not session.modified:
            self.remove(self.path())
            self.written = False
            self._written_revision = revision
            return None
        if now - self._time < AUTOSAVE_SECONDS:
            return None
        if (self.cost >= files.AUTOSAVE_BUSY_SECONDS
                and now - self._last_edit_time < files.AUTOSAVE_QUIET_SECONDS):
            return None
        return self._write(now, revision)

    def _write(self, now: float, revision: tuple[int, int]) -> Path | None:
        target = self.path()
        self._time = now
        began = _time.perf_counter()
        try:
            self.session.write_scene(target)
        except (OSError, ValueError) as error:
            self.session.report_error(f"autosave failed: {error}")
            return None
        self.cost = _time.perf_counter() - began
        self._written_revision, self.written = revision, True
        self.session.notice(event="autosave", path=str(target),
                            milliseconds=round(1000 * self.cost, 1))
        return target

    def close(self) -> str | None:
        """The window is closing: with unsaved edits write a recovery copy and return a
        message saying where it is; None when there was nothing to keep (or the edits
        were discarded: the close question's answer)."""
        session = self.session
        if not session.modified or session.discard_on_close:
            self.remove(self.path())
            return None
        target = self.path()
        try:
            session.write_scene(target)
        except (OSError, ValueError) as error:
            return f"splineview: unsaved edits could NOT be kept ({error})"
        self.written = True
        self.saw(session.revision())
        return (f"splineview: unsaved edits were written to {target} "
                f"(the scene file {session.path or '(none)'} is unchanged)")
