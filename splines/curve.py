"""The behaviour every kind shares: evaluation, sampling, conversion and analysis.

A kind supplies its basis matrix ``M`` and its geometry ``G`` (segments, 4, dim); every
segment is then ``P(u) = U · M · G[k]``. Everything here is written once on top of that.

The geometry is stored once, as :class:`GeometryWindows`: one array through which every
segment's ``G`` is a window at a constant stride (four consecutive keys, or a key with its
tangents and the next key). The hot paths read those windows in place:

- ``sample`` is ``(U · M) · G`` for all segments as one batch of small BLAS products
  (:func:`splines.solvers.small_products`), so BLAS stays on the calling thread;
- ``evaluate`` takes each parameter's segment as ``floor(t)`` (segment k spans
  ``[k, k + 1]``: no search, sorted or not) and runs Horner's rule on the power-basis
  coefficients ``M · G``, gathered per block of parameters.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property, lru_cache

import numpy as np
from numpy.typing import ArrayLike

from . import _validate, analysis
from .basis import POWER_TO_BEZIER, monomial
from .solvers import rows_per_product, scratch, small_products

#: Up to this many parameters ``evaluate`` works in one go, every operand contiguous and
#: of one shape (numpy's cheapest loops): a call costs about 0.5 µs before its first
#: element, so at 10³ parameters the count of calls is the cost (see ``_evaluate_few``).
_FEW_PARAMETERS = 1 << 10
#: Parameters per block above 2¹³. NB: the block's gathered coefficients and its
#: temporaries (64 bytes a parameter) stay in L1/L2; measured best of 2¹¹..2¹⁶.
_EVALUATION_BLOCK = 1 << 14
#: Up to this many parameters ``_evaluate_blocks`` gathers whole segments (all
#: coordinates) in one call: fewer calls and cache lines; above, a coordinate at a time
#: keeps every operand contiguous, which is as fast or faster once blocks stream
#: (measured, 10³..10⁶ parameters).
_ROW_PARAMETERS = 1 << 13
#: Coefficient tables up to this size count as cache-resident, where few parameters are
#: gathered one power at a time (``_evaluate_few``). From bigger tables each gathered row
#: costs a cache miss: few parameters gather whole segments instead, all coordinates in
#: one run of memory (``_evaluate_few_scattered``; parameters scattered over a 10⁵-key 3D
#: curve: 12.5 ns a parameter for the gather, against 29.5 one power at a time).
_CACHED_TABLE_BYTES = 1 << 20
#: ``d^nu/du^nu`` of ``[u³ u² u 1]`` applied to power coefficients: the factor of each row
#: that survives; the table of derivative ``nu`` keeps the first ``4 - nu`` rows.
_DERIVATIVE_FACTORS = ((1.0, 1.0, 1.0, 1.0), (3.0, 2.0, 1.0), (6.0, 2.0), (6.0,))


def _horner(
    gathered: np.ndarray,
    u: np.ndarray,
    used: int,
    result: np.ndarray,
    accumulator: np.ndarray | None = None,
) -> None:
    """``result = ((c₀ u + c₁) u + c₂) u + c₃`` with ``c_i = gathered[..., i]``, ``i < used``.

    ``gathered`` is ``(..., m, width)``, ``u`` ``(m,)``, ``result`` ``(..., m)`` (any strides).
    """
    if used == 1:
        result[...] = gathered[..., 0]
        return
    acc = np.multiply(gathered[..., 0], u, out=accumulator)
    for row in range(1, used - 1):
        acc += gathered[..., row]
        acc *= u
    np.add(acc, gathered[..., used - 1], out=result)


def _horner_in_place(coefficients: np.ndarray, u: np.ndarray, result: np.ndarray) -> None:
    """:func:`_horner` over ``coefficients[i]`` (``(used, m, dim)``, overwritten: row 0 is
    the accumulator), ``u`` ``(m, dim)``, ``result`` ``(m, dim)``.

    The same operations in the same order, so the same numbers; NB: in place and all of
    one shape, each call is numpy's plain contiguous loop (half the time of one that
    writes a third array, a third of one that broadcasts).
    """
    used = len(coefficients)
    if used == 1:
        result[...] = coefficients[0]
        return
    acc = coefficients[0]
    acc *= u
    for row in range(1, used - 1):
        acc += coefficients[row]
        acc *= u
    np.add(acc, coefficients[used - 1], out=result)


@dataclass(frozen=True)
class GeometryWindows:
    """Every segment's geometry as a window into one flat array.

    Segment k's geometry, flattened row by row, is the window
    ``values[offset + k * step : offset + k * step + 4 * dim]``. Window row ``order[c]``
    holds canonical geometry row ``c`` (``G[k][c]``), and ``basis`` is the kind's ``M``
    with its columns moved likewise (``basis[:, order[c]] = M[:, c]``), so that
    ``P(u) = U · basis · window`` holds without reordering anything.

    Examples
    --------
    >>> import splines as sp
    >>> windows = sp.BSpline([[0, 0], [1, 2], [3, 2], [4, 0]], ends="open")._windows()
    >>> windows.rows(0, 1)
    array([[0., 0., 1., 2., 3., 2., 4., 0.]])
    """

    values: np.ndarray
    offset: int
    step: int
    segments: int
    dim: int
    basis: np.ndarray
    order: tuple[int, ...] = (0, 1, 2, 3)

    def rows(self, first: int, every: int) -> np.ndarray:
        """Windows ``first, first + every, …`` as a read-only ``(count, 4·dim)`` view.

        With ``every · step ≥ 4·dim`` the rows do not overlap, and the view is a matrix
        BLAS takes as it is (unit column stride, row stride at least the row length).
        """
        count = len(range(first, self.segments, every))
        return self._view(
            self.offset + first * self.step, (count, 4 * self.dim), (every * self.step, 1)
        )

    def _view(self, start: int, shape: tuple[int, ...], strides: tuple[int, ...]) -> np.ndarray:
        # NB: np.ndarray over the values, not as_strided: a sixth of the cost, which counts
        # on 100-key curves. ``values`` is read-only, so the view is too.
        itemsize = self.values.itemsize
        return np.ndarray(
            shape,
            self.values.dtype,
            self.values,
            start * itemsize,
            tuple(itemsize * s for s in strides),
        )

    def product(self, matrix: np.ndarray, out: np.ndarray) -> np.ndarray:
        """``out[k] = window_k @ matrix`` for every segment; ``out`` is (segments, columns).

        Windows closer than a row length overlap, which BLAS cannot take; they are split
        by phase (segments ``≡ r`` mod the phase count), each phase a plain strided matrix.
        NB: the phases take turns per group of segments inside one batched product, so
        each group's output is written while it is still in cache, not once per phase.
        A few segments are copied out whole instead: one product, not one per phase.
        """
        phases = -(-4 * self.dim // self.step)
        rows = rows_per_product(*matrix.shape)  # see there why BLAS calls stay small
        group = phases * rows
        groups = self.segments // group
        if groups:
            windows = self._view(
                self.offset,
                (groups, phases, rows, 4 * self.dim),
                (group * self.step, self.step, phases * self.step, 1),
            )
            columns = out.shape[1]
            np.matmul(
                windows,
                matrix,
                out=out[: groups * group].reshape(groups, rows, phases, columns).swapaxes(1, 2),
            )
        done = groups * group
        if done < self.segments:
            rest = self.rows(done, 1)
            if phases > 1:
                rest = rest.copy()  # at most a group: cheaper than one product per phase
            small_products(rest, matrix, out[done:])
        return out

    def last(self) -> np.ndarray:
        """The last segment's window as ``(4, dim)``."""
        start = self.offset + (self.segments - 1) * self.step
        return self.values[start : start + 4 * self.dim].reshape(4, self.dim)


