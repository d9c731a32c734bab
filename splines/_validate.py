"""Input validation for the spline kinds: one helper per kind of input.

Every error is a ``ValueError`` whose message names the argument, and the index of the
first offending entry, so a user sees ``points[7]: coordinate 1 is nan`` rather than a
traceback from inside numpy.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def _as_float_array(value: ArrayLike, name: str) -> np.ndarray:
    try:
        # NB: always a copy: curves freeze their arrays, and must not freeze the caller's.
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name}: expected numbers in a regular array ({error})") from None
    return array


def _first_non_finite(array: np.ndarray, name: str) -> None:
    finite = np.isfinite(array)
    if finite.all():
        return
    where = np.argwhere(~finite)[0]
    bad = array[tuple(where)]
    place = f"{name}[{where[0]}]" if where.size else name
    detail = f": coordinate {where[1]}" if where.size > 1 else ""
    raise ValueError(f"{place}{detail} is {bad} (every value must be finite)")


def points(value: ArrayLike, *, name: str = "points", minimum: int = 2) -> np.ndarray:
    """``(n, dim)`` float64 points with dim 2 or 3, all finite, at least ``minimum`` of them."""
    array = _as_float_array(value, name)
    if array.ndim != 2 or array.shape[1] not in (2, 3):
        raise ValueError(
            f"{name}: expected an array of shape (n, 2) or (n, 3), got shape {array.shape}"
        )
    if len(array) < minimum:
        raise ValueError(f"{name}: this kind needs at least {minimum} points, got {len(array)}")
    _first_non_finite(array, name)
    return np.ascontiguousarray(array)


def vectors_like(value: ArrayLike, reference: np.ndarray, name: str) -> np.ndarray:
    """Per-key vectors (tangents) of exactly the shape of ``reference``."""
    array = _as_float_array(value, name)
    if array.shape != reference.shape:
        raise ValueError(f"{name}: expected shape {reference.shape}, got {array.shape}")
    _first_non_finite(array, name)
    return np.ascontiguousarray(array)


def vector(value: ArrayLike, dim: int, name: str) -> np.ndarray:
    """One ``(dim,)`` vector, finite."""
    array = _as_float_array(value, name)
    if array.shape != (dim,):
        raise ValueError(f"{name}: expected {dim} numbers, got shape {array.shape}")
    _first_non_finite(array[None], name)
    return array


def per_key(value: ArrayLike, count: int, name: str) -> np.ndarray:
    """A scalar or one value per key, returned as ``(count,)`` float64, all finite."""
    array = _as_float_array(value, name)
    if array.ndim == 0:
        if not np.isfinite(array):
            raise ValueError(f"{name}: {float(array)} is not finite")
        return np.full(count, float(array))
    if array.shape != (count,):
        raise ValueError(
            f"{name}: expected one number or one per key ({count}), got shape {array.shape}"
        )
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise ValueError(f"{name}[{bad[0]}] is {array[bad[0]]} (every value must be finite)")
    return array.copy()


def scalar(value: float, name: str) -> float:
    """A finite float (0 is a real value, never "unset")."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {value!r}") from None
    if not np.isfinite(number):
        raise ValueError(f"{name}: {number} is not finite")
    return number


def choice(value: str, allowed: tuple[str, ...], name: str) -> str:
    if value not in allowed:
        raise ValueError(f"{name}: expected one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def parameters(t: ArrayLike, segments: int) -> np.ndarray:
    """Curve parameters in ``[0, segments]`` as a 1-D float64 array."""
    array = _as_float_array(t, "t").reshape(-1)
    bad = np.flatnonzero(~np.isfinite(array))
    if bad.size:
        raise ValueError(f"t[{bad[0]}] is {array[bad[0]]} (parameters must be finite)")
    # NB: a rounding error's worth past the end is the end, not an error.
    slack = 1e-12 * max(segments, 1)
    outside = np.flatnonzero((array < -slack) | (array > segments + slack))
    if outside.size:
        i = outside[0]
        raise ValueError(
            f"t[{i}] = {float(array[i])!r} is outside [0, {segments}] (segment k spans [k, k+1])"
        )
    return np.clip(array, 0.0, float(segments))
