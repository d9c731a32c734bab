"""The behaviour every kind shares: evaluation, sampling, conversion and analysis.

A kind supplies its basis matrix ``M`` and its geometry ``G`` (segments, 4, dim); every
segment is then ``P(u) = U · M · G[k]``. Everything here is written once on top of that.
"""

from __future__ import annotations

from dataclasses import replace
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from . import _validate
from .basis import POWER_TO_BEZIER, monomial


class Curve:
    """A piecewise cubic curve in matrix form ``P(u) = U · M · G``.

    Subclasses set ``kind``, the validated ``points``, ``closed``, and implement
    :attr:`basis`, :meth:`_geometry`, :attr:`key_points` and :meth:`patch_indices`.

    The curve parameter ``t`` runs over ``[0, segments]``; segment ``k`` spans
    ``[k, k + 1]`` with local parameter ``u = t − k``.
    """

    kind: str = ""
    #: True for kinds whose curve passes through every one of ``points``.
    interpolating: bool = True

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
        """``key_points[patch_indices()]`` for the four-point kinds, as a strided copy.

        Their patches are windows of four consecutive keys (mod m) at a constant stride, so
        the keys they cover are laid out once in order and viewed as overlapping windows:
        a plain copy instead of a gather of every (segment, 4) index.
        """
        keys = self.key_points
        patches = self._patches
        count, dim = keys.shape
        segments = len(patches)
        stride = int(patches[1, 0] - patches[0, 0]) % count if segments > 1 else 1
        first = int(patches[0, 1]) - 1  # -1 when the first window wraps (closed curves)
        run = np.ascontiguousarray(
            keys[np.arange(first, first + stride * (segments - 1) + 4) % count]
        )
        step = run.itemsize
        windows = np.lib.stride_tricks.as_strided(
            run,
            shape=(segments, 4, dim),
            strides=(stride * dim * step, dim * step, step),
            writeable=False,
        )
        return windows.copy()

    def coefficients(self) -> np.ndarray:
        """Power-basis coefficients ``M · G`` of every segment, ``(segments, 4, dim)``.

        Row ``i`` of segment ``k`` multiplies ``u**(3 - i)``: ``P(u) = a u³ + b u² + c u + d``.
        """
        return self._coefficients.copy()

    @cached_property
    def _coefficients(self) -> np.ndarray:
        coefficients = np.matmul(self.basis, self._geometry_cached)
        coefficients.setflags(write=False)
        return coefficients

    # -- evaluation -------------------------------------------------------------------------

    def evaluate(self, t: ArrayLike, nu: int = 0) -> np.ndarray:
        """Position (``nu = 0``) or ``nu``-th derivative with respect to ``t`` (nu = 0..3).

        Parameters
        ----------
        t : float or array of floats in ``[0, segments]``
        nu : int
            Derivative order, 0 to 3.

        Returns
        -------
        (dim,) for a scalar ``t``, else ``(len(t), dim)``.

        Examples
        --------
        >>> import splines as sp
        >>> sp.CatmullRomSpline([[0, 0], [1, 1], [2, 0]]).evaluate(1.0)
        array([1., 1.])
        """
        if nu not in (0, 1, 2, 3):
            raise ValueError(f"nu: derivative order must be 0, 1, 2 or 3, got {nu!r}")
        scalar = np.ndim(t) == 0
        params = _validate.parameters(t, self.segments)
        segment = np.minimum(params.astype(np.intp), self.segments - 1)
        rows = monomial(params - segment, nu)
        values = np.einsum("mi,mid->md", rows, self._coefficients[segment])
        return values[0] if scalar else values

    __call__ = evaluate

    def sample(self, per_segment: int = 16) -> np.ndarray:
        """Points at ``per_segment`` equal parameter steps per segment, ends included.

        Returns ``(segments * per_segment + 1, dim)``. The blending weights ``U · M`` for
        the whole batch are one (per_segment, 4) matrix, so the work is a single matrix
        product over all segments.

        Examples
        --------
        >>> import splines as sp
        >>> sp.BSpline([[0, 0], [1, 2], [3, 2], [4, 0]]).sample(4).shape
        (13, 2)
        """
        per_segment = int(per_segment)
        if per_segment < 1:
            raise ValueError(f"per_segment: expected a positive integer, got {per_segment}")
        segments, dim = self.segments, self.dim
        geometry = self._geometry_cached.reshape(segments, 4 * dim)
        weights = monomial(np.arange(per_segment) / per_segment) @ self.basis  # (per, 4)
        # NB: kron lays the (per, 4) weights out so that one (segments, 4·dim) × (4·dim,
        # per·dim) product writes the samples in their final (segment, sample, coordinate)
        # order: one BLAS call, no transpose copy of the output.
        expand = np.kron(weights.T, np.eye(dim))
        out = np.empty((segments * per_segment + 1, dim))
        np.matmul(geometry, expand, out=out[:-1].reshape(segments, per_segment * dim))
        out[-1] = monomial([1.0]) @ self.basis @ self._geometry_cached[-1]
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
        return np.matmul(POWER_TO_BEZIER, self._coefficients)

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
        and ``.geometric`` (0..2 for G0..G2).

        Examples
        --------
        >>> import splines as sp
        >>> [str(j) for j in sp.NaturalCubicSpline([[0, 0], [1, 1], [2, 0]]).continuity()]
        ['C2/G2']
        """
        from . import analysis

        joints = analysis.continuity(self._coefficients, self._closed, rtol=rtol)
        # analysis numbers a joint by the segment starting there; report the user's key
        # instead: the second key of that segment's window (for Bezier the shared control
        # point 3j, for B-splines the point whose weight peaks at the joint).
        patches = self._patches
        column = 0 if self.kind == "bezier" else 1
        n = len(self._points)
        return [
            replace(j, index=int((patches[j.index, column] - self.key_offset) % n)) for j in joints
        ]

    def segment_lengths(self) -> np.ndarray:
        """Arc length of each segment, ``(segments,)``."""
        from . import analysis

        return analysis.segment_lengths(self._coefficients)

    def arc_length(self) -> float:
        """Total arc length, accurate to 1e-6 of itself."""
        from . import analysis

        return analysis.arc_length(self._coefficients)

    def arc_length_parameters(self, count: int) -> np.ndarray:
        """``count`` parameters equally spaced along the curve by arc length, ends included."""
        from . import analysis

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
        from . import analysis

        q = _validate.vector(q, self.dim, "q")
        return analysis.closest_parameter(self._coefficients, q)

    def frames(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rotation-minimizing frames ``(tangent, normal, binormal)``, each ``(len(t), 3)``."""
        from . import analysis

        params = _validate.parameters(t, self.segments)
        return analysis.frames(self._coefficients, params)

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}({len(self._points)} points, dim={self.dim}, "
            f"segments={self.segments}, closed={self._closed})"
        )
