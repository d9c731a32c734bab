"""Surface control nets in the window: pick a net point, drag it (issue 20).

A surface's control points are pickable while its net is shown (the spec's ``show_net``,
the panel's "net" box): otherwise a click on a surface orbits, as anywhere else. A net
point is ``net[i][j]`` of a net surface, or point ``[a][b]`` of patch ``n`` of a patch
set; dragging a patch-set point moves every point of the set equal to it too, so the
patches that share it (an edge or a corner, as the teapot's) stay joined. A surface built
from curves has no net of its own: its curves' keys are dragged instead, and it is
rebuilt from them whenever it is drawn.

Drags follow the curve keys' rules (:func:`viewer.app.editor.dragging.drag_target`): in
the view plane through the point, along the view direction with Alt, snapped with Ctrl.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from viewer.scene import Scene, SurfaceSpec

from .viewport import Viewport

__all__ = ["NetPick", "net_points", "pick_net_point", "net_point", "net_copies",
           "move_net_point"]


@dataclass(frozen=True)
class NetPick:
    """Control point ``index`` of ``scene.surfaces[surface]``: ``(i, j)`` of a net,
    ``(n, a, b)`` of a patch set."""

    surface: int
    index: tuple[int, ...]


def net_points(spec: SurfaceSpec) -> np.ndarray | None:
    """The spec's own control points as an array whose last axis is xyz: the net
    (rows, cols, 3) or the patches (N, 4, 4, 3); None for a surface built from curves."""
    if spec.source is not None:
        return None
    return spec.net if spec.net is not None else spec.patches


def pick_net_point(scene: Scene, viewport: Viewport, cursor: np.ndarray) -> NetPick | None:
    """The shown net point nearest framebuffer pixel ``cursor``, within the pick radius.

    Examples
    --------
    >>> from viewer.scene import Camera
    >>> x, y = np.mgrid[0:4, 0:4].astype(float)
    >>> scene = Scene(size=(200, 200), camera=Camera(mode="3d", eye=(1.5, 1.5, 10),
    ...     target=(1.5, 1.5, 0), up=(0, 1, 0), fov=40.0),
    ...     surfaces=[SurfaceSpec(net=np.dstack([x, y, 0 * x]), show_net=True)])
    >>> view = Viewport(scene, (200, 200), (200, 200))
    >>> pixel = view.project(np.array([[2.0, 1.0, 0.0]]))[0][0]
    >>> pick_net_point(scene, view, pixel + 2)
    NetPick(surface=0, index=(2, 1))
    """
    radius = viewport.pick_radius_px()
    best: tuple[float, NetPick] | None = None
    for number, spec in enumerate(scene.surfaces):
        points = net_points(spec)
        if points is None or not spec.show_net:
            continue
        flat = points.reshape(-1, 3)
        pixels, clip_w = viewport.project(flat)
        with np.errstate(invalid="ignore"):
            distance = np.linalg.norm(pixels - cursor, axis=1)
        distance = np.where((clip_w > 0) & np.isfinite(distance), distance, np.inf)
        nearest = int(np.argmin(distance))
        if distance[nearest] <= radius and (best is None or distance[nearest] < best[0]):
            index = tuple(int(k) for k in np.unravel_index(nearest, points.shape[:-1]))
            best = (float(distance[nearest]), NetPick(number, index))
    return None if best is None else best[1]


def net_point(scene: Scene, pick: NetPick) -> np.ndarray:
    """The picked point's position, (3,) float64 (a copy)."""
    return np.array(net_points(scene.surfaces[pick.surface])[pick.index], dtype=np.float64)


def net_copies(scene: Scene, pick: NetPick) -> np.ndarray:
    """Which of the spec's points move with the picked one: a boolean mask over
    :func:`net_points`' points (the last axis dropped). For a patch set, every point equal
    to it (the copies of a shared edge or corner); for a net, just it. Taken when a drag
    begins, so that passing over another point does not take that one along."""
    points = net_points(scene.surfaces[pick.surface])
    if scene.surfaces[pick.surface].patches is not None:
        return (points == points[pick.index]).all(axis=-1)
    mask = np.zeros(points.shape[:-1], dtype=bool)
    mask[pick.index] = True
    return mask


def move_net_point(scene: Scene, pick: NetPick, position: np.ndarray,
                   copies: np.ndarray | None = None) -> bool:
    """Put the picked point (and its ``copies``, :func:`net_copies` by default) at
    ``position``; False (nothing changed) when it is not finite or already there.

    Examples
    --------
    >>> x, y = np.mgrid[0:4, 0:4].astype(float)
    >>> patch = np.dstack([x, y, 0 * x])
    >>> scene = Scene(surfaces=[SurfaceSpec(patches=[patch, patch + [3, 0, 0]])])
    >>> move_net_point(scene, NetPick(0, (0, 3, 0)), [3.0, 0.0, 1.0])
    True
    >>> scene.surfaces[0].patches[1, 0, 0].tolist()     # the shared corner moved too
    [3.0, 0.0, 1.0]
    """
    position = np.asarray(position, dtype=np.float64)
    points = net_points(scene.surfaces[pick.surface])
    if points is None or not np.isfinite(position).all():
        return False
    if np.array_equal(points[pick.index], position):
        return False
    points[net_copies(scene, pick) if copies is None else copies] = position
    return True
