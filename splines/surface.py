"""Bicubic surfaces: the tensor product of two curve kinds, ``P(u, v) = U · M · G · Mᵀ · Vᵀ``.

A surface of kinds ``(kind_u, kind_v)`` over a control net ``(rows, cols, 3)`` is the curve
kind ``kind_u`` applied down every column (rows run along u) and ``kind_v`` along every row,
with the same end conditions, phantom keys and parameters as the curves. Every curve kind
whose geometry comes from its keys is *linear* in them: its exact Bezier form is a fixed
matrix ``C`` (``(segments, 4, n)``) times the keys. That matrix is read off the curve class
itself (:func:`bezier_operator`, the curve built once over unit keys and cached), so the
surface's exact Bezier patches are ``B[i, j] = C_u[i] · net · C_v[j]ᵀ``, two products, and no
curve rule is written twice.

Rational surfaces (``weights``) run the same products in homogeneous coordinates
``(w x, w y, w z, w)``: exact circles, spheres and tori (:func:`splines.construct.revolve`).

Patch ``(i, j)`` spans ``[i, i + 1] × [j, j + 1]`` of ``(u, v)``.

Examples
--------
>>> import numpy as np
>>> import splines as sp
>>> x, y = np.meshgrid(np.arange(4.0), np.arange(5.0), indexing="ij")
>>> s = sp.Surface("b-spline", np.stack([x, y, x * y / 4], axis=-1))
>>> s.patches, s.sample(per_patch=4).shape
((3, 4), (13, 17, 3))
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from math import comb

import numpy as np
from numpy.typing import ArrayLike

from .basis import BEZIER, monomial
from .curve import Curve
from .registry import REGISTRY, kind_info

__all__ = [
    "RationalBezierCurve",
    "Seam",
    "Surface",
    "bezier_operator",
    "bezier_patch_points",
    "patch_set_seams",
    "seam_curves",
]

#: Bernstein weights of the cubic Bezier basis in power form: ``U · M_B``.
_BERNSTEIN = BEZIER
#: Relative size below which ``|Su × Sv|`` counts as vanished (an edge collapsed to a point).
_DEGENERATE = 1e-12
#: Parameter nudges into the patch tried, in turn, where the normal is not defined.
_NUDGES = (1e-7, 1e-5, 1e-3, 1e-1)


# -- the curve kinds as linear operators ------------------------------------------------------


def surface_kinds() -> tuple[str, ...]:
    """Kind names that can be a surface direction (registry field ``surface``).

    Examples
    --------
    >>> surface_kinds()
    ('natural', 'cardinal', 'catmull-rom', 'kochanek-bartels', 'bezier', 'b-spline')
    """
    return tuple(name for name, info in REGISTRY.items() if info.surface)


def _freeze(value):
    if isinstance(value, np.ndarray):
        return ("array", value.shape, tuple(value.reshape(-1).tolist()))
    if isinstance(value, (list, tuple)):
        return tuple(_freeze(v) for v in value)
    return value


@lru_cache(maxsize=256)
def _operator_cached(kind: str, count: int, closed: bool, frozen: tuple) -> np.ndarray:
    cls = kind_info(kind).cls
    params = {
        name: (
            np.asarray(value[2]).reshape(value[1])
            if isinstance(value, tuple) and value and value[0] == "array"
            else value
        )
        for name, value in frozen
    }
    identity = np.eye(count)
    columns = []
    # NB: the curve classes take 2D or 3D keys, so the unit keys go three coordinates at a
    # time; the result is cached per (kind, count, closed, parameters), made once per shape.
    for start in range(0, count, 3):
        chunk = identity[:, start : start + 3]
        if chunk.shape[1] == 1:
            chunk = np.hstack([chunk, np.zeros((count, 1))])
        curve = cls(chunk, closed=closed, **params)
        columns.append(curve.to_bezier()[..., : min(3, count - start)])
    operator = np.concatenate(columns, axis=-1)  # (segments, 4, count)
    operator.setflags(write=False)
    return operator


def bezier_operator(kind: str, count: int, closed: bool = False, **params) -> np.ndarray:
    """The matrix ``C`` (``(segments, 4, count)``) with ``curve.to_bezier() == C @ keys``.

    For every kind whose geometry comes from its keys (registry field ``surface``) the
    Bezier control points are linear in the keys; ``C`` is read off the curve class over
    unit keys, so it carries the kind's own end conditions and phantom keys exactly.

    Examples
    --------
    >>> import splines as sp
    >>> keys = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]])
    >>> C = bezier_operator("catmull-rom", 4)
    >>> np.allclose(C @ keys, sp.CatmullRomSpline(keys).to_bezier())
    True
    """
    info = kind_info(kind)
    if not info.surface:
        raise ValueError(
            f"kind: {kind!r} cannot be a surface direction (its geometry does not come from "
            f"its keys); surfaces take {', '.join(surface_kinds())}"
        )
    if info.takes("alpha") and float(params.get("alpha", 0.0)) != 0.0:
        raise ValueError(
            "alpha: surfaces take uniform Catmull-Rom (alpha = 0) only: a non-uniform knot "
            "spacing is each curve's own, and a tensor product needs one per direction"
        )
    if params.get("ends", "natural") == "clamped":
        raise ValueError(
            'ends: "clamped" is not offered on surfaces (it would need a tangent per row); '
            'use "natural" or closed'
        )
    frozen = tuple(sorted((name, _freeze(value)) for name, value in params.items()))
    return _operator_cached(kind, int(count), bool(closed), frozen)


# -- validation -------------------------------------------------------------------------------


def _kind_pair(kind) -> tuple[str, str]:
    if isinstance(kind, str):
        pair = (kind, kind)
    else:
        try:
            pair = tuple(kind)
        except TypeError:
            raise ValueError(
                f"kind: expected a kind name or a pair of them, got {kind!r}"
            ) from None
        if len(pair) != 2 or not all(isinstance(k, str) for k in pair):
            raise ValueError(f"kind: expected a kind name or a pair (kind_u, kind_v), got {kind!r}")
    for direction, name in zip("uv", pair, strict=True):
        info = REGISTRY.get(name)
        if info is None or not info.surface:
            raise ValueError(
                f"kind ({direction}): {name!r} is not a surface kind; expected one of "
                f"{', '.join(surface_kinds())}"
            )
    return pair  # type: ignore[return-value]


def _bool_pair(value, name: str) -> tuple[bool, bool]:
    if isinstance(value, (bool, np.bool_)):
        return bool(value), bool(value)
    try:
        pair = tuple(value)
    except TypeError:
        raise ValueError(f"{name}: expected a pair of booleans (u, v), got {value!r}") from None
    if len(pair) != 2 or not all(isinstance(b, (bool, np.bool_)) for b in pair):
        raise ValueError(f"{name}: expected a pair of booleans (u, v), got {value!r}")
    return bool(pair[0]), bool(pair[1])


def _net_array(net: ArrayLike, name: str = "net") -> np.ndarray:
    try:
        array = np.array(net, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(
            f"{name}: expected a regular (rows, cols, 3) array of numbers ({error})"
        ) from None
    if array.ndim != 3 or array.shape[2] != 3:
        raise ValueError(f"{name}: expected shape (rows, cols, 3), got {array.shape}")
    bad = np.argwhere(~np.isfinite(array))
    if bad.size:
        i, j, k = (int(x) for x in bad[0])
        raise ValueError(f"{name}[{i}][{j}]: coordinate {k} is {array[i, j, k]} (must be finite)")
    return array


def _weight_array(weights: ArrayLike, shape: tuple[int, int]) -> np.ndarray:
    try:
        array = np.array(weights, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"weights: expected a regular (rows, cols) array ({error})") from None
    if array.shape != shape:
        raise ValueError(f"weights: expected shape {shape} (one per net point), got {array.shape}")
    bad = np.argwhere(~(np.isfinite(array) & (array > 0)))
    if bad.size:
        i, j = (int(x) for x in bad[0])
        raise ValueError(f"weights[{i}][{j}]: is {array[i, j]}; weights must be finite and > 0")
    return array


#: Parameters a surface may give each direction its own value of, as a pair ``(u, v)``.
PER_DIRECTION = ("tension", "bias", "continuity", "ends")


def _direction_params(kind: str, params: dict, direction: str) -> dict:
    """The parameters of ``direction``'s kind: each that the kind takes, a pair's own half."""
    fields = kind_info(kind).fields
    half = "uv".index(direction)
    return {name: value[half] if name in PER_DIRECTION and isinstance(value, (tuple, list))
            and len(value) == 2 else value
            for name, value in params.items() if name in fields}


def _operator_for(direction: str, kind: str, count: int, closed: bool, params: dict):
    try:
        return bezier_operator(kind, count, closed, **_direction_params(kind, params, direction))
    except ValueError as error:
        what = "rows" if direction == "u" else "columns"
        message = str(error).removeprefix("points: ")
        message = message.replace("control points", what).replace("points", what)
        raise ValueError(f"net: {count} {what} along {direction} ({kind}): {message}") from None


# -- evaluation helpers -----------------------------------------------------------------------


def _project(homogeneous: list[list[np.ndarray]], a: int, b: int) -> list[list[np.ndarray]]:
    """Euclidean partials ``S^(k,l)`` (k ≤ a, l ≤ b) from homogeneous ones ``A^(k,l)``
    (each ``(..., 4)``) by the quotient rule (Piegl & Tiller, *The NURBS Book*, eq. 4.20)."""
    w = [[homogeneous[k][m][..., 3:] for m in range(b + 1)] for k in range(a + 1)]
    s: list[list[np.ndarray]] = [[None] * (b + 1) for _ in range(a + 1)]  # type: ignore[list-item]
    for k in range(a + 1):
        for m in range(b + 1):
            value = homogeneous[k][m][..., :3].copy()
            for j in range(1, m + 1):
                value -= comb(m, j) * w[0][j] * s[k][m - j]
            for i in range(1, k + 1):
                value -= comb(k, i) * w[i][0] * s[k - i][m]
                for j in range(1, m + 1):
                    value -= comb(k, i) * comb(m, j) * w[i][j] * s[k - i][m - j]
            s[k][m] = value / w[0][0]
    return s


@dataclass(frozen=True)
class Seam:
    """Continuity across one patch edge.

    Attributes
    ----------
    direction : {"u", "v"}
        ``"u"``: the edge ``u = index`` between patches ``(index - 1, j)`` and ``(index, j)``;
        ``"v"`` likewise in v. For seams between two surfaces of a patch set, ``"set"``.
    index : int
        The edge's parameter (``u = index`` or ``v = index``); for a closed direction the
        wrap seam is ``0``.
    patches : tuple
        The two patches it joins: ``((i, j), (i', j'))``, or for a patch set
        ``((surface, i, j), (surface', i', j'))``.
    parametric : int
        Highest k in 0..2 with C^k (−1: the positions differ).
    geometric : int
        Highest k in 0..2 with G^k (−1: the positions differ).
    gap : float
        Largest distance between the two sides (scene units): G0.
    angle : float
        Largest angle between the two sides' normals, degrees: G1.
    mismatch : float
        Largest difference of the two sides' second fundamental forms (as ambient
        tensors, Frobenius norm, 1/units): G2.
    worst : tuple of float
        ``(x, y, z)`` on the seam where the worst of the three was found.
    """

    direction: str
    index: int
    patches: tuple
    parametric: int
    geometric: int
    gap: float
    angle: float
    mismatch: float
    worst: tuple[float, float, float]

    def __str__(self) -> str:
        if self.direction == "set":  # independent patches: no common parameterization
            return f"G{self.geometric}"
        return f"C{self.parametric}/G{self.geometric}"


#: Points per seam where continuity is measured (ends included).
_SEAM_SAMPLES = 9


def _shape_tensor(su, sv, suu, suv, svv, normal):
    """The second fundamental form as an ambient 3×3 tensor ``J I⁻¹ II I⁻¹ Jᵀ``."""
    e = np.einsum("...i,...i", su, su)
    f = np.einsum("...i,...i", su, sv)
    g = np.einsum("...i,...i", sv, sv)
    l_ = np.einsum("...i,...i", suu, normal)
    m_ = np.einsum("...i,...i", suv, normal)
    n_ = np.einsum("...i,...i", svv, normal)
    det = e * g - f * f
    det = np.where(det > 0, det, np.inf)
    inverse = np.stack([np.stack([g, -f], -1), np.stack([-f, e], -1)], -2) / det[..., None, None]
    second = np.stack([np.stack([l_, m_], -1), np.stack([m_, n_], -1)], -2)
    jac = np.stack([su, sv], -1)  # (..., 3, 2)
    middle = inverse @ second @ inverse
    return jac @ middle @ np.swapaxes(jac, -1, -2)


def _compare_sides(left: dict, right: dict, scale: float, cross=None) -> list[tuple]:
    """Continuity of many seams at once, from two sides' samples along each.

    Each side has ``p, su, sv, suu, suv, svv, n``, each ``(seams, samples, 3)``, at matching
    seam points. ``cross`` names the cross-seam derivative keys ``(first, second)`` for C1 /
    C2 (interior seams only). Returns per seam ``(parametric, geometric, gap, angle,
    mismatch, worst)``: the fields of :class:`Seam` after its place.
    """
    gap = np.linalg.norm(left["p"] - right["p"], axis=-1)  # (seams, samples)
    dots = np.einsum("...i,...i", left["n"], right["n"])
    angle = np.degrees(np.arctan2(np.linalg.norm(np.cross(left["n"], right["n"]), axis=-1),
                                  np.abs(dots)))
    sign = np.where(dots < 0, -1.0, 1.0)
    wl = _shape_tensor(left["su"], left["sv"], left["suu"], left["suv"], left["svv"], left["n"])
    wr = _shape_tensor(right["su"], right["sv"], right["suu"], right["suv"], right["svv"],
                       right["n"])
    mismatch = np.linalg.norm(wl - sign[..., None, None] * wr, axis=(-1, -2))
    tol = 1e-9 * scale
    atol = 1e-6  # degrees
    # NB: curvature in 1/units; relative to the larger of the two and the size's inverse.
    ctol = 1e-6 * np.maximum(
        np.maximum(np.linalg.norm(wl, axis=(-1, -2)), np.linalg.norm(wr, axis=(-1, -2))),
        1.0 / scale,
    )
    g0 = gap.max(axis=1) <= tol
    g1 = g0 & (angle.max(axis=1) <= atol)
    g2 = g1 & np.all(mismatch <= ctol, axis=1)
    geometric = np.where(g2, 2, np.where(g1, 1, np.where(g0, 0, -1)))
    parametric = np.full(len(gap), -1)
    if cross is not None:
        first, second = cross
        c1 = g0 & (np.linalg.norm(left[first] - right[first], axis=-1).max(axis=1) <= tol)
        c2 = c1 & (np.linalg.norm(left[second] - right[second], axis=-1).max(axis=1) <= tol)
        parametric = np.where(c2, 2, np.where(c1, 1, np.where(g0, 0, -1)))
        # NB: as for curves, C^k with regular partials is G^k; the measures' rounding on an
        # ill-conditioned tangent plane must not report less.
        geometric = np.maximum(geometric, parametric)
    # The worst point: where the highest failing measure is largest.
    measure = np.where((geometric < 0)[:, None], gap,
                       np.where((geometric < 1)[:, None], angle, mismatch / ctol))
    worst = left["p"][np.arange(len(gap)), np.argmax(measure, axis=1)]
    return [
        (int(c), int(g), float(a), float(b), float(m), tuple(float(x) for x in w))
        for c, g, a, b, m, w in zip(parametric, geometric, gap.max(axis=1), angle.max(axis=1),
                                    mismatch.max(axis=1), worst, strict=True)
    ]


class RationalBezierCurve:
    """A piecewise cubic rational Bezier curve: points ``(3k+1, 3)`` (``3k`` closed), weights.

    ``P(t) = Σ B_i(u) w_i p_i / Σ B_i(u) w_i`` on segment ``k = floor(t)``. Exact circles
    (:func:`splines.construct.circle`) and the isocurves of rational surfaces are of this
    kind; :func:`splines.construct.revolve`, ``sweep`` and ``loft`` take it as a profile.

    Examples
    --------
    >>> c = RationalBezierCurve([[1, 0, 0], [1, 1, 0], [0, 1, 0], [-1, 1, 0]], [1, 0.5, 0.5, 1])
    >>> c.segments, c.evaluate(0.0).tolist()
    (1, [1.0, 0.0, 0.0])
    """

    kind = "bezier"

    def __init__(
        self, points: ArrayLike, weights: ArrayLike | None = None, closed: bool = False
    ) -> None:
        from . import _validate

        pts = _validate.points(points, minimum=3 if closed else 4)
        if pts.shape[1] == 2:
            pts = np.hstack([pts, np.zeros((len(pts), 1))])
        n = len(pts)
        if (n % 3 != 0) if closed else (n % 3 != 1):
            raise ValueError(
                f"points: a {'closed ' if closed else ''}Bezier curve needs "
                f"{'3k' if closed else '3k+1'} control points, got {n}"
            )
        w = np.ones(n) if weights is None else np.array(weights, dtype=float).reshape(-1)
        if w.shape != (n,):
            raise ValueError(f"weights: expected {n} weights, got shape {np.shape(weights)}")
        bad = np.flatnonzero(~(np.isfinite(w) & (w > 0)))
        if bad.size:
            raise ValueError(f"weights[{bad[0]}]: is {w[bad[0]]}; weights must be finite and > 0")
        self.points, self.weights, self.closed, self.dim = pts, w, bool(closed), 3
        self.points.setflags(write=False)
        self.weights.setflags(write=False)

    @property
    def segments(self) -> int:
        return len(self.points) // 3

    @property
    def rational(self) -> bool:
        return bool(np.any(self.weights != 1.0))

    def _homogeneous(self) -> np.ndarray:
        """(segments, 4, 4): each segment's control points as ``(w x, w y, w z, w)``."""
        n = len(self.points)
        index = (3 * np.arange(self.segments)[:, None] + np.arange(4)) % n
        h = np.concatenate([self.points * self.weights[:, None], self.weights[:, None]], 1)
        return h[index]

    def to_bezier(self) -> np.ndarray:
        """Euclidean control points per segment, ``(segments, 4, 3)``."""
        h = self._homogeneous()
        return h[..., :3] / h[..., 3:]

    def bezier_weights(self) -> np.ndarray:
        """Weights per segment, ``(segments, 4)``."""
        return self._homogeneous()[..., 3]

    def evaluate(self, t: ArrayLike, nu: int = 0) -> np.ndarray:
        """Points (``nu = 0``) or derivatives (``nu`` 1 or 2), ``(len(t), 3)`` (``(3,)`` scalar)."""
        from . import _validate

        scalar = np.ndim(t) == 0
        params = _validate.parameters(t, self.segments)
        k = np.minimum(params.astype(np.intp), self.segments - 1)
        u = params - k
        coeffs = np.einsum("ab,kbx->kax", _BERNSTEIN, self._homogeneous())[k]  # (m, 4, 4)
        rows = [np.einsum("ma,max->mx", monomial(u, d), coeffs) for d in range(nu + 1)]
        s = _project([rows], 0, nu)[0][nu] if nu else rows[0][:, :3] / rows[0][:, 3:]
        return s[0] if scalar else s

    __call__ = evaluate

    def sample(self, per_segment: int = 16) -> np.ndarray:
        """``(segments * per_segment + 1, 3)`` points, ends included."""
        t = np.linspace(0.0, self.segments, self.segments * per_segment + 1)
        return self.evaluate(t)

    def __repr__(self) -> str:
        return f"RationalBezierCurve({len(self.points)} points, closed={self.closed})"


def curve_bezier_form(curve) -> tuple[np.ndarray, np.ndarray, bool]:
    """A curve's Bezier control points as a net line ``(3k+1 or 3k, 3)``, its weights and
    whether it is closed: any :class:`splines.Curve` (2D lifted to z = 0) or a
    :class:`RationalBezierCurve`."""
    if isinstance(curve, RationalBezierCurve):
        return np.array(curve.points), np.array(curve.weights), curve.closed
    if not isinstance(curve, Curve):
        raise ValueError(
            f"expected a curve (splines.Curve or RationalBezierCurve), got {type(curve).__name__}"
        )
    bezier = curve.to_bezier()  # (segments, 4, dim)
    if bezier.shape[-1] == 2:
        bezier = np.concatenate([bezier, np.zeros(bezier.shape[:-1] + (1,))], -1)
    line = bezier[:, :3].reshape(-1, 3)
    if not curve.closed:
        line = np.vstack([line, bezier[-1, 3]])
    return line, np.ones(len(line)), bool(curve.closed)


# -- the surface ------------------------------------------------------------------------------


@lru_cache(maxsize=32)
def _sample_expansion(per_patch: int, dim: int) -> np.ndarray:
    """``(dim·4, per_patch·dim)``: an ``(x, b)`` block of control points times it gives the
    ``per_patch`` samples along v as ``(t, x)`` (``kron`` of the Bernstein rows and I)."""
    weights = monomial(np.arange(per_patch) / per_patch) @ _BERNSTEIN  # (n, 4)
    expand = np.einsum("tb,xy->xbty", weights, np.eye(dim)).reshape(dim * 4, per_patch * dim)
    expand.setflags(write=False)
    return expand


def _bezier_form(cu: np.ndarray, cv: np.ndarray, net: np.ndarray, weights: np.ndarray | None,
                 first: tuple[int, int] = (0, 0)) -> np.ndarray:
    """Homogeneous Bezier patches ``(pu, pv, 4, 4, 4)`` of ``net`` under the operators
    ``cu`` ``(pu, 4, rows)`` and ``cv`` ``(pv, 4, cols)``; ``first`` numbers the patches
    in the errors (a window of a larger net).

    Raises
    ------
    ValueError
        A patch overflows float64, or has a Bezier weight <= 0 (named by patch).
    """
    rows, cols = net.shape[:2]
    homogeneous = np.concatenate(
        [
            net * (1.0 if weights is None else weights[..., None]),
            np.ones((rows, cols, 1)) if weights is None else weights[..., None],
        ],
        -1,
    )
    # B[i, j] = C_u[i] · net · C_v[j]ᵀ, all patches in two products. NB: subnormal
    # products are harmless; an overflow is reported below, by the patch it reaches.
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        half = np.tensordot(cu, homogeneous, axes=(2, 0))  # (pu, 4, cols, 4)
        bezier = np.tensordot(half, cv, axes=(2, 2))  # (pu, 4, 4h, pv, 4)
    if not np.all(np.isfinite(bezier)):
        i, _, _, j, _ = (int(x) for x in np.argwhere(~np.isfinite(bezier))[0])
        raise ValueError(f"net: the coordinates are too large: patch ({i + first[0]}, "
                         f"{j + first[1]}) of the Bezier form overflows float64")
    result = np.ascontiguousarray(bezier.transpose(0, 3, 1, 4, 2))
    if weights is None:
        # NB: the kinds' rows sum to one only to rounding; polynomial patches have weight
        # one exactly, and their points were never multiplied by it.
        result[..., 3] = 1.0
    bad = np.argwhere(~(result[..., 3] > 0))
    if bad.size:
        i, j = (int(x) for x in bad[0][:2])
        raise ValueError(
            f"weights: patch ({i + first[0]}, {j + first[1]}) of the Bezier form has a weight "
            "<= 0 (the kinds' end conditions extrapolate the weights); use other weights or "
            "closed/open ends"
        )
    return result


class _SurfaceEvaluation:
    """What a :class:`Surface`'s Bezier form computes: points, partial derivatives,
    normals, curvatures, samples and isocurves (the evaluation half of Surface, which
    builds that form: ``_power``, ``_homogeneous``, ``weights``, ``patches``, ``closed``).
    """

    def _locate(self, u: ArrayLike, v: ArrayLike):
        u = np.asarray(u, dtype=float)
        v = np.asarray(v, dtype=float)
        try:
            u, v = np.broadcast_arrays(u, v)
        except ValueError:
            raise ValueError(f"u, v: shapes {u.shape} and {v.shape} do not broadcast") from None
        shape = u.shape
        pu, pv = self.patches
        out = []
        for name, value, count in (("u", u, pu), ("v", v, pv)):
            flat = value.reshape(-1)
            bad = np.flatnonzero(~np.isfinite(flat))
            if bad.size:
                raise ValueError(f"{name}[{bad[0]}] is {flat[bad[0]]} (parameters must be finite)")
            slack = 1e-12 * count
            outside = np.flatnonzero((flat < -slack) | (flat > count + slack))
            if outside.size:
                raise ValueError(
                    f"{name}[{outside[0]}] = {float(flat[outside[0]])!r} is outside "
                    f"[0, {count}] (patch k spans [k, k+1])"
                )
            flat = np.clip(flat, 0.0, float(count))
            index = np.minimum(flat.astype(np.intp), count - 1)
            out += [index, flat - index]
        return shape, out

    def _partials(self, iu, su, iv, sv, a: int, b: int) -> list[list[np.ndarray]]:
        """Euclidean partials ``S^(k,l)``, ``k ≤ a, l ≤ b``, each ``(m, 3)``."""
        coeffs = self._power[iu, iv]  # (m, 4, 4, 4)
        rows_u = [monomial(su, k) for k in range(a + 1)]
        rows_v = [monomial(sv, m) for m in range(b + 1)]
        half = [np.einsum("ma,mabx->mbx", ru, coeffs) for ru in rows_u]
        homogeneous = [[np.einsum("mbx,mb->mx", h, rv) for rv in rows_v] for h in half]
        if not self.rational and self.weights is None:
            return [[h[:, :3] for h in row] for row in homogeneous]
        return _project(homogeneous, a, b)

    def evaluate(self, u: ArrayLike, v: ArrayLike, nu: tuple[int, int] = (0, 0)) -> np.ndarray:
        """Points or partial derivatives ``∂^(a+b) P / ∂u^a ∂v^b`` at ``(u, v)``.

        Parameters
        ----------
        u, v : float or array_like, broadcast together
            ``u`` in ``[0, pu]``, ``v`` in ``[0, pv]``.
        nu : (int, int)
            Derivative orders in u and v, each 0..3.

        Returns
        -------
        ``(..., 3)``: the broadcast shape of ``u`` and ``v`` plus the coordinates.

        Examples
        --------
        >>> import splines as sp
        >>> x, y = np.mgrid[0:4, 0:4].astype(float)
        >>> s = sp.Surface("bezier", np.dstack([x, y, 0 * x]))
        >>> s.evaluate([0.0, 1.0], 0.5, nu=(1, 0)).tolist()
        [[3.0, 0.0, 0.0], [3.0, 0.0, 0.0]]
        """
        a, b = self._orders(nu)
        shape, (iu, su, iv, sv) = self._locate(u, v)
        return self._partials(iu, su, iv, sv, a, b)[a][b].reshape(shape + (3,))

    @staticmethod
    def _orders(nu) -> tuple[int, int]:
        try:
            a, b = (int(x) for x in nu)
        except (TypeError, ValueError):
            raise ValueError(
                f"nu: expected a pair of derivative orders (a, b), got {nu!r}"
            ) from None
        if not (0 <= a <= 3 and 0 <= b <= 3):
            raise ValueError(f"nu: derivative orders must be 0..3, got {nu!r}")
        return a, b

    __call__ = evaluate

    def _regular(self, iu, su, iv, sv, order: int = 1):
        """Partials up to ``order`` in each direction at parameters nudged into their patch
        where ``Su × Sv`` vanishes (collapsed edges, degenerate corners).

        NB: the limit normal at a collapsed edge is the normal just inside the patch; the
        nudges grow until the cross product is well defined. A patch that stays degenerate
        everywhere (collapsed to a curve or a point) falls back to the diagonals of its
        corner quad, then to +z.
        """
        partials = self._partials(iu, su, iv, sv, order, order)
        cross = np.cross(partials[1][0], partials[0][1])
        # NB: relative to each patch's own size, so a small patch of a big net is not taken
        # for a degenerate one.
        scale2 = self._patch_scale[iu, iv] ** 2
        bad = np.linalg.norm(cross, axis=-1) <= _DEGENERATE * scale2
        for step in _NUDGES:
            if not bad.any():
                break
            idx = np.flatnonzero(bad)
            nu_ = su[idx] + step * (1.0 - 2.0 * su[idx])
            nv_ = sv[idx] + step * (1.0 - 2.0 * sv[idx])
            moved = self._partials(iu[idx], nu_, iv[idx], nv_, order, order)
            for k in range(order + 1):
                for m in range(order + 1):
                    if k + m:
                        partials[k][m][idx] = moved[k][m]
            cross[idx] = np.cross(moved[1][0], moved[0][1])
            bad[idx] = np.linalg.norm(cross[idx], axis=-1) <= _DEGENERATE * scale2[idx]
        if bad.any():
            idx = np.flatnonzero(bad)
            corners = self.to_bezier()[iu[idx], iv[idx]]
            diagonal = np.cross(
                corners[:, 3, 3] - corners[:, 0, 0], corners[:, 3, 0] - corners[:, 0, 3]
            )
            still = np.linalg.norm(diagonal, axis=-1) <= _DEGENERATE * scale2[idx]
            diagonal[still] = (0.0, 0.0, 1.0)
            cross[idx] = diagonal
        normal = cross / np.linalg.norm(cross, axis=-1, keepdims=True)
        return partials, normal

    def normal(self, u: ArrayLike, v: ArrayLike) -> np.ndarray:
        """Unit normals ``Su × Sv / |Su × Sv|``, ``(..., 3)``, defined everywhere.

        Where ``Su × Sv`` vanishes (an edge collapsed to a point, as the teapot's lid) the
        normal is the limit from inside the patch.

        Examples
        --------
        >>> import splines as sp
        >>> x, y = np.mgrid[0:4, 0:4] / 3.0
        >>> sp.Surface("bezier", np.dstack([x, y, 0 * x])).normal(1.0, 1.0).tolist()
        [0.0, 0.0, 1.0]
        """
        shape, (iu, su, iv, sv) = self._locate(u, v)
        return self._regular(iu, su, iv, sv, order=1)[1].reshape(shape + (3,))

    def curvature(self, u: ArrayLike, v: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Gaussian ``K`` and mean ``H`` curvature at ``(u, v)``, each of the broadcast shape.

        ``H`` is signed with respect to :meth:`normal` (positive where the surface bends
        towards the normal): ``K = (LN − M²)/(EG − F²)``,
        ``H = (EN − 2FM + GL) / (2 (EG − F²))``.

        Examples
        --------
        >>> import splines as sp
        >>> x, y = np.mgrid[0:4, 0:4] / 3.0
        >>> K, H = sp.Surface("bezier", np.dstack([x, y, 0 * x])).curvature(0.5, 0.5)
        >>> float(K), float(H)
        (0.0, 0.0)
        """
        shape, (iu, su, iv, sv) = self._locate(u, v)
        p, n = self._regular(iu, su, iv, sv, order=2)
        e, f, g = (
            np.einsum("mi,mi->m", x, y)
            for x, y in ((p[1][0], p[1][0]), (p[1][0], p[0][1]), (p[0][1], p[0][1]))
        )
        l_, m_, n_ = (np.einsum("mi,mi->m", x, n) for x in (p[2][0], p[1][1], p[0][2]))
        det = e * g - f * f
        gaussian = (l_ * n_ - m_ * m_) / det
        mean = (e * n_ - 2.0 * f * m_ + g * l_) / (2.0 * det)
        return gaussian.reshape(shape), mean.reshape(shape)

    def sample(self, per_patch: int = 16) -> np.ndarray:
        """Points on a regular parameter grid, ``(pu * per_patch + 1, pv * per_patch + 1, 3)``.

        Two products with the Bernstein weights of the ``per_patch`` steps (shared patch
        edges computed once), ends included.

        Examples
        --------
        >>> import splines as sp
        >>> sp.Surface("b-spline", np.random.default_rng(0).random((6, 5, 3))).sample(4).shape
        (21, 17, 3)
        """
        from . import _validate

        n = _validate.positive_integer(per_patch, "per_patch")
        pu, pv = self.patches
        rational = self.weights is not None
        # NB: polynomial patches skip the weight coordinate (a quarter less to move).
        h = self._homogeneous if rational else self._homogeneous[..., :3]  # (pu, pv, 4, 4, D)
        d = h.shape[-1]
        weights = monomial(np.arange(n) / n) @ _BERNSTEIN  # (n, 4) Bernstein rows
        rows_count = pu * n + 1
        # Along u, one product per patch row: rows[i*n + s] = W[s] · B[i] over a, laid out
        # (j, x, b) so the second step is one plain matrix product.
        by_a = np.ascontiguousarray(h.transpose(0, 2, 1, 4, 3)).reshape(pu, 4, pv * d * 4)
        rows = np.empty((rows_count, pv * d * 4))
        np.matmul(weights, by_a, out=rows[:-1].reshape(pu, n, pv * d * 4))
        rows[-1] = by_a[-1, 3]
        # Along v: each (row, patch column)'s (x, b) block times kron(Wᵀ, I_D), laid out
        # (t, x): the samples land in their final order, one GEMM for the whole grid.
        expand = _sample_expansion(n, d)  # (d * 4, n * d)
        grid = np.empty((rows_count, pv * n + 1, d))
        body = np.lib.stride_tricks.as_strided(
            grid, shape=(rows_count, pv, n * d),
            strides=(grid.strides[0], n * d * grid.itemsize, grid.itemsize))
        np.matmul(rows.reshape(rows_count, pv, d * 4), expand, out=body)
        grid[:, -1] = rows.reshape(rows_count, pv, d, 4)[:, -1, :, 3]
        if not rational:
            return grid
        return grid[..., :3] / grid[..., 3:]

    def isocurve(self, direction: str, t: float):
        """The curve ``u = t`` (``direction="u"``, running in v) or ``v = t`` (running in u).

        Exact: a :class:`splines.BezierSpline` (a :class:`RationalBezierCurve` when the
        surface is rational) whose segment k is the surface's patch column/row k.

        Examples
        --------
        >>> import splines as sp
        >>> x, y = np.mgrid[0:4, 0:4] / 3.0
        >>> c = sp.Surface("bezier", np.dstack([x, y, x * y])).isocurve("u", 0.5)
        >>> c.evaluate(1.0).tolist()
        [0.5, 1.0, 0.5]
        """
        from .kinds import BezierSpline

        if direction not in ("u", "v"):
            raise ValueError(f'direction: expected "u" or "v", got {direction!r}')
        h = self._homogeneous
        if direction == "u":
            _, (index, local, _, _) = self._locate(t, 0.0)
            bern = (monomial(local) @ _BERNSTEIN)[0]  # (4,): the Bernstein weights at t
            line = np.einsum("a,jabx->jbx", bern, h[index[0]])  # (pv, 4, D)
            closed = self.closed[1]
        else:
            _, (_, _, index, local) = self._locate(0.0, t)
            bern = (monomial(local) @ _BERNSTEIN)[0]
            line = np.einsum("b,iabx->iax", bern, h[:, index[0]])  # (pu, 4, D)
            closed = self.closed[0]
        points = line[:, :3].reshape(-1, line.shape[-1])
        if not closed:
            points = np.vstack([points, line[-1, 3]])
        if self.weights is None:
            return BezierSpline(points[:, :3], closed=closed)
        return RationalBezierCurve(points[:, :3] / points[:, 3:], points[:, 3], closed=closed)


class Surface(_SurfaceEvaluation):
    """A bicubic spline surface: the tensor product of two curve kinds.

    Parameters
    ----------
    kind : str or (str, str)
        A curve kind whose geometry comes from its keys (``natural``, ``cardinal``,
        ``catmull-rom``, ``kochanek-bartels``, ``bezier``, ``b-spline``), or a pair
        ``(kind_u, kind_v)``.
    net : array_like, (rows, cols, 3)
        The control net; rows run along u, columns along v (``net[i][j]``: i along u).
        Bezier directions need ``3m + 1`` keys (``3m`` closed).
    closed : bool or (bool, bool)
        Periodic in u and/or v.
    weights : array_like, (rows, cols), optional
        Positive weights: a rational surface (homogeneous coordinates).
    **params
        The curve kinds' parameters (``tension``, ``bias``, ``continuity``, ``ends``;
        ``alpha`` only 0): each goes to the direction(s) whose kind takes it; a pair
        ``(u, v)`` gives each direction its own (``tension=(0.2, 0.7)``).

    Examples
    --------
    >>> import numpy as np
    >>> import splines as sp
    >>> net = np.zeros((4, 4, 3)); net[..., 0], net[..., 1] = np.mgrid[0:4, 0:4]
    >>> s = sp.Surface("bezier", net)
    >>> s.evaluate(0.5, 0.5).tolist(), s.normal(0.5, 0.5).tolist()
    ([1.5, 1.5, 0.0], [0.0, 0.0, 1.0])
    """

    def __init__(self, kind, net: ArrayLike, closed=(False, False), weights=None, **params) -> None:
        self.kinds = _kind_pair(kind)
        self.closed = _bool_pair(closed, "closed")
        net_array = _net_array(net)
        rows, cols, _ = net_array.shape
        unknown = sorted(set(params) - {f for k in self.kinds for f in kind_info(k).fields})
        if unknown:
            raise ValueError(
                f"{unknown[0]}: not a parameter of {' or '.join(dict.fromkeys(self.kinds))}"
            )
        self.params = dict(params)
        self._operators = (
            _operator_for("u", self.kinds[0], rows, self.closed[0], params),
            _operator_for("v", self.kinds[1], cols, self.closed[1], params),
        )
        self.weights = None if weights is None else _weight_array(weights, (rows, cols))
        self.net = net_array
        self.net.setflags(write=False)
        if self.weights is not None:
            self.weights.setflags(write=False)
        cu, cv = self._operators
        self._homogeneous = _bezier_form(cu, cv, net_array, self.weights)
        self._homogeneous.setflags(write=False)
        self._scale = float(np.ptp(self.net.reshape(-1, 3), axis=0).max()) or 1.0

    def patches_touched(self, rows: ArrayLike, cols: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """The patches whose Bezier form depends on net rows ``rows`` or columns ``cols``:
        ``(patch indices along u, along v)``, sorted. Read off the operators' non-zero
        entries, so each kind's own reach: a b-spline point touches at most 4 × 4 patches,
        a Bezier point 1 or 2 per direction, a natural spline's (global) every one.

        Examples
        --------
        >>> net = np.random.default_rng(0).random((32, 32, 3))
        >>> [a.tolist() for a in Surface("b-spline", net).patches_touched([10], [0])]
        [[8, 9, 10, 11], [0, 1]]
        """
        cu, cv = self._operators
        return (np.flatnonzero((cu[:, :, np.asarray(rows, dtype=np.intp)] != 0).any(axis=(1, 2))),
                np.flatnonzero((cv[:, :, np.asarray(cols, dtype=np.intp)] != 0).any(axis=(1, 2))))

    def moved(self, net: ArrayLike, changed: ArrayLike, weights: ArrayLike | None = None
              ) -> tuple[Surface, tuple[np.ndarray, np.ndarray]]:
        """This surface with the net (and weights) replaced where ``changed`` says, only the
        patches those points touch converted again (:meth:`patches_touched`).

        Parameters
        ----------
        net : (rows, cols, 3)
            The new net, of this one's shape; it differs from :attr:`net` (and ``weights``
            from :attr:`weights`) only at the points ``changed`` lists.
        changed : (k, 2) int
            Net indices ``(i, j)`` of the points that moved.
        weights : (rows, cols), optional
            The new weights of a rational surface (None: unchanged).

        Returns
        -------
        surface : Surface
            Equal to ``Surface(kinds, net, ...)`` to rounding (the touched patches' sums run
            over the net's window that reaches them, not the whole net).
        touched : (patch indices along u, along v)
            Every patch outside their product is this surface's, bit for bit.

        Examples
        --------
        >>> net = np.random.default_rng(0).random((32, 32, 3))
        >>> s = Surface("b-spline", net)
        >>> net[10, 12] += 0.5
        >>> moved, (tu, tv) = s.moved(net, [[10, 12]])
        >>> np.allclose(moved.to_bezier(), Surface("b-spline", net).to_bezier(), atol=1e-15)
        True
        >>> len(tu) * len(tv), s.patches[0] * s.patches[1]
        (16, 961)
        """
        net_array = _net_array(net)
        if net_array.shape != self.net.shape:
            raise ValueError(f"net: expected shape {self.net.shape} (this surface's), "
                             f"got {net_array.shape}")
        if weights is None:
            new_weights = self.weights
        elif self.weights is None:
            raise ValueError("weights: this surface is not rational; build a new Surface")
        else:
            new_weights = _weight_array(weights, self.net.shape[:2])
        where = np.asarray(changed, dtype=np.intp).reshape(-1, 2)
        rows, cols = self.net.shape[:2]
        if len(where) and not ((where >= 0).all() and (where[:, 0] < rows).all()
                               and (where[:, 1] < cols).all()):
            bad = where[~((where >= 0).all(axis=1) & (where[:, 0] < rows) & (where[:, 1] < cols))]
            raise ValueError(f"changed: net index {bad[0].tolist()} is outside the "
                             f"{rows} x {cols} net")
        touched_u, touched_v = self.patches_touched(np.unique(where[:, 0]),
                                                    np.unique(where[:, 1]))
        cu, cv = self._operators
        homogeneous = np.array(self._homogeneous)
        if len(touched_u) and len(touched_v):
            cu_t, cv_t = cu[touched_u], cv[touched_v]
            # NB: only the net's window these patches read: rows and columns whose
            # operator entries are not all zero.
            window_u = np.flatnonzero((cu_t != 0).any(axis=(0, 1)))
            window_v = np.flatnonzero((cv_t != 0).any(axis=(0, 1)))
            part = _bezier_form(
                cu_t[:, :, window_u], cv_t[:, :, window_v],
                net_array[np.ix_(window_u, window_v)],
                None if new_weights is None else new_weights[np.ix_(window_u, window_v)],
                first=(int(touched_u[0]), int(touched_v[0])))
            homogeneous[np.ix_(touched_u, touched_v)] = part
        surface = object.__new__(Surface)
        surface.kinds, surface.closed, surface.params = self.kinds, self.closed, self.params
        surface._operators = self._operators
        surface.weights = None if new_weights is None else np.array(new_weights)
        surface.net = net_array
        surface.net.setflags(write=False)
        if surface.weights is not None:
            surface.weights.setflags(write=False)
        homogeneous.setflags(write=False)
        surface._homogeneous = homogeneous
        surface._scale = float(np.ptp(net_array.reshape(-1, 3), axis=0).max()) or 1.0
        return surface, (touched_u, touched_v)

    # -- the data ---------------------------------------------------------------------------

    @cached_property
    def _power(self) -> np.ndarray:
        """Power coefficients per patch, ``A = M_B · B · M_Bᵀ`` (``[i, j, a, b]`` multiplies
        ``u^(3-a) v^(3-b)``), made on first evaluation (sampling does not need them)."""
        with np.errstate(over="ignore", invalid="ignore", under="ignore"):
            along_u = np.tensordot(BEZIER, self._homogeneous, axes=(1, 2))  # (a, i, j, q, x)
            power = np.tensordot(along_u, BEZIER, axes=(3, 1))  # (a, i, j, x, b)
        power = np.ascontiguousarray(power.transpose(1, 2, 0, 4, 3))
        power.setflags(write=False)
        return power

    @cached_property
    def _patch_scale(self) -> np.ndarray:
        """``(pu, pv)``: each patch's size (its Bezier points' largest extent), or the
        net's for a patch collapsed to a point."""
        points = self.to_bezier().reshape(*self.patches, 16, 3)
        size = np.ptp(points, axis=2).max(axis=-1)
        return np.where(size > 0, size, self._scale)

    @property
    def patches(self) -> tuple[int, int]:
        """``(pu, pv)``: patches along u and along v."""
        return self._homogeneous.shape[0], self._homogeneous.shape[1]

    @property
    def rational(self) -> bool:
        """True when the surface has weights that are not all equal to one."""
        return self.weights is not None and bool(np.any(self.weights != 1.0))

    def to_bezier(self) -> np.ndarray:
        """Exact bicubic Bezier control points per patch, ``(pu, pv, 4, 4, 3)``.

        ``[i, j, a, b]``: patch (i, j), point a along u, b along v. For a rational surface
        these are the Euclidean points of the rational patch; :meth:`bezier_weights` gives
        the weights.
        """
        h = self._homogeneous
        if self.weights is None:
            return h[..., :3].copy()
        return h[..., :3] / h[..., 3:]

    def bezier_weights(self) -> np.ndarray:
        """``(pu, pv, 4, 4)`` weights of the Bezier patches: all ones when not rational."""
        return np.array(self._homogeneous[..., 3])

    def bezier_window(self, along_u: ArrayLike, along_v: ArrayLike
                      ) -> tuple[np.ndarray, np.ndarray]:
        """The Bezier points ``(a, b, 4, 4, 3)`` and weights ``(a, b, 4, 4)`` of the patches
        ``along_u × along_v`` (patch indices), as :meth:`to_bezier` and
        :meth:`bezier_weights` give them.

        Examples
        --------
        >>> s = Surface("b-spline", np.random.default_rng(0).random((6, 6, 3)))
        >>> points, _ = s.bezier_window([1], [0, 2])
        >>> np.array_equal(points, s.to_bezier()[[1]][:, [0, 2]])
        True
        """
        h = self._homogeneous[np.ix_(np.asarray(along_u, dtype=np.intp),
                                     np.asarray(along_v, dtype=np.intp))]
        if self.weights is None:
            return h[..., :3].copy(), h[..., 3].copy()
        return h[..., :3] / h[..., 3:], h[..., 3].copy()

    # -- analysis ---------------------------------------------------------------------------

    def _side(self, iu, su, iv, sv) -> dict:
        partials, normal = self._regular(iu, su, iv, sv, order=2)
        return {
            "p": partials[0][0],
            "su": partials[1][0],
            "sv": partials[0][1],
            "suu": partials[2][0],
            "suv": partials[1][1],
            "svv": partials[0][2],
            "n": normal,
        }

    def continuity(self) -> list[Seam]:
        """Continuity across every interior patch edge (and the wrap edge of a closed
        direction): a :class:`Seam` per edge between two patches, u-edges first.

        Examples
        --------
        >>> import splines as sp
        >>> s = sp.Surface("b-spline", np.random.default_rng(1).random((5, 4, 3)))
        >>> sorted({str(seam) for seam in s.continuity()})
        ['C2/G2']
        """
        pu, pv = self.patches
        w = np.linspace(0.0, 1.0, _SEAM_SAMPLES)
        seams: list[Seam] = []
        for direction, count, other, closed in (
            ("u", pu, pv, self.closed[0]),
            ("v", pv, pu, self.closed[1]),
        ):
            edges = list(range(1, count)) + ([0] if closed and count > 1 else [])
            if closed and count == 1:
                edges = [0]
            if not edges:
                continue
            # All edges of this direction at once: (edges, other patches, samples).
            e = np.array(edges)
            before = (e - 1) % count
            k = np.arange(other)
            eb, kb, wb = np.broadcast_arrays(
                before[:, None, None], k[None, :, None], w[None, None, :]
            )
            ea, _, _ = np.broadcast_arrays(e[:, None, None], k[None, :, None], w[None, None, :])
            ones, zeros = np.ones(eb.size), np.zeros(eb.size)
            flat = (eb.reshape(-1), kb.reshape(-1), wb.reshape(-1), ea.reshape(-1))
            if direction == "u":
                left = self._side(flat[0], ones, flat[1], flat[2])
                right = self._side(flat[3], zeros, flat[1], flat[2])
                cross = ("su", "suu")
            else:
                left = self._side(flat[1], flat[2], flat[0], ones)
                right = self._side(flat[1], flat[2], flat[3], zeros)
                cross = ("sv", "svv")
            shape = (len(edges) * other, _SEAM_SAMPLES)
            results = _compare_sides(
                {key: value.reshape(shape + value.shape[1:]) for key, value in left.items()},
                {key: value.reshape(shape + value.shape[1:]) for key, value in right.items()},
                self._scale, cross)
            for (n_edge, j), result in zip(
                    ((n, j) for n in range(len(edges)) for j in range(other)), results,
                    strict=True):
                edge = edges[n_edge]
                before = int((edge - 1) % count)
                pair = ((before, j), (edge, j)) if direction == "u" else ((j, before), (j, edge))
                seams.append(Seam(direction, edge, pair, *result))
        return seams

    def __repr__(self) -> str:
        kinds = self.kinds[0] if self.kinds[0] == self.kinds[1] else self.kinds
        return (
            f"Surface({kinds!r}, net {self.net.shape[0]}x{self.net.shape[1]}, "
            f"patches={self.patches}, closed={self.closed}, rational={self.rational})"
        )


