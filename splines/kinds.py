"""The seven cubic kinds.

Interpolating kinds pass through every key: natural cubic (C², one global tridiagonal
solve), Hermite (given tangents), cardinal (tension ``t``), Catmull-Rom (uniform,
centripetal or chordal) and Kochanek-Bartels (tension, bias, continuity per key).
Approximating kinds follow a control polygon: piecewise cubic Bezier and the uniform
cubic B-spline.

End conditions of open curves, for every kind that needs end tangents:

- ``ends="natural"`` (default): zero second derivative at the first and last key, as the
  ``splines`` package does. For Hermite-form kinds the end tangent is
  ``D₀ = (3 (p₁ − p₀) − D₁⁻) / 2`` from the neighbouring key's incoming tangent.
- ``ends="clamped"`` with ``start_tangent=`` and ``end_tangent=`` (per unit of ``t``).
- ``closed=True``: periodic, with a segment from the last key back to the first.

Tension conventions: our ``tension`` is the textbook's (Hearn & Baker, Kochanek &
Bartels, the ``splines`` package, Processing's ``curveTightness``): ``t = 0`` is
Catmull-Rom, ``t = 1`` gives zero tangents, ``t < 0`` loosens. three.js's
``CatmullRomCurve3.tension`` τ (default 0.5 = Catmull-Rom) multiplies the chord
``p_k+1 − p_k-1`` directly, so it is our ``s``: ``τ = s = (1 − t) / 2``, ``t = 1 − 2τ``.
"""

from __future__ import annotations

import math
from functools import cached_property, lru_cache

import numpy as np
from numpy.typing import ArrayLike

from . import _validate
from .basis import (
    BEZIER,
    BSPLINE,
    HERMITE,
    cardinal_matrix,
    kochanek_bartels_matrix,
    kochanek_bartels_tangent_weights,
)
from .curve import Curve, GeometryWindows, canonical_geometry, key_windows
from .solvers import natural_spline_tangents, scratch

_ENDS = ("natural", "clamped")


def _sliding_patches(count: int, closed: bool, segments: int) -> np.ndarray:
    """Windows ``k-1 .. k+2`` over ``count`` keys: wrapped when closed, clamped when open."""
    start = np.arange(segments)[:, None] + np.arange(-1, 3)[None, :]
    if closed:
        return start % count
    return np.clip(start, 0, count - 1)


