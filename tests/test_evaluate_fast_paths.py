"""The fast paths of evaluate and sample against plain per-segment math (issue 12).

``evaluate`` finds segments as ``floor(t)`` and runs Horner's rule on gathered power-basis
tables, block by block; ``sample`` multiplies geometry windows read in place; the natural
spline's tangents come from a banded solve (or a cached dense one for small curves).
Everything here is checked against the textbook formula, one segment at a time:
``P⁽ⁿᵘ⁾(u) = (dⁿᵘ/duⁿᵘ U) · M · G[k]`` from ``c.basis`` and ``c.geometry()``, and the power
form from ``c.coefficients()``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import splines as sp
from splines import curve as curve_module
from splines import solvers

RTOL = 1e-12


def random_points(seed: int, n: int, dim: int) -> np.ndarray:
    return np.random.default_rng(seed).normal(scale=10.0, size=(n, dim))


def curves(dim: int) -> dict[str, sp.Curve]:
    """Every kind, open and closed, with the variants whose fast paths differ."""
    p = random_points(dim, 13, dim)
    rng = np.random.default_rng(dim + 50)
    return {
        "natural": sp.NaturalCubicSpline(p),
        "natural closed": sp.NaturalCubicSpline(p, closed=True),
        "natural clamped": sp.NaturalCubicSpline(
            p, ends="clamped", start_tangent=rng.normal(size=dim), end_tangent=rng.normal(size=dim)
        ),
        "hermite": sp.HermiteSpline(p, rng.normal(size=(13, dim))),
        "hermite in/out": sp.HermiteSpline(
            p, tangents_in=rng.normal(size=(13, dim)), tangents_out=rng.normal(size=(13, dim))
        ),
        "hermite closed": sp.HermiteSpline(p, rng.normal(size=(13, dim)), closed=True),
        "cardinal": sp.CardinalSpline(p, tension=0.3),
        "cardinal closed": sp.CardinalSpline(p, tension=-0.4, closed=True),
        "catmull-rom": sp.CatmullRomSpline(p),
        "catmull-rom closed": sp.CatmullRomSpline(p, closed=True),
        "catmull-rom centripetal": sp.CatmullRomSpline(p, alpha=0.5),
        "catmull-rom chordal closed": sp.CatmullRomSpline(p, alpha=1.0, closed=True),
        "kochanek-bartels": sp.KochanekBartelsSpline(p, tension=0.2, bias=0.1),
        "kochanek-bartels per key": sp.KochanekBartelsSpline(
            p,
            tension=rng.uniform(-1, 1, 13),
            bias=rng.uniform(-1, 1, 13),
            continuity=rng.uniform(-1, 1, 13),
        ),
        "kochanek-bartels closed": sp.KochanekBartelsSpline(p, continuity=0.5, closed=True),
        "bezier": sp.BezierSpline(p),
        "bezier closed": sp.BezierSpline(p[:12], closed=True),
        "b-spline": sp.BSpline(p),
        "b-spline open": sp.BSpline(p, ends="open"),
        "b-spline closed": sp.BSpline(p, closed=True),
    }


NAMES = list(curves(2))


def textbook(curve: sp.Curve, t: np.ndarray, nu: int) -> np.ndarray:
    """``d^nu U · M · G[k]`` one parameter at a time (a Python loop: the reference)."""
    geometry, basis = curve.geometry(), curve.basis
    out = np.empty((len(t), curve.dim))
    for i, value in enumerate(t):
        k = min(int(np.floor(value)), curve.segments - 1)
        out[i] = sp.monomial([value - k], nu)[0] @ basis @ geometry[k]
    return out


def power_form(curve: sp.Curve, t: np.ndarray, nu: int) -> np.ndarray:
    """The power-basis coefficients, one parameter at a time."""
    coefficients = curve.coefficients()
    out = np.empty((len(t), curve.dim))
    for i, value in enumerate(t):
        k = min(int(np.floor(value)), curve.segments - 1)
        a, b, c, d = coefficients[k]
        u = value - k
        out[i] = [
            ((a * u + b) * u + c) * u + d,
            (3 * a * u + 2 * b) * u + c,
            6 * a * u + 2 * b,
            6 * a,
        ][nu]
    return out


def close(actual: np.ndarray, expected: np.ndarray) -> bool:
    scale = max(1.0, float(np.abs(expected).max(initial=0.0)))
    return float(np.abs(actual - expected).max(initial=0.0)) <= RTOL * scale


def parameters(segments: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    joints = np.arange(segments + 1, dtype=float)  # 0 and the end included
    inside = rng.uniform(0, segments, 40)
    return {
        "sorted": np.sort(np.concatenate([inside, joints])),
        "shuffled": rng.permutation(np.concatenate([inside, joints])),
        "duplicates": np.repeat(np.concatenate([inside[:5], [0.0, segments]]), 3),
        "ends": np.array([segments, 0.0, segments, segments - 1e-15, 1e-15]),
    }


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("nu", [0, 1, 2, 3])
def test_evaluate_matches_the_textbook_formula(name, dim, nu):
    curve = curves(dim)[name]
    for order, t in parameters(curve.segments, nu).items():
        actual = curve.evaluate(t, nu)
        assert actual.shape == (len(t), dim)
        assert close(actual, textbook(curve, t, nu)), (order, "geometry · basis")
        assert close(actual, power_form(curve, t, nu)), (order, "coefficients")


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_scalar_evaluate_matches_the_array_path(name, dim):
    curve = curves(dim)[name]
    for nu in range(4):
        for t in (0.0, 0.5, 1.0, curve.segments / 3, curve.segments - 0.25, curve.segments):
            scalar = curve.evaluate(t, nu)
            assert scalar.shape == (dim,)
            assert close(scalar, curve.evaluate([t], nu)[0])
            assert close(scalar, textbook(curve, np.array([t]), nu)[0])


@pytest.mark.parametrize("name", ["natural", "cardinal closed", "kochanek-bartels per key"])
def test_many_blocks_of_parameters(name):
    """More parameters than one evaluation block (2¹⁴), with a ragged last block."""
    curve = curves(3)[name]
    rng = np.random.default_rng(4)
    t = rng.uniform(0, curve.segments, 40_000)
    t[::997] = curve.segments  # the end, here and there
    for nu in range(4):
        expected = power_form(curve, t[::37], nu)
        assert close(curve.evaluate(t, nu)[::37], expected)
        assert close(curve.evaluate(np.sort(t), nu), curve.evaluate(t, nu)[np.argsort(t)])


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("per_segment", [1, 3, 16])
def test_sample_matches_evaluate(name, dim, per_segment):
    curve = curves(dim)[name]
    samples = curve.sample(per_segment)
    t = np.arange(curve.segments * per_segment + 1) / per_segment
    assert samples.shape == (len(t), dim)
    assert close(samples, textbook(curve, t, 0))


def test_sample_of_a_long_curve_uses_whole_groups_and_a_rest():
    """Enough segments for the grouped product (4 phases × 128) plus a partial group."""
    points = random_points(9, 1_300, 3)
    for curve in (
        sp.CatmullRomSpline(points),
        sp.NaturalCubicSpline(points),
        sp.KochanekBartelsSpline(points, continuity=0.3),
        sp.BezierSpline(points[:1_297]),
        sp.BSpline(points, closed=True),
    ):
        for per_segment in (5, 64):  # 64: fewer rows per BLAS call (wider products)
            t = np.arange(curve.segments * per_segment + 1) / per_segment
            assert close(curve.sample(per_segment), curve.evaluate(t))
            assert close(curve.sample(per_segment)[::501], textbook(curve, t[::501], 0))


def test_evaluate_accepts_lists_integers_shapes_and_nothing():
    curve = curves(2)["catmull-rom"]
    expected = curve.evaluate(np.array([0.0, 1.0, 2.0, 3.0]))
    np.testing.assert_array_equal(curve.evaluate([0, 1, 2, 3]), expected)
    np.testing.assert_array_equal(curve.evaluate(np.arange(4)), expected)
    np.testing.assert_array_equal(curve.evaluate(np.arange(4.0).reshape(2, 2)), expected)
    assert curve.evaluate(np.array([])).shape == (0, 2)
    strided = np.arange(8.0)[::2]
    np.testing.assert_array_equal(curve.evaluate(strided), curve.evaluate([0.0, 2.0, 4.0, 6.0]))


def test_evaluate_does_not_write_to_the_callers_parameters():
    curve = curves(3)["b-spline"]
    t = np.linspace(0, curve.segments, 50)
    t.setflags(write=False)
    curve.evaluate(t)
    slightly_past = np.array([curve.segments + 1e-13, -1e-13])
    before = slightly_past.copy()
    assert close(curve.evaluate(slightly_past), curve.evaluate([curve.segments, 0.0]))
    np.testing.assert_array_equal(slightly_past, before)


# -- out= ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["natural", "bezier", "kochanek-bartels per key"])
def test_out_is_filled_and_returned(name):
    curve = curves(3)[name]
    t = np.linspace(0, curve.segments, 101)
    for nu in range(4):
        buffer = np.full((101, 3), np.nan)
        assert curve.evaluate(t, nu, out=buffer) is buffer
        np.testing.assert_array_equal(buffer, curve.evaluate(t, nu))
    point = np.empty(3)
    assert curve.evaluate(1.5, out=point) is point
    np.testing.assert_array_equal(point, curve.evaluate(1.5))
    samples = np.empty((curve.segments * 8 + 1, 3))
    assert curve.sample(8, out=samples) is samples
    np.testing.assert_array_equal(samples, curve.sample(8))


def test_out_may_be_a_strided_view():
    curve = curves(2)["cardinal"]
    t = np.linspace(0, curve.segments, 30)
    wide = np.zeros((30, 5))
    view = wide[:, 1:3]
    curve.evaluate(t, out=view)
    np.testing.assert_array_equal(wide[:, 1:3], curve.evaluate(t))
    assert not wide[:, [0, 3, 4]].any()
    rows = np.zeros((2 * (curve.segments * 4 + 1), 2))
    assert curve.sample(4, out=rows[::2]).base is rows
    np.testing.assert_array_equal(rows[::2], curve.sample(4))


@pytest.mark.parametrize(
    "out, message",
    [
        (np.empty((10, 3)), r"out: expected shape \(11, 2\), got \(10, 3\)"),
        (np.empty((11, 2), dtype=np.float32), "out: expected dtype float64, got float32"),
        (np.empty((11, 2), dtype=np.int64), "out: expected dtype float64, got int64"),
        ([[0.0, 0.0]] * 11, "out: expected a numpy array, got list"),
    ],
)
def test_bad_out_names_the_argument(out, message):
    curve = curves(2)["natural"]
    with pytest.raises(ValueError, match=message):
        curve.evaluate(np.linspace(0, 1, 11), out=out)


def test_bad_out_for_scalars_samples_and_read_only_arrays():
    curve = curves(2)["bezier"]
    with pytest.raises(ValueError, match=r"out: expected shape \(2,\), got \(1, 2\)"):
        curve.evaluate(0.5, out=np.empty((1, 2)))
    shape = (curve.segments * 4 + 1, 2)
    with pytest.raises(ValueError, match=rf"out: expected shape \({shape[0]}, 2\)"):
        curve.sample(4, out=np.empty((shape[0] - 1, 2)))
    frozen = np.empty(shape)
    frozen.setflags(write=False)
    with pytest.raises(ValueError, match="out: the array is read-only"):
        curve.sample(4, out=frozen)


# -- the natural spline's two solves -------------------------------------------------------------


@pytest.mark.parametrize("n", [300, 1_025])
@pytest.mark.parametrize("dim", [2, 3])
def test_banded_solve_matches_scipy(n, dim):
    points = random_points(n, n, dim)
    knots = np.arange(n)
    t = np.random.default_rng(n).uniform(0, n - 1, 500)
    rng = np.random.default_rng(dim)
    start, end = rng.normal(size=dim), rng.normal(size=dim)
    pairs = [
        (sp.NaturalCubicSpline(points), CubicSpline(knots, points, bc_type="natural")),
        (
            sp.NaturalCubicSpline(points, ends="clamped", start_tangent=start, end_tangent=end),
            CubicSpline(knots, points, bc_type=((1, start), (1, end))),
        ),
    ]
    for curve, reference in pairs:
        for nu in range(4):
            assert close(curve.evaluate(t, nu), reference(t, nu))
    closed = sp.NaturalCubicSpline(points, closed=True)
    periodic = CubicSpline(np.arange(n + 1), np.vstack([points, points[:1]]), bc_type="periodic")
    t_closed = np.random.default_rng(1).uniform(0, n, 500)
    for nu in range(3):
        assert close(closed.evaluate(t_closed, nu), periodic(t_closed, nu))


@pytest.mark.parametrize("n", [2, 3, 4, 31, 32, 33, 100, 256])
@pytest.mark.parametrize("closed", [False, True])
def test_dense_and_banded_solves_agree(monkeypatch, n, closed):
    if closed and n < 3:
        pytest.skip("a closed curve needs three keys")
    points = random_points(n + 7, n, 3)
    rng = np.random.default_rng(n)
    ends = [{}] if closed else [{}, {"start_tangent": rng.normal(size=3)}]
    ends += (
        [] if closed else [{"start_tangent": rng.normal(size=3), "end_tangent": rng.normal(size=3)}]
    )
    for end in ends:
        dense = solvers.natural_spline_tangents(points, closed=closed, **end)
        monkeypatch.setattr(solvers, "_DENSE_KEYS", 0)
        banded = solvers.natural_spline_tangents(points, closed=closed, **end)
        monkeypatch.undo()
        assert close(banded, dense), end


@pytest.mark.parametrize("n", [257, 287, 288, 289, 319, 320, 321, 4_129])
@pytest.mark.parametrize("dim", [2, 3])
def test_banded_solve_at_block_boundaries_matches_scipy_tangents(n, dim):
    """The banded solve works in blocks of 32 keys, the first and last ones ragged: every
    key's tangent against scipy's, open (natural and clamped ends) and closed."""
    points = random_points(n + dim, n, dim)
    knots = np.arange(n, dtype=float)
    rng = np.random.default_rng(n)
    start, end = rng.normal(size=dim), rng.normal(size=dim)
    cases = [
        ({}, CubicSpline(knots, points, bc_type="natural")),
        (
            {"start_tangent": start, "end_tangent": end},
            CubicSpline(knots, points, bc_type=((1, start), (1, end))),
        ),
        (
            {"start_tangent": start},
            CubicSpline(knots, points, bc_type=((1, start), (2, np.zeros(dim)))),
        ),
    ]
    for ends, reference in cases:
        tangents = solvers.natural_spline_tangents(points, **ends)
        assert close(tangents, reference(knots, 1)), ends
    with np.errstate(under="ignore"):  # scipy's periodic solve underflows (harmlessly)
        periodic = CubicSpline(
            np.arange(n + 1.0), np.vstack([points, points[:1]]), bc_type="periodic"
        )
    assert close(solvers.natural_spline_tangents(points, closed=True), periodic(knots, 1))


@pytest.mark.parametrize("closed", [False, True])
def test_banded_solve_writes_into_strided_out_and_reads_strided_points(closed):
    """The blocks' solutions go straight into ``out`` (a column block of per-key records);
    points given as a strided or column-major array give the same tangents."""
    points = random_points(7, 1_000, 3)
    expected = solvers.natural_spline_tangents(points, closed=closed)
    records = np.full((1_000, 2, 3), 7.0)
    solvers.natural_spline_tangents(points, closed=closed, out=records[:, 1])
    np.testing.assert_array_equal(records[:, 1], expected)
    np.testing.assert_array_equal(records[:, 0], 7.0)  # the other field untouched
    for given in (np.asfortranarray(points), np.repeat(points, 2, axis=0)[::2]):
        np.testing.assert_array_equal(
            solvers.natural_spline_tangents(given, closed=closed), expected
        )
    curve = sp.NaturalCubicSpline(np.asfortranarray(points), closed=closed)
    np.testing.assert_array_equal(curve.points, points)
    np.testing.assert_array_equal(curve.tangents_out, expected)


def test_scratch_reuse_does_not_leak_between_solves():
    """Two long curves solved in turn share scratch buffers; neither sees the other."""
    a, b = random_points(1, 2_000, 3), random_points(2, 700, 2)
    first = sp.NaturalCubicSpline(a).tangents_out.copy()
    sp.NaturalCubicSpline(b)
    again = sp.NaturalCubicSpline(a).tangents_out
    np.testing.assert_array_equal(first, again)
    knots = np.arange(700)
    assert close(
        sp.NaturalCubicSpline(b).evaluate(knots[:-1] + 0.3),
        CubicSpline(knots, b, bc_type="natural")(knots[:-1] + 0.3),
    )


@pytest.mark.parametrize("rows", [1, 127, 128, 129, 1_000])
def test_small_products_equal_one_matmul(rows):
    rng = np.random.default_rng(rows)
    a, b = rng.normal(size=(rows, 12)), rng.normal(size=(12, 48))
    out = np.empty((rows, 48))
    assert solvers.small_products(a, b, out) is out
    np.testing.assert_allclose(out, a @ b, rtol=1e-14, atol=1e-13)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_blocked_and_few_parameter_paths_agree(name, dim):
    """Above 8192 parameters evaluate goes one coordinate at a time, block by block."""
    curve = curves(dim)[name]
    t = np.random.default_rng(7).permutation(np.linspace(0, curve.segments, 9_000))
    for nu in range(4):
        whole = curve.evaluate(t, nu)
        pieces = np.vstack([curve.evaluate(t[i : i + 3000], nu) for i in range(0, 9_000, 3000)])
        assert close(whole, pieces)
        assert close(whole[::301], textbook(curve, t[::301], nu))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_few_parameters_on_a_curve_too_big_for_the_cache(monkeypatch, name, dim):
    """Up to 2¹⁰ parameters gather whole segments when the tables would not stay in cache
    (curves over 10⁴ keys); here every curve counts as big."""
    monkeypatch.setattr(curve_module, "_CACHED_TABLE_BYTES", 0)
    curve = curves(dim)[name]
    assert not curve._tables_cached
    for nu in range(4):
        for order, t in parameters(curve.segments, nu).items():
            assert close(curve.evaluate(t, nu), textbook(curve, t, nu)), (order, nu)
    wide = np.zeros((7, dim + 2))
    t = np.linspace(0, curve.segments, 7)
    curve.evaluate(t, out=wide[:, 1:-1])
    assert close(wide[:, 1:-1], textbook(curve, t, 0)) and not wide[:, [0, -1]].any()


def test_few_parameter_path_keeps_the_callers_array_and_reuses_nothing():
    """The in-place Horner of few parameters works on its own gathered copy: the curve's
    tables and the caller's parameters stay as they were, call after call."""
    curve = curves(3)["natural"]
    t = np.linspace(0, curve.segments, 50)
    t.setflags(write=False)
    first = curve.evaluate(t, 1)
    for _ in range(3):
        np.testing.assert_array_equal(curve.evaluate(t, 1), first)
    assert close(first, textbook(curve, t, 1))


