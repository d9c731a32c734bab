"""Timing of paths (splines.timing): key times with Kochanek-Bartels tangent adjustment,
easing, constant speed, and the per-key Hermite form in time units.

References: DESIGN.md's Catmull-Rom velocity ``(P[k+1] − P[k−1]) / (t[k+1] − t[k−1])``,
KB's tangent formula written out here, the PyPI ``splines`` package's CubicHermite on a
time grid (an independent Hermite evaluator), scipy quadrature and root finding for arc
length, and central differences of positions for velocities.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, optimize

import splines as sp
from splines import analysis
from splines.timing import EASINGS, Motion, check_times, ease, timed_curve, timed_keys

RNG = np.random.default_rng(21)
KEYS_3D = np.array([[0, 0, 0], [2, 1, 0], [3, 3, 1], [1, 4, 2], [-1, 3, 1], [0, 1, -1.0]])
UNEVEN = np.array([0.0, 0.4, 1.9, 2.2, 3.5, 6.0])


def central_difference(motion: Motion, tau: np.ndarray, h: float = 1e-6) -> np.ndarray:
    return (motion.position(tau + h) - motion.position(tau - h)) / (2 * h)


def test_catmull_rom_velocity_at_keys_is_the_design_formula():
    curve = sp.CatmullRomSpline(KEYS_3D)
    keys = timed_keys(curve, UNEVEN)
    expected = (KEYS_3D[2:] - KEYS_3D[:-2]) / (UNEVEN[2:] - UNEVEN[:-2])[:, None]
    np.testing.assert_allclose(keys.out_tangents[1:-1], expected, rtol=1e-12)
    np.testing.assert_allclose(keys.in_tangents[1:-1], expected, rtol=1e-12)
    np.testing.assert_allclose(keys.values, KEYS_3D, atol=1e-12)
    # The motion passes each key at its time with that velocity (from both sides).
    motion = Motion(curve, UNEVEN)
    np.testing.assert_allclose(motion.position(UNEVEN), KEYS_3D, atol=1e-12)
    for side in (-1e-7, 1e-7):
        np.testing.assert_allclose(central_difference(motion, UNEVEN[1:-1] + side, 1e-8),
                                   expected, rtol=1e-5, atol=1e-4)


def test_kochanek_bartels_tangents_scaled_by_the_neighbouring_intervals():
    tension, bias, continuity = 0.3, -0.4, 0.5
    curve = sp.KochanekBartelsSpline(KEYS_3D, tension=tension, bias=bias, continuity=continuity)
    keys = timed_keys(curve, UNEVEN)
    p = KEYS_3D
    t, b, c = tension, bias, continuity
    before, after = p[1:-1] - p[:-2], p[2:] - p[1:-1]
    # KB 1984 (DESIGN.md's convention): outgoing and incoming tangents per unit parameter.
    d_out = (1 - t) * (1 + b) * (1 + c) / 2 * before + (1 - t) * (1 - b) * (1 - c) / 2 * after
    d_in = (1 - t) * (1 + b) * (1 - c) / 2 * before + (1 - t) * (1 - b) * (1 + c) / 2 * after
    delta = np.diff(UNEVEN)
    # Scaled by 2Δ_k / (Δ_{k−1} + Δ_k) (leaving) and 2Δ_{k−1} / (Δ_{k−1} + Δ_k) (arriving),
    # then divided by their own interval: both become 2D / (Δ_{k−1} + Δ_k) per second.
    span = (delta[:-1] + delta[1:])[:, None]
    np.testing.assert_allclose(keys.out_tangents[1:-1], 2 * d_out / span, rtol=1e-12)
    np.testing.assert_allclose(keys.in_tangents[1:-1], 2 * d_in / span, rtol=1e-12)


def test_even_times_are_the_curve_itself():
    curve = sp.NaturalCubicSpline(KEYS_3D)
    motion = Motion(curve, duration=5.0)
    tau = np.sort(RNG.uniform(0, 5, 50))
    np.testing.assert_allclose(motion.position(tau), curve.evaluate(tau / 5 * curve.segments),
                               atol=1e-12)
    np.testing.assert_allclose(motion.keys.evaluate(tau), motion.position(tau), atol=1e-12)


@pytest.mark.parametrize("make", [
    lambda: sp.CatmullRomSpline(KEYS_3D),
    lambda: sp.KochanekBartelsSpline(KEYS_3D, tension=0.2, bias=0.3),
    lambda: sp.NaturalCubicSpline(KEYS_3D),
    lambda: sp.CatmullRomSpline(KEYS_3D, alpha=0.5),
    lambda: sp.BSpline(KEYS_3D[:5], closed=True),
    lambda: sp.BezierSpline(KEYS_3D[:4]),
], ids=["catmull-rom", "kochanek-bartels", "natural", "centripetal", "closed-b-spline",
        "bezier"])
def test_timed_motion_matches_an_independent_hermite_evaluator(make, reference_splines):
    curve = make()
    times = np.cumsum(np.concatenate([[0.5], RNG.uniform(0.3, 2.0, curve.segments)]))
    motion = Motion(curve, times)
    keys = motion.keys
    tau = np.sort(RNG.uniform(times[0], times[-1], 40))
    tangents = np.stack([keys.out_tangents[:-1], keys.in_tangents[1:]], axis=1).reshape(-1, 3)
    theirs = reference_splines(
        "result = splines.CubicHermite(values, tangents, grid=times).evaluate(tau)",
        values=keys.values, tangents=tangents, times=times, tau=tau)
    np.testing.assert_allclose(motion.position(tau), theirs, atol=1e-9)
    np.testing.assert_allclose(keys.evaluate(tau), theirs, atol=1e-9)
    # The parameter-space form of the same path: timed_curve at t = k + s.
    k = np.clip(np.searchsorted(times, tau, side="right") - 1, 0, curve.segments - 1)
    t = k + (tau - times[k]) / np.diff(times)[k]
    np.testing.assert_allclose(timed_curve(curve, times).evaluate(t), theirs, atol=1e-9)
    # Velocity: the chain rule against differences of positions.
    inner = tau[(tau > times[0] + 1e-3) & (tau < times[-1] - 1e-3)]
    np.testing.assert_allclose(motion.velocity(inner), central_difference(motion, inner),
                               rtol=1e-5, atol=1e-5)


def test_closed_path_loops_smoothly_in_time():
    curve = sp.CatmullRomSpline(KEYS_3D[:5], closed=True)
    times = [0.0, 1.0, 1.5, 3.0, 3.2, 5.0]          # five segments: six times, back at key 0
    motion = Motion(curve, times)
    np.testing.assert_allclose(motion.position([0.0, 5.0]), KEYS_3D[[0, 0]], atol=1e-12)
    np.testing.assert_allclose(motion.velocity(5.0), motion.velocity(0.0), rtol=1e-12)
    # Joint 0 is scaled with the wrap interval (5 − 3.2) before it, as every other key.
    expected = (KEYS_3D[1] - KEYS_3D[4]) / (1.0 + 1.8)
    np.testing.assert_allclose(motion.velocity(0.0)[0], expected, rtol=1e-12)


def test_constant_speed_moves_equal_arc_lengths_in_equal_times():
    curve = sp.BezierSpline([[0, 0], [0, 90], [100, 90], [100, 0]])   # speed varies a lot
    motion = Motion(curve, duration=3.0, speed="constant")

    def speed(u):
        return float(np.linalg.norm(curve.evaluate(u, nu=1)))

    total = integrate.quad(speed, 0, 1, epsabs=1e-12)[0]
    tau = np.linspace(0, 3, 7)
    for when, point in zip(tau, motion.position(tau), strict=True):
        target = total * when / 3
        u = optimize.brentq(lambda u, target=target: integrate.quad(speed, 0, u,
                                                                    epsabs=1e-12)[0] - target,
                            0, 1, xtol=1e-14)
        np.testing.assert_allclose(point, curve.evaluate(u), atol=1e-6)
    np.testing.assert_allclose(motion.speed(np.linspace(0, 3, 11)), total / 3, rtol=1e-9)


def test_lengths_and_parameters_invert_each_other():
    curve = sp.CatmullRomSpline(KEYS_3D)
    coefficients = curve.coefficients()
    t = np.sort(RNG.uniform(0, curve.segments, 30))
    lengths = analysis.lengths_at_parameters(coefficients, t)

    def speed(u):
        return float(np.linalg.norm(curve.evaluate(u, nu=1)))

    expected = [integrate.quad(speed, 0, value, limit=200, epsabs=1e-12)[0] for value in t[:5]]
    np.testing.assert_allclose(lengths[:5], expected, rtol=1e-9)
    np.testing.assert_allclose(analysis.parameters_at_lengths(coefficients, lengths), t,
                               atol=1e-9)


def test_ease_is_constant_acceleration():
    u = np.linspace(0, 1, 101)
    for name, (a, b) in EASINGS.items():
        w, dw = ease(u, a, b)
        assert w[0] == 0 and w[-1] == 1 and np.all(np.diff(w) >= 0), name
        np.testing.assert_allclose(np.gradient(w, u)[1:-1], dw[1:-1], atol=0.03)
    np.testing.assert_allclose(ease(u, 1.0, 0.0)[0], u**2, atol=1e-15)
    np.testing.assert_allclose(ease(u, 0.0, 1.0)[0], 1 - (1 - u) ** 2, atol=1e-15)
    # A third accelerating, a third coasting, a third braking: top speed 2 / (2 − 2/3) = 1.5.
    w, dw = ease(np.array([0.5]), 1 / 3, 1 / 3)
    np.testing.assert_allclose((w, dw), ([0.5], [1.5]), rtol=1e-12)
    # a + b > 1 is scaled to a + b = 1.
    np.testing.assert_allclose(ease(u, 1.0, 1.0)[0], ease(u, 0.5, 0.5)[0])


def test_per_key_ease_stops_at_the_key_and_named_easing_eases_the_pass():
    curve = sp.CatmullRomSpline(KEYS_3D)
    ease_to = np.zeros(6)
    ease_to[2] = 0.5
    motion = Motion(curve, UNEVEN, ease_to=ease_to)
    assert motion.keys is None                       # no longer the plain Hermite form
    np.testing.assert_allclose(motion.speed(UNEVEN[2] - 1e-9), 0.0, atol=1e-6)
    assert motion.speed(UNEVEN[2] + 1e-9) > 0.1       # leaves at full speed: no ease_from
    np.testing.assert_allclose(motion.position(UNEVEN), KEYS_3D, atol=1e-12)
    tau = np.linspace(0.05, 5.95, 40)
    np.testing.assert_allclose(motion.velocity(tau), central_difference(motion, tau),
                               rtol=1e-5, atol=1e-5)
    eased = Motion(curve, duration=2.0, easing="ease-in-out")
    np.testing.assert_allclose(eased.speed([0.0, 2.0]), 0.0, atol=1e-12)
    np.testing.assert_allclose(eased.position(1.0), curve.evaluate([2.5]), atol=1e-12)
    np.testing.assert_allclose(eased.velocity(tau / 3), central_difference(eased, tau / 3),
                               rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("kwargs, message", [
    ({"times": [0, 1, 1, 2, 3, 4]}, r"times\[2\]: expected more than times\[1\] = 1.0"),
    ({"times": [0, 1, 3, 2, 4, 5]}, r"times\[3\]: expected more than times\[2\] = 3.0"),
    ({"times": [0, 1, 2]}, r"times: expected 6 times"),
    ({"times": [0, 1, np.nan, 3, 4, 5]}, r"times\[2\]: expected a finite number"),
    ({"times": [0, 1, 2, 3, 4, 5], "speed": "constant"}, r"speed: \"constant\""),
    ({"speed": "fast"}, "speed: expected one of keys, constant"),
    ({"easing": "bounce"}, "easing: expected one of linear"),
    ({"ease_to": [0, 0, 2, 0, 0, 0]}, r"ease_to\[2\]: expected a number in \[0, 1\]"),
    ({"ease_from": [0, 0]}, "ease_from: expected a number or 6 numbers"),
    ({"duration": 0.0}, "duration: expected a positive number"),
])
def test_bad_timing_names_the_entry(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Motion(sp.CatmullRomSpline(KEYS_3D), **kwargs)


def test_check_times_refuses_non_numbers():
    with pytest.raises(ValueError, match="times: expected a list of numbers"):
        check_times(["a", "b"], 2)
    with pytest.raises(ValueError, match=r"times\[0\]: expected a finite number"):
        check_times([np.inf, 1.0], 2)