def _end_tangent_arguments(
    points: np.ndarray, closed: bool, ends: str, start_tangent, end_tangent
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Validated clamped end tangents, or ``(None, None)`` for natural ends / closed curves."""
    _validate.choice(ends, _ENDS, "ends")
    if ends == "natural":
        if start_tangent is not None or end_tangent is not None:
            raise ValueError('start_tangent/end_tangent: only used with ends="clamped"')
        return None, None
    if closed:
        raise ValueError('ends: a closed curve has no ends; use ends="natural" (the default)')
    if start_tangent is None or end_tangent is None:
        raise ValueError('ends="clamped" needs both start_tangent= and end_tangent=')
    dim = points.shape[1]
    return (
        _validate.vector(start_tangent, dim, "start_tangent"),
        _validate.vector(end_tangent, dim, "end_tangent"),
    )


def _end_tangents(
    points: np.ndarray,
    second_in: np.ndarray | None,
    second_last_out: np.ndarray | None,
    start_tangent: np.ndarray | None,
    end_tangent: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    """An open curve's (start, end) tangents from its end conditions.

    Natural: ``P''(0) = 0`` on the first segment gives ``D₀ = (3 (p₁ − p₀) − D₁⁻) / 2``
    from the second key's incoming tangent ``second_in``, and likewise at the end from the
    second-to-last key's outgoing one. With two keys both ends are natural at once:
    ``D₀ = D₁ = p₁ − p₀`` (the inner tangents are not used). Clamped: as given.
    """
    if start_tangent is not None:
        return start_tangent, end_tangent
    n = len(points)
    if n == 2:
        chord = points[1] - points[0]
        return chord, chord.copy()
    # NB: both ends at once, rows (1, n-1) minus rows (0, n-2) through slices with a step:
    # on a 100-key curve the calls on (dim,) vectors are the cost.
    ends = np.subtract(points[1 :: n - 2], points[: n - 1 : n - 2])
    ends *= 3.0
    ends[0] -= second_in
    ends[1] -= second_last_out
    ends *= 0.5
    return ends[0], ends[1]


def _set_open_end_tangents(
    points: np.ndarray,
    incoming: np.ndarray,
    outgoing: np.ndarray,
    start_tangent: np.ndarray | None,
    end_tangent: np.ndarray | None,
) -> None:
    """Fill the end tangents of an open curve in place (:func:`_end_tangents`)."""
    outgoing[0], incoming[-1] = _end_tangents(
        points, incoming[1], outgoing[-2], start_tangent, end_tangent
    )
    # An open curve never uses the incoming tangent of its first key nor the outgoing one
    # of its last; repeat the used one so displays and exports have something sensible.
    incoming[0] = outgoing[0]
    outgoing[-1] = incoming[-1]


def _hermite_records(
    points: ArrayLike, closed: bool, shared: bool, validate: bool = True, fill: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Validate the points straight into the key records of a Hermite-form curve.

    One record per key, ``[p, D]`` when each key has one tangent (``shared``), else
    ``[D⁻, p, D⁺]``; a closed curve repeats key 0 after the last (filled by
    :class:`_HermiteForm`). Either way segment k's geometry is one contiguous window of
    the flat records (``[p_k, D_k, p_k+1, D_k+1]`` or ``[p_k, D⁺_k, D⁻_k+1, p_k+1]``),
    which sampling reads in place. Returns ``(records, points, incoming, outgoing)``: the
    last three are ``(n, dim)`` views into the records (the tangents' the same one when
    shared), the tangents left to fill. ``validate=False`` takes points already validated
    (a float64 ``(n, dim)`` array) and only copies them; ``fill=False`` leaves the points
    to the caller too (:func:`_validate.copy_checked`, with the tangents).
    """
    source = _validate.point_array(points, minimum=3 if closed else 2) if validate else points
    n, dim = source.shape
    records = np.empty((n + 1 if closed else n, 2 if shared else 3, dim))
    points = records[:n, 0 if shared else 1]
    if fill:
        _validate.copy_rows(points, source)
    if shared:
        return records, points, records[:n, 1], records[:n, 1]
    return records, points, records[:n, 0], records[:n, 2]


def _window_basis(rows: tuple[int, ...]) -> np.ndarray:
    basis = np.empty((4, 4))
    basis[:, list(rows)] = HERMITE
    basis.setflags(write=False)
    return basis


#: Per record layout (2 or 3 fields): the window row holding each canonical geometry row
#: ``p_k, p_k+1, D⁺_k, D⁻_k+1``, and ``M_H`` with its columns moved to match.
_HERMITE_WINDOWS = {
    fields: (rows, _window_basis(rows)) for fields, rows in ((2, (0, 2, 1, 3)), (3, (0, 3, 1, 2)))
}


class _HermiteForm(Curve):
    """Kinds evaluated as Hermite segments ``[p_k, p_k+1, D⁺_k, D⁻_k+1]`` with ``M_H``.

    ``records`` come from :func:`_hermite_records`, points and tangents filled in; the
    tangent properties are views of them. A kind may pass ``None`` and make them on first
    use in :meth:`_make_records` (when it samples and evaluates another way).
    """

    def __init__(self, points, closed, records, explicit):
        super().__init__(points, closed)
        explicit.setflags(write=False)
        self._explicit = explicit
        self._records_made = None
        if records is not None:
            self._keep_records(records)

    def _keep_records(self, records: np.ndarray) -> None:
        n = len(self._points)
        if self._closed:
            records[n] = records[0]
        records.setflags(write=False)
        shared = records.shape[1] == 2
        self._records_made = records
        self._tangents_in = records[:n, 1 if shared else 0]
        self._tangents_out = records[:n, 1 if shared else 2]

    @property
    def _records(self) -> np.ndarray:
        if self._records_made is None:
            self._keep_records(self._make_records())
        return self._records_made

    def _tangent_views(self) -> tuple[np.ndarray, np.ndarray]:
        self._records  # noqa: B018 (made on first use)
        return self._tangents_in, self._tangents_out

    def _make_records(self) -> np.ndarray:
        raise NotImplementedError

    @property
    def basis(self) -> np.ndarray:
        return HERMITE.copy()

    @property
    def tangents_in(self) -> np.ndarray:
        """Incoming tangent at each key, ``(n, dim)``: segment k ends with ``tangents_in[k+1]``."""
        return self._tangent_views()[0]

    @property
    def tangents_out(self) -> np.ndarray:
        """Outgoing tangent at each key, ``(n, dim)``: segment k starts with ``tangents_out[k]``."""
        return self._tangent_views()[1]

    @property
    def explicit_tangents(self) -> np.ndarray:
        """(n,) bool: keys whose tangents a GPU takes as given rather than by the kind's rule."""
        return self._explicit

    def _segment_count(self) -> int:
        n = len(self._points)
        return n if self._closed else n - 1

    def patch_indices(self) -> np.ndarray:
        return _sliding_patches(len(self._points), self._closed, self.segments)

    def _record_windows(self) -> GeometryWindows:
        records = self._records
        fields, dim = records.shape[1:]
        rows, basis = _HERMITE_WINDOWS[fields]
        offset = 0 if fields == 2 else dim
        return GeometryWindows(
            records.reshape(-1), offset, fields * dim, self.segments, dim, basis, rows
        )

    def _windows(self) -> GeometryWindows:
        return self._record_windows()

    def _geometry(self) -> np.ndarray:
        # The Hermite geometry from the records, whatever the kind samples with.
        return canonical_geometry(self._record_windows())


class NaturalCubicSpline(_HermiteForm):
    """The C² interpolating cubic spline through ``points`` (one segment per unit of ``t``).

    Its tangents come from one O(n) tridiagonal solve (:mod:`splines.solvers`); every
    segment is then a Hermite segment. It matches
    ``scipy.interpolate.CubicSpline(np.arange(n), points, bc_type=...)``.

    Parameters
    ----------
    points : (n, dim) array_like, n ≥ 2 (≥ 3 when closed), dim 2 or 3
    closed : bool
        Periodic spline through the keys and back to the first.
    ends : {"natural", "clamped"}
        Zero second derivative at the ends, or the given ``start_tangent``/``end_tangent``.

    Examples
    --------
    >>> import splines as sp
    >>> c = sp.NaturalCubicSpline([[0, 0], [1, 1], [2, 0], [3, 1]])
    >>> c.segments, c.evaluate(2.0)
    (3, array([2., 0.]))
    """

    kind = "natural"

    def __init__(
        self,
        points: ArrayLike,
        closed: bool = False,
        ends: str = "natural",
        start_tangent: ArrayLike | None = None,
        end_tangent: ArrayLike | None = None,
    ) -> None:
        source = _validate.point_array(points, minimum=3 if closed else 2, finite=False)
        records, points, _, tangents = _hermite_records(
            source, closed, True, validate=False, fill=False
        )
        _validate.copy_checked([(points, source, "points")])
        start, end = _end_tangent_arguments(points, closed, ends, start_tangent, end_tangent)
        # NB: the solve reads the points as given (contiguous rows) and writes the tangents
        # straight into the records sampling reads.
        natural_spline_tangents(
            source, closed=closed, start_tangent=start, end_tangent=end, out=tangents
        )
        self.ends = ends
        super().__init__(points, closed, records, np.ones(len(points), dtype=bool))


def _given_tangents(tangents, tangents_in, tangents_out, ends) -> list[tuple[object, str]]:
    """A Hermite spline's tangent arguments as ``(value, name)``: one, or incoming and outgoing."""
    if ends != "natural":
        raise ValueError("ends: a Hermite spline's end tangents are given with the tangents")
    if tangents is not None:
        if tangents_in is not None or tangents_out is not None:
            raise ValueError("give either tangents= or tangents_in=/tangents_out=, not both")
        return [(tangents, "tangents")]
    if tangents_in is not None and tangents_out is not None:
        return [(tangents_in, "tangents_in"), (tangents_out, "tangents_out")]
    raise ValueError("a Hermite spline needs tangents= or both tangents_in= and tangents_out=")


class HermiteSpline(_HermiteForm):
    """Hermite interpolation: a cubic between each pair of keys with the given tangents.

    Parameters
    ----------
    points : (n, dim) array_like
    tangents : (n, dim) array_like, optional
        One tangent per key (per unit of ``t``), used on both sides of the key.
    tangents_in, tangents_out : (n, dim) array_like, optional
        Separate incoming and outgoing tangents instead (a corner when they differ).
    closed : bool

    Examples
    --------
    >>> import splines as sp
    >>> c = sp.HermiteSpline([[0, 0], [1, 0]], [[0, 1], [0, -1]])
    >>> c.evaluate(0.5)
    array([0.5 , 0.25])
    """

    kind = "hermite"

    def __init__(
        self,
        points: ArrayLike,
        tangents: ArrayLike | None = None,
        *,
        tangents_in: ArrayLike | None = None,
        tangents_out: ArrayLike | None = None,
        closed: bool = False,
        ends: str = "natural",
    ) -> None:
        source = _validate.point_array(points, minimum=3 if closed else 2, finite=False)
        records, points, into_in, into_out = _hermite_records(
            source, closed, tangents is not None, validate=False, fill=False
        )
        # NB: points and tangents are copied into the records and checked in one blocked
        # pass (:func:`_validate.copy_checked`).
        copies = [(points, source, "points")]
        try:
            given = _given_tangents(tangents, tangents_in, tangents_out, ends)
            for target, (value, name) in zip((into_in, into_out), given, strict=False):
                copies.append((target, _validate.vector_array(value, source.shape, name), name))
        except ValueError:
            _validate.check_finite(source, "points")  # as always, the points' own error first
            raise
        _validate.copy_checked(copies)
        super().__init__(points, closed, records, np.ones(len(points), dtype=bool))


def _chord_blend(
    points: np.ndarray,
    chords: np.ndarray,
    before: np.ndarray,
    after: np.ndarray,
    ends: bool = True,
) -> np.ndarray:
    """``before · d⁻ + after · d⁺`` at every key, the chords wrapping round at the ends.

    ``d⁻ = p_k − p_k-1`` and ``d⁺ = p_k+1 − p_k``; ``chords`` is ``p[1:] − p[:-1]``; the
    weights are scalars or one per key (n,). Returns a scratch buffer (contiguous rows);
    without ``ends`` its first and last rows are left for the caller (open curves, whose
    end conditions decide them).
    """
    per_key = np.ndim(before) > 0
    if per_key:
        before, after = before[:, None], after[:, None]

    def at(weights: np.ndarray, rows: slice | int) -> np.ndarray:
        return weights[rows] if per_key else weights

    wrap = points[0] - points[-1]  # d⁻ of key 0, d⁺ of key n-1 (closed curves)
    inner = slice(1, -1)
    blend = scratch("kochanek-bartels.blend", points.shape)
    product = scratch("kochanek-bartels.product", chords[1:].shape)
    np.multiply(chords[:-1], at(before, inner), out=blend[inner])
    np.multiply(chords[1:], at(after, inner), out=product)
    blend[inner] += product
    if ends:
        blend[0] = at(before, 0) * wrap + at(after, 0) * chords[0]
        blend[-1] = at(before, -1) * chords[-1] + at(after, -1) * wrap
    return blend


@lru_cache(maxsize=64)
def _kochanek_bartels_basis(tension: float, bias: float, continuity: float) -> np.ndarray:
    """:func:`kochanek_bartels_matrix`, kept per parameter set (read-only)."""
    basis = kochanek_bartels_matrix(tension, bias, continuity)
    basis.setflags(write=False)
    return basis


def _per_key(value: ArrayLike, count: int, name: str) -> np.ndarray:
    """A validated per-key parameter, read-only; a scalar is one value seen ``count`` times.

    NB: a stride-0 view, not ``np.full``: three fresh arrays of 10⁵ keys cost more page
    faults than the rest of the curve's construction.
    """
    if isinstance(value, (int, float)):  # the common case, without numpy's conversions
        number = float(value)
        if not math.isfinite(number):
            raise ValueError(f"{name}: {number} is not finite")
        single = np.array([number])
    elif np.ndim(value) == 0:
        single = _validate.per_key(value, 1, name)
    else:
        array = _validate.per_key(value, count, name)
        array.setflags(write=False)
        return array
    view = np.ndarray((count,), np.float64, single, 0, (0,))
    view.setflags(write=False)
    return view


def _four_point_keys(
    keys: np.ndarray, closed: bool, weights: tuple[float, ...], ends: tuple
) -> bool:
    """Fill the phantom ends of a KB curve with one t, b, c, so that ``M_KB`` gives it.

    ``keys`` is ``(n + 2, dim)`` for open curves, the points in rows 1..n. The phantom
    ``p₋₁`` makes the outgoing tangent at key 0, ``out_prev (p₀ − p₋₁) + out_next (p₁ −
    p₀)``, the one the end condition asks for, and likewise ``p_n`` the incoming one at
    the last key. Returns False (and leaves the keys) where a weight that would divide
    is (nearly) zero: tension 1, continuity −1, bias ±1; the Hermite form serves then.
    """
    if closed:
        return True
    out_prev, out_next, in_prev, in_next = weights
    if min(abs(out_prev), abs(in_next)) < 1e-8:
        return False
    points = keys[1:-1]
    n = len(points)
    if n > 2:
        # The tangents next to the ends, which the natural end condition starts from.
        second_in = in_prev * (points[1] - points[0]) + in_next * (points[2] - points[1])
        second_last_out = out_prev * (points[-2] - points[-3]) + out_next * (
            points[-1] - points[-2]
        )
    else:
        second_in = second_last_out = None
    start, end = _end_tangents(points, second_in, second_last_out, *ends)
    keys[0] = points[0] - (start - out_next * (points[1] - points[0])) / out_prev
    keys[-1] = points[-1] + (end - in_prev * (points[-1] - points[-2])) / in_next
    return True


class KochanekBartelsSpline(_HermiteForm):
    """Kochanek-Bartels (TCB) spline: tension, bias and continuity, scalars or one per key.

    Tangents follow Kochanek & Bartels (1984), as the ``splines`` package does (some
    textbook transcriptions swap the continuity factors). At key k with chords
    ``d⁻ = p_k − p_k-1`` and ``d⁺ = p_k+1 − p_k``::

        outgoing D⁺_k = (1−t)(1+b)(1+c)/2 · d⁻ + (1−t)(1−b)(1−c)/2 · d⁺
        incoming D⁻_k = (1−t)(1+b)(1−c)/2 · d⁻ + (1−t)(1−b)(1+c)/2 · d⁺

    ``t = b = c = 0`` is Catmull-Rom; ``c = −1`` makes the segments straight; ``c ≠ 0``
    breaks tangent continuity (C0 joints). At the ends of an open curve the end
    conditions decide the tangent, so the end keys' own parameters have no effect.

    Examples
    --------
    >>> import splines as sp
    >>> c = sp.KochanekBartelsSpline([[0, 0], [1, 1], [2, 0]], continuity=-1)
    >>> c.evaluate(0.5)
    array([0.5, 0.5])
    """

    kind = "kochanek-bartels"

    def __init__(
        self,
        points: ArrayLike,
        tension: ArrayLike = 0.0,
        bias: ArrayLike = 0.0,
        continuity: ArrayLike = 0.0,
        closed: bool = False,
        ends: str = "natural",
        start_tangent: ArrayLike | None = None,
        end_tangent: ArrayLike | None = None,
    ) -> None:
        # NB: open curves' keys get room for two phantom ends in the same array, used when
        # the curve can be sampled in its four-point form (see _four_point_keys).
        keys = _validate.points_with_margin(
            points, minimum=3 if closed else 2, margin=0 if closed else 1
        )
        points = keys if closed else keys[1:-1]
        self._keys = keys
        n = len(points)
        #: Per-key parameters, (n,) each. NB: ``continuity`` is taken by the continuity
        #: report, so the parameter is ``continuity_parameter``; ``tcb`` holds all three.
        self.tension = _per_key(tension, n, "tension")
        self.bias = _per_key(bias, n, "bias")
        self.continuity_parameter = _per_key(continuity, n, "continuity")
        self._ends = _end_tangent_arguments(points, closed, ends, start_tangent, end_tangent)
        self.ends = ends
        # NB: parameters given as scalars give scalar weights: whole-array products then,
        # instead of broadcasting a column over (n, dim) rows.
        scalars = all(
            isinstance(x, (int, float)) or np.ndim(x) == 0 for x in (tension, bias, continuity)
        )
        if scalars:
            source = (
                float(self.tension[0]),
                float(self.bias[0]),
                float(self.continuity_parameter[0]),
            )
        else:
            source = (self.tension, self.bias, self.continuity_parameter)
        self._weights = kochanek_bartels_tangent_weights(*source)
        explicit = np.zeros(n, dtype=bool)
        if not closed:
            explicit[[0, -1]] = True
        super().__init__(points, closed, None, explicit)
        # One t, b, c for every key makes every segment U · M_KB · [p_k-1 .. p_k+2]: the
        # keys (with phantom ends) are the geometry and the tangents are made only if asked.
        self._four_point = scalars and _four_point_keys(keys, closed, self._weights, self._ends)
        self._four_point_basis = _kochanek_bartels_basis(*source) if self._four_point else None
        keys.setflags(write=False)
        if not self._four_point:
            self._keep_records(self._make_records())

    def _make_records(self) -> np.ndarray:
        points, closed, weights = self._points, self._closed, self._weights
        # With continuity 0 both tangents of a key are the same: computed once, stored once.
        shared = not self.continuity_parameter.any()
        records, _, incoming, outgoing = _hermite_records(points, closed, shared, validate=False)
        chords = scratch("kochanek-bartels.chords", (len(points) - 1, points.shape[1]))
        np.subtract(points[1:], points[:-1], out=chords)
        # Open curves' end rows come from the end conditions below.
        _validate.copy_rows(outgoing, _chord_blend(points, chords, *weights[:2], closed))
        if not shared:
            _validate.copy_rows(incoming, _chord_blend(points, chords, *weights[2:], closed))
        if not closed:
            _set_open_end_tangents(points, incoming, outgoing, *self._ends)
        return records

    def _windows(self) -> GeometryWindows:
        if not self._four_point:
            return self._record_windows()
        first = -1 if self._closed else 0
        return key_windows(self._keys, first, 1, self.segments, self._four_point_basis)

    @cached_property
    def tcb(self) -> np.ndarray:
        """``(n, 3)``: tension, bias and continuity of each key (made on first use)."""
        return np.stack([self.tension, self.bias, self.continuity_parameter], axis=1)


class CatmullRomSpline(Curve):
    """Catmull-Rom spline, uniform (α = 0), centripetal (α = 0.5) or chordal (α = 1).

    With α ≠ 0 the knots are spaced by ``|p_k+1 − p_k|^α`` and each segment is
    reparameterized to one unit of ``t``: the tangents at key k are those of the
    non-uniform spline, scaled by the knot interval of the segment they belong to, so
    ``tangents_in`` and ``tangents_out`` differ (the curve is C1 in its knot parameter,
    G1 in ``t``). With α = 0 this is the cardinal spline with ``t = 0``: ``basis`` is
    ``M_C(1/2)`` and the geometry four consecutive keys.

    Consecutive keys must be distinct when α ≠ 0 (their knot interval would be zero).

    Examples
    --------
    >>> import splines as sp
    >>> c = sp.CatmullRomSpline([[0, 0], [1, 1], [3, 1], [4, 0]], alpha=0.5)
    >>> c.evaluate(1.0)
    array([1., 1.])
    """

    kind = "catmull-rom"

    def __init__(
        self,
        points: ArrayLike,
        alpha: float = 0.0,
        closed: bool = False,
        ends: str = "natural",
        start_tangent: ArrayLike | None = None,
        end_tangent: ArrayLike | None = None,
    ) -> None:
        minimum = 3 if closed else 2
        self.alpha = _validate.scalar(alpha, "alpha")
        self.ends = ends
        self._hermite_form: _HermiteForm | None = None
        self._cardinal: _CardinalForm | None = None
        if self.alpha == 0.0:
            # NB: open curves' keys get their phantom ends in the same array (no second copy).
            keys = _validate.points_with_margin(points, minimum=minimum, margin=0 if closed else 1)
            points = keys if closed else keys[1:-1]
            start, end = _end_tangent_arguments(points, closed, ends, start_tangent, end_tangent)
            super().__init__(points, closed)
            self._cardinal = _CardinalForm(points, closed, 0.5, start, end, keys)
            return
        # NB: the points are validated straight into the key records (one copy, no keys
        # array with phantom ends: the Hermite form has none).
        source = _validate.point_array(points, minimum=minimum)
        records, points, incoming, outgoing = _hermite_records(
            source, closed, shared=False, validate=False
        )
        start, end = _end_tangent_arguments(points, closed, ends, start_tangent, end_tangent)
        super().__init__(points, closed)
        _nonuniform_catmull_rom_tangents(points, closed, self.alpha, incoming, outgoing)
        explicit = np.zeros(len(points), dtype=bool)
        if not closed:
            _set_open_end_tangents(points, incoming, outgoing, start, end)
            explicit[0] = explicit[-1] = True
        self._hermite_form = _HermiteForm(points, closed, records, explicit)

    @property
    def _hermite(self) -> _HermiteForm:
        """The Hermite form: the curve itself when α ≠ 0; with α = 0 made on first use, for
        the tangent properties only (the cardinal form is what gets evaluated)."""
        if self._hermite_form is None:
            tangents = self._cardinal.tangents()[0]  # the cardinal form's keys have one each
            records, _, into, _ = _hermite_records(
                self._points, self._closed, shared=True, validate=False
            )
            _validate.copy_rows(into, tangents)
            explicit = np.zeros(len(self._points), dtype=bool)
            self._hermite_form = _HermiteForm(self._points, self._closed, records, explicit)
        return self._hermite_form

    @property
    def tangents_in(self) -> np.ndarray:
        return self._hermite.tangents_in

    @property
    def tangents_out(self) -> np.ndarray:
        return self._hermite.tangents_out

    @property
    def explicit_tangents(self) -> np.ndarray:
        return self._hermite.explicit_tangents

    @property
    def basis(self) -> np.ndarray:
        return cardinal_matrix(0.5) if self._cardinal else HERMITE.copy()

    @property
    def key_points(self) -> np.ndarray:
        return self._cardinal.key_points if self._cardinal else self._points

    @property
    def key_offset(self) -> int:
        return self._cardinal.key_offset if self._cardinal else 0

    def patch_indices(self) -> np.ndarray:
        return self._cardinal.patch_indices() if self._cardinal else self._hermite.patch_indices()

    def _segment_count(self) -> int:
        n = len(self._points)
        return n if self._closed else n - 1

    def _key_window_layout(self) -> tuple[int, int]:
        return (-1 if self._closed else 0), 1

    def _windows(self) -> GeometryWindows:
        return super()._windows() if self._cardinal else self._hermite._geometry_windows


def _nonuniform_catmull_rom_tangents(
    points: np.ndarray, closed: bool, alpha: float, incoming: np.ndarray, outgoing: np.ndarray
) -> None:
    """Tangents of the non-uniform Catmull-Rom spline, each in its own segment's unit ``t``,
    written into ``incoming`` and ``outgoing`` (``(n, dim)``, any strides: record views).

    With knot intervals ``Δ_k = |p_k+1 − p_k|^α``, the derivative with respect to the
    knot parameter at key k is (Barry-Goldman / Yuksel et al.)::

        v_k = (p_k − p_k-1)/Δ_k-1 − (p_k+1 − p_k-1)/(Δ_k-1 + Δ_k) + (p_k+1 − p_k)/Δ_k

    and segment k, mapped to one unit of ``t``, starts with ``Δ_k v_k`` and ends with
    ``Δ_k v_k+1``. Open curves' end tangents are set by the end conditions afterwards.
    One curve is a stack of one for :func:`nonuniform_catmull_rom_tangents_stacked`.
    """
    if not nonuniform_catmull_rom_tangents_stacked(points[None], closed, alpha,
                                                   incoming[None], outgoing[None]):
        n = len(points)
        chords = np.roll(points, -1, axis=0) - points     # chord k: p_k → p_k+1 (wrapping)
        squared = np.einsum("ij,ij->i", chords, chords)[: n if closed else n - 1]
        k = int(np.flatnonzero(squared == 0.0)[0])
        raise ValueError(
            f"points[{k}] and points[{(k + 1) % n}] coincide: centripetal and chordal "
            "Catmull-Rom (alpha != 0) need distinct consecutive points"
        )


def nonuniform_catmull_rom_tangents_stacked(
    points: np.ndarray, closed: bool, alpha: float, incoming: np.ndarray, outgoing: np.ndarray
) -> bool:
    """:func:`_nonuniform_catmull_rom_tangents` of ``m`` curves at once: ``points``,
    ``incoming`` and ``outgoing`` are ``(m, n, dim)`` (any strides). False, with nothing
    written that matters, when two consecutive keys of a curve coincide.
    """
    m, n, dim = points.shape
    # Chord k-1 and chord k of key k are columns k and k+1 of one array: column 0 and
    # column n are both the wrap chord p_0 − p_n-1 (closed curves; never used by open
    # ones). NB: one array read through two offset views, instead of rolled copies: on a
    # 100-key curve the numpy calls are the cost (half of a 52 µs build + sample before).
    chords = np.empty((m, n + 1, dim))
    np.subtract(points[:, 1:], points[:, :-1], out=chords[:, 1:n])
    np.subtract(points[:, 0], points[:, -1], out=chords[:, 0])
    chords[:, n] = chords[:, 0]
    squared = np.einsum("mij,mij->mi", chords, chords)
    if not closed:
        squared[:, 0] = squared[:, n] = 1.0  # the wrap chord: any length, it is not used
    if np.count_nonzero(squared) < squared.size:  # NB: a third of the time of .all()
        return False
    # |chord|^α from the squared length. NB: square roots for the usual α (a power costs
    # 20 times a square root per element).
    if alpha == 0.5:
        intervals = np.sqrt(np.sqrt(squared, out=squared), out=squared)
    elif alpha == 1.0:
        intervals = np.sqrt(squared, out=squared)
    else:
        intervals = np.power(squared, alpha / 2.0, out=squared)
    previous, own = intervals[:, :-1], intervals[:, 1:]  # Δ_k-1 and Δ_k at key k
    inverse = 1.0 / intervals
    both = np.add(previous, own)
    np.divide(1.0, both, out=both)
    # v_k = before_k · chord_k-1 + after_k · chord_k
    before = np.subtract(inverse[:, :-1], both)
    after = np.subtract(inverse[:, 1:], both, out=both)
    velocity = np.multiply(chords[:, :-1], before[..., None])
    velocity += np.multiply(chords[:, 1:], after[..., None], out=chords[:, 1:])
    np.multiply(velocity, own[..., None], out=outgoing)
    np.multiply(velocity, previous[..., None], out=incoming)
    return True


class _CardinalForm:
    """Keys with one phantom point before and after (open curves) for the ``M_C(s)`` form.

    The phantom points are placed so that ``s (p₁ − p₋₁)`` is the end tangent the end
    condition asks for: ``p₋₁ = p₁ − D₀ / s``. NB: with ``s = 0`` (tension 1) the cardinal
    matrix ignores the outer points, so every tangent is zero, the ends' too.
    """

    def __init__(self, points, closed, s, start_tangent, end_tangent, keys=None):
        # ``keys``, when given, has ``points`` as its rows 1..n (see _validate.points_with_margin).
        self.points, self.closed, self.s = points, closed, s
        n = len(points)
        if closed:
            self.key_points = points
            self.key_offset = 0
            return
        if s == 0.0 and start_tangent is not None:
            raise ValueError(
                'tension: with tension 1 every cardinal tangent is zero, so ends="clamped" '
                "cannot be met; use another tension or natural ends"
            )
        # Only the tangents next to the ends are needed: s (p₂ − p₀) and s (p_n−1 − p_n−3).
        second = s * (points[2] - points[0]) if n > 2 else None
        second_last = s * (points[-1] - points[-3]) if n > 2 else None
        start, end = _end_tangents(points, second, second_last, start_tangent, end_tangent)
        if keys is None:
            keys = np.empty((n + 2, points.shape[1]))
            keys[1:-1] = points
        if s == 0.0:
            keys[0] = 2.0 * points[0] - points[1]
            keys[-1] = 2.0 * points[-1] - points[-2]
        else:
            keys[0] = points[1] - start / s
            keys[-1] = points[-2] + end / s
        keys.setflags(write=False)
        self.key_points = keys
        self.key_offset = 1

    def patch_indices(self) -> np.ndarray:
        n = len(self.points)
        if self.closed:
            return _sliding_patches(n, True, n)
        return np.arange(n - 1)[:, None] + np.arange(4)[None, :]

    def tangents(self) -> tuple[np.ndarray, np.ndarray]:
        """(incoming, outgoing) tangents at the user's keys, as the cardinal matrix makes them."""
        keys = self.key_points
        if self.closed:
            tangents = self.s * (np.roll(keys, -1, axis=0) - np.roll(keys, 1, axis=0))
        else:
            tangents = self.s * (keys[2:] - keys[:-2])
        return tangents, tangents.copy()


class CardinalSpline(Curve):
    """Cardinal spline with tension ``t``: tangents ``s (p_k+1 − p_k-1)``, ``s = (1 − t)/2``.

    Evaluated in the textbook's matrix form ``U · M_C(s) · [p_k-1, p_k, p_k+1, p_k+2]``.
    ``t = 0`` is Catmull-Rom, larger ``t`` tightens the curve (``t = 1``: zero tangents,
    including at the ends), negative ``t`` loosens it. Open curves get a phantom key
    before the first and after the last one that yields the end condition's tangent.

    Examples
    --------
    >>> import splines as sp
    >>> c = sp.CardinalSpline([[0, 0], [1, 1], [2, 0]], tension=0.5)
    >>> c.basis[2]
    array([-0.25,  0.  ,  0.25,  0.  ])
    """

    kind = "cardinal"

    def __init__(
        self,
        points: ArrayLike,
        tension: float = 0.0,
        closed: bool = False,
        ends: str = "natural",
        start_tangent: ArrayLike | None = None,
        end_tangent: ArrayLike | None = None,
    ) -> None:
        # NB: open curves' keys get their phantom ends in the same array (no second copy).
        keys = _validate.points_with_margin(
            points, minimum=3 if closed else 2, margin=0 if closed else 1
        )
        points = keys if closed else keys[1:-1]
        self.tension = _validate.scalar(tension, "tension")
        self.s = (1.0 - self.tension) / 2.0
        start, end = _end_tangent_arguments(points, closed, ends, start_tangent, end_tangent)
        self.ends = ends
        super().__init__(points, closed)
        self._form = _CardinalForm(points, closed, self.s, start, end, keys)

    @property
    def basis(self) -> np.ndarray:
        return cardinal_matrix(self.s)

    @property
    def key_points(self) -> np.ndarray:
        return self._form.key_points

    @property
    def key_offset(self) -> int:
        return self._form.key_offset

    def patch_indices(self) -> np.ndarray:
        return self._form.patch_indices()

    def _segment_count(self) -> int:
        n = len(self._points)
        return n if self._closed else n - 1

    def _key_window_layout(self) -> tuple[int, int]:
        return (-1 if self._closed else 0), 1

    @cached_property
    def _tangents(self) -> tuple[np.ndarray, np.ndarray]:
        tangents = self._form.tangents()
        for array in tangents:
            array.setflags(write=False)  # shared between calls, like the points
        return tangents

    @property
    def tangents_in(self) -> np.ndarray:
        return self._tangents[0]

    @property
    def tangents_out(self) -> np.ndarray:
        return self._tangents[1]


class BezierSpline(Curve):
    """Piecewise cubic Bezier curve over ``3k + 1`` control points (``3k`` when closed).

    Segment j uses points ``3j .. 3j+3``; consecutive segments share their end point. A
    closed curve's last segment ends at ``points[0]``.

    Examples
    --------
    >>> import splines as sp
    >>> c = sp.BezierSpline([[0, 0], [0, 1], [1, 1], [1, 0]])
    >>> c.evaluate(0.5)
    array([0.5 , 0.75])
    """

    kind = "bezier"
    interpolating = False
    _joint_column = 0

    def __init__(self, points: ArrayLike, closed: bool = False, ends: str = "natural") -> None:
        points = _validate.points(points, minimum=3 if closed else 4)
        if ends != "natural":
            raise ValueError("ends: a Bezier spline's ends are its first and last control points")
        n = len(points)
        if closed and n % 3 != 0:
            raise ValueError(
                f"points: a closed Bezier spline needs 3k control points, got {n}"
                f" (the nearest are {n - n % 3 or 3} and {n - n % 3 + 3})"
            )
        if not closed and n % 3 != 1:
            low = n - (n - 1) % 3
            raise ValueError(
                f"points: a Bezier spline needs 3k+1 control points, got {n}"
                f" (the nearest are {max(low, 4)} and {low + 3})"
            )
        super().__init__(points, closed)

    @property
    def basis(self) -> np.ndarray:
        return BEZIER.copy()

    def patch_indices(self) -> np.ndarray:
        n = len(self._points)
        segments = n // 3
        return (3 * np.arange(segments)[:, None] + np.arange(4)[None, :]) % n

    def _segment_count(self) -> int:
        return len(self._points) // 3

    def _key_window_layout(self) -> tuple[int, int]:
        return 0, 3


class BSpline(Curve):
    """Uniform cubic B-spline (C² everywhere, approximating).

    Parameters
    ----------
    points : (n, dim) array_like
    closed : bool
        Periodic: n segments over n ≥ 3 points.
    ends : {"natural", "open"}
        ``"natural"`` (default) adds a phantom point ``2 p₀ − p₁`` before the first and
        likewise after the last, so the curve starts at ``points[0]`` and ends at
        ``points[-1]`` with zero second derivative there (n − 1 segments, n ≥ 2).
        ``"open"`` is the plain uniform B-spline: n − 3 segments, n ≥ 4, starting near
        ``(p₀ + 4 p₁ + p₂) / 6``. Clamped tangents cannot be had without moving the end.

    Examples
    --------
    >>> import splines as sp
    >>> c = sp.BSpline([[0, 0], [1, 2], [3, 2], [4, 0]])
    >>> c.evaluate(0.0)
    array([0., 0.])
    """

    kind = "b-spline"
    interpolating = False

    def __init__(self, points: ArrayLike, closed: bool = False, ends: str = "natural") -> None:
        _validate.choice(ends, ("natural", "open"), "ends")
        minimum = 3 if closed else (2 if ends == "natural" else 4)
        phantoms = not closed and ends == "natural"
        # NB: the phantom ends live in the same array as the points (no second copy).
        keys = _validate.points_with_margin(points, minimum=minimum, margin=int(phantoms))
        points = keys[1:-1] if phantoms else keys
        self.ends = ends
        super().__init__(points, closed)
        if phantoms:
            # Reflected phantoms: P(0) = (p₋₁ + 4 p₀ + p₁)/6 = p₀ and P''(0) = 0.
            keys[0] = 2.0 * points[0] - points[1]
            keys[-1] = 2.0 * points[-1] - points[-2]
            keys.setflags(write=False)
        self._keys, self._offset = keys, int(phantoms)

    @property
    def basis(self) -> np.ndarray:
        return BSPLINE.copy()

    @property
    def key_points(self) -> np.ndarray:
        return self._keys

    @property
    def key_offset(self) -> int:
        return self._offset

    def patch_indices(self) -> np.ndarray:
        m = len(self._keys)
        if self._closed:
            return _sliding_patches(m, True, m)
        return np.arange(m - 3)[:, None] + np.arange(4)[None, :]

    def _segment_count(self) -> int:
        m = len(self._keys)
        return m if self._closed else m - 3

    def _key_window_layout(self) -> tuple[int, int]:
        return (-1 if self._closed else 0), 1
