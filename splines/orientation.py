"""Orientation along a path: rotation-minimizing, Frenet, or a fixed up vector with banking.

An object travelling a path turns with it. Its frame is a rotation ``R`` whose columns are
where the object's own axes go: **x forward** (the unit tangent), **y** the frame's normal
("up" for the up-vector mode), **z = x × y**; the object's points ``p`` are placed at
``R · (p − origin) + position``.

- ``"rmf"`` (default): rotation-minimizing frames (:func:`splines.analysis.frames`, double
  reflection): no twist about the tangent and no flips where the curvature vanishes. On a
  closed path the frame carried once around comes back turned by the path's holonomy
  angle φ about the tangent; :func:`orientation` takes ``−φ · s / L`` out of the frame at
  arc length ``s`` (of ``L``), so the loop closes without a jump and the twist is spread
  evenly along it.
- ``"frenet"``: the principal normal ``N = P''⊥ / |P''⊥|`` (toward the centre of curvature).
  It flips at inflections, where it is undefined; there (curvature below 1e-9 of the
  path's scale) the rotation-minimizing normal stands in.
- ``"up"``: y is the world ``up`` made perpendicular to the tangent (undefined where the
  path runs along ``up``: the rotation-minimizing normal stands in), rolled about the
  tangent by the bank angle ``atan(a · z / g)`` into the turn — ``a`` the lateral
  acceleration, ``g`` gravity (scene units per second²) — at most ``max_bank`` degrees,
  as a coordinated turn of an aircraft banks.

:func:`quaternions` gives the rotations as unit quaternions ``(x, y, z, w)`` (glTF's
order), each on the same side as the one before, so interpolating them never takes the
long way round.

Examples
--------
>>> import numpy as np
>>> import splines as sp
>>> circle = sp.BSpline([[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], closed=True)
>>> R = orientation(circle, np.linspace(0, 4, 9))
>>> bool(np.allclose(R.transpose(0, 2, 1) @ R, np.eye(3))), bool(np.allclose(R[0], R[-1]))
(True, True)

References
----------
Wang, W., Jüttler, B., Zheng, D., Liu, Y. (2008). Computation of rotation minimizing
frames. ACM Transactions on Graphics 27(1), 2.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from . import analysis

__all__ = ["ORIENTATIONS", "orientation", "quaternions", "rotate_about"]

#: The orientation modes of :func:`orientation`.
ORIENTATIONS = ("rmf", "frenet", "up")


def rotate_about(vectors: np.ndarray, axes: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Rodrigues' rotation of ``vectors`` (n, 3) about unit ``axes`` (n, 3) by ``angles``
    (n,) radians, counter-clockwise looking down the axis.

    Examples
    --------
    >>> rotate_about(np.array([[1.0, 0, 0]]), np.array([[0, 0, 1.0]]), np.array([np.pi / 2]))
    ... # doctest: +NORMALIZE_WHITESPACE
    array([[0., 1., 0.]])
    """
    cos, sin = np.cos(angles)[:, None], np.sin(angles)[:, None]
    along = np.einsum("ij,ij->i", axes, vectors)[:, None] * axes
    out = vectors * cos + np.cross(axes, vectors) * sin + along * (1.0 - cos)
    return np.where(np.abs(out) < 1e-15, 0.0, out)


def _lifted(values: np.ndarray) -> np.ndarray:
    values = np.asarray(values, dtype=np.float64).reshape(len(values), -1)
    if values.shape[1] == 2:
        return np.concatenate([values, np.zeros((len(values), 1))], axis=1)
    return values


