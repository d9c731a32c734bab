"""Fitting curves to points, and simplifying curves: digitizing drawings.

:func:`fit` turns dense points (a stroke, a scanned contour, samples of an outline) into
a curve of one kind with few keys, such that every input point lies within
``tolerance`` of the curve. :func:`simplify` refits an existing curve with fewer keys.

Bezier (``kind="bezier"``) follows Schneider, "An Algorithm for Automatically Fitting
Digitized Curves" (Graphics Gems, 1990), per piece between corners:

1. chord-length parameters ``u_i`` of the points, unit tangents ``t̂₁`` (leaving the first
   point) and ``t̂₂`` (pointing back from the last one);
2. the control points ``[p₀, p₀ + α₁ t̂₁, p₃ + α₂ t̂₂, p₃]`` whose handle lengths
   ``α₁, α₂`` minimize ``Σ |Q(u_i) − d_i|²`` (a 2×2 linear system);
3. while the worst ``|Q(u_i) − d_i|`` is above the tolerance and still falling, Newton
   steps move every ``u_i`` towards the curve point nearest to ``d_i`` and step 2 runs
   again (Schneider does this only within a few tolerances; a vectorized step is cheap,
   and it makes the worst point of step 4 a property of the shape, not of ``u``);
4. otherwise the piece is split at its worst point, with one tangent estimated there for
   both halves (so the joint is G1), and each half is fitted the same way.

Splits made at worst points of poor fits leave uneven pieces, so a sweep afterwards
joins neighbours wherever one cubic over both fits (keeping whichever of two variants
ends with fewer cubics). Tangents come from a least-squares parabola through the points
within ``4 · tolerance`` of arc length, which stays calm on pixel staircases.

Corners are found first: a point where the polyline turns by more than
``corner_angle`` degrees, measured between chords reaching ``4 · tolerance`` along the
polyline on either side (so pixel staircases do not count as corners), is a piece
boundary with a tangent of its own on each side.

The other kinds (``"catmull-rom"`` (uniform), ``"cardinal"``, ``"b-spline"``) are linear
in their keys: ``curve(t) = A · keys``. Given breakpoints along the points' arc length
(the ends and the corners among them), the keys that minimize ``Σ |curve(t_i) − d_i|²``
are one solve of the normal equations ``AᵀA keys = Aᵀd``; Newton steps then
reparameterize the ``t_i`` and the solve repeats. The number of keys in each stretch
between corners is searched (grown by the error, then bisected down) for the fewest
that fit. Keys are spread almost evenly along the arc length (a uniform kind follows
uneven keys poorly), a little denser where the curve bends. At a corner a B-spline gets
a triple key (an exact corner between two straight bits); an interpolating kind gets
its key on the corner and two close neighbours.

Before any of this, an edge of the input more than three times as long as the median
spacing (five for Bezier) — a straight stretch of a font outline or polygon, given by its
two ends — is filled in along its chord at the median spacing, so that the curve follows it
rather than only passing near its ends.

The deviation that is reported (``curve.fit_deviation``) is the largest distance from a
given point to the curve: from the nearest of 32 samples per segment, refined by Newton
steps along the curve.

References
----------
.. [1] P. J. Schneider, "An algorithm for automatically fitting digitized curves",
   Graphics Gems, Academic Press, 1990, pp. 612–626.
"""

from __future__ import annotations

import copy

import numpy as np
from numpy.typing import ArrayLike

from . import _validate
from .curve import Curve
from .kinds import BezierSpline
from .registry import kind_info

#: Kinds :func:`fit` can produce.
FIT_KINDS = ("bezier", "catmull-rom", "cardinal", "b-spline")

#: Chords this many tolerances long measure the turning angle and the tangents.
_SUPPORT = 4.0
#: Newton rounds stop after this many in a row that cut the error by less than 3 %: one
#: for a Bezier (its rounds improve steadily), three for the kinds fitted as a whole
#: (where a round can get worse before it gets better).
_PATIENCE_BEZIER = 1
_PATIENCE = 3


# --------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------


def fit(
    points: ArrayLike,
    kind: str = "bezier",
    tolerance: float = 0.5,
    closed: bool = False,
    *,
    corner_angle: float | None = 45.0,
    iterations: int = 32,
    tension: float = 0.0,
) -> Curve:
    """A curve of ``kind`` with few keys, within ``tolerance`` of every one of ``points``.

    Parameters
    ----------
    points : (n, dim) array_like, dim 2 or 3
        Ordered samples of a stroke or outline, n ≥ 2 (3 distinct ones when closed).
        Consecutive repeated points are dropped; so is a last point repeating the first of
        a closed curve.
    kind : {"bezier", "catmull-rom", "cardinal", "b-spline"}
        The kind of the result: :class:`~splines.BezierSpline`, uniform
        :class:`~splines.CatmullRomSpline`, :class:`~splines.CardinalSpline` (with
        ``tension``) or :class:`~splines.BSpline` (natural ends).
    tolerance : float > 0
        Largest distance allowed between an input point and the curve, in the points'
        units.
    closed : bool
        Fit a closed curve (the last point joins the first).
    corner_angle : float or None
        Turning angle in degrees (0–180) above which a point is a corner: a Bezier joint
        with a tangent of its own on each side, or a fixed key for the other kinds.
        ``None`` finds no corners.
    iterations : int ≥ 0
        Most Newton reparameterization rounds per least-squares fit (0: chord-length
        parameters only); a fit stops early once it meets the tolerance or stops improving.
    tension : float
        The cardinal spline's tension (``kind="cardinal"`` only).

    Returns
    -------
    Curve
        Of the requested kind, with the attribute ``fit_deviation`` (float): the largest
        distance from a given point to the curve. It is at most ``tolerance`` except for
        the non-Bezier kinds in pathological input, where it says what was reached.

    Examples
    --------
    >>> import numpy as np
    >>> import splines as sp
    >>> a = np.linspace(0, np.pi, 200)
    >>> arc = np.column_stack([np.cos(a), np.sin(a)]) * 100
    >>> c = sp.fit(arc, tolerance=0.1)
    >>> c.segments, c.fit_deviation <= 0.1
    (2, True)
    >>> sp.fit(arc, kind="b-spline", tolerance=0.1).segments
    20
    """
    tolerance = _positive(tolerance, "tolerance")
    kind = _validate.choice(kind, FIT_KINDS, "kind")
    iterations = _count(iterations, "iterations")
    if corner_angle is not None:
        corner_angle = _validate.scalar(corner_angle, "corner_angle")
        if not 0.0 < corner_angle < 180.0:
            raise ValueError(f"corner_angle: expected degrees in (0, 180), got {corner_angle}")
    tension = _validate.scalar(tension, "tension")
    if tension != 0.0 and not kind_info(kind).takes("tension"):
        raise ValueError(f'tension: only used with kind="cardinal", not {kind!r}')
    given = _distinct_points(points, bool(closed))
    pts = _fill_long_edges(given, bool(closed), _LONG_EDGE[kind])
    corners = (
        np.zeros(0, dtype=np.intp)
        if corner_angle is None
        else _find_corners(pts, bool(closed), _SUPPORT * tolerance, np.radians(corner_angle))
    )
    curve = _fit(pts, kind, tolerance, bool(closed), corners, iterations, tension)
    with np.errstate(under="ignore"):
        curve.fit_deviation = float(_distances_to(curve, given).max())
    return curve


