"""Many curves of one kind and shape built together: stacked keys in, curves out.

A page of 10⁵ small curves built one constructor call at a time spends its time in
Python, not in arithmetic. :func:`build_many` takes the keys of ``m`` curves of one kind,
one key count and one set of scalar parameters as one ``(m, n, dim)`` array and does each
kind's arithmetic once for all of them, in the same float64 operations, in the same order,
as the kind's constructor does for one curve (so the numbers are the same, bit for bit:
``tests/test_batched.py`` compares every kind, open and closed, with the constructor and
with the PyPI ``splines`` package). Each curve it returns is an ordinary instance of the
kind's class whose arrays are views into the group's stacked arrays.

Kinds with a vectorized form: Catmull-Rom (any α), cardinal, Bezier and B-spline with
natural or open ends. Any other case (clamped ends, per-key parameters, the natural
spline's global solve, Hermite's and Kochanek-Bartels's given tangents or per-key
parameters) is built curve by curve by the kind's constructor: same result, no speed-up.

Examples
--------
>>> import numpy as np
>>> keys = np.array([[[0, 0], [1, 1], [2, 0], [3, 1]], [[0, 1], [1, 2], [2, 1], [3, 2]]])
>>> curves = build_many("catmull-rom", keys, alpha=0.5)
>>> [c.segments for c in curves]
[3, 3]
>>> import splines as sp
>>> bool((curves[1].sample(4) == sp.CatmullRomSpline(keys[1], alpha=0.5).sample(4)).all())
True
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import _validate
from .curve import Curve
from .kinds import (
    BezierSpline,
    BSpline,
    CardinalSpline,
    CatmullRomSpline,
    _CardinalForm,
    _HermiteForm,
    nonuniform_catmull_rom_tangents_stacked,
)
from .registry import REGISTRY

__all__ = ["build_many", "batched_kinds"]


def batched_kinds() -> tuple[str, ...]:
    """The kinds :func:`build_many` builds with stacked arithmetic (others curve by curve).

    Examples
    --------
    >>> batched_kinds()
    ('catmull-rom', 'cardinal', 'bezier', 'b-spline')
    """
    return tuple(_BUILDERS)


def build_many(kind: str, points: ArrayLike, *, closed: bool = False, **parameters: Any
               ) -> list[Curve]:
    """The curves of ``kind`` through each of ``points[i]``, built together.

    Parameters
    ----------
    kind : str
        A kind of :data:`splines.REGISTRY`.
    points : array_like, shape (m, n, dim)
        The keys of ``m`` curves of ``n`` keys each (dim 2 or 3).
    closed : bool
        For every curve.
    **parameters
        The kind's other constructor arguments, the same for every curve (``alpha``,
        ``tension``, ``ends``, ...).

    Returns
    -------
    list of splines.Curve
        ``m`` instances of the kind's class, equal in every number to
        ``REGISTRY[kind].cls(points[i], closed=closed, **parameters)``.

    Raises
    ------
    ValueError
        As the kind's constructor raises it for the first curve that fails (the message is
        the constructor's; the caller adds which curve).

    Examples
    --------
    >>> import numpy as np
    >>> curves = build_many("bezier", np.zeros((3, 4, 2)))
    >>> len(curves), curves[0].segments
    (3, 1)
    """
    info = REGISTRY[kind]
    stacked = np.asarray(points, dtype=np.float64)
    if stacked.ndim != 3:
        raise ValueError(f"points: expected an array of shape (m, n, dim), got {stacked.shape}")
    builder = _BUILDERS.get(kind)
    if len(stacked) and builder is not None and stacked.shape[2] in (2, 3) \
            and _all_finite(stacked):
        built = builder(stacked, bool(closed), parameters)
        if built is not None:
            return built
    # NB: the constructor, one curve at a time: its own checks and messages.
    return [info.cls(keys, closed=closed, **parameters) for keys in stacked]


def _all_finite(array: np.ndarray) -> bool:
    return array.size == 0 or (math.isfinite(np.minimum.reduce(array, axis=None))
                               and math.isfinite(np.maximum.reduce(array, axis=None)))


def _curve(cls: type, points: np.ndarray, closed: bool) -> Any:
    """An instance of ``cls`` with the state :class:`Curve`'s constructor gives it."""
    curve = cls.__new__(cls)
    Curve.__init__(curve, points, closed)
    return curve


def _only(parameters: dict[str, Any], allowed: dict[str, Any]) -> dict[str, Any] | None:
    """``allowed`` updated with ``parameters``, or None if one is not a plain default-able
    scalar the stacked build takes (the constructor then builds and checks each curve)."""
    if not set(parameters) <= set(allowed):
        return None
    chosen = {**allowed, **parameters}
    if chosen.get("start_tangent") is not None or chosen.get("end_tangent") is not None:
        return None
    return chosen