def key_windows(
    keys: np.ndarray, first: int, stride: int, segments: int, basis: np.ndarray
) -> GeometryWindows:
    """Windows of four consecutive keys (mod m), segment k's starting at ``first + stride·k``.

    The keys they cover, in order, are the keys themselves when no window wraps (no copy
    at all), else the keys with the first few repeated after the last; ``first`` is −1
    when the first window wraps round (closed curves).

    Examples
    --------
    >>> keys = np.arange(8.0).reshape(4, 2)
    >>> key_windows(keys, -1, 1, 4, np.eye(4)).rows(0, 1)[0]  # closed: keys 3, 0, 1, 2
    array([6., 7., 0., 1., 2., 3., 4., 5.])
    """
    count, dim = keys.shape
    stop = first + stride * (segments - 1) + 4
    if first >= 0 and stop <= count and keys.flags.c_contiguous:
        run = keys[first:stop]
    else:
        run = np.ascontiguousarray(keys[np.arange(first, stop) % count])
        run.setflags(write=False)
    return GeometryWindows(
        run.reshape(-1), 0, stride * dim, segments, dim, np.ascontiguousarray(basis)
    )


def canonical_geometry(windows: GeometryWindows) -> np.ndarray:
    """``(segments, 4, dim)``: every window copied out, rows in canonical geometry order.

    Examples
    --------
    >>> import splines as sp
    >>> c = sp.HermiteSpline([[0, 0], [1, 0]], [[1, 1], [1, -1]])
    >>> canonical_geometry(c._geometry_windows)[0]  # p0, p1, D0, D1
    array([[ 0.,  0.],
           [ 1.,  0.],
           [ 1.,  1.],
           [ 1., -1.]])
    """
    rows = windows.rows(0, 1).reshape(windows.segments, 4, windows.dim)
    if windows.order == (0, 1, 2, 3):
        return rows.copy()
    # NB: row by row (four strided copies): fancy indexing the overlapping windows
    # gathers element by element, fifteen times slower.
    geometry = np.empty(rows.shape)
    for canonical, row in enumerate(windows.order):
        geometry[:, canonical] = rows[:, row]
    return geometry