def simplify(curve: Curve, tolerance: float, *, kind: str | None = None) -> Curve:
    """The same shape with fewer keys: every point of ``curve`` stays within ``tolerance``.

    The curve is sampled densely (joints included, at most ``tolerance / 10`` apart) and
    refitted with :func:`fit` to ``0.95 · tolerance``; the distance to the new curve is
    1-Lipschitz along the old one, so samples ``tolerance / 10`` apart bound it between
    them too. Joints where the curve has a corner (G0) stay corners. If the refit has no
    fewer keys (in any kind), misses the tolerance, or cannot be made (a degenerate curve),
    a copy of ``curve`` itself comes back: never more keys than it had.

    Parameters
    ----------
    curve : Curve
        Any kind, 2D or 3D, open or closed.
    tolerance : float > 0
        Largest distance allowed between the old shape and the new one (curve units).
    kind : str, optional
        Kind of the result (one of :data:`FIT_KINDS`); default: the curve's own kind when
        it can be fitted, else ``"bezier"``. A cardinal curve keeps its tension.

    Returns
    -------
    Curve
        With ``fit_deviation``: the largest distance reached from the samples of
        ``curve`` to the result (an upper bound, as in :func:`fit`).

    Examples
    --------
    >>> import numpy as np
    >>> import splines as sp
    >>> a = np.linspace(0, 2 * np.pi, 41)[:-1]
    >>> dense = sp.CatmullRomSpline(np.column_stack([np.cos(a), np.sin(a)]) * 50, closed=True)
    >>> lean = sp.simplify(dense, 0.05)
    >>> len(dense.points), len(lean.points), lean.fit_deviation <= 0.05
    (40, 12, True)
    """
    if not isinstance(curve, Curve):
        raise ValueError(f"curve: expected a splines curve, got {type(curve).__name__}")
    tolerance = _positive(tolerance, "tolerance")
    if kind is None:
        kind = curve.kind if curve.kind in FIT_KINDS else "bezier"
    kind = _validate.choice(kind, FIT_KINDS, "kind")
    tension = float(getattr(curve, "tension", 0.0)) if kind_info(kind).takes("tension") else 0.0
    spacing = tolerance / 10.0
    samples, joints = _dense_samples(curve, spacing)
    corners = joints[_corner_joints(curve)]
    closed = curve.closed
    if closed:
        samples = samples[:-1]
        corners = corners[corners < len(samples)]
    same = copy.copy(curve)
    same.fit_deviation = 0.0
    try:
        pts, kept = _distinct_points(samples, closed, return_index=True)
        corners = np.unique(np.searchsorted(kept, corners).clip(0, len(pts) - 1))
        result = _fit(pts, kind, tolerance - spacing / 2.0, closed, corners, 32, tension)
    except ValueError:
        # NB: a curve the fit cannot take (its samples collapse to too few distinct
        # points: a tiny or degenerate curve) is already as simple as it gets.
        return same
    if len(result.points) >= len(curve.points) or not result.fit_deviation <= tolerance:
        return same
    return result


# --------------------------------------------------------------------------------------
# input
# --------------------------------------------------------------------------------------


def _positive(value: float, name: str) -> float:
    number = _validate.scalar(value, name)
    if number <= 0.0:
        raise ValueError(f"{name}: must be > 0, got {number}")
    return number


def _count(value: int, name: str) -> int:
    if isinstance(value, bool) or int(value) != value or value < 0:
        raise ValueError(f"{name}: expected a whole number ≥ 0, got {value!r}")
    return int(value)


def _distinct_points(points: ArrayLike, closed: bool, return_index: bool = False):
    """Validated points without consecutive repeats (nor a closing repeat when closed)."""
    pts = _validate.points(points, minimum=1)
    scale = float(np.ptp(pts, axis=0).max()) if len(pts) else 0.0
    step = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    keep = np.concatenate([[True], step > 1e-12 * scale])
    if closed and keep.sum() > 1:
        last = np.flatnonzero(keep)[-1]
        if np.linalg.norm(pts[last] - pts[0]) <= 1e-12 * scale:
            keep[last] = False
    index = np.flatnonzero(keep)
    need = 3 if closed else 2
    if len(index) < need:
        if len(pts) < need:
            raise ValueError(
                f"points: a {'closed ' if closed else ''}fit needs at least {need} points, "
                f"got {len(pts)}"
            )
        raise ValueError(
            f"points: only {len(index)} distinct of {len(pts)} points (all at or near "
            f"points[{index[0]}] = {pts[index[0]].tolist()}); a {'closed ' if closed else ''}"
            f"curve needs {need}"
        )
    distinct = np.ascontiguousarray(pts[index])
    return (distinct, index) if return_index else distinct


#: An edge longer than this many times the median spacing of the points is a straight
#: stretch of the outline (font outlines and polygons give only its two ends). NB: the
#: linear kinds need it sooner: least squares leaves their keys between sparse points
#: free (loops, spikes far out), where a Bezier piece's handles are bounded by its points
#: and it only bulges; filling in smooth but unevenly sampled data (a cubic sampled evenly
#: in x, 4× sparser where it is steep) would cost a Bezier fit pieces for nothing.
_LONG_EDGE = {"bezier": 5.0, "catmull-rom": 3.0, "cardinal": 3.0, "b-spline": 3.0}


def _fill_long_edges(pts: np.ndarray, closed: bool, ratio: float = 3.0) -> np.ndarray:
    """The points with the long edges (over ``ratio`` times the median spacing) filled in
    along their chord at the median spacing.

    NB: a fit only answers to its points; where an outline gives a straight stretch as
    its two end points alone, the curve between them is free to wander. Filled in, it
    must follow the edge too. Evenly sampled input is returned as it is.

    Examples
    --------
    >>> _fill_long_edges(np.array([[0.0, 0], [1, 0], [2, 0], [10, 0]]), False)[:, 0].tolist()
    [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]
    """
    ring = np.vstack([pts, pts[:1]]) if closed else pts
    edges = np.diff(ring, axis=0)
    lengths = np.linalg.norm(edges, axis=1)
    spacing = float(np.median(lengths))
    parts = np.where(lengths > ratio * spacing, np.ceil(lengths / spacing), 1.0)
    parts = parts.astype(np.intp)
    if (parts == 1).all():
        return pts
    edge = np.repeat(np.arange(len(edges)), parts)
    first = np.repeat(np.cumsum(parts) - parts, parts)
    fraction = (np.arange(len(edge)) - first) / parts[edge]
    filled = ring[edge] + fraction[:, None] * edges[edge]
    return filled if closed else np.vstack([filled, ring[-1:]])