def bezier_patch_points(
    u: ArrayLike, v: ArrayLike, patches: ArrayLike, weights: ArrayLike | None = None
) -> np.ndarray:
    """Independent bicubic Bezier patches evaluated at ``(u, v)`` in ``[0, 1]²``.

    Parameters
    ----------
    u, v : array_like, broadcast together (shape S)
    patches : (N, 4, 4, 3)
        Control points ``[n, a, b]``: a along u, b along v.
    weights : (N, 4, 4), optional
        Rational patches.

    Returns
    -------
    ``(N, *S, 3)``: every patch at every parameter pair.

    Examples
    --------
    >>> x, y = np.mgrid[0:4, 0:4] / 3.0
    >>> bezier_patch_points(0.5, 0.25, np.dstack([x, y, x * y])[None]).tolist()
    [[0.5, 0.25, 0.125]]
    """
    p = np.asarray(patches, dtype=float)
    if p.ndim != 4 or p.shape[1:] != (4, 4, 3):
        raise ValueError(f"patches: expected shape (N, 4, 4, 3), got {p.shape}")
    u, v = np.broadcast_arrays(np.asarray(u, dtype=float), np.asarray(v, dtype=float))
    shape = u.shape
    bu = monomial(u.reshape(-1)) @ _BERNSTEIN  # (m, 4)
    bv = monomial(v.reshape(-1)) @ _BERNSTEIN
    if weights is None:
        result = np.einsum("ma,nabx,mb->nmx", bu, p, bv)
    else:
        w = np.asarray(weights, dtype=float)
        if w.shape != p.shape[:3]:
            raise ValueError(f"weights: expected shape {p.shape[:3]}, got {w.shape}")
        h = np.concatenate([p * w[..., None], w[..., None]], -1)
        hp = np.einsum("ma,nabx,mb->nmx", bu, h, bv)
        result = hp[..., :3] / hp[..., 3:]
    return result.reshape((len(p),) + shape + (3,))


