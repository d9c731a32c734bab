"""Input validation for the spline kinds: one helper per kind of input.

Every error is a ``ValueError`` whose message names the argument, and the index of the
first offending entry, so a user sees ``points[7]: coordinate 1 is nan`` rather than a
traceback from inside numpy.
"""

from __future__ import annotations

import math
from collections.abc import Callable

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
    return points_with_margin(value, name=name, minimum=minimum, margin=0)


def points_with_margin(
    value: ArrayLike, *, name: str = "points", minimum: int = 2, margin: int = 1
) -> np.ndarray:
    """:func:`points`, copied into rows ``margin .. margin + n`` of a ``(n + 2 margin, dim)``
    array whose other rows are left for the caller (phantom keys before and after).

    Examples
    --------
    >>> points_with_margin([[1, 2], [3, 4]])[1:-1]
    array([[1., 2.],
           [3., 4.]])
    """
    padded = []

    def allocate(n: int, dim: int) -> np.ndarray:
        padded.append(np.empty((n + 2 * margin, dim)))
        return padded[0][margin : margin + n]

    points_into(value, allocate, name=name, minimum=minimum)
    return padded[0]


def points_into(
    value: ArrayLike,
    allocate: Callable[[int, int], np.ndarray],
    *,
    name: str = "points",
    minimum: int = 2,
) -> np.ndarray:
    """:func:`points`, copied into the ``(n, dim)`` array ``allocate(n, dim)`` returns.

    The target may be a strided view (a column block of per-key records, say): the points
    are copied once, straight to where the curve keeps them. Returns the target.

    Examples
    --------
    >>> records = np.zeros((2, 2, 2))
    >>> points_into([[1, 2], [3, 4]], lambda n, dim: records[:n, 0])
    array([[1., 2.],
           [3., 4.]])
    """
    array = point_array(value, name=name, minimum=minimum)
    # NB: always a copy: curves freeze their arrays, and must not freeze the caller's.
    target = allocate(*array.shape)
    copy_rows(target, array)
    return target


def point_array(
    value: ArrayLike, *, name: str = "points", minimum: int = 2, finite: bool = True
) -> np.ndarray:
    """The checks of :func:`points` without the copy: a float64 ``(n, dim)`` array that may
    be the caller's own (read it, never keep or write it).

    ``finite=False`` leaves out the check that every value is finite, for a caller that
    makes it while copying the points (:func:`copy_checked`).

    Examples
    --------
    >>> point_array([[0, 1], [2, 3]]).dtype
    dtype('float64')
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name}: expected numbers in a regular array ({error})") from None
    if array.ndim != 2 or array.shape[1] not in (2, 3):
        raise ValueError(
            f"{name}: expected an array of shape (n, 2) or (n, 3), got shape {array.shape}"
        )
    if len(array) < minimum:
        raise ValueError(f"{name}: this kind needs at least {minimum} points, got {len(array)}")
    if finite:
        check_finite(array, name)
    return array


def check_finite(array: np.ndarray, name: str) -> None:
    """Raise the error of the first value of ``array`` that is not finite, if any."""
    if not _all_finite(array):
        _first_non_finite(array, name)


def _all_finite(array: np.ndarray) -> bool:
    """Whether every value is finite, from the minimum and the maximum.

    NB: min and max see a NaN or an infinity without a boolean temporary per value (and
    on the source: on a strided copy they take seven times as long). The ufuncs' own
    ``reduce`` and ``math.isfinite`` skip the Python wrappers of ``ndarray.min`` and
    ``np.isfinite`` on a scalar: 1.5 µs of a 100-key curve's build.
    """
    return math.isfinite(np.minimum.reduce(array, axis=None)) and math.isfinite(
        np.maximum.reduce(array, axis=None)
    )


#: One float64 row of 1 to 3 coordinates as a single opaque item.
_ROW_ITEMS = {dim: np.dtype((np.void, 8 * dim)) for dim in (1, 2, 3)}


def copy_rows(destination: np.ndarray, source: np.ndarray) -> None:
    """``destination[...] = source`` for ``(n, dim)`` float64 arrays, a row at a time.

    NB: a plain assignment into a strided ``(n, dim)`` view runs an inner loop of ``dim``
    elements per row; viewing each row as one ``dim``-double item makes it one loop over
    the rows, twice as fast. Needs rows with unit column stride on both sides.

    Examples
    --------
    >>> records = np.zeros((2, 2, 2))
    >>> copy_rows(records[:, 1], np.array([[1.0, 2.0], [3.0, 4.0]]))
    >>> records[1]
    array([[0., 0.],
           [3., 4.]])
    """
    item = _ROW_ITEMS.get(source.shape[1])
    if item is None or destination.strides[1] != 8 or not source.flags.c_contiguous:
        destination[...] = source
        return
    destination.view(item)[:, 0] = source.view(item)[:, 0]


#: Rows per block of :func:`copy_checked`: a block of each source and of the records it is
#: copied into stay in L2 between the copy and the check (best of 2¹³..2¹⁵ at 10⁵ keys).
_COPY_BLOCK = 1 << 14


def copy_checked(copies: list[tuple[np.ndarray, np.ndarray, str]]) -> None:
    """:func:`copy_rows` of every ``(target, source, name)``, each source checked finite.

    The sources are ``(n, dim)`` float64 arrays of one length, already checked but for
    finiteness; the targets views of per-key records, say. On a value that is not finite
    the error names the first source (in the order given) that has one, and its first such
    value, as the sources' own checks would.

    NB: block by block, every source in turn: the records' cache lines are written while
    they are in cache, not once per source, and each block is checked while it is (a
    Hermite spline's points and tangents at 10⁵ keys: 0.62 against 0.93 ms).

    Examples
    --------
    >>> records = np.zeros((2, 2, 2))
    >>> copy_checked([(records[:, 1], np.array([[1.0, 2.0], [3.0, np.nan]]), "tangents")])
    Traceback (most recent call last):
    ...
    ValueError: tangents[1]: coordinate 1 is nan (every value must be finite)
    """
    if len(copies[0][1]) <= _COPY_BLOCK:  # NB: no blocks: on a 100-key curve calls count
        for target, source, name in copies:
            if not _all_finite(source):
                _first_non_finite(source, name)
            copy_rows(target, source)
        return
    finite = True
    for start in range(0, len(copies[0][1]), _COPY_BLOCK):
        rows = slice(start, start + _COPY_BLOCK)
        for target, source, _ in copies:
            block = source[rows]
            copy_rows(target[rows], block)
            finite = finite and _all_finite(block)
    if not finite:
        for _, source, name in copies:
            check_finite(source, name)


def vector_array(value: ArrayLike, shape: tuple[int, ...], name: str) -> np.ndarray:
    """Per-key vectors (tangents) as a float64 array of exactly ``shape``, not yet checked
    finite (:func:`copy_checked` does that): the caller's own when it already is one.

    Examples
    --------
    >>> vector_array([[0, 1]], (2, 2), "tangents")
    Traceback (most recent call last):
    ...
    ValueError: tangents: expected shape (2, 2), got (1, 2)
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name}: expected numbers in a regular array ({error})") from None
    if array.shape != shape:
        raise ValueError(f"{name}: expected shape {shape}, got {array.shape}")
    return array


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


