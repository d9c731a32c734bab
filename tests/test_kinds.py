"""The seven kinds against independent references: scipy, PyPI `splines`, closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline, CubicSpline

import splines as sp

SEEDS = [0, 1, 7]
DIMS = [2, 3]


def random_points(seed: int, n: int, dim: int) -> np.ndarray:
    return np.random.default_rng(seed).normal(scale=10.0, size=(n, dim))


def relative_error(actual: np.ndarray, expected: np.ndarray) -> float:
    return float(np.abs(actual - expected).max() / max(1.0, np.abs(expected).max()))


def natural_end_tangents(points, inner_in_1, inner_out_before_last):
    """The natural end condition P''=0, written out independently of splines/kinds.py."""
    start = (3 * (points[1] - points[0]) - inner_in_1) / 2
    end = (3 * (points[-1] - points[-2]) - inner_out_before_last) / 2
    return start, end


# -- natural cubic spline vs scipy.interpolate.CubicSpline -------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("n", [2, 3, 5, 40])
def test_natural_matches_scipy_natural(seed, dim, n):
    points = random_points(seed, n, dim)
    curve = sp.NaturalCubicSpline(points)
    reference = CubicSpline(np.arange(n), points, bc_type="natural")
    t = np.linspace(0, n - 1, 257)
    for nu in range(4):
        assert relative_error(curve.evaluate(t, nu), reference(t, nu)) < 1e-12


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("dim", DIMS)
def test_natural_clamped_matches_scipy(seed, dim):
    points = random_points(seed, 9, dim)
    rng = np.random.default_rng(seed + 100)
    d0, dn = rng.normal(size=dim), rng.normal(size=dim)
    curve = sp.NaturalCubicSpline(points, ends="clamped", start_tangent=d0, end_tangent=dn)
    reference = CubicSpline(np.arange(9), points, bc_type=((1, d0), (1, dn)))
    t = np.linspace(0, 8, 301)
    for nu in range(3):
        assert relative_error(curve.evaluate(t, nu), reference(t, nu)) < 1e-12


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("n", [3, 4, 11, 64])
def test_natural_closed_matches_scipy_periodic(seed, dim, n):
    points = random_points(seed, n, dim)
    curve = sp.NaturalCubicSpline(points, closed=True)
    reference = CubicSpline(np.arange(n + 1), np.vstack([points, points[:1]]), bc_type="periodic")
    t = np.linspace(0, n, 333)
    assert curve.segments == n
    for nu in range(3):
        assert relative_error(curve.evaluate(t, nu), reference(t, nu)) < 1e-12


# -- Hermite-family kinds vs scipy.interpolate.CubicHermiteSpline with the same tangents -------


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("dim", DIMS)
def test_hermite_matches_scipy(seed, dim):
    points = random_points(seed, 8, dim)
    tangents = np.random.default_rng(seed + 1).normal(size=(8, dim))
    curve = sp.HermiteSpline(points, tangents)
    reference = CubicHermiteSpline(np.arange(8), points, tangents)
    t = np.linspace(0, 7, 300)
    for nu in range(4):
        assert relative_error(curve.evaluate(t, nu), reference(t, nu)) < 1e-12


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("tension", [0.0, 0.5, -0.3])
def test_cardinal_matches_scipy_with_textbook_tangents(seed, dim, tension):
    points = random_points(seed, 7, dim)
    s = (1 - tension) / 2
    tangents = np.empty_like(points)
    tangents[1:-1] = s * (points[2:] - points[:-2])
    tangents[0], tangents[-1] = natural_end_tangents(points, tangents[1], tangents[-2])
    curve = sp.CardinalSpline(points, tension=tension)
    reference = CubicHermiteSpline(np.arange(7), points, tangents)
    t = np.linspace(0, 6, 241)
    for nu in range(3):
        assert relative_error(curve.evaluate(t, nu), reference(t, nu)) < 1e-12


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("dim", DIMS)
def test_cardinal_closed_matches_scipy(seed, dim):
    points = random_points(seed, 6, dim)
    tension = 0.25
    s = (1 - tension) / 2
    tangents = s * (np.roll(points, -1, axis=0) - np.roll(points, 1, axis=0))
    curve = sp.CardinalSpline(points, tension=tension, closed=True)
    reference = CubicHermiteSpline(
        np.arange(7), np.vstack([points, points[:1]]), np.vstack([tangents, tangents[:1]])
    )
    t = np.linspace(0, 6, 241)
    assert relative_error(curve.evaluate(t), reference(t)) < 1e-12


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("dim", DIMS)
def test_kochanek_bartels_per_segment_matches_scipy(seed, dim):
    """c ≠ 0 gives different tangents on either side of a key: compare segment by segment."""
    n = 7
    points = random_points(seed, n, dim)
    rng = np.random.default_rng(seed + 5)
    t_, b_, c_ = (rng.uniform(-0.8, 0.8, n) for _ in range(3))
    curve = sp.KochanekBartelsSpline(points, tension=t_, bias=b_, continuity=c_, closed=True)
    before = points - np.roll(points, 1, axis=0)
    after = np.roll(points, -1, axis=0) - points
    w = ((1 - t_) / 2)[:, None]
    outgoing = (
        w * ((1 + b_) * (1 + c_))[:, None] * before + w * ((1 - b_) * (1 - c_))[:, None] * after
    )
    incoming = (
        w * ((1 + b_) * (1 - c_))[:, None] * before + w * ((1 - b_) * (1 + c_))[:, None] * after
    )
    u = np.linspace(0, 1, 33)
    for k in range(n):
        j = (k + 1) % n
        segment = CubicHermiteSpline([0, 1], points[[k, j]], np.stack([outgoing[k], incoming[j]]))
        assert relative_error(curve.evaluate(k + u), segment(u)) < 1e-12


# -- against the PyPI `splines` package (its own virtualenv) ------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("dim", DIMS)
def test_kochanek_bartels_matches_pypi_splines(reference_splines, seed, dim):
    n = 8
    points = random_points(seed, n, dim)
    rng = np.random.default_rng(seed + 9)
    tcb = rng.uniform(-0.7, 0.7, size=(n, 3))  # columns: tension, bias, continuity (ours)
    t = np.linspace(0, n - 1, 97)
    ours = sp.KochanekBartelsSpline(
        points, tension=tcb[:, 0], bias=tcb[:, 1], continuity=tcb[:, 2]
    ).evaluate(t)
    # Their tcb rows are (tension, continuity, bias), for the interior vertices only.
    theirs = reference_splines(
        "result = splines.KochanekBartels(points, tcb=tcb[1:-1][:, [0, 2, 1]]).evaluate(t)",
        points=points,
        tcb=tcb,
        t=t,
    )
    assert relative_error(ours, theirs) < 1e-12
    closed_t = np.linspace(0, n, 97)
    ours = sp.KochanekBartelsSpline(
        points, tension=tcb[:, 0], bias=tcb[:, 1], continuity=tcb[:, 2], closed=True
    ).evaluate(closed_t)
    theirs = reference_splines(
        "result = splines.KochanekBartels(points, tcb=tcb[:, [0, 2, 1]],"
        " endconditions='closed').evaluate(t)",
        points=points,
        tcb=tcb,
        t=closed_t,
    )
    assert relative_error(ours, theirs) < 1e-12


@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("closed", [False, True])
def test_catmull_rom_alpha_matches_pypi_splines(reference_splines, alpha, closed):
    points = random_points(3, 7, 3)
    curve = sp.CatmullRomSpline(points, alpha=alpha, closed=closed)
    t = np.linspace(0, curve.segments, 121)
    code = (
        "c = splines.CatmullRom(points, alpha=float(alpha)"
        + (", endconditions='closed'" if closed else "")
        + ")\n"
        "g = np.asarray(c.grid, dtype=float)\n"
        "k = np.minimum(t.astype(int), len(g) - 2)\n"
        "result = c.evaluate(g[k] + (t - k) * (g[k + 1] - g[k]))"
    )
    theirs = reference_splines(code, points=points, alpha=alpha, t=t)
    assert relative_error(curve.evaluate(t), theirs) < 1e-12


# -- textbook identities -----------------------------------------------------------------------


def test_seed_hermite_blending_functions():
    u = np.linspace(0, 1, 11)
    expected = np.stack(
        [2 * u**3 - 3 * u**2 + 1, -2 * u**3 + 3 * u**2, u**3 - 2 * u**2 + u, u**3 - u**2], axis=1
    )
    np.testing.assert_allclose(sp.blending_functions("hermite", u), expected, atol=1e-15)


def test_seed_cardinal_matrix_and_blending_functions():
    s = 0.3
    expected = np.array(
        [[-s, 2 - s, s - 2, s], [2 * s, s - 3, 3 - 2 * s, -s], [-s, 0, s, 0], [0, 1, 0, 0]]
    )
    np.testing.assert_array_equal(sp.cardinal_matrix(s), expected)
    u = np.linspace(0, 1, 9)
    car = np.stack(
        [
            -s * u**3 + 2 * s * u**2 - s * u,
            (2 - s) * u**3 + (s - 3) * u**2 + 1,
            (s - 2) * u**3 + (3 - 2 * s) * u**2 + s * u,
            s * u**3 - s * u**2,
        ],
        axis=1,
    )
    np.testing.assert_allclose(
        sp.blending_functions("cardinal", u, tension=1 - 2 * s), car, atol=1e-15
    )


@pytest.mark.parametrize(
    "kind", ["bezier", "b-spline", "cardinal", "catmull-rom", "kochanek-bartels"]
)
def test_four_point_blending_functions_sum_to_one(kind):
    u = np.linspace(0, 1, 17)
    np.testing.assert_allclose(sp.blending_functions(kind, u).sum(axis=1), 1.0, atol=1e-14)


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("dim", DIMS)
def test_cardinal_zero_equals_catmull_rom_equals_kb_zero(closed, dim):
    points = random_points(11, 9, dim)
    cardinal = sp.CardinalSpline(points, tension=0.0, closed=closed)
    catmull = sp.CatmullRomSpline(points, alpha=0.0, closed=closed)
    kb = sp.KochanekBartelsSpline(points, tension=0, bias=0, continuity=0, closed=closed)
    t = np.linspace(0, cardinal.segments, 401)
    np.testing.assert_allclose(catmull(t), cardinal(t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(kb(t), cardinal(t), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(catmull.basis, sp.cardinal_matrix(0.5))
    np.testing.assert_allclose(sp.kochanek_bartels_matrix(0, 0, 0), sp.cardinal_matrix(0.5))


def test_kochanek_bartels_continuity_minus_one_is_straight():
    points = random_points(4, 6, 3)
    curve = sp.KochanekBartelsSpline(points, continuity=-1.0, closed=True)
    u = np.linspace(0, 1, 21)
    for k in range(6):
        a, b = points[k], points[(k + 1) % 6]
        along = curve(k + u) - a
        chord = b - a
        perpendicular = along - np.outer(along @ chord / (chord @ chord), chord)
        assert np.abs(perpendicular).max() < 1e-12 * np.abs(points).max()


@pytest.mark.parametrize("kind", list(sp.KINDS))
@pytest.mark.parametrize("closed", [False, True])
def test_to_bezier_reproduces_the_curve(kind, closed):
    curve = make(
        kind, random_points(5, 10 if kind != "bezier" else (9 if closed else 10), 3), closed
    )
    control = curve.to_bezier()
    u = np.linspace(0, 1, 13)
    via_bezier = np.einsum("mi,sid->smd", sp.monomial(u) @ sp.BEZIER, control)
    direct = curve.evaluate((np.arange(curve.segments)[:, None] + u[None, :]).reshape(-1))
    np.testing.assert_allclose(via_bezier.reshape(-1, 3), direct, atol=1e-11)


def make(kind: str, points: np.ndarray, closed: bool = False) -> sp.Curve:
    n, dim = points.shape
    if kind == "hermite":
        tangents = np.random.default_rng(n).normal(size=(n, dim))
        return sp.HermiteSpline(points, tangents, closed=closed)
    if kind == "kochanek-bartels":
        return sp.KochanekBartelsSpline(
            points, tension=0.2, bias=-0.3, continuity=0.4, closed=closed
        )
    if kind == "cardinal":
        return sp.CardinalSpline(points, tension=0.4, closed=closed)
    if kind == "catmull-rom":
        return sp.CatmullRomSpline(points, alpha=0.5, closed=closed)
    return sp.KINDS[kind](points, closed=closed)


# -- approximating kinds: closed forms ----------------------------------------------------------


def test_bezier_matches_de_casteljau():
    points = random_points(2, 7, 2)
    curve = sp.BezierSpline(points)
    for k, u in [(0, 0.3), (1, 0.75)]:
        level = points[3 * k : 3 * k + 4]
        while len(level) > 1:
            level = (1 - u) * level[:-1] + u * level[1:]
        np.testing.assert_allclose(curve(k + u), level[0], atol=1e-12)


def test_bspline_open_and_natural_ends():
    points = random_points(8, 6, 3)
    plain = sp.BSpline(points, ends="open")
    assert plain.segments == 3
    np.testing.assert_allclose(plain(0.0), (points[0] + 4 * points[1] + points[2]) / 6, atol=1e-12)
    natural = sp.BSpline(points)
    assert natural.segments == 5
    np.testing.assert_allclose(natural(0.0), points[0], atol=1e-12)
    np.testing.assert_allclose(natural(5.0), points[-1], atol=1e-12)
    np.testing.assert_allclose(natural.evaluate([0.0, 5.0], nu=2), 0.0, atol=1e-10)
    closed = sp.BSpline(points, closed=True)
    assert closed.segments == 6
    np.testing.assert_allclose(closed(6.0), closed(0.0), atol=1e-12)


# -- sampling, edge cases ---------------------------------------------------------------------


@pytest.mark.parametrize("kind", list(sp.KINDS))
def test_sample_equals_evaluate(kind):
    curve = make(kind, random_points(6, 10, 3))
    samples = curve.sample(per_segment=7)
    assert samples.shape == (curve.segments * 7 + 1, 3)
    np.testing.assert_allclose(samples, curve(np.arange(len(samples)) / 7), atol=1e-11)


@pytest.mark.parametrize(
    "build",
    [
        lambda p: sp.NaturalCubicSpline(p),
        lambda p: sp.CardinalSpline(p, tension=0.5),
        lambda p: sp.CatmullRomSpline(p, alpha=0.5),
        lambda p: sp.KochanekBartelsSpline(p, tension=0.3, bias=0.2, continuity=0.1),
        lambda p: sp.BSpline(p),
        lambda p: sp.HermiteSpline(p, [[1, 0], [1, 0]]),
    ],
)
def test_two_point_curves_are_straight(build):
    points = np.array([[1.0, 2.0], [4.0, 6.0]])
    curve = build(points)
    assert curve.segments == 1
    ends = curve.evaluate([0.0, 1.0])
    np.testing.assert_allclose(ends, points, atol=1e-12)
    if not isinstance(curve, sp.HermiteSpline):
        mid = curve.sample(8) - points[0]
        cross = mid[:, 0] * 4 - mid[:, 1] * 3
        assert np.abs(cross).max() < 1e-12


def test_tension_zero_is_a_real_value():
    points = random_points(1, 5, 2)
    zero = sp.CardinalSpline(points, tension=0)
    assert zero.s == 0.5
    np.testing.assert_allclose(zero(1.5), sp.CatmullRomSpline(points)(1.5))
    assert sp.KochanekBartelsSpline(points, tension=0.0).tension.tolist() == [0.0] * 5


@pytest.mark.parametrize(
    "kind", ["natural", "cardinal", "catmull-rom", "kochanek-bartels", "b-spline"]
)
def test_closed_curve_with_three_keys(kind):
    points = np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 3.0]])
    if kind == "kochanek-bartels":  # c = 0 keeps the wrap joint smooth
        curve = sp.KochanekBartelsSpline(points, tension=0.2, bias=-0.3, closed=True)
    else:
        curve = make(kind, points, closed=True)
    assert curve.segments == 3
    np.testing.assert_allclose(curve(3.0), curve(0.0), atol=1e-12)
    arriving, leaving = curve.evaluate(3.0, nu=1), curve.evaluate(0.0, nu=1)
    # Non-uniform Catmull-Rom is G1 in t (C1 in its knot parameter): compare directions.
    np.testing.assert_allclose(
        arriving / np.linalg.norm(arriving), leaving / np.linalg.norm(leaving), atol=1e-12
    )


def test_catmull_rom_matches_cardinal_structure_at_ends_with_phantoms():
    points = random_points(9, 5, 2)
    curve = sp.CatmullRomSpline(points)
    assert curve.key_offset == 1 and len(curve.key_points) == 7
    np.testing.assert_array_equal(curve.key_points[1:-1], points)


def test_clamped_ends_for_local_kinds():
    points = random_points(2, 6, 2)
    start, end = np.array([3.0, -1.0]), np.array([0.5, 2.0])
    for curve in [
        sp.CardinalSpline(
            points, tension=0.3, ends="clamped", start_tangent=start, end_tangent=end
        ),
        sp.CatmullRomSpline(
            points, alpha=0.5, ends="clamped", start_tangent=start, end_tangent=end
        ),
        sp.KochanekBartelsSpline(
            points, bias=0.4, ends="clamped", start_tangent=start, end_tangent=end
        ),
        sp.NaturalCubicSpline(points, ends="clamped", start_tangent=start, end_tangent=end),
    ]:
        np.testing.assert_allclose(curve.evaluate(0.0, nu=1), start, atol=1e-12)
        np.testing.assert_allclose(curve.evaluate(5.0, nu=1), end, atol=1e-12)


@pytest.mark.parametrize("kind", ["natural", "cardinal", "catmull-rom", "kochanek-bartels"])
def test_natural_ends_have_zero_second_derivative(kind):
    curve = make(kind, random_points(12, 7, 3))
    np.testing.assert_allclose(curve.evaluate([0.0, 6.0], nu=2), 0.0, atol=1e-10)


@pytest.mark.parametrize("kind", ["cardinal", "catmull-rom", "bezier", "b-spline"])
@pytest.mark.parametrize("closed", [False, True])
def test_four_point_geometry_is_the_patch_windows(kind, closed):
    n = 9 if kind == "bezier" and closed else 10
    curve = sp.KINDS[kind](random_points(2, n, 2), closed=closed)
    np.testing.assert_array_equal(curve.geometry(), curve.key_points[curve.patch_indices()])
    if kind == "b-spline" and not closed:
        plain = sp.BSpline(random_points(2, n, 2), ends="open")
        np.testing.assert_array_equal(plain.geometry(), plain.key_points[plain.patch_indices()])


def _barry_goldman(p: np.ndarray, alpha: float, u: float) -> np.ndarray:
    """The non-uniform Catmull-Rom point between p[1] and p[2] by the Barry-Goldman pyramid
    (Yuksel et al.), at local parameter u of that segment: an independent reference."""
    knots = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1) ** alpha)])
    t = knots[1] + u * (knots[2] - knots[1])

    def lerp(a, b, i, j):
        return ((knots[j] - t) * a + (t - knots[i]) * b) / (knots[j] - knots[i])

    a = [lerp(p[i], p[i + 1], i, i + 1) for i in range(3)]
    b = [lerp(a[i], a[i + 1], i, i + 2) for i in range(2)]
    return lerp(b[0], b[1], 1, 2)


@pytest.mark.parametrize("alpha", [0.5, 1.0, 0.3])
@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("dim", [2, 3])
def test_nonuniform_catmull_rom_matches_barry_goldman(alpha, closed, dim):
    """Centripetal, chordal and any other α (square roots for 0.5 and 1, a power else)."""
    n = 9
    points = random_points(dim + 20, n, dim)
    curve = sp.CatmullRomSpline(points, alpha=alpha, closed=closed)
    segments = range(n) if closed else range(1, n - 2)  # open ends follow the end condition
    for k in segments:
        window = points[np.arange(k - 1, k + 3) % n]
        for u in (0.0, 0.3, 0.5, 0.9):
            expected = _barry_goldman(window, alpha, u)
            np.testing.assert_allclose(curve.evaluate(k + u), expected, rtol=1e-12, atol=1e-12)