# -- seams between the surfaces of a patch set ------------------------------------------------


def _edge_params(side: str, w: np.ndarray):
    """Local (s, t) along a patch side and the side's orientation."""
    ones, zeros = np.ones_like(w), np.zeros_like(w)
    return {"u0": (zeros, w), "u1": (ones, w), "v0": (w, zeros), "v1": (w, ones)}[side]


def patch_set_seams(surfaces: list[Surface], tolerance: float | None = None) -> list[Seam]:
    """Seams between boundary edges of different surfaces that share their control points
    (a patch set such as the teapot, whose patches join by equal coordinates only).

    Two boundary edges join when their four Bezier control points coincide within
    ``tolerance`` (default 1e-9 of the model's size), in the same or the opposite order;
    edges collapsed to a point are not seams. Returns a :class:`Seam` per joined pair
    (``direction="set"``, ``patches=((s, i, j), (s', i', j'))``).

    Examples
    --------
    >>> import splines as sp
    >>> x, y = np.mgrid[0:4, 0:4] / 3.0
    >>> a = sp.Surface("bezier", np.dstack([x, y, 0 * x]))
    >>> b = sp.Surface("bezier", np.dstack([x + 1, y, 0 * x]))
    >>> [str(s) for s in patch_set_seams([a, b])]
    ['G2']
    """
    if not surfaces:
        return []
    beziers = [s.to_bezier() for s in surfaces]
    scale = float(
        max(np.ptp(np.concatenate([b.reshape(-1, 3) for b in beziers]), axis=0).max(), 1e-300)
    )
    tol = 1e-9 * scale if tolerance is None else float(tolerance)
    edges = []  # (surface, i, j, side, points (4, 3))
    for index, (surface, bez) in enumerate(zip(surfaces, beziers, strict=True)):
        pu, pv = surface.patches
        closed_u, closed_v = surface.closed
        for i in range(pu):
            for j in range(pv):
                patch = bez[i, j]
                if i == 0 and not closed_u:
                    edges.append((index, i, j, "u0", patch[0]))
                if i == pu - 1 and not closed_u:
                    edges.append((index, i, j, "u1", patch[3]))
                if j == 0 and not closed_v:
                    edges.append((index, i, j, "v0", patch[:, 0]))
                if j == pv - 1 and not closed_v:
                    edges.append((index, i, j, "v1", patch[:, 3]))
    edges = [e for e in edges if np.ptp(e[4], axis=0).max() > tol]
    if not edges:
        return []
    points = np.array([e[4] for e in edges])  # (E, 4, 3)
    # Candidate pairs by their end points' grid cells (both orders), then checked exactly.
    key = np.round(points / max(tol * 1e3, 1e-12 * scale)).astype(np.int64)
    buckets: dict[tuple, list[int]] = {}
    for n, k in enumerate(key):
        ends = tuple(sorted((tuple(k[0]), tuple(k[3]))))
        buckets.setdefault(ends, []).append(n)
    w = np.linspace(0.0, 1.0, _SEAM_SAMPLES)
    seams = []
    for members in buckets.values():
        for x in range(len(members)):
            for y in range(x + 1, len(members)):
                a, b = edges[members[x]], edges[members[y]]
                if a[0] == b[0]:
                    continue
                same = np.abs(a[4] - b[4]).max() <= tol
                flipped = np.abs(a[4] - b[4][::-1]).max() <= tol
                if not (same or flipped):
                    continue
                sides = []
                for edge, reverse in ((a, False), (b, flipped and not same)):
                    surface = surfaces[edge[0]]
                    s, t = _edge_params(edge[3], w[::-1] if reverse else w)
                    iu = np.full(w.shape, edge[1])
                    iv = np.full(w.shape, edge[2])
                    sides.append(surface._side(iu, s, iv, t))
                one = [{key: value[None] for key, value in side.items()} for side in sides]
                result = _compare_sides(one[0], one[1], scale, None)[0]
                seams.append(Seam("set", 0, ((a[0], a[1], a[2]), (b[0], b[1], b[2])), *result))
    return seams


