"""Timing of a path: key times, easing, constant speed, and the timed Hermite form.

A curve's parameter ``t ∈ [0, segments]`` says *where*; an animation also needs *when*.
The joints of a curve (where its segments meet, ends included: ``segments + 1`` of them,
the last of a closed curve being the first again) get times ``τ_0 < τ_1 < … < τ_S``;
segment k runs from ``τ_k`` to ``τ_{k+1}``, ``Δ_k = τ_{k+1} − τ_k`` long.

**Tangents adjusted to the intervals** (Kochanek & Bartels 1984): a segment's
Hermite form has tangents ``D`` per unit of its own parameter; run in ``Δ_k`` seconds its
velocity is ``D / Δ_k``, so unequal intervals would make the speed jump at every key. As
KB do, the tangent leaving key k (segment k) is scaled by ``2Δ_k / (Δ_{k−1} + Δ_k)`` and
the one arriving at key k (segment k − 1) by ``2Δ_{k−1} / (Δ_{k−1} + Δ_k)``; both
velocities are then ``2D / (Δ_{k−1} + Δ_k)``: continuous wherever the curve was C¹. For
Catmull-Rom (``D = (P_{k+1} − P_{k−1}) / 2``) this is the velocity
``(P_{k+1} − P_{k−1}) / (τ_{k+1} − τ_{k−1})``. The open ends are not scaled. Every kind
goes through its segments' exact Hermite form (joint positions and the derivatives
``curve.key_tangents()``), so this holds for Bezier, B-spline and natural paths too.
:func:`timed_keys` gives the result per key in time units — (in-tangent, value,
out-tangent), which is glTF 2.0's ``CUBICSPLINE`` sampler exactly — and
:func:`timed_curve` the same path as a :class:`splines.HermiteSpline` in ``t``.

**Easing** maps time to progress within an interval by constant acceleration (Parent,
*Computer Animation*, 3rd ed., §3.2): the speed ramps up linearly over the first
fraction ``a`` of the interval, stays constant, and ramps down over the last ``b``;
:func:`ease` is that map. Per key, ``ease_from[k]`` is the ``a`` of the segment leaving key
k and ``ease_to[k]`` the ``b`` of the segment arriving at it (3ds Max's TCB "ease from" and
"ease to"); a named easing (:data:`EASINGS`) applies the same map to the whole pass.

**Constant speed**: without times, ``speed="constant"`` moves by arc length (the curve
itself, inverted by :func:`splines.analysis.parameters_at_lengths`).

:class:`Motion` puts these together: time in seconds → parameter, position, velocity.

Examples
--------
>>> import splines as sp
>>> path = sp.CatmullRomSpline([[0, 0], [1, 0], [3, 0], [4, 0]])
>>> motion = Motion(path, times=[0, 1, 3, 4])
>>> motion.velocity(1.0)[0].tolist()          # (P2 − P0) / (τ2 − τ0) = 3 / 3
[1.0, 0.0]
>>> keys = motion.keys
>>> keys.times.tolist(), keys.out_tangents[1].tolist()
([0.0, 1.0, 3.0, 4.0], [1.0, 0.0])

References
----------
Kochanek, D. H. U., Bartels, R. H. (1984). Interpolating splines with local tension,
continuity, and bias control. SIGGRAPH '84, 33-41.
Parent, R. (2012). Computer Animation: Algorithms and Techniques, 3rd ed., §3.2.
The Khronos Group. glTF 2.0 specification, Appendix C: Interpolation (cubic spline).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from . import analysis

__all__ = ["EASINGS", "SPEEDS", "HermiteKeys", "Motion", "check_times", "ease", "easing",
           "joint_count", "timed_curve", "timed_keys"]

#: Named easings of a whole pass: (a, b) of :func:`ease` — the fractions of the pass spent
#: speeding up and slowing down.
EASINGS: dict[str, tuple[float, float]] = {
    "linear": (0.0, 0.0),
    "ease-in": (1.0, 0.0),       # starts at rest: u²
    "ease-out": (0.0, 1.0),      # ends at rest: 1 − (1 − u)²
    "ease-in-out": (0.5, 0.5),   # both: 2u², then 1 − 2(1 − u)²
}
#: How a path without times is run: keys evenly spaced in time, or constant speed.
SPEEDS = ("keys", "constant")


def joint_count(curve) -> int:
    """How many times a path takes: one per segment joint, ends included (``segments + 1``;
    a closed curve's last joint is its first again, one period later).

    Examples
    --------
    >>> import splines as sp
    >>> joint_count(sp.CatmullRomSpline([[0, 0], [1, 1], [2, 0]])), joint_count(
    ...     sp.BezierSpline([[0, 0], [1, 1], [2, 1], [3, 0]]))
    (3, 2)
    """
    return int(curve.segments) + 1


def check_times(times: ArrayLike, count: int, name: str = "times") -> np.ndarray:
    """``times`` as a float64 array of ``count`` strictly increasing finite seconds.

    Raises
    ------
    ValueError
        Naming the first bad entry: ``times[2]: expected more than times[1] = 1.5, got 1.0``.

    Examples
    --------
    >>> check_times([0, 1, 1], 3)
    Traceback (most recent call last):
    ...
    ValueError: times[2]: expected more than times[1] = 1.0, got 1.0
    """
    try:
        array = np.asarray(times, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a list of numbers (seconds)") from None
    if array.ndim != 1 or len(array) != count:
        raise ValueError(f"{name}: expected {count} times (one per key of the path: its "
                         f"segments + 1), got {array.size if array.ndim else 'a number'}")
    bad = ~np.isfinite(array)
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(f"{name}[{k}]: expected a finite number, got {float(array[k])}")
    steps = np.diff(array)
    if (steps <= 0).any():
        k = int(np.argmax(steps <= 0)) + 1
        raise ValueError(f"{name}[{k}]: expected more than {name}[{k - 1}] = "
                         f"{float(array[k - 1])!r}, got {float(array[k])!r}")
    return array


def ease(u: ArrayLike, a: ArrayLike = 0.0, b: ArrayLike = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Progress ``w(u)`` and its derivative ``w'(u)`` of constant-acceleration easing.

    The speed ``w'`` rises linearly from 0 over ``[0, a]``, is ``v = 2 / (2 − a − b)`` over
    ``[a, 1 − b]`` and falls linearly to 0 over ``[1 − b, 1]`` (Parent §3.2); ``w(0) = 0``,
    ``w(1) = 1``. ``a = b = 0`` is the identity. Where ``a + b > 1`` both are scaled down
    to sum to 1.

    Parameters
    ----------
    u : array_like
        Time through the interval, in [0, 1].
    a, b : array_like
        Fractions of the interval spent speeding up and slowing down, each in [0, 1];
        broadcast with ``u``.

    Examples
    --------
    >>> ease([0.0, 0.25, 0.5, 1.0], 0.5, 0.5)[0].tolist()
    [0.0, 0.125, 0.5, 1.0]
    >>> ease(0.5, 1.0, 0.0)[1].tolist()
    1.0
    """
    u, a, b = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (u, a, b)))
    total = a + b
    shrink = np.where(total > 1.0, 1.0 / np.where(total > 1.0, total, 1.0), 1.0)
    a, b = a * shrink, b * shrink
    v = 2.0 / (2.0 - a - b)
    with np.errstate(divide="ignore", invalid="ignore"):
        rising = u < a
        falling = u > 1.0 - b
        w = np.where(rising, v * u * u / np.where(rising, 2 * a, 1.0),
                     np.where(falling, 1.0 - v * (1.0 - u) ** 2 / np.where(falling, 2 * b, 1.0),
                              v * (u - a / 2.0)))
        dw = np.where(rising, v * u / np.where(rising, a, 1.0),
                      np.where(falling, v * (1.0 - u) / np.where(falling, b, 1.0), v))
    return w, dw


