"""Open what a user names — a scene file, a points file, a drawing, or the demo — and word
what went wrong in one line.

The command line, the window's ``Open`` and ``python -m viewer.app.window`` all read a
SCENE argument the same way (:func:`load_scene`) and report a failure the same way
(:func:`error_line`: the message, then the limit's hint where there is one). No GL here.

Examples
--------
>>> len(load_scene(None).curves)
6
>>> try:
...     load_scene("missing.json")
... except ValueError as error:
...     print(error_line(error))
missing.json: cannot read: No such file or directory
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

from .model import Scene
from .points import POINTS_SUFFIXES, is_points_file, load_points

__all__ = ["error_line", "load_scene"]


def load_scene(path: str | None, kind: str | None = None, closed: bool = False) -> Scene:
    """The scene named on the command line: a scene file, a points file, a ``.bpt`` patch
    model (:func:`viewer.scene.bpt_import.scene_from_bpt`), or the demo.

    Parameters
    ----------
    path : str or None
        None gives :meth:`viewer.scene.Scene.demo`.
    kind : str, optional
        The curve kind for a points file (default ``catmull-rom``); an error with a scene
        file, whose curves name their own kinds.
    closed : bool
        A closed (periodic) curve through a points file's points; an error otherwise.

    Raises
    ------
    viewer.scene.SceneError, ValueError
        Invalid file or options (the message names the file and place).

    Examples
    --------
    >>> load_scene(None).camera.mode
    '2d'
    """
    if path is None:
        if kind is not None or closed:
            raise ValueError(f"{'--kind' if kind is not None else '--closed'} is for points "
                             "files; no SCENE was given")
        return Scene.demo()
    if is_points_file(path):
        extra = {"closed": True} if closed else {}
        return Scene.from_points(load_points(path), kind=kind or "catmull-rom", source=path,
                                 **extra)
    suffix = Path(path).suffix.lower()
    if suffix == ".bpt":
        from .bpt_import import scene_from_bpt

        if kind is not None or closed:
            raise ValueError(f"{'--kind' if kind is not None else '--closed'} is for points "
                             f"files (.csv, .tsv, .txt, .npy); {path} is a patch model")
        return scene_from_bpt(path)
    if suffix == ".svg" and _svg_importer() is not None:
        return _svg_importer().scene_from_svg(path)
    if suffix not in ("", ".json"):
        known = ".json (scene), " + ", ".join(POINTS_SUFFIXES) + " (points)"
        if _svg_importer() is not None:
            known += ", .svg (drawing)"
        known += ", .bpt (patch model)"
        raise ValueError(f"{path}: unknown file type '{suffix}'; expected {known}")
    if kind is not None or closed:
        option, what = ("--kind", "name their kinds") if kind is not None else (
            "--closed", "say whether they are closed")
        raise ValueError(f"{option} is for points files (.csv, .tsv, .txt, .npy); {path} is a "
                         f"scene file whose curves {what}")
    return Scene.load(path)


def _svg_importer() -> Any:
    """``viewer.scene.svg_import`` where it is installed (SVG drawings as scenes)."""
    if importlib.util.find_spec("viewer.scene.svg_import") is None:
        return None
    from . import svg_import

    return svg_import if hasattr(svg_import, "scene_from_svg") else None


def error_line(error: BaseException) -> str:
    """One line for a user: the error's message, then how to raise a limit it is over.

    An ``OSError`` with a file name reads ``"name: reason"``; a :class:`LimitError` (or a
    :class:`SceneError` made from one) ends with its hint (``"; raise the limit with
    SPLINEVIEW_MAX_FILE_BYTES=N"``); line breaks are folded into spaces.

    Examples
    --------
    >>> error_line(FileNotFoundError(2, "No such file or directory", "a.json"))
    'a.json: No such file or directory'
    """
    message = str(error) or type(error).__name__
    if isinstance(error, OSError) and error.filename and error.strerror:
        message = f"{error.filename}: {error.strerror}"
    hint = getattr(error, "hint", None)
    if hint:
        message += f"; {hint}"
    return " ".join(message.split())