def seam_curves(surfaces: list[Surface], seams: list[Seam], count: int = 17) -> np.ndarray:
    """Points along each seam: where :meth:`Surface.continuity` and :func:`patch_set_seams`
    found them, for drawing them.

    Parameters
    ----------
    surfaces : list of Surface
        The surfaces the seams were found on (one for :meth:`Surface.continuity`'s seams,
        the patch set for :func:`patch_set_seams`'s; a mix of both works).
    seams : list of Seam
        A net seam (``"u"`` / ``"v"``) belongs to ``surfaces[0]``; a ``"set"`` seam names
        its surfaces.
    count : int
        Points per seam, its ends included.

    Returns
    -------
    ``(len(seams), count, 3)`` float64: the edge of the seam's second patch (``patches[1]``
    for a net seam, the first for a set seam: the two coincide there), evaluated exactly
    (rational when the surface is).

    Examples
    --------
    >>> import splines as sp
    >>> x, y = np.mgrid[0:7, 0:4] / 3.0
    >>> s = sp.Surface("bezier", np.dstack([x, y, 0 * x]))
    >>> seam_curves([s], s.continuity(), 3)[0].tolist()
    [[1.0, 0.0, 0.0], [1.0, 0.5, 0.0], [1.0, 1.0, 0.0]]
    """
    if not seams:
        return np.zeros((0, count, 3))
    beziers = [s.to_bezier() for s in surfaces]
    weights = [s.bezier_weights() for s in surfaces]
    patches = np.empty((len(seams), 4, 4, 3))
    patch_weights = np.empty((len(seams), 4, 4))
    sides = []
    for n, seam in enumerate(seams):
        if seam.direction == "set":
            (s, i, j), (s2, i2, j2) = seam.patches
            patch, other = beziers[s][i, j], beziers[s2][i2, j2]
            mine = np.stack([patch[0], patch[3], patch[:, 0], patch[:, 3]])
            theirs = np.stack([other[0], other[3], other[:, 0], other[:, 3]])
            gap = np.minimum(np.abs(mine[:, None] - theirs[None]).max(axis=(2, 3)),
                             np.abs(mine[:, None] - theirs[None, :, ::-1]).max(axis=(2, 3)))
            side = ("u0", "u1", "v0", "v1")[int(np.argmin(gap.min(axis=1)))]
        else:
            s, (i, j) = 0, seam.patches[1]
            side = "u0" if seam.direction == "u" else "v0"
        patches[n], patch_weights[n] = beziers[s][i, j], weights[s][i, j]
        sides.append(side)
    w = np.linspace(0.0, 1.0, count)[None, :]
    side = np.array(sides)[:, None]
    su = np.where(side == "u0", 0.0, np.where(side == "u1", 1.0, w))
    sv = np.where(side == "v0", 0.0, np.where(side == "v1", 1.0, w))
    bu = monomial(su.reshape(-1)).reshape(len(seams), count, 4) @ _BERNSTEIN
    bv = monomial(sv.reshape(-1)).reshape(len(seams), count, 4) @ _BERNSTEIN
    homogeneous = np.concatenate([patches * patch_weights[..., None], patch_weights[..., None]],
                                 -1)
    h = np.einsum("sma,sabx,smb->smx", bu, homogeneous, bv)
    return h[..., :3] / h[..., 3:]