def _closed_rmf(curve, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tangent and normal of the RMF with the holonomy spread by arc length."""
    coefficients = curve.coefficients()
    segments = float(curve.segments)
    tangent, normal, _ = analysis.frames(coefficients, np.concatenate([t, [0.0, segments]]))
    start, end = normal[-2], normal[-1]
    axis = tangent[-2]
    holonomy = np.arctan2(np.dot(np.cross(start, end), axis), np.dot(start, end))
    lengths = analysis.lengths_at_parameters(coefficients, t)
    total = float(curve.arc_length()) or 1.0
    tangent, normal = tangent[:-2], normal[:-2]
    return tangent, rotate_about(normal, tangent, -holonomy * lengths / total)


def orientation(curve, t: ArrayLike, mode: str = "rmf", *, up: ArrayLike = (0.0, 1.0, 0.0),
                lateral: ArrayLike | None = None, gravity: float = 9.81,
                max_bank: float = 45.0, size: float | None = None) -> np.ndarray:
    """Rotations ``(n, 3, 3)`` of an object travelling ``curve`` at parameters ``t``.

    Parameters
    ----------
    curve : splines.Curve
        2D curves lie in z = 0.
    t : array_like, shape (n,)
        Parameters in ``[0, segments]``.
    mode : {"rmf", "frenet", "up"}
        See the module docstring.
    up : (3,) array_like
        The world's up for ``mode="up"``.
    lateral : (n, dim) array_like, optional
        Lateral accelerations at ``t`` for banking (``splines.timing.Motion``
        ``.lateral_acceleration``); without them, no bank.
    gravity : float
        Scene units per second², > 0.
    max_bank : float
        Degrees, in [0, 90).
    size : float, optional
        The curve's size where the caller keeps it (``Motion.geometry_scale``), handed to
        ``curve.frames``; computed there when not given.

    Returns
    -------
    ndarray, shape (n, 3, 3)
        Columns: forward (unit tangent), normal, their cross product. Orthonormal,
        determinant +1.

    Examples
    --------
    >>> import splines as sp
    >>> line = sp.HermiteSpline([[0, 0, 0], [1, 0, 0]], [[1, 0, 0], [1, 0, 0]])
    >>> orientation(line, [0.5], "up", up=(0, 0, 1))[0].round(12).tolist()
    [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]
    """
    if mode not in ORIENTATIONS:
        raise ValueError(f"orientation: expected one of {', '.join(ORIENTATIONS)}, got {mode!r}")
    params = np.atleast_1d(np.asarray(t, dtype=np.float64)).reshape(-1)
    if curve.closed and curve.dim == 3:
        tangent, normal = _closed_rmf(curve, params)
    else:
        tangent, normal, _ = curve.frames(params, size=size)
    if mode == "frenet":
        second = _lifted(curve.evaluate(params, nu=2))
        across = second - np.einsum("ij,ij->i", second, tangent)[:, None] * tangent
        norm = np.linalg.norm(across, axis=1)
        scale = float(np.ptp(curve.points, axis=0).max()) or 1.0
        usable = norm > 1e-9 * scale
        normal = np.where(usable[:, None],
                          across / np.where(usable, norm, 1.0)[:, None], normal)
    elif mode == "up":
        normal = _banked_up(tangent, normal, up, lateral, gravity, max_bank)
    side = np.cross(tangent, normal)
    return np.stack([tangent, normal, side], axis=2)


def _banked_up(tangent: np.ndarray, fallback: np.ndarray, up: ArrayLike,
               lateral: ArrayLike | None, gravity: float, max_bank: float) -> np.ndarray:
    world = np.asarray(up, dtype=np.float64)
    if world.shape != (3,) or not np.isfinite(world).all() or not np.linalg.norm(world) > 0:
        raise ValueError(f"up: expected 3 finite numbers, not all zero, got {world.tolist()}")
    if not (np.isfinite(gravity) and gravity > 0):
        raise ValueError(f"gravity: expected a positive number, got {gravity!r}")
    if not (np.isfinite(max_bank) and 0 <= max_bank < 90):
        raise ValueError(f"max_bank: expected degrees in [0, 90), got {max_bank!r}")
    world = world / np.linalg.norm(world)
    normal = world - (tangent @ world)[:, None] * tangent
    norm = np.linalg.norm(normal, axis=1)
    usable = norm > 1e-9
    normal = np.where(usable[:, None], normal / np.where(usable, norm, 1.0)[:, None], fallback)
    if lateral is None:
        return normal
    side = np.cross(tangent, normal)
    across = np.einsum("ij,ij->i", _lifted(lateral), side)
    limit = np.radians(max_bank)
    bank = np.clip(np.arctan2(across, gravity), -limit, limit)
    return rotate_about(normal, tangent, bank)


def quaternions(rotations: ArrayLike) -> np.ndarray:
    """Unit quaternions ``(n, 4)`` as ``(x, y, z, w)`` of rotation matrices ``(n, 3, 3)``,
    each with a non-negative dot product with the one before (no sign flips).

    Shepperd's method: the largest of the four squared components decides which
    formula is used, so every row is well conditioned.

    Examples
    --------
    >>> quarter = np.array([[[0.0, -1, 0], [1, 0, 0], [0, 0, 1]]])   # 90° about z
    >>> quaternions(quarter).round(6).tolist()
    [[0.0, 0.0, 0.707107, 0.707107]]
    """
    m = np.asarray(rotations, dtype=np.float64)
    if m.ndim != 3 or m.shape[1:] != (3, 3):
        raise ValueError(f"rotations: expected shape (n, 3, 3), got {m.shape}")
    trace = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    squares = np.stack([1 + 2 * m[:, 0, 0] - trace, 1 + 2 * m[:, 1, 1] - trace,
                        1 + 2 * m[:, 2, 2] - trace, 1 + trace], axis=1)   # 4·(x², y², z², w²)
    largest = np.argmax(squares, axis=1)
    root = np.sqrt(np.maximum(squares[np.arange(len(m)), largest], 0.0))
    q = np.empty((len(m), 4))
    # Each row: the largest component from its square, the others from off-diagonal sums.
    pairs = {
        0: (root / 2, (m[:, 0, 1] + m[:, 1, 0]), (m[:, 0, 2] + m[:, 2, 0]),
            (m[:, 2, 1] - m[:, 1, 2])),
        1: ((m[:, 0, 1] + m[:, 1, 0]), root / 2, (m[:, 1, 2] + m[:, 2, 1]),
            (m[:, 0, 2] - m[:, 2, 0])),
        2: ((m[:, 0, 2] + m[:, 2, 0]), (m[:, 1, 2] + m[:, 2, 1]), root / 2,
            (m[:, 1, 0] - m[:, 0, 1])),
        3: ((m[:, 2, 1] - m[:, 1, 2]), (m[:, 0, 2] - m[:, 2, 0]), (m[:, 1, 0] - m[:, 0, 1]),
            root / 2),
    }
    for index, parts in pairs.items():
        rows = largest == index
        if not rows.any():
            continue
        denominator = 2.0 * root[rows]   # = 4 · the largest component
        for column, value in enumerate(parts):
            q[rows, column] = value[rows] if column == index else value[rows] / denominator
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    # NB: q and −q are the same rotation; keep consecutive ones in one hemisphere.
    flips = np.concatenate([[False], np.einsum("ij,ij->i", q[1:], q[:-1]) < 0])
    sign = np.where(np.logical_xor.accumulate(flips), -1.0, 1.0)
    return q * sign[:, None]
