"""A Utah-style ``.bpt`` patch model (the teapot, Gumbo) as a scene: one patch-set surface
and a 3D camera framing it. ``splineview model.bpt`` and ``splineview render model.bpt``
open it directly; ``splineview import model.bpt`` writes it as a scene file."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

import splines

from .model import Scene, SurfaceSpec, _framing_camera, read_limited

__all__ = ["scene_from_bpt"]

DEFAULT_SIZE = (800, 600)


def scene_from_bpt(path: str | os.PathLike[str], size: tuple[int, int] | None = None
                   ) -> Scene:
    """The patch model at ``path`` as a scene, validated.

    The surface is a ``"bezier"`` patch set named after the file's stem; the camera frames
    it, z up when the model is flatter along z than along y (as the teapot), else y (a
    model's up axis is not in the file).

    Raises
    ------
    ValueError
        Not a text file, or not a patch model (``splines.parse_bpt``'s message names the
        file and line).
    viewer.scene.SceneError
        Over a patch limit (``docs/limits.md``).

    Examples
    --------
    >>> import tempfile
    >>> lines = ["1", "3 3"] + [f"{i} {j} 0" for i in range(4) for j in range(4)]
    >>> with tempfile.NamedTemporaryFile("w", suffix=".bpt", delete=False) as f:
    ...     _ = f.write("\\n".join(lines))
    >>> scene_from_bpt(f.name).surfaces[0].patches.shape
    (1, 4, 4, 3)
    """
    source = os.fspath(path)
    try:
        text = read_limited(source).decode("utf-8")
    except UnicodeDecodeError as error:
        raise ValueError(f"{source}: not a text file ({error.reason})") from None
    patches = splines.parse_bpt(text, source)
    size = tuple(size) if size else DEFAULT_SIZE
    spec = SurfaceSpec("bezier", patches=patches, name=Path(source).stem)
    camera = _framing_camera(patches.reshape(-1, 3), size)
    extent = np.ptp(patches.reshape(-1, 3), axis=0)
    camera.up = (0.0, 0.0, 1.0) if extent[2] <= extent[1] else (0.0, 1.0, 0.0)
    scene = Scene(size=size, camera=camera, surfaces=[spec])
    scene.validate(source)
    return scene