def derivative_order(nu: int) -> int:
    """A derivative order 0..3.

    Examples
    --------
    >>> derivative_order(4)
    Traceback (most recent call last):
    ...
    ValueError: nu: derivative order must be 0, 1, 2 or 3, got 4
    """
    if nu not in (0, 1, 2, 3):
        raise ValueError(f"nu: derivative order must be 0, 1, 2 or 3, got {nu!r}")
    return int(nu)


def positive_integer(value: int, name: str) -> int:
    """An integer ≥ 1 (floats pass through ``int()``, as they always have).

    Examples
    --------
    >>> positive_integer(16.0, "per_segment")
    16
    """
    try:
        number = int(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a positive integer, got {value!r}") from None
    if number < 1:
        raise ValueError(f"{name}: expected a positive integer, got {number}")
    return number


def output(out: np.ndarray | None, shape: tuple[int, ...], name: str = "out") -> np.ndarray:
    """A writeable float64 array of exactly ``shape`` for results (any strides), or a new one.

    Examples
    --------
    >>> output(None, (2, 3)).shape
    (2, 3)
    >>> output(np.zeros((2, 2), dtype=np.float32), (2, 3))
    Traceback (most recent call last):
    ...
    ValueError: out: expected dtype float64, got float32
    """
    if out is None:
        return np.empty(shape)
    if not isinstance(out, np.ndarray):
        raise ValueError(f"{name}: expected a numpy array, got {type(out).__name__}")
    if out.dtype != np.float64:
        raise ValueError(f"{name}: expected dtype float64, got {out.dtype}")
    if out.shape != shape:
        raise ValueError(f"{name}: expected shape {shape}, got {out.shape}")
    if not out.flags.writeable:
        raise ValueError(f"{name}: the array is read-only")
    return out


def _parameter_error(array: np.ndarray, segments: int) -> np.ndarray:
    """The first bad parameter's error, or the parameters clipped when only rounding is off."""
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


def parameter(t: float, segments: int) -> float:
    """One curve parameter in ``[0, segments]`` (a rounding error past an end is the end).

    Examples
    --------
    >>> parameter(3 + 1e-13, 3)
    3.0
    """
    try:
        value = float(t)
    except (TypeError, ValueError):
        raise ValueError(f"t: expected a number, got {t!r}") from None
    if 0.0 <= value <= segments:
        return value
    return float(_parameter_error(np.array([value]), segments)[0])


def parameter_array(t: ArrayLike, segments: int) -> np.ndarray:
    """Curve parameters in ``[0, segments]`` as a 1-D float64 array, without a copy when
    they already are one (the caller must not write to it: it may be the caller's own).

    One pass for the minimum and one for the maximum check everything (NaN fails both
    comparisons); only parameters off by a rounding error are copied, clipped.

    Examples
    --------
    >>> parameter_array([0.0, 2.0, 1.5], 2)
    array([0. , 2. , 1.5])
    """
    try:
        array = np.asarray(t, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ValueError(f"t: expected numbers in a regular array ({error})") from None
    if array.ndim != 1:
        array = array.reshape(-1)
    # NB: the ufuncs' reduce, not ndarray.min/max: no Python wrapper (fixed cost counts).
    if array.size and not (
        np.minimum.reduce(array) >= 0.0 and np.maximum.reduce(array) <= segments
    ):
        array = _parameter_error(array, segments)
    return array


def parameters(t: ArrayLike, segments: int) -> np.ndarray:
    """Curve parameters in ``[0, segments]`` as a 1-D float64 array."""
    array = _as_float_array(t, "t").reshape(-1)
    return _parameter_error(array, segments)