@pytest.mark.parametrize("n", [2, 3, 4, 40])
@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize(
    "tcb", [(0.0, 0.0, 0.0), (0.3, -0.2, 0.4), (-0.5, 0.9, -0.7), (1.0, 0.0, 0.0), (0, 0, -1)]
)
def test_kochanek_bartels_four_point_form_matches_its_hermite_form(n, closed, tcb):
    """One t, b, c: sampled as U · M_KB · keys (phantom ends); per key: Hermite records."""
    if closed and n < 3:
        pytest.skip("a closed curve needs three keys")
    points = random_points(n, n, 3)
    rng = np.random.default_rng(n)
    ends = (
        [{}]
        if closed
        else [
            {},
            {
                "ends": "clamped",
                "start_tangent": rng.normal(size=3),
                "end_tangent": rng.normal(size=3),
            },
        ]
    )
    t = np.linspace(0, n if closed else n - 1, 301)
    for end in ends:
        scalar = sp.KochanekBartelsSpline(points, *tcb, closed=closed, **end)
        per_key = sp.KochanekBartelsSpline(
            points, *(np.full(n, x, dtype=float) for x in tcb), closed=closed, **end
        )
        for nu in range(4):
            assert close(scalar.evaluate(t, nu), per_key.evaluate(t, nu)), (end, nu)
        assert close(scalar.sample(7), per_key.sample(7))
        np.testing.assert_allclose(scalar.tangents_in, per_key.tangents_in, atol=1e-12)
        np.testing.assert_allclose(scalar.tangents_out, per_key.tangents_out, atol=1e-12)
        assert close(scalar.geometry(), per_key.geometry())
        np.testing.assert_array_equal(scalar.basis, sp.HERMITE)
