"""Analysis of piecewise cubic curves: continuity, arc length, closest point, frames, hull.

Every function here works on power-basis coefficients, so it does not depend on a kind:
``coeffs`` has shape ``(segments, 4, dim)`` and rows ``[a, b, c, d]``, segment ``k`` being

    P_k(u) = a u³ + b u² + c u + d,   0 ≤ u ≤ 1.

The global parameter ``t ∈ [0, segments]`` maps to segment ``k = min(floor(t), segments − 1)``
and local ``u = t − k`` (``Curve.coefficients()`` gives this array; the Curve methods
``continuity``, ``arc_length``, ``sample_by_arc_length``, ``closest_point`` and ``frames``
call the functions below).

Tolerances are relative to the size of the geometry (the diagonal of the bounding box of
the segments' Bezier control points), so every answer is invariant under scaling and
translation of the curve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .basis import POWER_TO_BEZIER

__all__ = [
    "Joint",
    "continuity",
    "segment_lengths",
    "arc_length",
    "arc_length_parameters",
    "parameters_at_lengths",
    "lengths_at_parameters",
    "closest_parameter",
    "frames",
    "SegmentBoxes",
    "segment_boxes",
    "convex_hull",
]

# Gauss–Legendre rule on [0, 1] used by every length integral: 8 nodes, exact for
# polynomials of degree 15, so a speed |P'| that is smooth on an interval converges fast.
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)
_GL_NODES = (_GL_NODES + 1.0) / 2.0
_GL_WEIGHTS = _GL_WEIGHTS / 2.0

# Target accuracy of the adaptive length quadrature, relative to the total length.
# NB: far below the 1e-6 the API promises, so arc-length inversion has room to spare.
_LENGTH_RTOL = 1e-9
# Deepest bisection of a segment (intervals of width 2**-_MAX_DEPTH): reached only next
# to a cusp of a planar curve, where |P'| has a kink and converges like h².
_MAX_DEPTH = 48

# Rotation-minimizing frames are propagated over at least this many steps per segment,
# merged with the caller's parameters; double reflection has global error O(h⁴).
_RMF_STEPS_PER_SEGMENT = 16
# Block length of the prefix product of the double-reflection rotations.
_SCAN_BLOCK = 2048


# --------------------------------------------------------------------------------------
# validation and evaluation helpers
# --------------------------------------------------------------------------------------


def _as_coeffs(coeffs: np.ndarray) -> np.ndarray:
    """Return ``coeffs`` as a float64 (segments, 4, dim) array or raise ValueError."""
    arr = np.asarray(coeffs, dtype=np.float64)
    if arr.ndim != 3 or arr.shape[0] < 1 or arr.shape[1] != 4 or arr.shape[2] < 1:
        raise ValueError(f"coeffs: expected shape (segments, 4, dim), got {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        k, row, axis = (int(i) for i in np.argwhere(bad)[0])
        raise ValueError(
            f"coeffs[{k}, {row}, {axis}] is {arr[k, row, axis]}: coefficients must be finite"
        )
    return arr


def _bezier_points(coeffs: np.ndarray) -> np.ndarray:
    """Exact Bezier control points (segments, 4, dim) of each power-basis segment."""
    return np.matmul(POWER_TO_BEZIER, coeffs)


def _geometry_scale(coeffs: np.ndarray) -> float:
    """Diagonal of the bounding box of all Bezier control points (the curve's size)."""
    return segment_boxes(coeffs).scale


def _changed_segments(previous: SegmentBoxes | LengthTable | None, coeffs: np.ndarray
                      ) -> np.ndarray | None:
    """The segments whose coefficients differ from ``previous.coeffs`` (a table made for
    the curve before an edit), or None when there is no previous table of that shape and
    everything is to be made afresh."""
    if previous is None or previous.coeffs.shape != coeffs.shape:
        return None
    return np.flatnonzero((previous.coeffs != coeffs).reshape(len(coeffs), -1).any(axis=1))


@dataclass(frozen=True)
class SegmentBoxes:
    """Each segment's bounding box of its Bezier control points, and the curve's size.

    Attributes
    ----------
    coeffs : ndarray, shape (segments, 4, dim)
        The curve they were made for.
    lo, hi : ndarray, each (dim, segments)
        Each segment's least and greatest control point coordinates, one row per axis.
    scale : float
        The diagonal of the box of all control points: the size every tolerance of this
        module is relative to.

    Examples
    --------
    >>> import numpy as np
    >>> line = np.array([[[0, 0], [0, 0], [3, 4], [0, 0]]], dtype=float)
    >>> segment_boxes(line).scale
    5.0
    """

    coeffs: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    scale: float


def segment_boxes(coeffs: np.ndarray, previous: SegmentBoxes | None = None) -> SegmentBoxes:
    """Bounding boxes of every segment's Bezier control points and the curve's size.

    With ``previous`` (the boxes of the same number of segments before an edit), only the
    segments whose coefficients differ are converted to Bezier points again; the others
    keep their boxes. Each box is exact (a min and a max of the same control points), so
    the result is bit-identical to boxes made afresh.

    Parameters
    ----------
    coeffs : array_like, shape (segments, 4, dim)
        Power-basis rows ``[a, b, c, d]`` per segment.
    previous : SegmentBoxes, optional
        The boxes of the curve before an edit.

    Returns
    -------
    SegmentBoxes

    Examples
    --------
    >>> import numpy as np
    >>> line = np.array([[[0, 0], [0, 0], [3, 4], [0, 0]]] * 2, dtype=float)
    >>> moved = line.copy(); moved[1, 2] = [6, 8]
    >>> again = segment_boxes(moved, previous=segment_boxes(line))
    >>> again.scale == segment_boxes(moved).scale, again.scale
    (True, 10.0)
    """
    c = _as_coeffs(coeffs)
    segments, dim = c.shape[0], c.shape[2]
    changed = _changed_segments(previous, c)
    if changed is not None:
        lo, hi = previous.lo.copy(), previous.hi.copy()
    else:
        changed = slice(None)
        lo, hi = np.empty((dim, segments)), np.empty((dim, segments))
    # NB: (dim, segments, 4): per axis one contiguous row of points, reduced four by four.
    control = np.moveaxis(_bezier_points(c[changed]), -1, 0)
    lo[:, changed] = control.min(axis=2)
    hi[:, changed] = control.max(axis=2)
    scale = float(np.linalg.norm(hi.max(axis=1) - lo.min(axis=1)))
    return SegmentBoxes(c, lo, hi, scale)


def _as_size(size: float) -> float:
    """A caller's curve size as a float, or ValueError unless finite and ≥ 0."""
    value = float(size)
    if not (np.isfinite(value) and value >= 0.0):
        raise ValueError(f"size: expected a finite number >= 0 (the curve's size), got {size!r}")
    return value


def _split_parameter(t: np.ndarray, segments: int) -> tuple[np.ndarray, np.ndarray]:
    """Segment index and local u of global parameters ``t`` (already validated)."""
    k = np.minimum(np.floor(t), segments - 1).astype(np.int64)
    return k, t - k


def _as_parameters(t: np.ndarray, segments: int) -> np.ndarray:
    """Return ``t`` as a 1D float64 array in [0, segments] or raise ValueError."""
    arr = np.atleast_1d(np.asarray(t, dtype=np.float64))
    if arr.ndim != 1:
        raise ValueError(f"t: expected a scalar or a 1D array, got shape {arr.shape}")
    bad = ~np.isfinite(arr) | (arr < 0.0) | (arr > segments)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"t[{i}] = {arr[i]} is outside [0, {segments}]")
    return arr