def easing(name: str) -> tuple[float, float]:
    """The ``(a, b)`` of :func:`ease` for a named easing (:data:`EASINGS`).

    Examples
    --------
    >>> easing("ease-in-out")
    (0.5, 0.5)
    """
    if name not in EASINGS:
        raise ValueError(f"easing: expected one of {', '.join(EASINGS)}, got {name!r}")
    return EASINGS[name]


@dataclass(frozen=True)
class HermiteKeys:
    """A path in time as per-key (in-tangent, value, out-tangent): glTF's ``CUBICSPLINE``.

    Between keys k and k+1, with ``Δ = times[k+1] − times[k]`` and ``s = (τ − times[k]) / Δ``,

        p(τ) = (2s³ − 3s² + 1) v_k + Δ (s³ − 2s² + s) b_k + (−2s³ + 3s²) v_{k+1}
               + Δ (s³ − s²) a_{k+1}

    with ``a`` = ``in_tangents`` and ``b`` = ``out_tangents`` in scene units per second.

    Attributes
    ----------
    times : (J,) seconds, strictly increasing
    values, in_tangents, out_tangents : (J, dim)

    Examples
    --------
    >>> keys = HermiteKeys(np.array([0.0, 2.0]), np.array([[0.0], [2.0]]),
    ...                    np.ones((2, 1)), np.ones((2, 1)))
    >>> keys.evaluate([0.5, 1.0]).ravel().tolist(), keys.evaluate(1.0, nu=1).ravel().tolist()
    ([0.5, 1.0], [1.0])
    """

    times: np.ndarray
    values: np.ndarray
    in_tangents: np.ndarray
    out_tangents: np.ndarray

    def evaluate(self, time: ArrayLike, nu: int = 0) -> np.ndarray:
        """Position (``nu=0``) or velocity (``nu=1``) at ``time`` (clamped to the keys'
        span), ``(n, dim)``."""
        tau = np.clip(np.atleast_1d(np.asarray(time, dtype=np.float64)), self.times[0],
                      self.times[-1])
        k = np.clip(np.searchsorted(self.times, tau, side="right") - 1, 0, len(self.times) - 2)
        delta = np.diff(self.times)[k][:, None]
        s = ((tau - self.times[k]) / delta[:, 0])[:, None]
        p0, p1 = self.values[k], self.values[k + 1]
        m0, m1 = self.out_tangents[k] * delta, self.in_tangents[k + 1] * delta
        if nu == 0:
            return ((2 * s**3 - 3 * s**2 + 1) * p0 + (s**3 - 2 * s**2 + s) * m0
                    + (-2 * s**3 + 3 * s**2) * p1 + (s**3 - s**2) * m1)
        if nu == 1:
            return ((6 * s**2 - 6 * s) * p0 + (3 * s**2 - 4 * s + 1) * m0
                    + (-6 * s**2 + 6 * s) * p1 + (3 * s**2 - 2 * s) * m1) / delta
        raise ValueError(f"nu: expected 0 or 1, got {nu!r}")


