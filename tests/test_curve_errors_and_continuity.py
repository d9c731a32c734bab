"""Bad input gets a clear ValueError naming the place; continuity reports through the public API."""

from __future__ import annotations

import numpy as np
import pytest

import splines as sp

P5 = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.5], [4.0, 0.5], [6.0, 1.0]])


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (
            lambda: sp.NaturalCubicSpline([[0, 0], [1, np.nan], [2, 0]]),
            r"points\[1\]: coordinate 1 is nan",
        ),
        (
            lambda: sp.CardinalSpline([[0, 0, 0], [1, 1, np.inf]]),
            r"points\[1\]: coordinate 2 is inf",
        ),
        (lambda: sp.NaturalCubicSpline([[0, 0]]), "at least 2 points, got 1"),
        (lambda: sp.BSpline(P5[:3], ends="open"), "at least 4 points, got 3"),
        (lambda: sp.CatmullRomSpline(P5[:2], closed=True), "at least 3 points, got 2"),
        (
            lambda: sp.NaturalCubicSpline(np.zeros((4, 4))),
            r"shape \(n, 2\) or \(n, 3\), got shape \(4, 4\)",
        ),
        (lambda: sp.NaturalCubicSpline([1, 2, 3]), r"got shape \(3,\)"),
        (lambda: sp.NaturalCubicSpline([[0, 0], ["x", 1]]), "expected numbers"),
        (lambda: sp.NaturalCubicSpline([[0, 0], [1]]), "expected numbers"),
        (
            lambda: sp.KochanekBartelsSpline(P5, tension=[0, 1]),
            r"tension: expected one number or one per key \(5\)",
        ),
        (lambda: sp.KochanekBartelsSpline(P5, bias=[0, 0, np.nan, 0, 0]), r"bias\[2\] is nan"),
        (
            lambda: sp.BezierSpline(P5[:5]),
            "3k\\+1 control points, got 5 \\(the nearest are 4 and 7\\)",
        ),
        (lambda: sp.BezierSpline(P5[:4], closed=True), "3k control points, got 4"),
        (lambda: sp.HermiteSpline(P5, np.zeros((4, 2))), r"tangents: expected shape \(5, 2\)"),
        (lambda: sp.HermiteSpline(P5), "needs tangents="),
        (
            lambda: sp.CatmullRomSpline([[0, 0], [1, 1], [1, 1], [2, 0]], alpha=0.5),
            r"points\[1\] and points\[2\] coincide",
        ),
        (lambda: sp.CardinalSpline(P5, ends="clamped"), "needs both start_tangent"),
        (lambda: sp.CardinalSpline(P5, ends="wobbly"), "ends: expected one of"),
        (
            lambda: sp.NaturalCubicSpline(
                P5, ends="clamped", start_tangent=[1, 0, 0], end_tangent=[1, 0]
            ),
            "start_tangent: expected 2 numbers",
        ),
        (lambda: sp.CardinalSpline(P5, tension=float("nan")), "tension: nan is not finite"),
        (lambda: sp.NaturalCubicSpline(P5)(4.5), r"t\[0\] = 4.5 is outside \[0, 4\]"),
        (lambda: sp.NaturalCubicSpline(P5)([0.0, -0.1]), r"t\[1\] = -0.1 is outside"),
        (lambda: sp.NaturalCubicSpline(P5)(np.nan), r"t\[0\] is nan"),
        (lambda: sp.NaturalCubicSpline(P5).evaluate(1.0, nu=4), "nu: derivative order"),
        (lambda: sp.NaturalCubicSpline(P5).sample(0), "per_segment: expected a positive integer"),
        (lambda: sp.NaturalCubicSpline(P5).closest_point([1.0]), "q: expected 2 numbers"),
    ],
)
def test_bad_input_names_the_problem(build, message):
    with pytest.raises(ValueError, match=message):
        build()


def _long(n: int = 40_000, seed: int = 0) -> np.ndarray:
    """3D keys, by default more than one block of the copy into key records (2¹⁴ rows)."""
    return np.random.default_rng(seed).normal(size=(n, 3))


@pytest.mark.parametrize(
    ("build", "message"),
    [
        # a bad value in a later block of the copy, and the first of several
        (lambda p, v: sp.NaturalCubicSpline(p), r"points\[20000\]: coordinate 2 is nan"),
        (lambda p, v: sp.HermiteSpline(p, v), r"points\[20000\]: coordinate 2 is nan"),
        (
            lambda p, v: sp.HermiteSpline(p[:20000], v[:20000]),
            r"tangents\[39\]: coordinate 0 is inf",
        ),
        (
            lambda p, v: sp.HermiteSpline(
                p[:20000], tangents_in=v[:20000], tangents_out=v[:20000] + p[20000]
            ),
            r"tangents_in\[39\]: coordinate 0 is inf",
        ),
        (
            lambda p, v: sp.HermiteSpline(
                p[:20000], tangents_in=v[40:20040], tangents_out=v[:20000]
            ),
            r"tangents_out\[39\]: coordinate 0 is inf",
        ),
        # the points' error comes before any error of the other arguments, as it always has
        (lambda p, v: sp.HermiteSpline(p, v[:5]), r"points\[20000\]: coordinate 2 is nan"),
        (lambda p, v: sp.HermiteSpline(p, v, ends="clamped"), r"points\[20000\]: coordinate 2"),
        (lambda p, v: sp.HermiteSpline(p), r"points\[20000\]: coordinate 2 is nan"),
        (lambda p, v: sp.HermiteSpline(p[:20000], v[:5]), r"tangents: expected shape \(20000, 3\)"),
    ],
)
def test_bad_values_of_long_inputs_name_the_first_one(build, message):
    points, tangents = _long(), _long(seed=1)
    points[20000, 2] = points[30000, 0] = np.nan
    tangents[39, 0] = tangents[25000, 1] = np.inf
    with pytest.raises(ValueError, match=message):
        build(points, tangents)