def _distances_to(curve: Curve, points: np.ndarray) -> np.ndarray:
    """Distance from each point to ``curve``: the nearest of a dense sampling, refined by a
    ternary search over the sample steps on either side of it (robust at corners, where a
    Newton step oscillates across the joint)."""
    per_segment = 32
    t_grid = np.linspace(0.0, curve.segments, curve.segments * per_segment + 1)
    samples = curve.evaluate(t_grid)
    nearest = np.empty(len(points), dtype=np.intp)
    best = np.empty(len(points))
    chunk = max(1, (1 << 22) // max(len(samples), 1))
    for start in range(0, len(points), chunk):  # NB: bounded memory, not a loop per point
        block = points[start : start + chunk]
        squared = ((block[:, None, :] - samples[None, :, :]) ** 2).sum(axis=2)
        nearest[start : start + chunk] = squared.argmin(axis=1)
        best[start : start + chunk] = np.sqrt(squared.min(axis=1))
    step = 1.0 / per_segment
    low, high = t_grid[nearest] - step, t_grid[nearest] + step
    if not curve.closed:
        low, high = np.clip(low, 0.0, curve.segments), np.clip(high, 0.0, curve.segments)

    def distance(t: np.ndarray) -> np.ndarray:  # a closed curve's bracket may cross the seam
        t = t % curve.segments if curve.closed else t
        return np.linalg.norm(curve.evaluate(t) - points, axis=1)

    for _ in range(40):  # (2/3)^40: the bracket shrinks to 1e-7 of a sample step
        a, b = low + (high - low) / 3.0, high - (high - low) / 3.0
        nearer_a = distance(a) < distance(b)
        high = np.where(nearer_a, b, high)
        low = np.where(nearer_a, low, a)
    return np.minimum(best, distance(0.5 * (low + high)))


def _arc_lengths(pts: np.ndarray) -> np.ndarray:
    """Cumulative chord length of a polyline, ``(n,)`` starting at 0."""
    s = np.zeros(len(pts))
    np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1), out=s[1:])
    return s