def _end_tangents(points: np.ndarray, second_in: np.ndarray, second_last_out: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`splines.kinds._end_tangents` with natural ends, for (m, n, dim) points."""
    n = points.shape[1]
    if n == 2:
        chord = points[:, 1] - points[:, 0]
        return chord, chord.copy()
    ends = np.subtract(points[:, 1 :: n - 2], points[:, : n - 1 : n - 2])
    ends *= 3.0
    ends[:, 0] -= second_in
    ends[:, 1] -= second_last_out
    ends *= 0.5
    return ends[:, 0], ends[:, 1]


# ------------------------------------------------------------------ Catmull-Rom


def _catmull_rom(points: np.ndarray, closed: bool, parameters: dict[str, Any]
                 ) -> list[Curve] | None:
    chosen = _only(parameters, {"alpha": 0.0, "ends": "natural", "start_tangent": None,
                                "end_tangent": None})
    if chosen is None or chosen["ends"] != "natural":
        return None
    alpha = _validate.scalar(chosen["alpha"], "alpha")
    m, n, dim = points.shape
    if n < (3 if closed else 2):
        return None
    if alpha == 0.0:
        return _cardinal_group(CatmullRomSpline, points, closed, 0.5, {
            "alpha": alpha, "ends": "natural", "_hermite_form": None})
    records = np.empty((m, n + 1 if closed else n, 3, dim))
    keys = records[:, :n, 1]
    keys[...] = points
    incoming, outgoing = records[:, :n, 0], records[:, :n, 2]
    if not nonuniform_catmull_rom_tangents_stacked(keys, closed, alpha, incoming, outgoing):
        return None
    explicit = np.zeros((m, n), dtype=bool)
    if not closed:
        outgoing[:, 0], incoming[:, -1] = _end_tangents(keys, incoming[:, 1], outgoing[:, -2])
        incoming[:, 0] = outgoing[:, 0]
        outgoing[:, -1] = incoming[:, -1]
        explicit[:, 0] = explicit[:, -1] = True
    if closed:
        records[:, n] = records[:, 0]
    curves = []
    for index in range(m):
        curve = _curve(CatmullRomSpline, keys[index], closed)
        curve.alpha, curve.ends, curve._cardinal = alpha, "natural", None
        form = _curve(_HermiteForm, curve._points, closed)
        mine = explicit[index]
        mine.setflags(write=False)
        form._explicit, form._records_made = mine, None
        form._keep_records(records[index])
        curve._hermite_form = form
        curves.append(curve)
    return curves


# ------------------------------------------------------------------ cardinal form


def _cardinal(points: np.ndarray, closed: bool, parameters: dict[str, Any]
              ) -> list[Curve] | None:
    chosen = _only(parameters, {"tension": 0.0, "ends": "natural", "start_tangent": None,
                                "end_tangent": None})
    if chosen is None or chosen["ends"] != "natural" or np.ndim(chosen["tension"]) != 0:
        return None
    if points.shape[1] < (3 if closed else 2):
        return None
    tension = _validate.scalar(chosen["tension"], "tension")
    s = (1.0 - tension) / 2.0
    return _cardinal_group(CardinalSpline, points, closed, s,
                           {"tension": tension, "s": s, "ends": "natural"})


def _cardinal_group(cls: type, points: np.ndarray, closed: bool, s: float,
                    attributes: dict[str, Any]) -> list[Curve]:
    """Curves in the cardinal form (cardinal, Catmull-Rom with α = 0): keys with a phantom
    key at each open end, as :class:`splines.kinds._CardinalForm` places them."""
    m, n, dim = points.shape
    keys = np.empty((m, n if closed else n + 2, dim))
    mine = keys if closed else keys[:, 1:-1]
    mine[...] = points
    if not closed:
        second = s * (mine[:, 2] - mine[:, 0]) if n > 2 else None
        second_last = s * (mine[:, -1] - mine[:, -3]) if n > 2 else None
        start, end = _end_tangents(mine, second, second_last)
        if s == 0.0:
            keys[:, 0] = 2.0 * mine[:, 0] - mine[:, 1]
            keys[:, -1] = 2.0 * mine[:, -1] - mine[:, -2]
        else:
            keys[:, 0] = mine[:, 1] - start / s
            keys[:, -1] = mine[:, -2] + end / s
    keys.setflags(write=False)
    slot = "_cardinal" if cls is CatmullRomSpline else "_form"
    curves = []
    for index in range(m):
        curve = _curve(cls, mine[index], closed)
        vars(curve).update(attributes)
        form = _CardinalForm.__new__(_CardinalForm)
        form.points, form.closed, form.s = curve._points, closed, s
        form.key_points, form.key_offset = keys[index], 0 if closed else 1
        setattr(curve, slot, form)
        curves.append(curve)
    return curves


# ------------------------------------------------------------------ approximating kinds


def _bezier(points: np.ndarray, closed: bool, parameters: dict[str, Any]) -> list[Curve] | None:
    chosen = _only(parameters, {"ends": "natural"})
    n = points.shape[1]
    if chosen is None or chosen["ends"] != "natural" or n < (3 if closed else 4) \
            or n % 3 != (0 if closed else 1):
        return None
    keys = points.copy()
    return [_curve(BezierSpline, keys[index], closed) for index in range(len(keys))]


def _b_spline(points: np.ndarray, closed: bool, parameters: dict[str, Any]
              ) -> list[Curve] | None:
    chosen = _only(parameters, {"ends": "natural"})
    if chosen is None or chosen["ends"] not in ("natural", "open"):
        return None
    m, n, dim = points.shape
    phantoms = not closed and chosen["ends"] == "natural"
    if n < (3 if closed else (2 if phantoms else 4)):
        return None
    keys = np.empty((m, n + 2 * phantoms, dim))
    mine = keys[:, 1:-1] if phantoms else keys
    mine[...] = points
    if phantoms:
        keys[:, 0] = 2.0 * mine[:, 0] - mine[:, 1]
        keys[:, -1] = 2.0 * mine[:, -1] - mine[:, -2]
    keys.setflags(write=False)
    curves = []
    for index in range(m):
        curve = _curve(BSpline, mine[index], closed)
        curve.ends = chosen["ends"]
        curve._keys, curve._offset = keys[index], int(phantoms)
        curves.append(curve)
    return curves


_BUILDERS = {"catmull-rom": _catmull_rom, "cardinal": _cardinal, "bezier": _bezier,
             "b-spline": _b_spline}