def _adjusted_tangents(curve, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint positions and KB-adjusted tangents per unit ``t``: (values, m_in, m_out),
    each ``(segments + 1, dim)``; ``m_out[k]`` starts segment k, ``m_in[k]`` ends k − 1."""
    segments = curve.segments
    joints = np.arange(segments + 1, dtype=np.float64)
    values = curve.evaluate(joints)
    incoming, outgoing = curve.key_tangents()
    if curve.closed:   # joint S is joint 0 one period later
        incoming = np.vstack([incoming, incoming[:1]])
        outgoing = np.vstack([outgoing, outgoing[:1]])
        values[-1] = values[0]
    delta = np.diff(times)
    before = np.concatenate([[delta[-1] if curve.closed else np.nan], delta])  # Δ_{k−1}
    after = np.concatenate([delta, [delta[0] if curve.closed else np.nan]])    # Δ_k
    total = before + after
    scale_out = np.where(np.isfinite(total), 2.0 * after / total, 1.0)
    scale_in = np.where(np.isfinite(total), 2.0 * before / total, 1.0)
    return values, incoming * scale_in[:, None], outgoing * scale_out[:, None]


def timed_keys(curve, times: ArrayLike) -> HermiteKeys:
    """The path of ``curve`` run at ``times``, per key in time units (glTF ``CUBICSPLINE``).

    Parameters
    ----------
    curve : splines.Curve
    times : (segments + 1,) array_like
        Seconds at each joint (:func:`joint_count`), strictly increasing.

    Returns
    -------
    HermiteKeys
        ``values`` are the joints; tangents are velocities (scene units per second), the
        curve's Hermite tangents scaled as Kochanek & Bartels (1984) prescribe. At an open
        end the missing side repeats the other.

    Examples
    --------
    >>> import splines as sp
    >>> c = sp.CatmullRomSpline([[0, 0], [1, 0], [3, 0], [4, 0]])
    >>> timed_keys(c, [0, 1, 3, 4]).in_tangents[2].tolist()    # (P3 − P1) / (τ3 − τ1)
    [1.0, 0.0]
    """
    times = check_times(times, joint_count(curve))
    values, m_in, m_out = _adjusted_tangents(curve, times)
    delta = np.diff(times)
    in_tangents = np.empty_like(m_in)
    out_tangents = np.empty_like(m_out)
    in_tangents[1:] = m_in[1:] / delta[:, None]
    out_tangents[:-1] = m_out[:-1] / delta[:, None]
    in_tangents[0], out_tangents[-1] = (
        (in_tangents[-1], out_tangents[0]) if curve.closed
        else (out_tangents[0], in_tangents[-1]))
    return HermiteKeys(times, values, in_tangents, out_tangents)


def timed_curve(curve, times: ArrayLike):
    """The same path as :func:`timed_keys`, as a :class:`splines.HermiteSpline` in ``t``:
    segment k of it is the path from ``times[k]`` to ``times[k+1]``, at ``t = k + s``.

    Examples
    --------
    >>> import splines as sp
    >>> c = sp.BezierSpline([[0, 0], [1, 1], [2, 1], [3, 0]])
    >>> bool(np.allclose(timed_curve(c, [0, 5]).sample(8), c.sample(8)))   # one segment
    True
    """
    from .kinds import HermiteSpline

    times = check_times(times, joint_count(curve))
    values, m_in, m_out = _adjusted_tangents(curve, times)
    if curve.closed:
        return HermiteSpline(values[:-1], tangents_in=np.vstack([m_in[-1:], m_in[1:-1]]),
                             tangents_out=m_out[:-1], closed=True)
    return HermiteSpline(values, tangents_in=m_in, tangents_out=m_out)


def _per_joint(value: ArrayLike, count: int, name: str) -> np.ndarray:
    array = np.asarray(value, dtype=np.float64)
    if array.ndim == 0:
        array = np.full(count, float(array))
    if array.shape != (count,):
        raise ValueError(f"{name}: expected a number or {count} numbers (one per key of the "
                         f"path), got {array.size}")
    bad = ~np.isfinite(array) | (array < 0.0) | (array > 1.0)
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(f"{name}[{k}]: expected a number in [0, 1], got {float(array[k])!r}")
    return array


class Motion:
    """A path run in time: seconds → parameter, position, velocity.

    Parameters
    ----------
    curve : splines.Curve
        The path.
    times : (segments + 1,) array_like, optional
        Seconds at each joint (:func:`joint_count`), strictly increasing. Without them the
        joints are evenly spaced over ``[0, duration]``, or ``speed="constant"``.
    duration : float
        Seconds of one pass when there are no ``times``.
    speed : {"keys", "constant"}
        Without ``times``: evenly spaced keys (the curve's own parameter) or constant speed
        (by arc length). ``"constant"`` with ``times`` is refused.
    ease_from, ease_to : float or (segments + 1,) array_like
        Per key, the fraction in [0, 1] of the interval leaving (``ease_from``) or arriving
        at (``ease_to``) the key spent speeding up or slowing down (:func:`ease`).
    easing : str
        A named easing of the whole pass (:data:`EASINGS`), applied first.
    previous : Motion, optional
        The motion of this curve before an edit: with constant speed only the segments
        the edit changed are measured again (:func:`analysis.length_table
        <splines.analysis.length_table>`), and only their boxes are made again for
        :attr:`geometry_scale` (:func:`analysis.segment_boxes
        <splines.analysis.segment_boxes>`).

    Attributes
    ----------
    path : splines.Curve
        The curve the object follows, in its parameter ``t`` (with unequal ``times`` the
        KB-adjusted :func:`timed_curve`, otherwise ``curve`` itself).
    start, end, duration : float
        Seconds.
    keys : HermiteKeys or None
        The exact per-key form in time units; None when an easing or constant speed makes
        the time → parameter map other than piecewise linear.

    Examples
    --------
    >>> import splines as sp
    >>> line = sp.HermiteSpline([[0, 0], [3, 0]], [[1, 0], [5, 0]])
    >>> m = Motion(line, duration=2.0, speed="constant")
    >>> m.position([0.0, 1.0, 2.0])[:, 0].round(12).tolist(), m.speed(0.3).round(12).tolist()
    ([0.0, 1.5, 3.0], [1.5])
    """

    def __init__(self, curve, times: ArrayLike | None = None, *, duration: float = 4.0,
                 speed: str = "keys", ease_from: ArrayLike = 0.0, ease_to: ArrayLike = 0.0,
                 easing: str = "linear", previous: Motion | None = None) -> None:
        if speed not in SPEEDS:
            raise ValueError(f"speed: expected one of {', '.join(SPEEDS)}, got {speed!r}")
        if speed == "constant" and times is not None:
            raise ValueError('speed: "constant" is for a path without times (the times '
                             "already say how fast it goes)")
        self.curve = curve
        self.speed_mode = speed
        count = joint_count(curve)
        if times is None:
            if not (np.isfinite(duration) and duration > 0):
                raise ValueError(f"duration: expected a positive number, got {duration!r}")
            self.times = np.linspace(0.0, float(duration), count)
        else:
            self.times = check_times(times, count)
        self.start, self.end = float(self.times[0]), float(self.times[-1])
        self.duration = self.end - self.start
        self.ease_from = _per_joint(ease_from, count, "ease_from")
        self.ease_to = _per_joint(ease_to, count, "ease_to")
        self.easing = easing
        if not isinstance(easing, str) or easing not in EASINGS:
            raise ValueError(f"easing: expected one of {', '.join(EASINGS)}, got {easing!r}")
        self._global_ease = EASINGS[easing]
        uniform = times is None or np.allclose(np.diff(self.times), self.duration / (count - 1),
                                               rtol=1e-12, atol=0.0)
        self.path = curve if uniform else timed_curve(curve, self.times)
        plain = (self._global_ease == (0.0, 0.0) and not self.ease_from.any()
                 and not self.ease_to.any() and speed == "keys")
        self.keys = timed_keys(curve, self.times) if plain else None
        self._coefficients = self.path.coefficients()
        # NB: the path's size (the frames' tolerance) is kept per segment across edits, too;
        # made when first asked for (geometry_scale).
        self._boxes: analysis.SegmentBoxes | None = None
        self._boxes_before = getattr(previous, "_boxes", None)
        self._lengths = None
        if speed == "constant":
            table = getattr(previous, "_lengths", None)
            self._lengths = analysis.length_table(self._coefficients, previous=table)
            self.length = float(np.bincount(self._lengths.segment, weights=self._lengths.length,
                                            minlength=len(self._coefficients)).sum())

    @property
    def geometry_scale(self) -> float:
        """The size of :attr:`path` (:class:`splines.analysis.SegmentBoxes` ``.scale``), for
        its frames (``orientation(motion.path, t, size=motion.geometry_scale)``); after an
        edit (``previous``) only the changed segments' boxes are made again."""
        if self._boxes is None:
            self._boxes = analysis.segment_boxes(self._coefficients, previous=self._boxes_before)
            self._boxes_before = None
        return self._boxes.scale

    # -- time → parameter ---------------------------------------------------------------

    def _seconds(self, time: ArrayLike) -> np.ndarray:
        tau = np.atleast_1d(np.asarray(time, dtype=np.float64)).reshape(-1)
        if not np.isfinite(tau).all():
            k = int(np.argmax(~np.isfinite(tau)))
            raise ValueError(f"time[{k}]: expected a finite number of seconds, got {tau[k]}")
        return np.clip(tau, self.start, self.end)

    def parameter(self, time: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """``(t, dt/dτ)`` on :attr:`path` at seconds ``time`` (clamped to the pass), each
        ``(n,)``; with constant speed ``dt/dτ`` is where the speed is not zero."""
        tau = self._seconds(time)
        fraction, rate = ease((tau - self.start) / self.duration, *self._global_ease)
        if self.speed_mode == "constant":
            t = analysis.parameters_at_lengths(self._coefficients, fraction * self.length,
                                               table=self._lengths)
            speed = np.linalg.norm(self.path.evaluate(t, nu=1).reshape(len(t), -1), axis=1)
            ds = self.length * rate / self.duration
            return t, np.divide(ds, speed, out=np.zeros_like(ds), where=speed > 0)
        warped = self.start + fraction * self.duration
        k = np.clip(np.searchsorted(self.times, warped, side="right") - 1, 0,
                    len(self.times) - 2)
        delta = np.diff(self.times)[k]
        u = np.clip((warped - self.times[k]) / delta, 0.0, 1.0)
        w, dw = ease(u, self.ease_from[k], self.ease_to[k + 1])
        return k + w, dw / delta * rate

    # -- what is where, when --------------------------------------------------------------

    def position(self, time: ArrayLike) -> np.ndarray:
        """Where the object is at seconds ``time``, ``(n, dim)``."""
        t, _ = self.parameter(time)
        return self.path.evaluate(t).reshape(len(t), -1)

    def velocity(self, time: ArrayLike) -> np.ndarray:
        """Velocity at seconds ``time``, scene units per second, ``(n, dim)``."""
        if self.speed_mode == "constant":
            tau = self._seconds(time)
            t, _ = self.parameter(tau)
            _, rate = ease((tau - self.start) / self.duration, *self._global_ease)
            tangent = self.path.evaluate(t, nu=1).reshape(len(t), -1)
            norm = np.linalg.norm(tangent, axis=1, keepdims=True)
            unit = np.divide(tangent, norm, out=np.zeros_like(tangent), where=norm > 0)
            return unit * (self.length * rate / self.duration)[:, None]
        t, rate = self.parameter(time)
        return self.path.evaluate(t, nu=1).reshape(len(t), -1) * rate[:, None]

    def speed(self, time: ArrayLike) -> np.ndarray:
        """``|velocity|`` at seconds ``time``, ``(n,)``."""
        return np.linalg.norm(self.velocity(time), axis=1)

    def lateral_acceleration(self, time: ArrayLike) -> np.ndarray:
        """The acceleration across the direction of travel, ``κ v²`` towards the centre of
        the turn, ``(n, dim)`` (the along-track part, from changes of speed, is left out)."""
        t, _ = self.parameter(time)
        first = self.path.evaluate(t, nu=1).reshape(len(t), -1)
        second = self.path.evaluate(t, nu=2).reshape(len(t), -1)
        squared = np.einsum("ij,ij->i", first, first)
        along = np.divide(np.einsum("ij,ij->i", second, first), squared,
                          out=np.zeros_like(squared), where=squared > 0)
        curvature = np.divide(second - along[:, None] * first, squared[:, None],
                              out=np.zeros_like(first), where=squared[:, None] > 0)
        return curvature * (self.speed(time) ** 2)[:, None]

    def frame_times(self, count: int) -> np.ndarray:
        """``count`` seconds evenly over the pass: ends included for an open path; for a
        closed one the pass's end (its start again) left out, so the frames loop."""
        if isinstance(count, bool) or int(count) != count or count < 2:
            raise ValueError(f"frames: expected an integer ≥ 2, got {count!r}")
        if self.curve.closed:
            return np.linspace(self.start, self.end, int(count) + 1)[:-1]
        return np.linspace(self.start, self.end, int(count))