@pytest.mark.parametrize("n", [5, 16_384, 16_385, 40_000])
def test_hermite_records_hold_the_inputs_whatever_their_layout(n):
    points, tangents = _long(n), _long(n, seed=1)
    reference = sp.HermiteSpline(points, tangents)
    np.testing.assert_array_equal(reference.points, points)
    np.testing.assert_array_equal(reference.tangents_in, tangents)
    np.testing.assert_array_equal(reference.tangents_out, tangents)
    for given in (np.asfortranarray(tangents), np.repeat(tangents, 2, axis=0)[::2]):
        curve = sp.HermiteSpline(np.asfortranarray(points), given.tolist() if n == 5 else given)
        np.testing.assert_array_equal(curve.sample(3), reference.sample(3))
    split = sp.HermiteSpline(points, tangents_in=tangents, tangents_out=-tangents)
    np.testing.assert_array_equal(split.tangents_in, tangents)
    np.testing.assert_array_equal(split.tangents_out, -tangents)
    np.testing.assert_array_equal(split.points, points)


def test_coincident_points_are_fine_for_uniform_catmull_rom():
    curve = sp.CatmullRomSpline([[0, 0], [1, 1], [1, 1], [2, 0]])
    assert np.isfinite(curve.sample(8)).all()


def test_points_are_read_only_and_copied():
    source = P5.copy()
    curve = sp.NaturalCubicSpline(source)
    source[0] = 99.0
    assert curve.points[0, 0] == 0.0
    with pytest.raises(ValueError):
        curve.points[0, 0] = 1.0


# -- continuity: the list --------------------------------------------------------------


def orders(curve):
    return [(j.parametric, j.geometric) for j in curve.continuity()]


def test_natural_is_c2_everywhere():
    curve = sp.NaturalCubicSpline(np.random.default_rng(0).normal(size=(9, 3)), closed=True)
    assert orders(curve) == [(2, 2)] * 9


def test_catmull_rom_is_c1_not_c2():
    result = orders(sp.CatmullRomSpline(P5))
    assert all(p == 1 for p, _ in result)


def test_kochanek_bartels_with_continuity_is_c0():
    result = orders(sp.KochanekBartelsSpline(P5, continuity=0.5))
    assert [p for p, _ in result] == [0, 0, 0]
    assert [g for _, g in result] == [0, 0, 0]


def test_hermite_scaled_tangents_are_g1_not_c1():
    tangent = np.array([1.0, 1.0])
    curve = sp.HermiteSpline(
        [[0, 0], [1, 1], [2, 0]],
        tangents_in=[tangent, tangent, tangent],
        tangents_out=[tangent, 2.5 * tangent, tangent],
    )
    (joint,) = curve.continuity()
    assert (joint.index, joint.parametric, joint.geometric) == (1, 0, 1)


def test_bspline_is_c2():
    assert orders(sp.BSpline(P5)) == [(2, 2)] * 3
    assert orders(sp.BSpline(P5, closed=True)) == [(2, 2)] * 5


def test_bezier_with_collinear_joint_is_g1():
    # Joint at points[3]; points[2], [3], [4] collinear with different spacing: G1 not C1.
    points = [[0, 0], [1, 2], [2, 2], [3, 2], [5, 2], [6, 0], [7, 0]]
    (joint,) = sp.BezierSpline(points).continuity()
    assert (joint.index, joint.parametric, joint.geometric) == (3, 0, 1)
    # Equal spacing: C1.
    points[4] = [4, 2]
    (joint,) = sp.BezierSpline(points).continuity()
    assert joint.parametric >= 1


def _hermite_joint(scale: float, speed: float = 1.0, turn: float = 0.0) -> sp.HermiteSpline:
    """Three keys ``scale`` apart; at the middle key the outgoing tangent is the incoming
    one times ``speed``, turned by ``turn`` radians."""
    points = scale * np.array([[0.0, 0.0], [1.0, 0.5], [2.0, 0.0]]) + [3.0 * scale, -scale]
    tangent = scale * np.array([1.0, 0.2])
    rotation = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]])
    tangents_in = np.array([tangent, tangent, tangent])
    tangents_out = tangents_in.copy()
    tangents_out[1] = speed * (rotation @ tangent)
    return sp.HermiteSpline(points, tangents_in=tangents_in, tangents_out=tangents_out)


@pytest.mark.parametrize("scale", [1e-4, 1.0, 1e7])
def test_continuity_threshold_is_scale_relative_between_1e_12_and_1e_6(scale):
    # Issue 17: the C1/G1 threshold was untested; a tolerance loosened to 1e-5 or tightened
    # to exact equality passed every other test. rtol = 1e-9 of the curve's size.
    (exact,) = _hermite_joint(scale).continuity()
    assert (exact.parametric, exact.geometric) == (1, 1)
    (rounded,) = _hermite_joint(scale, speed=1 + 1e-12).continuity()
    assert rounded.parametric == 1
    (slower,) = _hermite_joint(scale, speed=1 + 1e-6).continuity()
    assert (slower.parametric, slower.geometric) == (0, 1)   # same direction: G1
    (turned,) = _hermite_joint(scale, turn=1e-6).continuity()
    assert (turned.parametric, turned.geometric) == (0, 0)
    (barely,) = _hermite_joint(scale, turn=1e-12).continuity()
    assert (barely.parametric, barely.geometric) == (1, 1)