def _angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Unsigned angle between rows of ``a`` and ``b`` (radians), 0 where either is zero."""
    dot = np.einsum("ij,ij->i", a, b)
    if a.shape[1] == 2:
        cross = np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    else:
        cross = np.linalg.norm(np.cross(a, b), axis=1)
    return np.arctan2(cross, dot)


# --------------------------------------------------------------------------------------
# corners
# --------------------------------------------------------------------------------------


def _turns(pts: np.ndarray, closed: bool, support: float) -> tuple[np.ndarray, np.ndarray]:
    """Turning angle at every point, and the mean length of the two chords measuring it.

    The turn at point i is the angle between the chords from the point ``support`` back
    along the polyline to i and from i to the point ``support`` ahead (the polyline
    wraps when closed; an open one's end points turn by 0).
    """
    n = len(pts)
    s = _arc_lengths(pts)
    index = np.arange(n)
    if closed:
        total = s[-1] + np.linalg.norm(pts[0] - pts[-1])
        s_all = np.concatenate([s - total, s, s + total])
        support = min(support, total / 4.0)
        behind = (np.searchsorted(s_all, s + total - support, side="right") - 1) % n
        ahead = np.searchsorted(s_all, s + total + support, side="left") % n
        valid = np.ones(n, dtype=bool)
    else:
        behind = np.searchsorted(s, s - support, side="right") - 1
        ahead = np.searchsorted(s, s + support, side="left")
        valid = (index > 0) & (index < n - 1)
        behind, ahead = behind.clip(0, n - 1), ahead.clip(0, n - 1)
    # NB: near a sharp turn a chord of length ``support`` may not exist on a short side;
    # the nearest neighbour on that side stands in (never the point itself).
    behind = np.where(behind == index, (index - 1) % n, behind)
    ahead = np.where(ahead == index, (index + 1) % n, ahead)
    back, forth = pts - pts[behind], pts[ahead] - pts
    turn = np.where(valid, _angle_between(back, forth), 0.0)
    span = (np.linalg.norm(back, axis=1) + np.linalg.norm(forth, axis=1)) / 2.0
    return turn, np.maximum(span, 1e-300)


def _find_corners(pts: np.ndarray, closed: bool, support: float, threshold: float) -> np.ndarray:
    """Indices of corners: the sharpest point of each run turning by more than ``threshold``
    (:func:`_turns`), sorted."""
    n = len(pts)
    turn, _ = _turns(pts, closed, support)
    sharp = turn > threshold
    if not sharp.any():
        return np.zeros(0, dtype=np.intp)
    if closed and sharp.all():
        return np.array([int(np.argmax(turn))])
    # Runs of sharp points; a closed curve is rotated to start outside a run.
    shift = int(np.argmin(sharp)) if closed else 0
    rolled = np.roll(sharp, -shift)
    edges = np.diff(np.concatenate([[0], rolled.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    rolled_turn = np.roll(turn, -shift)
    # The sharpest point of each run: sort by (run, turn) and take each run's last.
    run_of = np.repeat(np.arange(len(starts)), stops - starts)
    members = np.flatnonzero(rolled)
    order = np.lexsort((rolled_turn[members], run_of))
    best = members[order[np.cumsum(stops - starts) - 1]]
    return np.sort((best + shift) % n)


# --------------------------------------------------------------------------------------
# tangents
# --------------------------------------------------------------------------------------


def _unit(v: np.ndarray) -> np.ndarray | None:
    length = float(np.linalg.norm(v))
    return v / length if length > 0.0 and np.isfinite(length) else None


def _tangent(piece: np.ndarray, s: np.ndarray, i: int, reach: float, side: int) -> np.ndarray:
    """Unit tangent (in the direction of travel) of the polyline ``piece`` at point ``i``.

    The points within ``reach`` of arc length ahead (``side = 1``), behind (``-1``) or
    both (``0``) get a least-squares quadratic in arc length; its derivative at ``i`` is
    the tangent (exact for points on a parabola, second order for smooth curves, and
    calm on pixel staircases). With fewer than three points the chord stands in.
    """
    n = len(piece)
    lo = i if side == 1 else int(np.searchsorted(s, s[i] - reach, side="left"))
    hi = i if side == -1 else int(np.searchsorted(s, s[i] + reach, side="right")) - 1
    # At least two neighbours on a one-sided window, one on each side of a central one.
    lo = max(0, min(lo, i - (2 if side == -1 else 1 if side == 0 else 0)))
    hi = min(n - 1, max(hi, i + (2 if side == 1 else 1 if side == 0 else 0)))
    window = slice(lo, hi + 1)
    sigma = s[window] - s[i]
    tangent = None
    if hi - lo >= 2:
        scale = float(np.abs(sigma).max())
        x = sigma / scale
        design = np.column_stack([np.ones_like(x), x, x * x])
        coef = np.linalg.lstsq(design, piece[window], rcond=None)[0]
        tangent = _unit(coef[1])
    if tangent is None:
        tangent = _unit(piece[hi] - piece[lo])
    if tangent is None:
        tangent = _unit(piece[-1] - piece[0])
    if tangent is None:
        tangent = np.eye(piece.shape[1])[0]
    return tangent


# --------------------------------------------------------------------------------------
# Bezier: Schneider's algorithm
# --------------------------------------------------------------------------------------


def _bernstein(u: np.ndarray) -> np.ndarray:
    """The cubic Bernstein polynomials at ``u``, ``(len(u), 4)``."""
    v = 1.0 - u
    return np.column_stack([v**3, 3.0 * u * v * v, 3.0 * u * u * v, u**3])


def _chord_parameters(d: np.ndarray) -> np.ndarray:
    s = _arc_lengths(d)
    return s / s[-1]


def _handles(d: np.ndarray, b: np.ndarray, t1: np.ndarray, t2: np.ndarray) -> np.ndarray:
    """Schneider's least-squares Bezier with end points ``d[0], d[-1]`` and unit tangents.

    Minimizes ``Σ |Q(u_i) − d_i|²`` over the handle lengths ``α₁, α₂`` of
    ``Q = [d₀, d₀ + α₁ t̂₁, d₋₁ + α₂ t̂₂, d₋₁]``, where ``b`` holds the Bernstein
    polynomials at the points' parameters, ``(n, 4)``. The 2×2 system needs only
    ``bᵀb`` and ``bᵀd``. A singular system, or a handle shorter than ``1e-6`` of the
    chord (or negative), falls back to ``chord / 3``.
    """
    p0, p3 = d[0], d[-1]
    gram = b.T @ b  # (4, 4)
    moment = b.T @ d  # (4, dim)
    c00, c11 = gram[1, 1], gram[2, 2]
    c01 = float(t1 @ t2) * gram[1, 2]
    rest1 = moment[1] - (gram[1, 0] + gram[1, 1]) * p0 - (gram[1, 2] + gram[1, 3]) * p3
    rest2 = moment[2] - (gram[2, 0] + gram[2, 1]) * p0 - (gram[2, 2] + gram[2, 3]) * p3
    x0, x1 = float(t1 @ rest1), float(t2 @ rest2)
    det = c00 * c11 - c01 * c01
    chord = float(np.linalg.norm(p3 - p0))
    epsilon = 1e-6 * chord
    if c00 > 0.0 and c11 > 0.0 and abs(det) > 1e-12 * c00 * c11:
        alpha1 = (x0 * c11 - x1 * c01) / det
        alpha2 = (c00 * x1 - c01 * x0) / det
    else:
        alpha1 = alpha2 = -1.0
    if not (alpha1 > epsilon and alpha2 > epsilon and np.isfinite(alpha1 + alpha2)):
        alpha1 = alpha2 = chord / 3.0
    else:
        # NB: with few points (tight tolerances, a handful per piece) the system can be
        # near-singular and give handles far longer than the piece: the cubic then passes
        # its points but loops far away between them (a coastline fitted at 0.002 units got
        # 170-unit handles on a piece 0.06 units long). A handle longer than the points'
        # own path cannot belong to a good fit of them: it falls back to chord / 3, and the
        # recursion splits the piece if that does not fit. (Paper.js's rule, handles that
        # cross when projected on the chord, also refuses exact S-shaped cubics.)
        path = float(np.linalg.norm(np.diff(d, axis=0), axis=1).sum())
        if max(alpha1, alpha2) > path:
            alpha1 = alpha2 = chord / 3.0
    return np.stack([p0, p0 + alpha1 * t1, p3 + alpha2 * t2, p3])


def _newton_parameters(bez: np.ndarray, offset: np.ndarray, u: np.ndarray) -> np.ndarray:
    """One Newton step for every ``u_i`` towards the root of ``(Q(u) − d_i) · Q'(u)``;
    ``offset`` is ``Q(u) − d`` at the current parameters."""
    v = 1.0 - u
    first = 3.0 * np.diff(bez, axis=0)
    second = 2.0 * np.diff(first, axis=0)
    dq = np.column_stack([v * v, 2.0 * u * v, u * u]) @ first
    ddq = np.column_stack([v, u]) @ second
    speed2 = np.einsum("ij,ij->i", dq, dq)
    numerator = np.einsum("ij,ij->i", offset, dq)
    denominator = speed2 + np.einsum("ij,ij->i", offset, ddq)
    return np.clip(u - _safe_step(numerator, denominator, speed2), 0.0, 1.0)


def _safe_step(numerator: np.ndarray, newton: np.ndarray, gauss: np.ndarray) -> np.ndarray:
    """``numerator / newton`` where the distance is convex (``newton > 0``), else the
    Gauss-Newton step ``numerator / |Q'|²`` (never towards a maximum), 0 where both vanish."""
    denominator = np.where(newton > 0.0, newton, gauss)
    step = np.zeros_like(numerator)
    np.divide(numerator, denominator, out=step, where=denominator > 0.0)
    return step


def _least_squares_cubic(d, u, t1, t2):
    """The least-squares cubic at parameters ``u``, ``Q(u) − d`` and the distances."""
    b = _bernstein(u)
    bez = _handles(d, b, t1, t2)
    offset = b @ bez - d
    return bez, offset, np.sqrt(np.einsum("ij,ij->i", offset, offset))


def _fit_cubic(
    d: np.ndarray, t1: np.ndarray, t2: np.ndarray, tolerance: float, iterations: int
) -> tuple[np.ndarray, np.ndarray]:
    """One cubic for the points ``d``: least squares, then Newton reparameterization.

    Returns the control points ``(4, dim)`` and the distance of every point to the cubic
    at its parameter. The Newton rounds run until the tolerance is met, the error stops
    falling, or ``iterations`` ran; the best cubic seen is kept.
    """
    if len(d) == 2:
        return _handles(d, _bernstein(np.array([0.0, 1.0])), t1, t2), np.zeros(2)
    u = _chord_parameters(d)
    bez, offset, errors = _least_squares_cubic(d, u, t1, t2)
    best = (float(errors.max()), bez, errors)
    # NB: Schneider reparameterizes only when the error is within a few tolerances. Here
    # a Newton step is one vectorized pass, and without it the worst point of a bad
    # chord-length fit says little about where the shape needs a split.
    idle = 0
    for _ in range(iterations):
        if best[0] <= tolerance or idle == _PATIENCE_BEZIER:
            break
        u = _newton_parameters(bez, offset, u)
        bez, offset, errors = _least_squares_cubic(d, u, t1, t2)
        error = float(errors.max())
        idle = idle + 1 if error > 0.97 * best[0] else 0
        if error < best[0]:
            best = (error, bez, errors)
    return best[1], best[2]


def _fit_bezier_piece(
    piece: np.ndarray,
    t1: np.ndarray,
    t2: np.ndarray,
    tolerance: float,
    iterations: int,
) -> tuple[list[np.ndarray], float]:
    """Schneider's recursion over one corner-free polyline; returns its cubics in order.

    Each failing stretch is split at its worst point. Splits made early, at the worst
    point of a poor fit, can be wasteful; a sweep afterwards joins neighbouring cubics
    whenever one cubic over both meets the tolerance (with the outer tangents).
    """
    s = _arc_lengths(piece)
    reach = _SUPPORT * tolerance
    done: list[tuple[int, int, np.ndarray, np.ndarray, np.ndarray, float]] = []
    stack = [(0, len(piece) - 1, t1, t2)]
    while stack:
        first, last, t_first, t_last = stack.pop()
        d = piece[first : last + 1]
        bez, errors = _fit_cubic(d, t_first, t_last, tolerance, iterations)
        error = float(errors.max())
        if error <= tolerance:
            done.append((first, last, t_first, t_last, bez, error))
            continue
        split = first + 1 + int(np.argmax(errors[1:-1]))
        centre = _tangent(piece, s, split, min(reach, (s[last] - s[first]) / 4.0), 0)
        # NB: right half pushed first: the left one is popped, and emitted, first.
        stack.append((split, last, centre, t_last))
        stack.append((first, split, t_first, -centre))
    if iterations and len(done) > 1:
        # Two ways to join neighbours; the one with fewer cubics wins (ties: the first).
        candidates = [
            done,
            _join_neighbours(piece, s, done, tolerance, iterations, bisect=False),
            _join_neighbours(piece, s, done, tolerance, iterations, bisect=True),
        ]
        done = min(candidates, key=len)
    return [item[4] for item in done], max(item[5] for item in done)


def _join_neighbours(piece, s, done, tolerance, iterations, bisect):
    """Fewer cubics: from each joint, one cubic grows as far as it meets the tolerance.

    Schneider's splits sit at worst points of poor fits, so the pieces they leave are
    uneven. Here a cubic starting at a joint takes in the following pieces while one
    cubic over all of them fits (with the outer tangents), and then (``bisect``) as much
    of the next piece as fits, found by bisection on the point where it ends; the new
    joint's tangent is estimated there, as for a split. A stretch of two points always
    fits, so the sweep moves on. Growing into a piece moves every later joint, which
    can help or hurt (a sine wants its joints at the same phase), hence both variants.
    """
    reach = _SUPPORT * tolerance
    joints = [item[0] for item in done] + [done[-1][1]]
    leaving = {item[0]: item[2] for item in done}
    arriving = {item[1]: item[3] for item in done}
    last = joints[-1]

    def attempt(first, stop, t_first):
        t_stop = arriving.get(stop)
        if t_stop is None:
            reach_here = min(reach, (s[stop] - s[first]) / 4.0)
            t_stop = -_tangent(piece, s, stop, reach_here, 0)
        bez, errors = _fit_cubic(piece[first : stop + 1], t_first, t_stop, tolerance, iterations)
        error = float(errors.max())
        return (first, stop, t_first, t_stop, bez, error) if error <= tolerance else None

    result = []
    first = 0
    while first < last:
        t_first = leaving[first] if first in leaving else -result[-1][3]
        following = [j for j in joints if j > first]
        best = None
        for stop in following:
            fitted = attempt(first, stop, t_first)
            if fitted is None:
                break
            best = fitted
        if not bisect and best is None:
            best = next(item for item in done if item[0] == first)
        low = best[1] if best is not None else first + 1
        high = stop if bisect and (best is None or best[1] != last) else low
        if best is None:
            best = attempt(first, low, t_first) or _two_points(piece, first, t_first)
        # Bisection for the farthest end in (low, high) that still fits.
        while high - low > 1:
            middle = (low + high) // 2
            fitted = attempt(first, middle, t_first)
            if fitted is None:
                high = middle
            else:
                low, best = middle, fitted
        result.append(best)
        first = best[1]
    return result if len(result) <= len(done) else done


def _two_points(piece, first, t_first):
    """The cubic over two neighbouring points (exact at both), as a last resort."""
    d = piece[first : first + 2]
    t_stop = -t_first
    return (
        first,
        first + 1,
        t_first,
        t_stop,
        _handles(d, _bernstein(np.array([0.0, 1.0])), t_first, t_stop),
        0.0,
    )


def _pieces(pts: np.ndarray, closed: bool, corners: np.ndarray) -> list[np.ndarray]:
    """The corner-free polylines to fit, in order; a closed curve's pieces share ends."""
    if not closed:
        bounds = np.unique(np.concatenate([[0], corners, [len(pts) - 1]]))
        return [pts[a : b + 1] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
    if len(corners) == 0:
        return [np.vstack([pts, pts[:1]])]
    ring = np.roll(pts, -int(corners[0]), axis=0)
    ring = np.vstack([ring, ring[:1]])
    bounds = np.concatenate([(corners - corners[0]) % len(pts), [len(pts)]])
    bounds = np.unique(bounds)
    return [ring[a : b + 1] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]


def _fit_bezier(
    pts: np.ndarray, tolerance: float, closed: bool, corners: np.ndarray, iterations: int
) -> BezierSpline:
    cubics: list[np.ndarray] = []
    worst = 0.0
    reach = _SUPPORT * tolerance
    for piece in _pieces(pts, closed, corners):
        s = _arc_lengths(piece)
        end_reach = min(reach, s[-1] / 3.0)
        if closed and len(corners) == 0:
            # One tangent at the seam for both ends: the point in the middle of a rolled
            # copy has its neighbours on both sides.
            half = len(pts) // 2
            ring = np.roll(pts, half, axis=0)
            t1 = _tangent(ring, _arc_lengths(ring), half, end_reach, 0)
            t2 = -t1
        else:
            t1 = _tangent(piece, s, 0, end_reach, 1)
            t2 = -_tangent(piece, s, len(piece) - 1, end_reach, -1)
        piece_cubics, piece_worst = _fit_bezier_piece(piece, t1, t2, tolerance, iterations)
        cubics.extend(piece_cubics)
        worst = max(worst, piece_worst)
    control = np.concatenate([cubics[0][:1]] + [c[1:] for c in cubics])
    if closed:
        control = control[:-1]
    curve = BezierSpline(control, closed=closed)
    curve.fit_deviation = worst
    return curve


# --------------------------------------------------------------------------------------
# kinds linear in their keys: least squares on chosen keys
# --------------------------------------------------------------------------------------


def _make(kind: str, keys: np.ndarray, closed: bool, tension: float) -> Curve:
    info = kind_info(kind)
    extra = {"tension": tension} if info.takes("tension") else {}
    return info.cls(keys, closed=closed, **extra)


def _key_map(kind: str, m: int, closed: bool, tension: float) -> np.ndarray:
    """``E`` with ``key_points = E @ points``: ``(len(key_points), m)``.

    The user's keys sit at ``key_offset`` unchanged; phantom end points (open curves)
    are linear in the first and last three keys, read off curves whose keys are unit
    vectors (tested against the kinds' own ``key_points``).
    """
    probe = _make(kind, np.zeros((m, 3)), closed, tension)
    count, offset = len(probe.key_points), probe.key_offset
    e = np.zeros((count, m))
    e[offset + np.arange(m), np.arange(m)] = 1.0
    phantom = np.setdiff1d(np.arange(count), offset + np.arange(m))
    if len(phantom):
        for block in (np.arange(min(3, m)), np.arange(max(0, m - 3), m)):
            unit = np.zeros((m, 3))
            unit[block, np.arange(len(block))] = 1.0
            keys = _make(kind, unit, closed, tension).key_points
            e[np.ix_(phantom, block)] = keys[phantom][:, : len(block)]
    return e


def _normal_equations(
    kind: str, m: int, closed: bool, tension: float, t: np.ndarray, d: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``AᵀA`` and ``Aᵀd`` for ``curve(t) = A @ keys`` with ``m`` keys of ``kind``.

    Each sample has four weights (the blending functions ``U · M``) on the four key
    points of its segment, so the products are sums of ``4 × 4`` outer products per
    sample, gathered by ``bincount``, then mapped to the user's keys by ``E``
    (:func:`_key_map`): ``(m, m)`` and ``(m, dim)``.
    """
    probe = _make(kind, np.zeros((m, 2)), closed, tension)
    segment = np.minimum(t.astype(np.intp), probe.segments - 1)
    u = t - segment
    weights = np.column_stack([u**3, u**2, u, np.ones_like(u)]) @ probe.basis  # (N, 4)
    columns = probe.patch_indices()[segment]  # (N, 4) into key_points
    count = len(probe.key_points)
    pairs = (columns[:, :, None] * count + columns[:, None, :]).ravel()
    products = (weights[:, :, None] * weights[:, None, :]).ravel()
    gram = np.bincount(pairs, products, minlength=count * count).reshape(count, count)
    rhs = np.column_stack(
        [
            np.bincount(columns.ravel(), (weights * d[:, j : j + 1]).ravel(), minlength=count)
            for j in range(d.shape[1])
        ]
    )
    # NB: E is the identity but for the phantom rows, so E^T G E is formed from slices.
    e = _key_map(kind, m, closed, tension)
    offset = probe.key_offset
    own = slice(offset, offset + m)
    phantom = np.setdiff1d(np.arange(count), np.arange(offset, offset + m))
    if len(phantom) == 0:
        return gram[own, own], rhs[own]
    ge = gram[:, own] + gram[:, phantom] @ e[phantom]
    return ge[own] + e[phantom].T @ ge[phantom], rhs[own] + e[phantom].T @ rhs[phantom]


def _solve_keys(
    normal: np.ndarray, rhs: np.ndarray, guess: np.ndarray, pinned: np.ndarray
) -> np.ndarray:
    """Least-squares keys from the normal equations; ``pinned`` keys keep their ``guess``.

    The free keys lean on their guess with a vanishing weight, so a key that no sample
    constrains stays where it was put instead of making the system singular.
    """
    free = ~pinned
    keys = guess.copy()
    a = normal[np.ix_(free, free)]
    b = rhs[free] - normal[np.ix_(free, pinned)] @ guess[pinned]
    ridge = 1e-9 * max(float(np.trace(a)) / max(len(a), 1), 1e-300)
    a[np.diag_indices_from(a)] += ridge
    keys[free] = np.linalg.solve(a, b + ridge * guess[free])
    return keys


def _breakpoint_parameters(s: np.ndarray, breaks: np.ndarray) -> np.ndarray:
    """Chord-length ``t`` of every sample: segment k spans arc lengths ``breaks[k:k+2]``."""
    k = np.clip(np.searchsorted(breaks, s, side="right") - 1, 0, len(breaks) - 2)
    return k + (s - breaks[k]) / (breaks[k + 1] - breaks[k])


def _newton_on_curve(curve: Curve, d: np.ndarray, t: np.ndarray) -> np.ndarray:
    """One Newton step of every ``t_i`` towards the curve point nearest to ``d_i``."""
    q, dq, ddq = (curve.evaluate(t, nu) for nu in range(3))
    offset = q - d
    numerator = np.einsum("ij,ij->i", offset, dq)
    denominator = np.einsum("ij,ij->i", dq, dq) + np.einsum("ij,ij->i", offset, ddq)
    step = np.clip(_safe_step(numerator, denominator, np.einsum("ij,ij->i", dq, dq)), -0.5, 0.5)
    if curve.closed:
        return (t - step) % curve.segments
    return np.clip(t - step, 0.0, curve.segments)


#: Error of a uniform cubic over keys ``h`` apart on a curve of curvature κ, about
#: ``c h⁴ κ³`` (least-squares Catmull-Rom on a circle gives c ≈ 0.0125): the first
#: key counts come from it.
_ERROR_CONSTANT = 0.015


def _key_density(
    d: np.ndarray, s: np.ndarray, closed: bool, reach: float
) -> tuple[np.ndarray, np.ndarray]:
    """Cumulative key densities along ``d``: where to place keys, and how many to start with.

    κ is the turning angle over chords ``reach`` long divided by their mean length,
    averaged over ``4 · reach`` of arc length. Keys ``h`` apart over curvature κ err by
    about ``c h⁴ κ³``, so an even error would want density ``κ^¾``; but uniform kinds
    follow uneven key spacing poorly (their parameter runs at one speed), and a milder
    ``(κ + 1/L)^¼`` does better on ellipses and sines alike. Returns
    ``(∫ (κ + 1/L)^¼ ds, ∫ (κ + 1/L)^¾ ds)`` at every sample.
    """
    pts = d[:-1] if closed else d
    turn, span = _turns(pts, closed, reach)
    curvature = turn / span
    if closed:
        curvature = np.append(curvature, curvature[0])
    total = s[-1]
    steps = np.diff(s)

    def integral(f: np.ndarray) -> np.ndarray:
        return np.concatenate([[0.0], np.cumsum(steps * (f[1:] + f[:-1]) / 2.0)])

    mass = integral(curvature)
    width = 4.0 * reach
    lo, hi = np.clip(s - width, 0.0, total), np.clip(s + width, 0.0, total)
    smooth = (np.interp(hi, s, mass) - np.interp(lo, s, mass)) / np.maximum(hi - lo, 1e-300)
    smooth += 1.0 / total
    return integral(smooth**0.25), integral(smooth**0.75)


def _breakpoints(
    s: np.ndarray, mass: np.ndarray, mandatory: np.ndarray, counts: np.ndarray
) -> np.ndarray:
    """Arc lengths of the breakpoints: equal steps of the key density in each stretch.

    NB: breakpoints lie between samples where the density puts them. Rounding them to
    samples would space uniform keys unevenly, and that error falls only like ``h``.
    """
    parts = [s[mandatory[:1]]]
    for a, b, k in zip(mandatory[:-1], mandatory[1:], counts, strict=True):
        targets = np.linspace(mass[a], mass[b], k + 1)[1:]
        parts.append(np.interp(targets, mass, s))
        parts[-1][-1] = s[b]
    return np.concatenate(parts)


def _gap_errors(curve: Curve, t: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Per sample: how far the curve strays, between it and each neighbour (at a quarter,
    half and three quarters of the way in ``t``), from the chord joining them. Least
    squares sees only the samples; a uniform kind forced round a corner can loop between
    two of them, and this catches it."""
    segments = curve.segments
    following = np.roll(t, -1)
    step = following - t
    if curve.closed:
        # The shorter way round between the two parameters (either may cross the seam).
        step = (step + segments / 2.0) % segments - segments / 2.0
        a, b = d, np.roll(d, -1, axis=0)
    else:
        t, step = t[:-1], step[:-1]
        a, b = d[:-1], d[1:]
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    gap = np.zeros(len(ab))
    for fraction in (0.25, 0.5, 0.75):
        inside = t + fraction * step
        point = curve.evaluate(inside % segments if curve.closed else inside)
        along = np.zeros(len(ab))
        np.divide(np.einsum("ij,ij->i", point - a, ab), length2, out=along, where=length2 > 0)
        foot = a + np.clip(along, 0.0, 1.0)[:, None] * ab
        gap = np.maximum(gap, np.linalg.norm(point - foot, axis=1))
    if curve.closed:
        return np.maximum(gap, np.roll(gap, 1))
    return np.maximum(np.append(gap, 0.0), np.append(0.0, gap))


def _keys_at(
    s: np.ndarray,
    breaks: np.ndarray,
    corners: np.ndarray,
    closed: bool,
    kind: str,
    reach: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Breakpoints, the arc length each key starts from, and the pinned keys.

    Open ends are pinned, and corners. A B-spline corner becomes a triple key at the
    corner point: the curve then runs straight into the corner and out of it, over a
    sixth of the neighbouring spans (two more breakpoints, that far on either side).
    Catmull-Rom and cardinal curves cannot turn sharply; they get a free key on either
    side of a corner, ``reach`` from it (one per corner; at most a third of the span),
    so that the overshoot next to the corner stays small.
    """
    corner_s = s[corners]
    anchors = breaks.copy()
    at_corner = np.isin(breaks, corner_s)
    if len(corners):
        span = np.diff(breaks)
        index = np.flatnonzero(at_corner)
        if closed:
            before = span[(index - 1) % len(span)]
            after = span[index % len(span)]
        else:
            before, after = span[index - 1], span[index]
        if not kind_info(kind).interpolating:
            before, after = before / 6.0, after / 6.0
        else:
            near = np.asarray(reach)[np.searchsorted(corner_s, breaks[index])]
            before = np.minimum(before / 3.0, near)
            after = np.minimum(after / 3.0, near)
        total = s[-1]
        extra = np.concatenate([breaks[index] - before, breaks[index] + after])
        if closed:
            extra = np.where(extra < 0.0, extra + total, extra)
        home = (np.concatenate([breaks[index], breaks[index]])
                if not kind_info(kind).interpolating else extra)
        order = np.argsort(np.concatenate([breaks, extra]), kind="stable")
        breaks = np.concatenate([breaks, extra])[order]
        anchors = np.concatenate([anchors, home])[order]
        at_corner = np.isin(anchors, corner_s)
        if closed:
            # The seam (a corner when there are any) is both breakpoint 0 and the last.
            anchors[-1] = 0.0
            at_corner[-1] = True
    fixed = at_corner
    if not closed:
        fixed[[0, -1]] = True
    return breaks, anchors, fixed


def _fit_stretches(kind, d, s, breaks, anchors, closed, fixed, iterations, tension, tolerance):
    """Least-squares keys for one set of breakpoints, then Newton reparameterization.

    Key j starts at the point at arc length ``anchors[j]``; ``fixed`` keys stay there.
    Returns the curve, the error at every sample (the seam repeated for closed curves)
    and the largest error.
    """
    last = len(d) - 1
    rows = slice(0, last) if closed else slice(0, last + 1)
    m = len(breaks) - 1 if closed else len(breaks)
    guess = np.column_stack([np.interp(anchors[:m], s, d[:, j]) for j in range(d.shape[1])])
    pinned = fixed[:m].copy()
    t = _breakpoint_parameters(s, breaks)[rows]
    target = d[rows]
    best = None
    idle = 0
    for step in range(iterations + 1):
        normal, rhs = _normal_equations(kind, m, closed, tension, t, target)
        curve = _make(kind, _solve_keys(normal, rhs, guess, pinned), closed, tension)
        errors = np.maximum(
            np.linalg.norm(curve.evaluate(t) - target, axis=1),
            _gap_errors(curve, t, target),
        )
        error = float(errors.max())
        idle = idle + 1 if best is not None and error > 0.97 * best[2] else 0
        if best is None or error < best[2]:
            best = (curve, errors, error)
        if error <= tolerance or idle == _PATIENCE or step == iterations:
            break
        t = _newton_on_curve(curve, target, t)
    curve, errors, error = best
    if closed:
        errors = np.append(errors, errors[0])
    return curve, errors, error


def _fit_linear(
    pts: np.ndarray,
    kind: str,
    tolerance: float,
    closed: bool,
    corners: np.ndarray,
    iterations: int,
    tension: float,
) -> Curve:
    """Least squares on chosen keys; the key count of each stretch between corners is
    searched (grown by the error, then bisected) until the fewest that fit are found."""
    d, corners = _from_the_seam(pts, corners, closed)
    s = _arc_lengths(d)
    last = len(d) - 1
    mandatory = np.unique(np.concatenate([[0], corners, [last]])).astype(np.intp)
    stretches = len(mandatory) - 1
    reach = _SUPPORT * tolerance
    mass, need = _key_density(d, s, closed, reach)
    room = np.diff(mandatory)  # a stretch can hold at most this many segments
    counts = np.ceil(np.diff(need[mandatory]) * (_ERROR_CONSTANT / tolerance) ** 0.25)
    counts = np.clip(counts.astype(np.intp), 1, room)
    if closed and counts.sum() < 3:
        counts = np.clip(np.maximum(counts, 3 // stretches + 1), 1, room)
    failing_at = np.zeros(stretches, dtype=np.intp)  # most segments known to fail
    passing_at = np.full(stretches, -1, dtype=np.intp)  # fewest known to fit, -1: none
    best_fit = None  # (keys, curve, error): fewest keys among fits that pass
    best_any = None
    tried = set()
    corner_reach = np.full(len(corners), reach)
    for _ in range(64):
        tried.add((tuple(counts), tuple(corner_reach)))
        breaks, anchors, fixed = _keys_at(
            s, _breakpoints(s, mass, mandatory, counts), corners, closed, kind, corner_reach
        )
        curve, errors, error = _fit_stretches(
            kind, d, s, breaks, anchors, closed, fixed, iterations, tension, tolerance
        )
        if best_any is None or error < best_any[1]:
            best_any = (curve, error)
        if error <= tolerance and (best_fit is None or len(curve.points) < best_fit[0]):
            best_fit = (len(curve.points), curve, error)
        stretch_error = np.maximum.reduceat(errors, mandatory[:-1])
        ok = stretch_error <= tolerance
        # A stretch failing with as many keys as once fitted: its neighbours changed.
        passing_at = np.where(~ok & (counts >= passing_at), -1, passing_at)
        passing_at = np.where(ok & ((passing_at < 0) | (counts < passing_at)), counts, passing_at)
        at_corner = _worst_next_to_corner(s, errors, mandatory, ok, corners, corner_reach)
        at_corner &= corner_reach > tolerance / 8.0
        if kind_info(kind).interpolating and at_corner.any():
            # Overshoot beside a corner: the keys flanking that corner move closer.
            which = np.flatnonzero(at_corner)
            corner_reach[which] /= 2.0
            failing_at = np.where(~ok, np.maximum(failing_at, counts), failing_at)
            continue
        failing_at = np.where(~ok, np.maximum(failing_at, counts), failing_at)
        proposal = _next_counts(counts, failing_at, passing_at, stretch_error / tolerance, ok,
                                room, closed)
        state = (tuple(proposal), tuple(corner_reach))
        if state in tried:
            proposal = np.where(passing_at >= 0, passing_at, proposal).clip(1, room)
            if (tuple(proposal), tuple(corner_reach)) in tried:
                break
        counts = proposal
    curve, error = (best_fit[1], best_fit[2]) if best_fit is not None else best_any
    curve.fit_deviation = error
    return curve


def _from_the_seam(pts: np.ndarray, corners: np.ndarray, closed: bool
                   ) -> tuple[np.ndarray, np.ndarray]:
    """The samples to fit and their corners: a closed curve's start at its first corner
    (the seam), with sample n repeating sample 0; an open curve's as they are."""
    if not closed:
        return pts, corners
    n = len(pts)
    shift = int(corners[0]) if len(corners) else 0
    d = np.roll(pts, -shift, axis=0)
    return np.vstack([d, d[:1]]), (corners - shift) % n


def _next_counts(counts: np.ndarray, failing_at: np.ndarray, passing_at: np.ndarray,
                 relative_error: np.ndarray, ok: np.ndarray, room: np.ndarray, closed: bool
                 ) -> np.ndarray:
    """The next key count of each stretch: grown by its error until a count fits, then
    bisected between the most known to fail and the fewest known to fit (-1: none yet)."""
    grown = np.ceil(counts * 1.05 * np.maximum(relative_error, 1.0) ** 0.25)
    grown = np.maximum(grown.astype(np.intp), counts + 1)
    known = passing_at >= 0
    bisected = (failing_at + np.where(known, passing_at, 0)) // 2
    settled = known & (passing_at - failing_at <= 1)
    proposal = np.where(settled, passing_at, np.where(known, bisected, grown))
    proposal = np.where(ok | settled, proposal, np.maximum(proposal, failing_at + 1))
    proposal = np.clip(proposal, 1, room)
    if closed and proposal.sum() < 3:
        proposal = counts
    return proposal


def _worst_next_to_corner(s, errors, mandatory, ok, corners, corner_reach) -> np.ndarray:
    """Corners (as a mask over ``corners``) where a failing stretch has its worst point
    within twice the flanking keys' distance."""
    hit = np.zeros(len(corners), dtype=bool)
    if not len(corners):
        return hit
    corner_s = s[corners]
    total = s[-1]
    for k in np.flatnonzero(~ok):
        a, b = mandatory[k], mandatory[k + 1]
        worst = a + int(np.argmax(errors[a : b + 1]))
        gap = np.abs(corner_s - s[worst])
        gap = np.minimum(gap, total - gap)  # the seam of a closed curve is a corner
        near = gap <= 2.0 * corner_reach
        hit |= near & (gap == gap.min())
    return hit


def _fit(
    pts: np.ndarray,
    kind: str,
    tolerance: float,
    closed: bool,
    corners: np.ndarray,
    iterations: int,
    tension: float,
) -> Curve:
    # NB: tiny products (a Bernstein weight near an end, a vanishing handle) may
    # underflow to zero, which is harmless; overflow and invalid values still raise.
    with np.errstate(under="ignore"):
        if kind_info(kind).handles:
            return _fit_bezier(pts, tolerance, closed, corners, iterations)
        return _fit_linear(pts, kind, tolerance, closed, corners, iterations, tension)


# --------------------------------------------------------------------------------------
# simplify helpers
# --------------------------------------------------------------------------------------


def _dense_samples(curve: Curve, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Samples at most ``spacing`` apart along ``curve``, and the index of every joint.

    Segment k gets ``ceil(speed bound / spacing)`` equal parameter steps, where the speed
    bound ``3 · max |b_i+1 − b_i|`` over its Bezier points bounds ``|P'(u)|``.
    """
    bezier = curve.to_bezier()
    speed = 3.0 * np.linalg.norm(np.diff(bezier, axis=1), axis=2).max(axis=1)
    steps = np.clip(np.ceil(speed / spacing), 1, 100_000).astype(np.intp)
    joints = np.concatenate([[0], np.cumsum(steps)])
    segment = np.repeat(np.arange(curve.segments), steps)
    local = (np.arange(joints[-1]) - joints[segment]) / steps[segment]
    t = np.append(segment + local, curve.segments)
    return curve.evaluate(t), joints


def _corner_joints(curve: Curve) -> np.ndarray:
    """Joint numbers (0..segments) where the curve turns (G0), ends of open curves aside."""
    incoming, outgoing = curve.key_tangents()
    turn = _angle_between(incoming, outgoing)
    tiny = 1e-12 * max(float(np.abs(curve.to_bezier()).max()), 1.0)
    degenerate = (np.linalg.norm(incoming, axis=1) <= tiny) | (
        np.linalg.norm(outgoing, axis=1) <= tiny
    )
    corner = (turn > 1e-3) | degenerate
    joints = np.flatnonzero(corner)
    if not curve.closed:
        joints = joints[(joints > 0) & (joints < curve.segments)]
    return joints


__all__ = ["FIT_KINDS", "fit", "simplify"]