def _evaluate(coeffs: np.ndarray, k: np.ndarray, u: np.ndarray, nu: int = 0) -> np.ndarray:
    """Derivative ``nu`` of segment ``k`` at local ``u``; k and u broadcast, result (..., dim)."""
    a, b, c, d = (coeffs[k, row] for row in range(4))
    u = np.asarray(u)[..., None]
    if nu == 0:
        return ((a * u + b) * u + c) * u + d
    if nu == 1:
        return (3.0 * a * u + 2.0 * b) * u + c
    if nu == 2:
        return 6.0 * a * u + 2.0 * b
    return np.broadcast_to(6.0 * a, np.broadcast_shapes(a.shape, u.shape))


# --------------------------------------------------------------------------------------
# continuity
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Joint:
    """Continuity at one joint of a piecewise cubic curve.

    Attributes
    ----------
    index : int
        Key index of the joint, which is also the index of the segment that starts there
        (for a closed curve the wrap joint, between the last and the first segment, is 0).
    parametric : int
        Highest ``k`` in 0..2 with ``C^k``; -1 when even the positions differ.
    geometric : int
        Highest ``k`` in 0..2 with ``G^k``; -1 when even the positions differ.

    Examples
    --------
    >>> str(Joint(index=3, parametric=1, geometric=2))
    'C1/G2'
    """

    index: int
    parametric: int
    geometric: int

    def __str__(self) -> str:
        return f"C{self.parametric}/G{self.geometric}"


