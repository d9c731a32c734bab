"""Tridiagonal solvers for the natural cubic spline, vectorized with numpy.

The natural spline's tangents solve one tridiagonal system. Thomas' algorithm is a
sequential loop over the keys; here the system is solved by cyclic reduction instead:
each level eliminates every other unknown with a handful of whole-array operations, so
the work is O(n) in about ``2 log₂ n`` numpy calls, with no Python loop over keys.
Periodic systems add one Sherman-Morrison correction.
"""

from __future__ import annotations

import numpy as np


def solve_tridiagonal(
    lower: np.ndarray, diagonal: np.ndarray, upper: np.ndarray, rhs: np.ndarray
) -> np.ndarray:
    """Solve ``lower[i] x[i-1] + diagonal[i] x[i] + upper[i] x[i+1] = rhs[i]``.

    Parameters
    ----------
    lower, diagonal, upper : (n,) arrays
        The three diagonals; ``lower[0]`` and ``upper[n-1]`` are ignored.
    rhs : (n,) or (n, k) array
        One or several right-hand sides.

    Returns
    -------
    (n,) or (n, k) array
        The solution. The system must be non-singular; cyclic reduction is stable for the
        diagonally dominant systems splines produce.

    Examples
    --------
    >>> solve_tridiagonal(np.ones(3), np.full(3, 4.0), np.ones(3), np.array([5.0, 6.0, 5.0]))
    array([1., 1., 1.])
    """
    rhs = np.asarray(rhs, dtype=float)
    column = rhs.ndim == 1
    d = rhs.reshape(len(rhs), -1)
    a = np.asarray(lower, dtype=float).copy()
    b = np.asarray(diagonal, dtype=float).copy()
    c = np.asarray(upper, dtype=float).copy()
    a[0] = 0.0
    c[-1] = 0.0
    x = _cyclic_reduction(a, b, c, d)
    return x[:, 0] if column else x


def _cyclic_reduction(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    n = len(b)
    if n == 1:
        return d / b[:, None]
    if n == 2:
        det = b[0] * b[1] - c[0] * a[1]
        return np.stack([(d[0] * b[1] - c[0] * d[1]) / det, (b[0] * d[1] - a[1] * d[0]) / det])
    # Pad to odd length with a decoupled identity row, so the kept (even) unknowns always
    # have both odd neighbours: row 2i is combined with rows 2i-1 and 2i+1.
    if n % 2 == 0:
        a = np.append(a, 0.0)
        b = np.append(b, 1.0)
        c = np.append(c, 0.0)
        d = np.vstack([d, np.zeros((1, d.shape[1]))])
    odd = slice(1, None, 2)
    # Factors that eliminate x[2i-1] and x[2i+1] from row 2i, for the interior even rows.
    alpha = -a[2::2] / b[odd]
    gamma = -c[0:-1:2] / b[odd]
    ea, eb, ec, ed = a[0::2].copy(), b[0::2].copy(), c[0::2].copy(), d[0::2].copy()
    # Row 2i (i >= 1) takes alpha * row (2i-1); row 2i (i < last) takes gamma * row (2i+1).
    eb[1:] += alpha * c[odd]
    ea[1:] = alpha * a[odd]
    ed[1:] += alpha[:, None] * d[odd]
    eb[:-1] += gamma * a[odd]
    ec[:-1] = gamma * c[odd]
    ed[:-1] += gamma[:, None] * d[odd]
    x_even = _cyclic_reduction(ea, eb, ec, ed)
    x = np.empty_like(d)
    x[0::2] = x_even
    x[odd] = (d[odd] - a[odd, None] * x_even[:-1] - c[odd, None] * x_even[1:]) / b[odd, None]
    return x[:n]


def solve_cyclic_tridiagonal(
    lower: np.ndarray, diagonal: np.ndarray, upper: np.ndarray, rhs: np.ndarray
) -> np.ndarray:
    """Solve a periodic tridiagonal system: row 0 couples ``x[n-1]`` through ``lower[0]``,
    row ``n-1`` couples ``x[0]`` through ``upper[n-1]``.

    Sherman-Morrison: the periodic matrix is a plain tridiagonal one plus a rank-one
    corner term, so two plain solves (stacked into one) and a correction give the answer.

    Examples
    --------
    >>> solve_cyclic_tridiagonal(np.ones(4), np.full(4, 4.0), np.ones(4), np.full(4, 6.0))
    array([1., 1., 1., 1.])
    """
    rhs = np.asarray(rhs, dtype=float)
    column = rhs.ndim == 1
    d = rhs.reshape(len(rhs), -1)
    n = len(d)
    a = np.asarray(lower, dtype=float)
    b = np.asarray(diagonal, dtype=float).copy()
    c = np.asarray(upper, dtype=float)
    if n < 3:
        raise ValueError(f"a periodic system needs at least 3 unknowns, got {n}")
    corner_top, corner_bottom = a[0], c[-1]
    gamma = -b[0]
    b[0] -= gamma
    b[-1] -= corner_bottom * corner_top / gamma
    u = np.zeros((n, 1))
    u[0, 0] = gamma
    u[-1, 0] = corner_bottom
    solved = solve_tridiagonal(a, b, c, np.hstack([d, u]))
    y, z = solved[:, :-1], solved[:, -1:]
    # v = [1, 0, ..., 0, corner_top / gamma]
    v_dot_y = y[0] + corner_top / gamma * y[-1]
    v_dot_z = z[0, 0] + corner_top / gamma * z[-1, 0]
    x = y - z * (v_dot_y / (1.0 + v_dot_z))
    return x[:, 0] if column else x


def natural_spline_tangents(
    points: np.ndarray,
    *,
    closed: bool = False,
    start_tangent: np.ndarray | None = None,
    end_tangent: np.ndarray | None = None,
) -> np.ndarray:
    """Tangents ``D`` (per unit of the curve parameter) of the C² cubic spline through ``points``.

    Segment k spans one unit of parameter, so continuity of the second derivative at each
    interior key gives ``D[k-1] + 4 D[k] + D[k+1] = 3 (p[k+1] − p[k-1])``. Ends: natural
    (``P'' = 0``: ``2 D[0] + D[1] = 3 (p[1] − p[0])``), clamped (given tangent), or
    periodic when ``closed``.

    Parameters
    ----------
    points : (n, dim) array
    closed : bool
    start_tangent, end_tangent : (dim,) arrays or None
        Given end tangents (clamped ends); None means a natural end.

    Returns
    -------
    (n, dim) array
    """
    n = len(points)
    lower = np.ones(n)
    diagonal = np.full(n, 4.0)
    upper = np.ones(n)
    if closed:
        rhs = 3.0 * (np.roll(points, -1, axis=0) - np.roll(points, 1, axis=0))
        return solve_cyclic_tridiagonal(lower, diagonal, upper, rhs)
    rhs = np.empty_like(points)
    rhs[1:-1] = 3.0 * (points[2:] - points[:-2])
    if start_tangent is None:
        diagonal[0] = 2.0
        rhs[0] = 3.0 * (points[1] - points[0])
    else:
        diagonal[0], upper[0] = 1.0, 0.0
        rhs[0] = start_tangent
    if end_tangent is None:
        diagonal[-1] = 2.0
        rhs[-1] = 3.0 * (points[-1] - points[-2])
    else:
        diagonal[-1], lower[-1] = 1.0, 0.0
        rhs[-1] = end_tangent
    return solve_tridiagonal(lower, diagonal, upper, rhs)
