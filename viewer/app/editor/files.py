"""Files of the editor: where a scene saves, its recovery copy, and what may be written.

- A scene opened from ``horse.json`` saves there; one opened from a points file or a
  drawing (``horse.csv``, ``horse.svg``) saves to ``horse.json`` beside it, and asks
  before overwriting a ``horse.json`` that it did not open or write itself.
- The recovery copy is ``<stem>.recovery.json`` beside the scene file
  (``untitled.recovery.json`` in the working folder for a scene from no file). The editor
  writes it atomically (:meth:`viewer.scene.Scene.save`) within
  :data:`AUTOSAVE_SECONDS` of an edit, removes it once the scene is saved (or back to
  its saved state), and offers it when a scene is opened whose recovery copy is newer.
- A file without write permission bits, or a folder without them, is *read-only*: the
  editor refuses to write there, even for a user (root) whom the system would let through.

Example
-------
>>> save_target("data/horse.csv"), recovery_path("data/horse.json")
(PosixPath('data/horse.json'), PosixPath('data/horse.recovery.json'))
"""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass
from pathlib import Path

__all__ = ["AUTOSAVE_SECONDS", "AUTOSAVE_BUSY_SECONDS", "AUTOSAVE_QUIET_SECONDS", "Prompt",
           "save_target", "recovery_path", "newer_recovery", "unwritable", "scene_files",
           "SCENE_SUFFIXES"]

#: At most this many seconds pass between an edit and a recovery copy that holds it
#: (plus one turn of the window's event loop, 1/30 s), for scenes that write quickly.
AUTOSAVE_SECONDS = 1.0
#: A recovery write that took this long (10⁵ keys and more) waits for a pause in the
#: edits of :data:`AUTOSAVE_QUIET_SECONDS` instead of interrupting a drag every second.
AUTOSAVE_BUSY_SECONDS = 0.05
AUTOSAVE_QUIET_SECONDS = 0.5

#: Files the Open dialog lists (what ``splineview SCENE`` reads).
SCENE_SUFFIXES = (".json", ".csv", ".tsv", ".txt", ".npy", ".svg")


@dataclass
class Prompt:
    """A question the panel puts to the user.

    ``kind`` is ``"save_as"`` or ``"open"`` (a file name to type; ``path`` is the
    suggestion), ``"overwrite"`` (``path`` exists: write over it?) or ``"recovery"``
    (``path`` is a recovery copy newer than the scene: restore it?) or ``"close"``
    (unsaved edits: save, discard or cancel?). ``message`` says it in words.
    """

    kind: str
    path: Path
    message: str


def save_target(path: str | os.PathLike[str] | None) -> Path | None:
    """The scene file a document opened from ``path`` saves to: itself when it is a
    ``.json`` file, else ``<stem>.json`` beside it; None for no file."""
    if path is None:
        return None
    path = Path(path)
    return path if path.suffix.lower() == ".json" else path.with_suffix(".json")


def recovery_path(path: str | os.PathLike[str] | None) -> Path:
    """``<stem>.recovery.json`` beside ``path`` (``untitled.recovery.json`` for None)."""
    if path is None:
        return Path("untitled.recovery.json")
    path = Path(path)
    return path.with_name(path.stem + ".recovery.json")


def newer_recovery(source: str | os.PathLike[str] | None) -> Path | None:
    """The recovery copy of the scene read from ``source`` if it is newer than
    ``source`` (or ``source`` is gone, or there is none), else None."""
    recovery = recovery_path(save_target(source))
    try:
        saved = recovery.stat().st_mtime_ns
    except OSError:
        return None
    if source is not None:
        try:
            if Path(source).stat().st_mtime_ns >= saved:
                return None
        except OSError:
            pass
    return recovery


def _read_only(path: Path) -> bool:
    try:
        mode = path.stat().st_mode
    except OSError:
        return False
    return not mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH) or not os.access(
        path, os.W_OK)


def unwritable(path: str | os.PathLike[str]) -> str | None:
    """Why ``path`` cannot be written (a read-only file, a read-only or missing folder),
    or None when it looks writable."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        return f"{path} is a folder"
    if path.exists() and _read_only(path):
        return f"{path} is read-only"
    if not folder.is_dir():
        return f"no folder {folder}"
    if _read_only(folder):
        return f"the folder {folder} is read-only"
    return None


def scene_files(folder: str | os.PathLike[str], limit: int = 200) -> list[Path]:
    """Scene, points and drawing files in ``folder`` (recovery copies left out), sorted."""
    try:
        entries = sorted(Path(folder).iterdir())
    except OSError:
        return []
    found = [p for p in entries if p.suffix.lower() in SCENE_SUFFIXES and p.is_file()
             and not p.name.endswith(".recovery.json") and not p.name.startswith(".")]
    return found[:limit]