def _unit_direction(
    derivatives: np.ndarray, signs: tuple[float, float, float], threshold: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One-sided unit tangent from the first derivative that does not vanish.

    ``derivatives`` is (3, joints, dim): P', P'', P''' on one side of each joint. Where P'
    vanishes the curve still travels in the direction of the first non-vanishing higher
    derivative, with sign ``signs[m]`` (−P'' when arriving at the joint, +P'' when leaving).
    Returns the unit vectors (joints, dim), the norms of the vectors used (joints,) and
    whether a direction exists (False where the segment collapses to a point).
    """
    norms = np.linalg.norm(derivatives, axis=-1)  # (3, joints)
    usable = norms > threshold
    order = np.argmax(usable, axis=0)  # first usable derivative per joint
    exists = usable.any(axis=0)
    joints = np.arange(derivatives.shape[1])
    sign = np.asarray(signs)[order]
    vector = sign[:, None] * derivatives[order, joints]
    norm = norms[order, joints]
    safe = np.where(exists, norm, 1.0)
    return vector / safe[:, None], norm, exists


def continuity(coeffs: np.ndarray, closed: bool, rtol: float = 1e-9) -> list[Joint]:
    """Parametric and geometric continuity order at every joint of a piecewise cubic.

    ``C1`` holds when the first derivatives on both sides agree, ``C2`` when the second ones
    also agree, each within ``rtol · max(size, |D⁻|, |D⁺|)`` (``size``: the diagonal of the
    bounding box of the Bezier control points). ``G1`` holds when the unit tangents agree:
    parallel and the same direction. ``G2`` holds when, in addition, the curvature vectors
    ``κN = (P'' − (P''·T)T) / |P'|²`` agree, with a tolerance that propagates ``rtol`` through
    that formula. All tests are invariant under scaling and translation of the curve.

    A first derivative that vanishes (``|P'| ≤ rtol · size``) on one side: the tangent
    direction there is the one-sided limit of ``P'/|P'|``, i.e. the first non-vanishing
    higher derivative (``−P''`` arriving at the joint, ``+P''`` leaving it, then ``P'''``),
    which is the direction the curve really travels; so a C1 joint with zero velocity can
    be a cusp and report G0. The curvature is unbounded at such a point, so G2 is not
    reported there. A side whose segment collapses to a point has no tangent: G0.
    Wherever ``P'`` does not vanish, ``geometric ≥ parametric``.

    Parameters
    ----------
    coeffs : array_like, shape (segments, 4, dim)
        Power-basis rows ``[a, b, c, d]`` per segment.
    closed : bool
        Whether the last segment joins the first; adds the wrap joint, index 0.
    rtol : float
        Relative tolerance, > 0.

    Returns
    -------
    list of Joint
        One per joint in increasing index: keys 1..segments−1, and 0 first when closed.

    Examples
    --------
    >>> import numpy as np
    >>> line = np.array([[[0, 0], [0, 0], [1, 0], [0, 0]],
    ...                  [[0, 0], [0, 0], [2, 0], [1, 0]]], dtype=float)
    >>> [str(j) for j in continuity(line, closed=False)]  # speed 1 then 2: straight
    ['C0/G2']
    """
    c = _as_coeffs(coeffs)
    if not (np.isfinite(rtol) and rtol > 0):
        raise ValueError(f"rtol = {rtol}: expected a finite positive number")
    segments = c.shape[0]
    starts = np.arange(segments) if closed else np.arange(1, segments)
    if starts.size == 0:
        return []
    ends = (starts - 1) % segments
    a_in, b_in, c_in, d_in = (c[ends, row] for row in range(4))
    a_out, b_out, c_out, d_out = (c[starts, row] for row in range(4))
    # One side of each joint: the end (u = 1) of the incoming segment; the other the start
    # (u = 0) of the outgoing one. Derivatives 0..3 of a u³ + b u² + c u + d there:
    incoming = np.stack(
        [a_in + b_in + c_in + d_in, 3 * a_in + 2 * b_in + c_in, 6 * a_in + 2 * b_in, 6 * a_in]
    )
    outgoing = np.stack([d_out, c_out, 2 * b_out, 6 * a_out])

    size = _geometry_scale(c)
    norm_in = np.linalg.norm(incoming, axis=-1)  # (4, joints)
    norm_out = np.linalg.norm(outgoing, axis=-1)
    gap = np.linalg.norm(incoming - outgoing, axis=-1)
    # C^k, order by order: positions against the size only (translation invariance).
    equal = np.empty_like(gap, dtype=bool)
    equal[0] = gap[0] <= rtol * size
    equal[1:] = gap[1:] <= rtol * np.maximum(size, np.maximum(norm_in[1:], norm_out[1:]))
    c0, c1, c2 = equal[0], equal[0] & equal[1], equal[0] & equal[1] & equal[2]
    parametric = np.where(c2, 2, np.where(c1, 1, np.where(c0, 0, -1)))

    threshold = rtol * size
    tangent_in, lever_in, has_in = _unit_direction(incoming[1:], (1.0, -1.0, 1.0), threshold)
    tangent_out, lever_out, has_out = _unit_direction(outgoing[1:], (1.0, 1.0, 1.0), threshold)
    with np.errstate(divide="ignore", invalid="ignore"):
        # Rounding of a derivative D moves D/|D| by about rtol · max(size, |D|) / |D|.
        direction_tol = rtol * (
            np.maximum(size, lever_in) / lever_in + np.maximum(size, lever_out) / lever_out
        )
    g1 = (
        c0 & has_in & has_out & (np.linalg.norm(tangent_in - tangent_out, axis=-1) <= direction_tol)
    )

    moving = (norm_in[1] > threshold) & (norm_out[1] > threshold)
    curvature_in, curvature_tol_in = _curvature(incoming[1], incoming[2], size, rtol, moving)
    curvature_out, curvature_tol_out = _curvature(outgoing[1], outgoing[2], size, rtol, moving)
    g2 = (
        g1
        & moving
        & (
            np.linalg.norm(curvature_in - curvature_out, axis=-1)
            <= curvature_tol_in + curvature_tol_out
        )
    )
    geometric = np.where(g2, 2, np.where(g1, 1, np.where(c0, 0, -1)))
    # C^k with a non-vanishing velocity implies G^k; keep the report consistent even where
    # the two tolerances disagree by rounding.
    geometric = np.where(moving, np.maximum(geometric, parametric), geometric)
    return [
        Joint(index=int(k), parametric=int(p), geometric=int(g))
        for k, p, g in zip(starts, parametric, geometric, strict=True)
    ]


def _curvature(
    d1: np.ndarray, d2: np.ndarray, size: float, rtol: float, moving: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Curvature vectors κN (joints, dim) and their rounding tolerance (joints,)."""
    speed = np.where(moving, np.linalg.norm(d1, axis=-1), 1.0)
    tangent = d1 / speed[:, None]
    normal_part = d2 - np.sum(d2 * tangent, axis=-1, keepdims=True) * tangent
    kappa = normal_part / speed[:, None] ** 2
    # Propagate δD1 ≈ rtol·max(size,|D1|) and δD2 ≈ rtol·max(size,|D2|) through κN.
    norm2 = np.linalg.norm(d2, axis=-1)
    tol = rtol * (
        np.maximum(size, norm2) / speed**2 + 3.0 * norm2 * np.maximum(size, speed) / speed**3
    )
    return kappa, tol


# --------------------------------------------------------------------------------------
# arc length
# --------------------------------------------------------------------------------------


def _speed_integral(
    squared_speed: np.ndarray, segment: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> np.ndarray:
    """Gauss–Legendre estimate of ∫ |P'(u)| du over [lo, hi] of each listed segment.

    ``squared_speed`` (segments, 5) holds the quartic ``|P'(u)|²``, highest power first
    (see :func:`_squared_speed`): five numbers per interval instead of the 3·dim of P'.
    """
    width = hi - lo
    u = lo[:, None] + width[:, None] * _GL_NODES  # (intervals, nodes)
    quartic = squared_speed[segment]
    value = quartic[:, 0, None] * u
    for power in range(1, 4):
        value += quartic[:, power, None]
        value *= u
    value += quartic[:, 4, None]
    # NB: rounding can leave a vanishing quartic a hair below zero.
    np.maximum(value, 0.0, out=value)
    return width * (np.sqrt(value, out=value) @ _GL_WEIGHTS)


def _squared_speed(coeffs: np.ndarray) -> np.ndarray:
    """Coefficients (segments, 5), highest power first, of |P'(u)|² = |3a u² + 2b u + c|²."""
    a3, b2, c1 = 3.0 * coeffs[:, 0], 2.0 * coeffs[:, 1], coeffs[:, 2]

    def dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.einsum("ij,ij->i", x, y)

    return np.stack(
        [
            dot(a3, a3),
            2.0 * dot(a3, b2),
            dot(b2, b2) + 2.0 * dot(a3, c1),
            2.0 * dot(b2, c1),
            dot(c1, c1),
        ],
        axis=1,
    )


@dataclass(frozen=True)
class LengthTable:
    """The adaptive Gauss–Legendre partition of a piecewise cubic's arc length.

    Attributes
    ----------
    coeffs : ndarray, shape (segments, 4, dim)
        The curve it was made for.
    segment, lo, hi, length : ndarray, each (intervals,)
        The accepted intervals sorted by segment then ``lo``, and the length of each.
    first : ndarray, shape (segments,)
        Each segment's first two-half estimate: their sum sets every interval's tolerance.

    Examples
    --------
    >>> import numpy as np
    >>> line = np.array([[[0, 0], [0, 0], [3, 4], [0, 0]]], dtype=float)
    >>> round(float(length_table(line).length.sum()), 12)
    5.0
    """

    coeffs: np.ndarray
    segment: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    length: np.ndarray
    first: np.ndarray

    def intervals(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        return self.segment, self.lo, self.hi, self.length


def length_table(coeffs: np.ndarray, previous: LengthTable | None = None) -> LengthTable:
    """Adaptive Gauss–Legendre partition of every segment, vectorized over intervals.

    Each round integrates every open interval as a whole and as two halves; an interval is
    accepted when the two estimates agree within its share of ``_LENGTH_RTOL`` · total,
    otherwise its halves go to the next round. One numpy pass per round over all open
    intervals of all segments: no Python loop over segments, and smooth segments are done
    after the first round.

    With ``previous`` (the table of the same number of segments before an edit), only the
    segments whose coefficients differ are integrated again; the others keep their
    intervals. Its tolerance is the one a table made afresh would use (from every segment's
    first estimate, kept per segment: :attr:`LengthTable.first`), so it is as accurate;
    the two may differ by rounding (numpy's sums round by batch), which can tip an interval
    at the tolerance's edge into one more bisection.

    Examples
    --------
    >>> import numpy as np
    >>> line = np.array([[[0, 0], [0, 0], [3, 4], [0, 0]]] * 2, dtype=float)
    >>> moved = line.copy(); moved[1, 2] = [6, 8]
    >>> again = length_table(moved, previous=length_table(line))
    >>> bool(np.allclose(again.length, length_table(moved).length, rtol=1e-15, atol=0))
    True
    >>> round(float(again.length.sum()), 12)
    15.0
    """
    c = _as_coeffs(coeffs)
    segments = c.shape[0]
    segment = _changed_segments(previous, c)
    if segment is not None:
        first = previous.first.copy()
        derivative = np.zeros((segments, 5))
        derivative[segment] = _squared_speed(c[segment])
    else:
        previous = None
        segment = np.arange(segments)
        first = np.empty(segments)
        derivative = _squared_speed(c)
    changed = segment
    lo = np.zeros(len(segment))
    hi = np.ones(len(segment))
    whole = _speed_integral(derivative, segment, lo, hi)
    accepted: list[tuple[np.ndarray, ...]] = []
    tol_per_unit = None
    for depth in range(_MAX_DEPTH + 1):
        mid = 0.5 * (lo + hi)
        left = _speed_integral(derivative, segment, lo, mid)
        right = _speed_integral(derivative, segment, mid, hi)
        halves = left + right
        if tol_per_unit is None:
            # Total from the first refinement; the parameter widths add up to `segments`.
            first[segment] = halves
            tol_per_unit = _LENGTH_RTOL * float(first.sum()) / segments
        done = np.abs(halves - whole) <= tol_per_unit * (hi - lo)
        if depth == _MAX_DEPTH:
            done[:] = True
        accepted.append((segment[done], lo[done], hi[done], halves[done]))
        refine = ~done
        if not refine.any():
            break
        segment = np.repeat(segment[refine], 2)
        lo = np.stack([lo[refine], mid[refine]], axis=1).ravel()
        hi = np.stack([mid[refine], hi[refine]], axis=1).ravel()
        whole = np.stack([left[refine], right[refine]], axis=1).ravel()
    segment, lo, hi, length = (np.concatenate(parts) for parts in zip(*accepted, strict=True))
    order = np.lexsort((lo, segment))
    parts = [segment[order], lo[order], hi[order], length[order]]
    if previous is not None:
        # The unchanged segments' intervals, in order; the new ones go in between.
        was_changed = np.zeros(segments, bool)
        was_changed[changed] = True
        kept = [part[~was_changed[previous.segment]] for part in previous.intervals()]
        at = np.searchsorted(kept[0], parts[0], side="left")
        parts = [np.insert(old, at, new) for old, new in zip(kept, parts, strict=True)]
    return LengthTable(c, *parts, first)


def _length_intervals(
    coeffs: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(segment, lo, hi, length)`` of :func:`length_table`'s accepted intervals."""
    return length_table(coeffs).intervals()


def segment_lengths(coeffs: np.ndarray) -> np.ndarray:
    """Arc length of every segment, to about 1e-9 of the total length or better.

    Adaptive Gauss–Legendre quadrature of the speed ``|P'(u)|``, vectorized over all
    segments (see :func:`arc_length`).

    Parameters
    ----------
    coeffs : array_like, shape (segments, 4, dim)
        Power-basis rows ``[a, b, c, d]`` per segment.

    Returns
    -------
    ndarray, shape (segments,)

    Examples
    --------
    >>> import numpy as np
    >>> segment_lengths(np.array([[[0, 0], [0, 0], [3, 4], [0, 0]]], dtype=float))
    array([5.])
    """
    c = _as_coeffs(coeffs)
    segment, _, _, length = _length_intervals(c)
    return np.bincount(segment, weights=length, minlength=c.shape[0])


def arc_length(coeffs: np.ndarray) -> float:
    """Total arc length of a piecewise cubic, to about 1e-9 relative or better.

    Each segment's speed ``|P'(u)|`` is integrated with an 8-node Gauss–Legendre rule on
    an adaptive partition: an interval is bisected until its whole and two-half estimates
    agree; all intervals of all segments are processed together, one numpy pass per level.
    Smooth segments stop at the first level; only cusps of planar curves (where ``|P'|``
    has a kink) go deep, on a handful of intervals.

    Parameters
    ----------
    coeffs : array_like, shape (segments, 4, dim)
        Power-basis rows ``[a, b, c, d]`` per segment.

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> parabola = np.array([[[0, 0], [0, 1], [1, 0], [0, 0]]], dtype=float)  # (u, u²)
    >>> round(arc_length(parabola), 12)  # (2√5 + asinh 2) / 4
    1.478942857545
    """
    return float(segment_lengths(coeffs).sum())


def arc_length_parameters(coeffs: np.ndarray, count: int) -> np.ndarray:
    """Parameters ``t`` of ``count`` points equally spaced by arc length, ends included.

    The cumulative length is tabulated on the adaptive quadrature partition of
    :func:`arc_length`; each target length falls in one interval, where
    ``s(u) = s(lo) + ∫_lo^u |P'|`` is inverted by Newton iterations (derivative: the speed),
    safeguarded by bisection on the interval's bracket, all targets at once. The points
    are equally spaced to about 1e-9 of the total length. A curve of zero length gives
    parameters equally spaced in ``t``.

    Parameters
    ----------
    coeffs : array_like, shape (segments, 4, dim)
        Power-basis rows ``[a, b, c, d]`` per segment.
    count : int
        Number of points, ≥ 2.

    Returns
    -------
    ndarray, shape (count,)
        Non-decreasing ``t`` in ``[0, segments]``; the first is 0, the last ``segments``.

    Examples
    --------
    >>> import numpy as np
    >>> parabola = np.array([[[0, 0], [0, 1], [1, 0], [0, 0]]], dtype=float)  # (u, u²)
    >>> arc_length_parameters(parabola, 3).round(6)
    array([0.      , 0.610739, 1.      ])
    """
    c = _as_coeffs(coeffs)
    if isinstance(count, bool) or int(count) != count or count < 2:
        raise ValueError(f"count = {count!r}: expected an integer ≥ 2")
    count = int(count)
    segments = c.shape[0]
    segment, lo, hi, length = _length_intervals(c)
    total = float(length.sum())
    if not total > 0.0:
        return np.linspace(0.0, segments, count)
    t = _invert_lengths(c, np.linspace(0.0, total, count), (segment, lo, hi, length))
    t[0], t[-1] = 0.0, float(segments)
    return np.maximum.accumulate(t)


def parameters_at_lengths(coeffs: np.ndarray, lengths: np.ndarray,
                          table: LengthTable | None = None) -> np.ndarray:
    """Parameters ``t`` where the arc length from the start reaches ``lengths``.

    The inverse of :func:`lengths_at_parameters`, by the same Newton inversion as
    :func:`arc_length_parameters` (which asks for equally spaced lengths); lengths outside
    ``[0, total]`` are clipped to it. A curve of zero length gives ``t = 0``.

    Parameters
    ----------
    coeffs : array_like, shape (segments, 4, dim)
    lengths : array_like, shape (n,)
        Arc lengths from the start, any order.
    table : LengthTable, optional
        ``length_table(coeffs)``, when the caller keeps it (asked again and again).

    Returns
    -------
    ndarray, shape (n,)
        ``t`` in ``[0, segments]``.

    Examples
    --------
    >>> import numpy as np
    >>> line = np.array([[[0, 0], [0, 0], [3, 4], [0, 0]]], dtype=float)   # length 5
    >>> parameters_at_lengths(line, [0.0, 2.5, 5.0]).round(12).tolist()
    [0.0, 0.5, 1.0]
    """
    c = _as_coeffs(coeffs)
    wanted = np.atleast_1d(np.asarray(lengths, dtype=np.float64))
    if wanted.ndim != 1 or not np.isfinite(wanted).all():
        raise ValueError("lengths: expected a 1D array of finite numbers")
    intervals = (table if table is not None else length_table(c)).intervals()
    total = float(intervals[3].sum())
    if not total > 0.0:
        return np.zeros_like(wanted)
    return _invert_lengths(c, np.clip(wanted, 0.0, total), intervals)


def lengths_at_parameters(coeffs: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Arc length from the start of the curve to each parameter ``t``.

    The lengths of the adaptive partition's intervals before ``t`` (as in
    :func:`segment_lengths`), plus the same Gauss–Legendre rule over the rest.

    Examples
    --------
    >>> import numpy as np
    >>> line = np.array([[[0, 0], [0, 0], [3, 4], [0, 0]]], dtype=float)   # length 5
    >>> lengths_at_parameters(line, [0.0, 0.5, 1.0]).tolist()
    [0.0, 2.5, 5.0]
    """
    c = _as_coeffs(coeffs)
    segments = c.shape[0]
    params = _as_parameters(t, segments)
    segment, lo, _, length = _length_intervals(c)
    cumulative = np.cumsum(length)
    k, u = _split_parameter(params, segments)
    # The last accepted interval of segment k starting at or before u.
    keys = segment * 2.0 + lo
    interval = np.searchsorted(keys, k * 2.0 + u, side="right") - 1
    before = cumulative[interval] - length[interval]
    start = lo[interval]
    return before + _speed_integral(_squared_speed(c), k, start, u)


def _invert_lengths(c: np.ndarray, target: np.ndarray,
                    intervals: tuple[np.ndarray, ...]) -> np.ndarray:
    """Parameters at arc lengths ``target`` (already within [0, total])."""
    segment, lo, hi, length = intervals
    cumulative = np.cumsum(length)
    total = float(cumulative[-1])
    # First interval whose end reaches the target; its start length is `before`.
    interval = np.minimum(np.searchsorted(cumulative, target, side="left"), len(length) - 1)
    before = cumulative[interval] - length[interval]
    k, u_lo, u_hi = segment[interval], lo[interval].copy(), hi[interval].copy()
    wanted = np.clip(target - before, 0.0, length[interval])
    span = length[interval]
    fraction = np.divide(wanted, span, out=np.zeros_like(wanted), where=span > 0)
    u = u_lo + fraction * (u_hi - u_lo)
    # NB: the speed of the segments the targets fall in only.
    rows, row = np.unique(k, return_inverse=True)
    derivative = _squared_speed(c[rows])
    start = lo[interval]
    for _ in range(60):
        residual = _speed_integral(derivative, row, start, u) - wanted
        converged = np.abs(residual) <= 1e-14 * total
        if converged.all():
            break
        # Shrink the bracket around the root, then take Newton's step where it stays inside.
        u_hi = np.where(residual > 0, u, u_hi)
        u_lo = np.where(residual < 0, u, u_lo)
        speed = np.linalg.norm(_evaluate(c, k, u, nu=1), axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = u - residual / speed
        inside = (speed > 0) & (newton > u_lo) & (newton < u_hi)
        u = np.where(converged, u, np.where(inside, newton, 0.5 * (u_lo + u_hi)))
        if np.all(converged | (u_hi - u_lo <= 4e-16)):
            break
    return np.clip(k + u, 0.0, c.shape[0])


# --------------------------------------------------------------------------------------
# closest point
# --------------------------------------------------------------------------------------


def closest_parameter(coeffs: np.ndarray, q: np.ndarray) -> tuple[float, np.ndarray]:
    """Parameter and point of the curve nearest to ``q``.

    Per segment, ``|P(u) − q|²`` is stationary where the quintic ``(P(u) − q)·P'(u)``
    vanishes. Its roots come from the eigenvalues of the stacked (segments, 5, 5)
    companion matrices, are polished by Newton steps and clipped to [0, 1]; with the two
    end points they are the candidates, and the global minimum over all of them wins.
    Segments whose Bezier bounding box lies farther than the best end point found are
    skipped first. If several points are equally near, one of them is returned.

    Parameters
    ----------
    coeffs : array_like, shape (segments, 4, dim)
        Power-basis rows ``[a, b, c, d]`` per segment.
    q : array_like, shape (dim,)
        The query point.

    Returns
    -------
    t : float
        Global parameter in ``[0, segments]``.
    point : ndarray, shape (dim,)
        The curve at ``t``.

    Examples
    --------
    >>> import numpy as np
    >>> parabola = np.array([[[0, 0], [0, 1], [1, 0], [0, 0]]], dtype=float)  # (u, u²)
    >>> t, point = closest_parameter(parabola, [0.0, 1.0])
    >>> round(t, 12), point.round(12).tolist()
    (0.707106781187, [0.707106781187, 0.5])
    """
    c = _as_coeffs(coeffs)
    dim = c.shape[2]
    query = np.asarray(q, dtype=np.float64)
    if query.shape != (dim,):
        raise ValueError(f"q: expected shape ({dim},) like the curve, got {query.shape}")
    if not np.isfinite(query).all():
        i = int(np.argmax(~np.isfinite(query)))
        raise ValueError(f"q[{i}] is {query[i]}: coordinates must be finite")

    # Prune: the curve lies in the bounding box of its Bezier points, so a segment whose
    # box is farther than some segment's end point cannot hold the minimum.
    control = _bezier_points(c)
    box_gap = np.maximum(control.min(axis=1) - query, 0.0) + np.maximum(
        query - control.max(axis=1), 0.0
    )
    lower = np.einsum("ij,ij->i", box_gap, box_gap)
    ends = control[:, [0, 3]] - query
    upper = np.einsum("ijk,ijk->ij", ends, ends).min()
    candidates_of = np.flatnonzero(lower <= upper * (1 + 1e-12))

    a, b, cc = (c[candidates_of, row] for row in range(3))
    e = c[candidates_of, 3] - query
    dot = lambda x, y: np.einsum("ij,ij->i", x, y)  # noqa: E731
    # (a u³ + b u² + c u + e) · (3a u² + 2b u + c), highest power first.
    quintic = np.stack(
        [
            3 * dot(a, a),
            5 * dot(a, b),
            4 * dot(a, cc) + 2 * dot(b, b),
            3 * dot(b, cc) + 3 * dot(a, e),
            dot(cc, cc) + 2 * dot(b, e),
            dot(cc, e),
        ],
        axis=1,
    )
    roots = _quintic_roots_in_unit_interval(quintic)
    u = np.concatenate([roots, np.zeros((len(roots), 1)), np.ones((len(roots), 1))], axis=1)
    k = np.broadcast_to(candidates_of[:, None], u.shape)
    offset = _evaluate(c, k, u) - query
    best = np.unravel_index(np.argmin(np.einsum("ijk,ijk->ij", offset, offset)), u.shape)
    segment, local = int(k[best]), float(u[best])
    return segment + local, _evaluate(c, np.array(segment), np.array(local))


def _quintic_roots_in_unit_interval(quintic: np.ndarray) -> np.ndarray:
    """Real parts of the roots of each quintic (rows, 6), polished and clipped to [0, 1]."""
    scale = np.abs(quintic).max(axis=1, keepdims=True)
    zero = scale[:, 0] == 0.0
    poly = quintic / np.where(zero[:, None], 1.0, scale)
    poly[zero] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # constant distance: any u will do
    # NB: a vanishing leading term (a = 0: a quadratic segment) would make the companion
    # matrix infinite; a tiny positive stand-in adds roots far outside [0, 1] instead and
    # perturbs the others by ~1e-13, which the Newton polish removes.
    poly[:, 0] = np.maximum(poly[:, 0], 1e-13)
    companion = np.zeros((len(poly), 5, 5))
    companion[:, 0, :] = -poly[:, 1:] / poly[:, :1]
    companion[:, np.arange(1, 5), np.arange(4)] = 1.0
    u = np.clip(np.linalg.eigvals(companion).real, 0.0, 1.0)
    slope = quintic[:, :5] * np.array([5.0, 4.0, 3.0, 2.0, 1.0])
    for _ in range(4):
        value = _horner(quintic, u)
        derivative = _horner(slope, u)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(derivative != 0, value / derivative, 0.0)
        u = np.clip(u - np.nan_to_num(step), 0.0, 1.0)
    return u


def _horner(poly: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Evaluate polynomials (rows, degree+1), highest power first, at u (rows, m)."""
    value = np.zeros_like(u)
    for column in range(poly.shape[1]):
        value = value * u + poly[:, column : column + 1]
    return value


# --------------------------------------------------------------------------------------
# rotation-minimizing frames
# --------------------------------------------------------------------------------------


def _tangents(coeffs: np.ndarray, k: np.ndarray, u: np.ndarray, size: float,
              last: bool = True) -> np.ndarray:
    """Unit tangents (n, 3); where P' vanishes, the direction of travel from P'', P'''.

    ``coeffs`` may hold some of the curve's segments only (``k`` indexes them); ``last``
    says whether its last row is the curve's last segment."""
    d1, d2, d3 = (_evaluate(coeffs, k, u, nu) for nu in (1, 2, 3))
    # At the very end of the curve the curve arrives: the limit of P'/|P'| there is −P''.
    arriving = (u == 1.0) & (k == coeffs.shape[0] - 1) & last
    d2 = np.where(arriving[:, None], -d2, d2)
    derivatives = np.stack([d1, d2, d3])
    norms = np.linalg.norm(derivatives, axis=-1)
    usable = norms > 1e-12 * size
    order = np.argmax(usable, axis=0)
    rows = np.arange(len(k))
    vector = derivatives[order, rows]
    norm = norms[order, rows]
    tangent = np.zeros_like(vector)
    tangent[:, 0] = 1.0  # a curve that is a single point: any direction
    has = usable.any(axis=0)
    tangent[has] = vector[has] / norm[has, None]
    return tangent


def _plane_normal(coeffs3: np.ndarray, planar_2d: bool) -> np.ndarray | None:
    """The unit normal of the plane a curve lies in (+z for 2D curves), or None.

    A curve is planar when its Bezier points are: their smallest singular value vanishes
    next to the largest, and the second does not (collinear points span no one plane).
    The sign makes the normal's largest component positive.
    """
    if planar_2d:
        return np.array([0.0, 0.0, 1.0])
    control = _bezier_points(coeffs3).reshape(-1, 3)
    _, singular, axes = np.linalg.svd(control - control.mean(axis=0), full_matrices=False)
    largest = singular[0] if singular[0] > 0 else 1.0
    if singular[1] > 1e-12 * largest and singular[2] <= 1e-9 * largest:
        return axes[2] * np.sign(axes[2][np.argmax(np.abs(axes[2]))])
    return None


def _initial_normal(coeffs3: np.ndarray, tangent: np.ndarray) -> np.ndarray:
    """A unit normal ⊥ ``tangent`` to start the frames of a non-planar curve from.

    The principal normal at the start, or, on a straight start, the world axis least
    aligned with the tangent, made orthogonal to it.
    """
    second = _evaluate(coeffs3, np.array(0), np.array(0.0), nu=2)
    candidate = second - np.dot(second, tangent) * tangent
    if not np.linalg.norm(candidate) > 1e-9 * np.linalg.norm(second):
        axis = np.eye(3)[np.argmin(np.abs(tangent))]
        candidate = axis - np.dot(axis, tangent) * tangent
    return candidate / np.linalg.norm(candidate)


def _reflection_steps(position: np.ndarray, tangent: np.ndarray) -> np.ndarray:
    """The double-reflection map of each step i → i+1 (Wang et al. 2008), (n−1, 3, 3).

    ``R_i = H2 H1``: H1 reflects in the plane bisecting x_i, x_{i+1}; H2 then reflects
    the mirrored tangent onto t_{i+1}. Both depend only on the samples, so all steps are
    built at once; only their composition is sequential.
    """
    chord = np.diff(position, axis=0)
    c1 = np.einsum("ij,ij->i", chord, chord)
    # NB: a zero chord (repeated parameter, or zero speed) has no bisecting plane; the
    # mean tangent is the chord's direction in the limit.
    flat = c1 <= 1e-30 * float(np.max(c1, initial=0.0))
    chord = np.where(flat[:, None], tangent[:-1] + tangent[1:], chord)
    c1 = np.einsum("ij,ij->i", chord, chord)
    eye = np.eye(3)

    def reflection(v: np.ndarray, vv: np.ndarray, floor: float) -> np.ndarray:
        usable = vv > floor
        coefficient = np.divide(2.0, vv, out=np.zeros_like(vv), where=usable)
        return eye - coefficient[:, None, None] * v[:, :, None] * v[:, None, :]

    first = reflection(chord, c1, 0.0)
    mirrored = np.einsum("nij,nj->ni", first, tangent[:-1])
    second_axis = tangent[1:] - mirrored
    # NB: the axis is about 2·t_{i+1} on smooth curves; near zero only at a reversal.
    second = reflection(second_axis, np.einsum("ij,ij->i", second_axis, second_axis), 1e-30)
    return second @ first


def _prefix_products(steps: np.ndarray) -> np.ndarray:
    """``P_0 = I``, ``P_{i+1} = R_i P_i`` for steps R (m, 3, 3); returns (m+1, 3, 3).

    Hillis–Steele scan (log₂ B batched matmuls) inside blocks of ``_SCAN_BLOCK`` steps,
    carried from block to block, so memory stays bounded on long sample arrays.
    """
    out = np.empty((len(steps) + 1, 3, 3))
    out[0] = np.eye(3)
    for start in range(0, len(steps), _SCAN_BLOCK):
        block = steps[start : start + _SCAN_BLOCK].copy()
        shift = 1
        while shift < len(block):
            block[shift:] = block[shift:] @ block[:-shift]
            shift *= 2
        out[start + 1 : start + 1 + len(block)] = block @ out[start]
    return out


def frames(coeffs: np.ndarray, t: np.ndarray, *, size: float | None = None,
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotation-minimizing frames (tangent, normal, binormal) at parameters ``t``.

    The frame is carried from ``t = 0`` along the curve by the double-reflection method
    (Wang, Jüttler, Zheng, Liu 2008, "Computation of rotation minimizing frames"), over
    the caller's parameters merged with the evenly spaced ``k / 16`` up to the largest
    ``t`` asked for, so a frame at ``t`` does not depend on which other parameters were
    asked for. All step
    rotations are built at once; their composition, a recurrence, runs as a blocked
    parallel-prefix product of 3×3 matrices (a few batched matmuls, no loop per sample).
    The frame does not twist about the tangent and does not flip where the curvature
    vanishes (inflections, straight parts), unlike the Frenet frame.

    2D curves (lifted to z = 0) and planar 3D curves have the normal in the plane,
    ``N = n × T``, and the plane normal as binormal (+z for 2D) all along: that is their
    RMF exactly, so it is computed at ``t`` directly, without the stepping. Other curves
    begin with the principal normal, or on a straight start with the world axis least
    aligned with the tangent. Where ``P'`` vanishes the tangent is the direction of
    travel (from ``P''``).

    Parameters
    ----------
    coeffs : array_like, shape (segments, 4, dim), dim 2 or 3
        Power-basis rows ``[a, b, c, d]`` per segment.
    t : float or array_like, shape (n,)
        Global parameters in ``[0, segments]``, any order.
    size : float, optional
        The curve's size, :attr:`SegmentBoxes.scale` of ``coeffs``, where the caller keeps
        it (:class:`splines.timing.Motion` does, across edits); computed when not given.

    Returns
    -------
    tangent, normal, binormal : ndarray, each (n, 3)
        Orthonormal, right-handed: ``binormal = tangent × normal``.

    Examples
    --------
    >>> import numpy as np
    >>> arc = np.array([[[0, 0], [-1, 0], [1, 1], [0, 0]]], dtype=float)
    >>> tangent, normal, binormal = frames(arc, [0.0, 0.5, 1.0])
    >>> np.abs(binormal).tolist()
    [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]
    """
    c = _as_coeffs(coeffs)
    dim = c.shape[2]
    if dim not in (2, 3):
        raise ValueError(f"coeffs: frames need a 2D or 3D curve, got dim = {dim}")
    segments = c.shape[0]
    requested = _as_parameters(t, segments)
    # NB: a 2D curve's z = 0 adds nothing to the diagonal.
    size = _geometry_scale(c) if size is None else _as_size(size)
    if dim == 2:
        # NB: the RMF of a planar curve is (T, n × T, n) in closed form (below); a 2D
        # curve's n is +z, and only the segments asked for are lifted to z = 0.
        k, u = _split_parameter(requested, segments)
        rows, k = np.unique(k, return_inverse=True)
        lifted = np.concatenate([c[rows], np.zeros((len(rows), 4, 1))], axis=2)
        last = bool(len(rows)) and rows[-1] == segments - 1
        tangent = _tangents(lifted, k, u, size, last=last)
        normal = np.cross(np.array([0.0, 0.0, 1.0]), tangent)
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        return tangent, normal, np.cross(tangent, normal)
    coeffs3 = c
    plane = _plane_normal(coeffs3, False)
    if plane is not None:
        # NB: a planar curve's plane normal is itself rotation-minimizing (constant and
        # ⊥ T), so its RMF is (T, n × T, n) in closed form: no stepping from t = 0.
        k, u = _split_parameter(requested, segments)
        tangent = _tangents(coeffs3, k, u, size)
        normal = np.cross(plane, tangent)
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        return tangent, normal, np.cross(tangent, normal)

    grid = np.linspace(0.0, segments, _RMF_STEPS_PER_SEGMENT * segments + 1)
    grid = grid[grid <= requested.max()]  # the frame at t depends on [0, t] only
    merged = np.concatenate([grid, requested])
    order = np.argsort(merged, kind="stable")
    k, u = _split_parameter(merged[order], segments)
    position = _evaluate(coeffs3, k, u)
    tangent = _tangents(coeffs3, k, u, size)

    normal0 = _initial_normal(coeffs3, tangent[0])
    rotation = _prefix_products(_reflection_steps(position, tangent))
    normal = rotation @ normal0
    # Remove the rounding drift of the long product: back to exactly ⊥ and unit length.
    normal -= np.einsum("ij,ij->i", normal, tangent)[:, None] * tangent
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)

    where = np.empty(len(merged), dtype=np.int64)
    where[order] = np.arange(len(merged))
    pick = where[len(grid) :]
    tangent, normal = tangent[pick], normal[pick]
    binormal = np.cross(tangent, normal)
    return tangent, normal, binormal


# --------------------------------------------------------------------------------------
# convex hull
# --------------------------------------------------------------------------------------


def convex_hull(points_2d: np.ndarray) -> np.ndarray:
    """Indices of the convex hull's vertices, counter-clockwise.

    Andrew's monotone chain. Vectorized: the lexicographic sort, the removal of duplicate
    points, and an Akl–Toussaint pre-filter that drops every point strictly inside the
    octagon of the extreme points in eight directions (most points of a typical set); the
    stack walk over the remaining candidates is sequential by nature.

    Degenerate inputs: the hull starts at the lexicographically smallest point (least x,
    then least y). Points on a hull edge are not vertices. Duplicates count once, as the
    smallest index among them. One distinct point gives one index; two distinct points,
    or any number of collinear ones, give the two extreme points.

    Parameters
    ----------
    points_2d : array_like, shape (n, 2), n ≥ 1

    Returns
    -------
    ndarray of int64, shape (h,)

    Examples
    --------
    >>> convex_hull([[0, 0], [1, 1], [2, 0], [1, 0.5], [2, 2], [0, 2], [1, 0]]).tolist()
    [0, 2, 4, 5]
    """
    points = np.asarray(points_2d, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2 or points.shape[0] < 1:
        raise ValueError(f"points_2d: expected shape (n, 2) with n ≥ 1, got {points.shape}")
    bad = ~np.isfinite(points)
    if bad.any():
        i, axis = (int(x) for x in np.argwhere(bad)[0])
        raise ValueError(f"points_2d[{i}, {axis}] is {points[i, axis]}: must be finite")
    order = np.lexsort((points[:, 1], points[:, 0]))
    ordered = points[order]
    distinct = np.ones(len(order), dtype=bool)
    distinct[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
    order, ordered = order[distinct], ordered[distinct]
    if len(order) <= 2:
        return order.astype(np.int64)

    keep = ~_inside_extreme_octagon(ordered)
    order, ordered = order[keep], ordered[keep]
    xs, ys = ordered[:, 0].tolist(), ordered[:, 1].tolist()

    def chain(indices: range) -> list[int]:
        hull: list[int] = []
        for i in indices:
            while len(hull) >= 2:
                o, m = hull[-2], hull[-1]
                turn = (xs[m] - xs[o]) * (ys[i] - ys[o]) - (ys[m] - ys[o]) * (xs[i] - xs[o])
                if turn > 0.0:
                    break
                hull.pop()
            hull.append(i)
        return hull

    lower = chain(range(len(xs)))
    upper = chain(range(len(xs) - 1, -1, -1))
    return order[np.array(lower[:-1] + upper[:-1], dtype=np.int64)].astype(np.int64)


def _inside_extreme_octagon(points: np.ndarray) -> np.ndarray:
    """Mask of points strictly inside the polygon of the extreme points (Akl–Toussaint)."""
    x, y = points[:, 0], points[:, 1]
    # Extremes in the directions −90°, −45°, 0°, 45°, 90°, 135°, 180°, 225°: in that order
    # they are hull points in counter-clockwise order.
    extremes = np.array(
        [
            np.argmin(y),
            np.argmax(x - y),
            np.argmax(x),
            np.argmax(x + y),
            np.argmax(y),
            np.argmax(y - x),
            np.argmin(x),
            np.argmin(x + y),
        ]
    )
    extremes = extremes[np.r_[True, extremes[1:] != extremes[:-1]]]
    if len(extremes) > 1 and extremes[-1] == extremes[0]:
        extremes = extremes[:-1]
    if len(extremes) < 3:
        return np.zeros(len(points), dtype=bool)
    start = points[extremes]
    edge = np.roll(start, -1, axis=0) - start  # (vertices, 2)
    relative = points[:, None, :] - start[None, :, :]  # (n, vertices, 2)
    turn = edge[None, :, 0] * relative[..., 1] - edge[None, :, 1] * relative[..., 0]
    return np.all(turn > 0.0, axis=1)