@lru_cache(maxsize=64)
def _sample_weights(basis: bytes, per_segment: int, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """``(kron((U · M)ᵀ, I_dim), U(1) · M)`` for ``per_segment`` steps and a basis's bytes.

    The first is (4·dim, per_segment·dim): one window row times it gives the segment's
    samples in their final (sample, coordinate) order.
    """
    matrix = np.frombuffer(basis).reshape(4, 4)
    weights = monomial(np.arange(per_segment) / per_segment) @ matrix  # (per, 4)
    expand = np.kron(weights.T, np.eye(dim))
    end = monomial([1.0])[0] @ matrix
    expand.setflags(write=False)
    end.setflags(write=False)
    return expand, end


@lru_cache(maxsize=16)
def _coefficient_expansion(basis: bytes, dim: int) -> np.ndarray:
    """``kron(Mᵀ, I_dim)``: one window row times it is the segment's ``M · G`` (``M`` the
    4×4 matrix of the bytes: a basis for power coefficients, ``B⁻¹ · M`` for Bezier points)."""
    expand = np.kron(np.frombuffer(basis).reshape(4, 4).T, np.eye(dim))
    expand.setflags(write=False)
    return expand


class Curve:
    """A piecewise cubic curve in matrix form ``P(u) = U · M · G``.

    Subclasses set ``kind``, the validated ``points``, ``closed``, and implement
    :attr:`basis`, :attr:`key_points` and :meth:`patch_indices`; kinds whose geometry is
    not four keys override :meth:`_windows`.

    The curve parameter ``t`` runs over ``[0, segments]``; segment ``k`` spans
    ``[k, k + 1]`` with local parameter ``u = t − k``.
    """

    kind: str = ""
    #: True for kinds whose curve passes through every one of ``points``.
    interpolating: bool = True
    #: Which key of a segment's window sits at the segment's start (the joint a
    #: continuity report names): the second for sliding windows, the first for Bezier.
    _joint_column: int = 1

    def __init__(self, points: np.ndarray, closed: bool) -> None:
        self._points = points
        self._points.setflags(write=False)
        self._closed = bool(closed)

    # -- the data ---------------------------------------------------------------------------

    @property
    def points(self) -> np.ndarray:
        """The keys as given: ``(n, dim)`` float64 (read-only)."""
        return self._points

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def dim(self) -> int:
        return self._points.shape[1]

    @cached_property
    def segments(self) -> int:
        """Number of cubic segments."""
        return self._segment_count()

    def _segment_count(self) -> int:
        # NB: kinds override this (and _key_window_layout) with arithmetic: building the
        # (segments, 4) patch indices just to count them costs a millisecond at 10⁵ keys.
        return len(self._patches)

    @cached_property
    def _patches(self) -> np.ndarray:
        # NB: curves never change, so the patch windows are computed once and shared.
        patches = self.patch_indices()
        patches.setflags(write=False)
        return patches

    @property
    def basis(self) -> np.ndarray:
        """The (4, 4) basis matrix ``M``."""
        raise NotImplementedError

    @property
    def key_points(self) -> np.ndarray:
        """The vertices the patches index: ``points`` plus any phantom end points, (m, dim)."""
        return self._points

    @property
    def key_offset(self) -> int:
        """Index in :attr:`key_points` of ``points[0]``."""
        return 0

    def patch_indices(self) -> np.ndarray:
        """Indices into :attr:`key_points` of each segment's four keys, ``(segments, 4)``."""
        raise NotImplementedError

    def geometry(self) -> np.ndarray:
        """The geometry ``G`` of every segment, ``(segments, 4, dim)``."""
        return self._geometry_cached.copy()

    @cached_property
    def _geometry_cached(self) -> np.ndarray:
        geometry = self._geometry()
        geometry.setflags(write=False)
        return geometry

    def _geometry(self) -> np.ndarray:
        """The windows of :attr:`_geometry_windows`, copied out in canonical row order."""
        return canonical_geometry(self._geometry_windows)

    @cached_property
    def _geometry_windows(self) -> GeometryWindows:
        return self._windows()

    def _windows(self) -> GeometryWindows:
        """The four-point kinds' windows: their keys laid out once in patch order."""
        first, stride = self._key_window_layout()
        return key_windows(self.key_points, first, stride, self.segments, self.basis)

    def _key_window_layout(self) -> tuple[int, int]:
        """``(first, stride)``: segment k's keys are ``first + stride·k + (0..3)`` mod m.

        ``first`` is −1 when the first window wraps round (closed curves).
        """
        patches = self._patches
        count = len(self.key_points)
        stride = int(patches[1, 0] - patches[0, 0]) % count if len(patches) > 1 else 1
        return int(patches[0, 1]) - 1, stride

    def coefficients(self) -> np.ndarray:
        """Power-basis coefficients ``M · G`` of every segment, ``(segments, 4, dim)``.

        Row ``i`` of segment ``k`` multiplies ``u**(3 - i)``: ``P(u) = a u³ + b u² + c u + d``.
        """
        return self._coefficients.copy()

    @cached_property
    def _coefficients(self) -> np.ndarray:
        windows = self._geometry_windows
        expand = _coefficient_expansion(windows.basis.tobytes(), windows.dim)
        coefficients = np.empty((windows.segments, 4 * windows.dim))
        windows.product(expand, coefficients)
        coefficients = coefficients.reshape(windows.segments, 4, windows.dim)
        coefficients.setflags(write=False)
        return coefficients

    def _derivative_coefficients(self, nu: int) -> np.ndarray:
        """Power coefficients of derivative ``nu``, ``(segments + 1, 4 - nu, dim)``.

        Highest power first, derivative factors applied (``[3a, 2b, c]`` for ``nu = 1``).
        The extra last row is the constant polynomial of the value at ``t = segments``
        (summed in Horner's order, so it is the same number), so that ``floor(t)`` is a
        valid row for every ``t`` in ``[0, segments]`` without clipping.
        """
        factors = _DERIVATIVE_FACTORS[nu]
        used, segments = len(factors), self.segments
        table = np.zeros((segments + 1, used, self.dim))
        np.multiply(self._coefficients[:, :used], np.array(factors)[:, None], out=table[:segments])
        end = table[segments - 1, 0].copy()
        for row in range(1, used):
            end += table[segments - 1, row]
        table[segments, used - 1] = end
        return table

    def _power_table(self, layout: str, nu: int) -> np.ndarray:
        """:meth:`_derivative_coefficients` laid out for one way of gathering them.

        - ``"powers"``, ``(4 - nu, segments + 1, dim)``: a table per power; gathered along
          axis 1 it gives each power's ``(m, dim)`` coefficients contiguous, for
          :func:`_horner_in_place` (few parameters, cache-resident tables).
        - ``"coordinates"``, ``(dim, segments + 1, width)``: a table per coordinate, rows of
          width 4, 2 or 1 (``nu = 1`` padded with a zero): the row sizes numpy's ``take``
          copies fastest (more than 2¹³ parameters).
        - ``"segments"``, ``(segments + 1, dim · (4 - nu))``: row k holds every coordinate's
          coefficients of segment k, one gather brings a parameter's segment in one or two
          cache lines (up to 2¹³ parameters, except few on a cache-resident table).

        Each is made on first use and kept: curves never change.
        """
        key = (layout, nu)
        table = self._power_tables.get(key)
        if table is None:
            coefficients = self._derivative_coefficients(nu)  # (segments + 1, used, dim)
            used = coefficients.shape[1]
            if layout == "powers":
                table = np.ascontiguousarray(coefficients.transpose(1, 0, 2))
            elif layout == "coordinates":
                table = np.zeros((self.dim, self.segments + 1, 4 if used == 3 else used))
                table[..., :used] = coefficients.transpose(2, 0, 1)
            else:
                table = np.ascontiguousarray(coefficients.transpose(0, 2, 1)).reshape(
                    self.segments + 1, -1
                )
            table.setflags(write=False)
            self._power_tables[key] = table
        return table

    @cached_property
    def _power_tables(self) -> dict[tuple[str, int], np.ndarray]:
        return {}

    @cached_property
    def _tables_cached(self) -> bool:
        """Whether a coefficient table is small enough to stay in cache (see
        ``_CACHED_TABLE_BYTES``)."""
        return (self.segments + 1) * 4 * self.dim * 8 <= _CACHED_TABLE_BYTES

    # -- evaluation -------------------------------------------------------------------------

    def evaluate(self, t: ArrayLike, nu: int = 0, *, out: np.ndarray | None = None) -> np.ndarray:
        """Position (``nu = 0``) or ``nu``-th derivative with respect to ``t`` (nu = 0..3).

        Parameters
        ----------
        t : float or array of floats in ``[0, segments]``
            Any order; segment ``k`` spans ``[k, k + 1]``, so a parameter's segment is
            ``floor(t)`` (``t = segments`` belongs to the last one), found without a search.
        nu : int
            Derivative order, 0 to 3.
        out : float64 array, optional
            Where to write the result, of the shape it would have (``(dim,)`` for a
            scalar ``t``, else ``(len(t), dim)``); it is returned.

        Returns
        -------
        (dim,) for a scalar ``t``, else ``(len(t), dim)``.

        Examples
        --------
        >>> import splines as sp
        >>> sp.CatmullRomSpline([[0, 0], [1, 1], [2, 0]]).evaluate(1.0)
        array([1., 1.])
        >>> buffer = np.empty((2, 2))
        >>> sp.CatmullRomSpline([[0, 0], [1, 1], [2, 0]]).evaluate([0.0, 2.0], out=buffer)
        array([[0., 0.],
               [2., 0.]])
        """
        nu = _validate.derivative_order(nu)
        segments, dim = self.segments, self.dim
        if np.ndim(t) == 0:
            return self._evaluate_scalar(_validate.parameter(t, segments), nu, out)
        params = _validate.parameter_array(t, segments)
        m = len(params)
        out = _validate.output(out, (m, dim), "out")
        if m == 0:
            return out
        if m > _FEW_PARAMETERS:
            _evaluate_blocks(self, params, nu, out)
        elif self._tables_cached:
            _evaluate_few(self, params, nu, out)
        else:
            _evaluate_few_scattered(self, params, nu, out)
        return out

    def _evaluate_scalar(self, t: float, nu: int, out: np.ndarray | None) -> np.ndarray:
        if out is not None:
            out = _validate.output(out, (self.dim,), "out")
        k = min(int(t), self.segments - 1)
        u = t - k
        if nu == 0:
            row = (u * u * u, u * u, u, 1.0)
        elif nu == 1:
            row = (3.0 * u * u, 2.0 * u, 1.0, 0.0)
        elif nu == 2:
            row = (6.0 * u, 2.0, 0.0, 0.0)
        else:
            row = (6.0, 0.0, 0.0, 0.0)
        value = np.dot(row, self._coefficients[k])
        if out is None:
            return value
        out[...] = value
        return out

    __call__ = evaluate

    def sample(self, per_segment: int = 16, *, out: np.ndarray | None = None) -> np.ndarray:
        """Points at ``per_segment`` equal parameter steps per segment, ends included.

        Returns ``(segments * per_segment + 1, dim)`` (``out`` when given, a float64 array
        of that shape). The blending weights ``U · M`` for the whole batch are one
        (per_segment, 4) matrix, so the work is one product of every segment's geometry
        with that matrix, laid out (NB: through ``kron(Wᵀ, I)``) so that it writes the
        samples in their final (segment, sample, coordinate) order.

        Examples
        --------
        >>> import splines as sp
        >>> sp.BSpline([[0, 0], [1, 2], [3, 2], [4, 0]]).sample(4).shape
        (13, 2)
        """
        per_segment = _validate.positive_integer(per_segment, "per_segment")
        segments, dim = self.segments, self.dim
        shape = (segments * per_segment + 1, dim)
        out = _validate.output(out, shape, "out")
        target = out if out.flags.c_contiguous else np.empty(shape)
        windows = self._geometry_windows
        expand, end = _sample_weights(windows.basis.tobytes(), per_segment, dim)
        windows.product(expand, target[:-1].reshape(segments, per_segment * dim))
        np.dot(end, windows.last(), out=target[-1])
        if target is not out:
            out[...] = target
        return out

    def to_bezier(self) -> np.ndarray:
        """The exact cubic Bezier control points of every segment, ``(segments, 4, dim)``.

        Examples
        --------
        >>> import splines as sp
        >>> c = sp.NaturalCubicSpline([[0, 0], [1, 1], [2, 0]])
        >>> c.to_bezier()[0, 0]
        array([0., 0.])
        """
        windows = self._geometry_windows
        expand = _coefficient_expansion((POWER_TO_BEZIER @ windows.basis).tobytes(), windows.dim)
        control = np.empty((windows.segments, 4 * windows.dim))
        windows.product(expand, control)
        return control.reshape(windows.segments, 4, windows.dim)

    def key_tangents(self) -> tuple[np.ndarray, np.ndarray]:
        """Derivatives ``dP/dt`` arriving at and leaving each segment joint.

        Returns ``(incoming, outgoing)``, each ``(segments + 1, dim)`` for open curves and
        ``(segments, dim)`` for closed ones (joint k is where segment k starts). At an open
        curve's first joint ``incoming`` repeats ``outgoing``, and the reverse at the last.
        """
        c = self._coefficients
        leaving = c[:, 2]
        arriving = 3.0 * c[:, 0] + 2.0 * c[:, 1] + c[:, 2]
        if self._closed:
            return np.roll(arriving, 1, axis=0), leaving.copy()
        incoming = np.vstack([leaving[:1], arriving])
        outgoing = np.vstack([leaving, arriving[-1:]])
        return incoming, outgoing

    # -- analysis ---------------------------------------------------------------------------

    def continuity(self, rtol: float = 1e-9):
        """Continuity order at every interior joint (and the wrap joint of a closed curve).

        Returns a list of records with ``.index`` (key), ``.parametric`` (0..2 for C0..C2)
        and ``.geometric`` (0..2 for G0..G2). Derivatives (and unit tangents) agree within
        ``rtol`` times the curve's size (the diagonal of its Bezier points' box), so the
        test does not change with scale: a joint mismatched by 1e-6 of the size reads C0
        (G0 when its direction turns that much), one by 1e-12 reads C1
        (:func:`splines.analysis.continuity`).

        Examples
        --------
        >>> import splines as sp
        >>> [str(j) for j in sp.NaturalCubicSpline([[0, 0], [1, 1], [2, 0]]).continuity()]
        ['C2/G2']
        """
        joints = analysis.continuity(self._coefficients, self._closed, rtol=rtol)
        # analysis numbers a joint by the segment starting there; report the user's key
        # instead: the second key of that segment's window (for Bezier the shared control
        # point 3j, for B-splines the point whose weight peaks at the joint).
        patches = self._patches
        column = self._joint_column
        n = len(self._points)
        return [
            replace(j, index=int((patches[j.index, column] - self.key_offset) % n)) for j in joints
        ]

    def segment_lengths(self) -> np.ndarray:
        """Arc length of each segment, ``(segments,)``."""
        return analysis.segment_lengths(self._coefficients)

    def arc_length(self) -> float:
        """Total arc length, accurate to 1e-6 of itself."""
        return analysis.arc_length(self._coefficients)

    def arc_length_parameters(self, count: int) -> np.ndarray:
        """``count`` parameters equally spaced along the curve by arc length, ends included."""
        return analysis.arc_length_parameters(self._coefficients, count)

    def sample_by_arc_length(self, count: int) -> np.ndarray:
        """``count`` points equally spaced along the curve, ``(count, dim)``: constant speed.

        Examples
        --------
        >>> import splines as sp
        >>> sp.HermiteSpline([[0, 0], [3, 0]], [[1, 0], [1, 0]]).sample_by_arc_length(4)[:, 0]
        array([0., 1., 2., 3.])
        """
        return self.evaluate(self.arc_length_parameters(count))

    def closest_point(self, q: ArrayLike) -> tuple[float, np.ndarray]:
        """``(t, point)`` of the curve nearest to ``q`` (a ``(dim,)`` point)."""
        q = _validate.vector(q, self.dim, "q")
        return analysis.closest_parameter(self._coefficients, q)

    def frames(self, t: ArrayLike, *, size: float | None = None,
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rotation-minimizing frames ``(tangent, normal, binormal)``, each ``(len(t), 3)``;
        ``size``: the curve's size where the caller keeps it (:func:`analysis.frames`)."""
        params = _validate.parameters(t, self.segments)
        return analysis.frames(self._coefficients, params, size=size)

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}({len(self._points)} points, dim={self.dim}, "
            f"segments={self.segments}, closed={self._closed})"
        )


# -- the ways evaluate() takes, by the number of parameters ---------------------------------


def _evaluate_few(curve: Curve, params: np.ndarray, nu: int, out: np.ndarray) -> None:
    """Up to 2¹⁰ parameters on a cache-resident curve, in eight numpy calls.

    One gather brings every power's coefficients as a contiguous ``(m, dim)`` array,
    ``u`` is repeated per coordinate, and Horner's rule runs in place on arrays of one
    shape: no broadcasting, no strides, no third array (each of those costs as much
    again per call at this size). 10³ parameters on a 10³-key curve: 13.5 µs in 2D and
    18.6 µs in 3D, against 25 and 28 µs gathering whole segments.
    """
    m, dim = len(params), curve.dim
    table = curve._power_table("powers", nu)
    segment = params.astype(np.intp)  # floor, as parameters are ≥ 0
    local = (params - segment).repeat(dim).reshape(m, dim)
    # NB: "wrap" checks no bounds (parameters are validated; row ``segments`` exists).
    gathered = table.take(segment, axis=1, mode="wrap")  # (used, m, dim), fresh
    _horner_in_place(gathered, local, out)

def _evaluate_few_scattered(curve: Curve, params: np.ndarray, nu: int, out: np.ndarray) -> None:
    """Up to 2¹⁰ parameters on a curve too big for the cache: one gather of whole
    segments (one or two cache lines a parameter, against one per power or
    coordinate), then Horner's rule on ``(m, dim)`` strided operands."""
    m, dim, used = len(params), curve.dim, 4 - nu
    rows = curve._power_table("segments", nu)
    segment = params.astype(np.intp)  # floor, as parameters are ≥ 0
    local = params - segment
    gathered = rows.take(segment, axis=0, mode="wrap").reshape(m, dim, used)
    _horner(gathered, local[:, None], used, out)

def _evaluate_blocks(curve: Curve, params: np.ndarray, nu: int, out: np.ndarray) -> None:
    """More than 2¹⁰ parameters: Horner's rule a coordinate at a time, block by block.

    Two layouts of the same coefficients (see :meth:`Curve._power_table`): whole segments
    for up to 2¹³ parameters (one block, one gather), one coordinate at a time beyond
    (each operand contiguous). NB: measured against gathering every coordinate in one
    call and running Horner's rule on ``(dim, block)`` operands (fewer calls, but
    strided and broadcast ones): 3-30 % slower here, so not taken.
    """
    m, dim, used = len(params), curve.dim, 4 - nu
    by_rows = m <= _ROW_PARAMETERS
    if by_rows:
        table, block = curve._power_table("segments", nu), m
        width = table.shape[1]
    else:
        table, block = curve._power_table("coordinates", nu), min(m, _EVALUATION_BLOCK)
        width = table.shape[2]
    # NB: scratch, not fresh arrays: fresh buffers past malloc's mmap threshold cost
    # page faults on every call.
    floor = scratch("evaluate.floor", (block,))
    local = scratch("evaluate.local", (block,))
    segment = scratch("evaluate.segment", (block,), np.intp)
    gathered = scratch("evaluate.gathered", (block, width))
    accumulator = scratch("evaluate.accumulator", (block,))
    # NB: blocks keep the gathered coefficients in cache; the loop runs m / block
    # times, each block fully vectorized.
    for start in range(0, m, block):
        stop = min(start + block, m)
        size = stop - start
        tb, kf, u, k = params[start:stop], floor[:size], local[:size], segment[:size]
        g, acc = gathered[:size], accumulator[:size]
        np.floor(tb, out=kf)
        np.subtract(tb, kf, out=u)
        k[:] = kf  # exact: small non-negative integers
        if by_rows:
            np.take(table, k, axis=0, out=g, mode="clip")
        for j in range(dim):
            if by_rows:
                coordinate = g[:, j * used : (j + 1) * used]
            else:
                coordinate = np.take(table[j], k, axis=0, out=g, mode="clip")
            _horner(coordinate, u, used, out[start:stop, j], acc)
