"""sp.fit and sp.simplify against closed-form curves and an independent distance check.

Every error bound is checked by a dense distance computation written here (the fitted
curve sampled finely, each input point's distance to that polyline, with the polyline's
sagitta as the only slack), never by the fitting code's own error estimate. Key counts
are compared with minima derived here from the geometry (circles) or with a simple
construction that any good fit should beat (cubic Hermite interpolation of a sine).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline
from scipy.optimize import minimize_scalar
from scipy.spatial import cKDTree

import splines as sp
from splines import fitting

# -- the independent distance ----------------------------------------------------------------


def polyline_distance(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance from every point to a polyline: the edges beside its 8 nearest vertices
    (several, so that a vertex repeated, as where a closed curve's samples meet, or a
    nearer edge whose ends are both farther, are not missed)."""
    tree = cKDTree(polyline)
    near, index = tree.query(points, k=min(8, len(polyline)))
    best = near.min(axis=1)
    for column in range(index.shape[1]):
        for first in (index[:, column] - 1, index[:, column]):
            first = np.clip(first, 0, len(polyline) - 2)
            a, b = polyline[first], polyline[first + 1]
            ab = b - a
            length2 = np.einsum("ij,ij->i", ab, ab)
            u = np.einsum("ij,ij->i", points - a, ab) / np.where(length2 > 0, length2, 1.0)
            foot = a + np.clip(u, 0.0, 1.0)[:, None] * ab
            best = np.minimum(best, np.linalg.norm(points - foot, axis=1))
    return best


def curve_distance(curve: sp.Curve, points: np.ndarray, per_segment: int = 256):
    """(distance of every point to the curve, slack): the curve is sampled per segment;
    a chord of a cubic lies within ``max|P''| h² / 8`` of the arc (h the parameter step),
    so the true distance is at least ``distance − slack``."""
    dense = curve.sample(per_segment)
    bezier = curve.to_bezier()
    second = 6.0 * np.linalg.norm(np.diff(bezier, n=2, axis=1), axis=2).max()
    slack = second / (8.0 * per_segment**2)
    return polyline_distance(np.asarray(points, dtype=float), dense), slack


def assert_within(curve: sp.Curve, points: np.ndarray, tolerance: float) -> float:
    distance, slack = curve_distance(curve, points)
    worst = float(distance.max())
    assert worst <= tolerance + slack + 1e-12 * max(1.0, np.abs(points).max()), (
        f"worst distance {worst} > tolerance {tolerance}"
    )
    # The reported deviation is an upper bound on the true distance, and within tolerance.
    assert curve.fit_deviation <= tolerance
    assert worst <= curve.fit_deviation + slack + 1e-9
    return worst


def circle(radius: float, count: int, start: float = 0.0) -> np.ndarray:
    a = start + np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
    return radius * np.column_stack([np.cos(a), np.sin(a)])


# -- minima from the geometry ---------------------------------------------------------------


def best_arc_cubic_error(angle: float) -> float:
    """Least radial error (unit circle) of a G1 cubic over an arc of ``angle``: the
    symmetric cubic with handle length k along the end tangents, k minimizing the worst
    |radius − 1| over dense samples."""
    u = np.linspace(0.0, 1.0, 2001)
    b = np.column_stack([(1 - u) ** 3, 3 * u * (1 - u) ** 2, 3 * u**2 * (1 - u), u**3])
    p0 = np.array([1.0, 0.0])
    p3 = np.array([np.cos(angle), np.sin(angle)])
    t0 = np.array([0.0, 1.0])
    t3 = np.array([np.sin(angle), -np.cos(angle)])

    def worst(k: float) -> float:
        control = np.stack([p0, p0 + k * t0, p3 + k * t3, p3])
        return float(np.abs(np.linalg.norm(b @ control, axis=1) - 1.0).max())

    return minimize_scalar(worst, bounds=(0.0, 2.0), method="bounded").fun


def fewest_bezier_segments_for_circle(radius: float, tolerance: float) -> int:
    n = 2  # one cubic closing on itself cannot be round: its ends meet at a cusp or corner
    while best_arc_cubic_error(2 * np.pi / n) * radius > tolerance:
        n += 1
    return n


def fewest_uniform_keys_for_circle(kind: str, radius: float, tolerance: float) -> int:
    """Keys evenly spaced on a circle (the symmetric optimum), their radius scaled so the
    curve's radius swings evenly about the true one: the fewest keys within tolerance."""
    cls = {"catmull-rom": sp.CatmullRomSpline, "b-spline": sp.BSpline}[kind]
    m = 3
    while True:
        radii = np.linalg.norm(cls(circle(1.0, m), closed=True).sample(64), axis=1)
        error = radius * (radii.max() - radii.min()) / (radii.max() + radii.min())
        if error <= tolerance:
            return m
        m += 1


# -- circles ----------------------------------------------------------------------------------


@pytest.mark.parametrize("tolerance", [0.05, 0.01, 0.001])
def test_circle_bezier_uses_the_fewest_segments(tolerance):
    points = circle(100.0, 2000)
    curve = sp.fit(points, tolerance=tolerance, closed=True)
    assert isinstance(curve, sp.BezierSpline) and curve.closed
    assert_within(curve, points, tolerance)
    fewest = fewest_bezier_segments_for_circle(100.0, tolerance)
    assert fewest <= curve.segments <= fewest + 1


@pytest.mark.parametrize("kind", ["catmull-rom", "b-spline"])
@pytest.mark.parametrize("tolerance", [0.05, 0.01])
def test_circle_uniform_kinds_near_the_fewest_keys(kind, tolerance):
    points = circle(100.0, 2000)
    curve = sp.fit(points, kind=kind, tolerance=tolerance, closed=True)
    assert curve.kind == kind and curve.closed
    assert_within(curve, points, tolerance)
    fewest = fewest_uniform_keys_for_circle(kind, 100.0, tolerance)
    assert len(curve.points) <= fewest + 2


def test_closed_smooth_loop_is_smooth_at_its_seam():
    points = circle(50.0, 500, start=0.3)
    curve = sp.fit(points, tolerance=0.01, closed=True)
    assert len(curve.points) % 3 == 0  # a closed Bezier spline: 3k control points
    joints = curve.continuity()
    assert len(joints) == curve.segments  # the seam is a joint of a closed curve
    assert all(j.geometric >= 1 for j in joints)


# -- a sine and a cubic -----------------------------------------------------------------------


def hermite_segments_for_sine(amplitude, wavelength, length, tolerance) -> int:
    """Uniform cubic Hermite interpolation with the exact tangents: segments it needs."""
    k = 1
    x = np.linspace(0, length, 4001)
    while True:
        knots = np.linspace(0, length, k + 1)
        w = 2 * np.pi / wavelength
        spline = CubicHermiteSpline(
            knots, amplitude * np.sin(w * knots), amplitude * w * np.cos(w * knots)
        )
        if np.abs(spline(x) - amplitude * np.sin(w * x)).max() <= tolerance:
            return k
        k += 1


def test_sine_bezier_within_tolerance_with_few_segments():
    x = np.linspace(0, 4 * np.pi, 800)
    points = np.column_stack([10 * x, 10 * np.sin(x)])
    curve = sp.fit(points, tolerance=0.01)
    assert_within(curve, points, 0.01)
    np.testing.assert_allclose(curve.points[[0, -1]], points[[0, -1]])  # ends kept
    # A G1 cubic per half wave at most; Hermite interpolation with exact tangents (vertical
    # error only, so an upper bound of the distance) is the yardstick to beat.
    assert curve.segments <= hermite_segments_for_sine(10, 20 * np.pi, 40 * np.pi, 0.01)
    assert curve.segments >= 4  # two waves cannot be less than four cubics at 1e-3


@pytest.mark.parametrize("kind", ["catmull-rom", "cardinal", "b-spline"])
def test_sine_other_kinds_within_tolerance(kind):
    x = np.linspace(0, 4 * np.pi, 800)
    points = np.column_stack([10 * x, 10 * np.sin(x)])
    curve = sp.fit(
        points, kind=kind, tolerance=0.05, **({"tension": 0.2} if kind == "cardinal" else {})
    )
    assert curve.kind == kind
    assert_within(curve, points, 0.05)
    np.testing.assert_allclose(curve.evaluate([0.0, curve.segments]), points[[0, -1]], atol=1e-9)
    assert len(curve.points) < 60


def test_a_cubic_is_one_segment():
    u = np.linspace(-1.5, 1.5, 400)
    points = np.column_stack([u, u**3 - u])
    curve = sp.fit(points, tolerance=1e-3)
    assert curve.segments == 1
    assert_within(curve, points, 1e-3)


def test_helix_in_3d():
    a = np.linspace(0, 4 * np.pi, 600)
    points = np.column_stack([20 * np.cos(a), 20 * np.sin(a), 3 * a])
    for kind in ("bezier", "b-spline"):
        curve = sp.fit(points, kind=kind, tolerance=0.05)
        assert curve.dim == 3
        assert_within(curve, points, 0.05)


# -- corners ---------------------------------------------------------------------------------


def polygon(vertices: np.ndarray, per_side: int, closed: bool) -> np.ndarray:
    ends = np.vstack([vertices, vertices[:1]]) if closed else vertices
    u = np.linspace(0, 1, per_side, endpoint=False)[:, None]
    sides = [a + u * (b - a) for a, b in zip(ends[:-1], ends[1:], strict=True)]
    return np.vstack(sides + ([] if closed else [ends[-1:]]))


SQUARE = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]])


def test_square_is_four_straight_cubics_meeting_at_the_corners():
    points = polygon(SQUARE, 50, closed=True)
    curve = sp.fit(points, tolerance=0.1, closed=True)
    assert curve.segments == 4
    assert_within(curve, points, 0.1)
    joints = curve.to_bezier()[:, 0]
    assert sorted(map(tuple, joints.round(9))) == sorted(map(tuple, SQUARE))
    assert all(j.geometric == 0 for j in curve.continuity())


def test_open_zigzag_keeps_its_corners_and_its_ends():
    vertices = np.array([[0.0, 0.0], [30.0, 40.0], [60.0, 0.0], [90.0, 40.0]])
    points = polygon(vertices, 40, closed=False)
    curve = sp.fit(points, tolerance=0.05)
    assert curve.segments == 3
    assert_within(curve, points, 0.05)
    np.testing.assert_allclose(curve.to_bezier()[:, 0], vertices[:3], atol=1e-9)


def test_d_shape_corner_between_an_arc_and_a_line():
    a = np.linspace(-np.pi / 2, np.pi / 2, 300)
    arc = 50 * np.column_stack([np.cos(a), np.sin(a)])
    line = np.column_stack([np.zeros(100), np.linspace(50, -50, 100, endpoint=False)])
    points = np.vstack([arc, line[1:]])
    curve = sp.fit(points, tolerance=0.05, closed=True)
    assert_within(curve, points, 0.05)
    starts = curve.to_bezier()[:, 0]
    for corner in ([0.0, -50.0], [0.0, 50.0]):
        assert np.linalg.norm(starts - corner, axis=1).min() < 1e-9
    assert sum(j.geometric == 0 for j in curve.continuity()) == 2


def test_b_spline_corner_is_exact_and_catmull_rom_stays_within_tolerance():
    points = polygon(SQUARE, 50, closed=True)
    bs = sp.fit(points, kind="b-spline", tolerance=0.1, closed=True)
    assert_within(bs, points, 0.1)
    # A triple key at each corner: the curve passes through the corner itself.
    for corner in SQUARE:
        assert (np.linalg.norm(bs.points - corner, axis=1) < 1e-9).sum() == 3
    cr = sp.fit(points, kind="catmull-rom", tolerance=0.1, closed=True)
    assert_within(cr, points, 0.1)
    for corner in SQUARE:
        assert np.linalg.norm(cr.points - corner, axis=1).min() < 1e-9


def test_corner_angle_none_rounds_instead():
    points = polygon(SQUARE, 50, closed=True)
    curve = sp.fit(points, tolerance=0.5, closed=True, corner_angle=None)
    assert_within(curve, points, 0.5)
    assert curve.segments > 4
    assert all(j.geometric >= 1 for j in curve.continuity())


# -- degenerate input ------------------------------------------------------------------------


def test_two_points_are_a_straight_segment():
    curve = sp.fit([[0.0, 0.0], [3.0, 4.0]])
    assert curve.segments == 1
    np.testing.assert_allclose(curve.evaluate(0.5), [1.5, 2.0])
    assert curve.fit_deviation == 0.0


def test_repeated_points_change_nothing():
    x = np.linspace(0, 2 * np.pi, 200)
    points = np.column_stack([10 * x, 10 * np.sin(x)])
    once = sp.fit(points, tolerance=0.01)
    thrice = sp.fit(np.repeat(points, 3, axis=0), tolerance=0.01)
    np.testing.assert_allclose(thrice.points, once.points)


def test_collinear_points_are_one_straight_segment():
    points = np.column_stack([np.linspace(0, 10, 50), np.linspace(0, 5, 50)])
    for kind in fitting.FIT_KINDS:
        curve = sp.fit(points, kind=kind, tolerance=1e-6)
        assert curve.segments == 1, kind
        assert_within(curve, points, 1e-6)


def test_there_and_back_on_a_line_turns_at_the_far_end():
    out = np.column_stack([np.linspace(0, 10, 30), np.zeros(30)])
    points = np.vstack([out, out[-2::-1]])
    curve = sp.fit(points, tolerance=1e-3)
    assert curve.segments == 2
    assert_within(curve, points, 1e-3)
    np.testing.assert_allclose(curve.to_bezier()[1, 0], [10.0, 0.0], atol=1e-12)


def test_closed_input_repeating_its_start_is_the_same_loop():
    points = circle(10.0, 100)
    a = sp.fit(points, tolerance=0.01, closed=True)
    b = sp.fit(np.vstack([points, points[:1]]), tolerance=0.01, closed=True)
    np.testing.assert_allclose(a.points, b.points)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: sp.fit([[0.0, 0.0]]), "points: a fit needs at least 2 points, got 1"),
        (lambda: sp.fit([[1.0, 1.0]] * 5), r"only 1 distinct of 5 points .*points\[0\]"),
        (lambda: sp.fit([[0, 0], [1, 1]], closed=True), "closed fit needs at least 3"),
        (lambda: sp.fit([[0, 0], [1, 1], [0, 0]], closed=True), "only 2 distinct of 3"),
        (lambda: sp.fit([[0, 0], [1, np.nan], [2, 0]]), r"points\[1\]: coordinate 1 is nan"),
        (lambda: sp.fit([[0, 0], [1, 1]], tolerance=0), "tolerance: must be > 0, got 0.0"),
        (lambda: sp.fit([[0, 0], [1, 1]], tolerance=-1), "tolerance: must be > 0"),
        (lambda: sp.fit([[0, 0], [1, 1]], tolerance=np.inf), "tolerance: inf is not finite"),
        (lambda: sp.fit([[0, 0], [1, 1]], kind="natural"), "kind: expected one of"),
        (lambda: sp.fit([[0, 0], [1, 1]], corner_angle=200), "corner_angle: expected degrees"),
        (lambda: sp.fit([[0, 0], [1, 1]], iterations=-1), "iterations: expected a whole"),
        (lambda: sp.fit([[0, 0], [1, 1]], tension=0.5), 'tension: only used with kind="cardinal"'),
        (lambda: sp.fit([0, 1, 2]), r"expected an array of shape \(n, 2\) or \(n, 3\)"),
        (lambda: sp.simplify([[0, 0], [1, 1]], 0.1), "curve: expected a splines curve"),
        (lambda: sp.simplify(sp.BSpline([[0, 0], [1, 1]]), 0), "tolerance: must be > 0"),
    ],
)
def test_bad_input_says_what_and_where(call, message):
    with pytest.raises(ValueError, match=message):
        call()


# -- the linear machinery against the kinds themselves ---------------------------------------


@pytest.mark.parametrize("kind", ["catmull-rom", "cardinal", "b-spline"])
@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("m", [2, 3, 4, 5, 6, 9])
def test_normal_equations_match_a_dense_design_built_by_linearity(kind, closed, m):
    if closed and m < 3:
        pytest.skip("a closed curve needs three keys")
    tension = 0.3 if kind == "cardinal" else 0.0
    make = lambda keys: fitting._make(kind, keys, closed, tension)  # noqa: E731
    segments = make(np.zeros((m, 2))).segments
    t = np.random.default_rng(m).uniform(0, segments, 300)
    # Column j of A is the curve whose keys are all zero but key j = (1, 0).
    design = np.empty((len(t), m))
    for j in range(m):
        keys = np.zeros((m, 2))
        keys[j, 0] = 1.0
        design[:, j] = make(keys).evaluate(t)[:, 0]
    d = np.random.default_rng(m + 1).normal(size=(len(t), 2))
    normal, rhs = fitting._normal_equations(kind, m, closed, tension, t, d)
    np.testing.assert_allclose(normal, design.T @ design, atol=1e-10)
    np.testing.assert_allclose(rhs, design.T @ d, atol=1e-10)


# -- simplify --------------------------------------------------------------------------------


def test_simplify_a_dense_loop_keeps_its_shape():
    dense = sp.CatmullRomSpline(circle(50.0, 60), closed=True)
    lean = sp.simplify(dense, 0.05)
    assert lean.kind == "catmull-rom" and lean.closed
    assert len(lean.points) < len(dense.points) / 3
    # Both ways: the old shape near the new one, and the new near the old.
    old = dense.sample(64)
    new = lean.sample(64)
    assert polyline_distance(old, new).max() <= 0.05 + 1e-6
    assert polyline_distance(new, old).max() <= 0.05 + 1e-6


def test_simplify_keeps_corners_and_returns_the_curve_when_nothing_can_go():
    after = np.roll(SQUARE, -1, axis=0)
    thirds = [SQUARE + (after - SQUARE) * f for f in (0.0, 1 / 3, 2 / 3)]
    square = sp.BezierSpline(np.stack(thirds, axis=1).reshape(-1, 2), closed=True)
    lean = sp.simplify(square, 0.01)
    assert lean.segments == 4
    assert lean.fit_deviation == 0.0
    np.testing.assert_allclose(lean.points, square.points)


def test_simplify_a_bezier_with_a_corner():
    a = np.linspace(0, np.pi, 90)
    arc = np.column_stack([np.cos(a), np.sin(a)]) * 40  # leaves (-40, 0) heading down
    line = np.column_stack([np.linspace(-40, -10, 30), np.zeros(30)])  # ... and turns right
    points = np.vstack([arc, line[1:]])
    dense = sp.fit(points, tolerance=1e-4)  # many cubics, a corner at (-40, 0)
    assert sum(j.geometric == 0 for j in dense.continuity()) == 1
    lean = sp.simplify(dense, 0.1)
    assert lean.segments < dense.segments
    assert polyline_distance(dense.sample(64), lean.sample(64)).max() <= 0.1 + 1e-6
    corners = [j for j in lean.continuity() if j.geometric == 0]
    assert len(corners) == 1
    np.testing.assert_allclose(lean.points[corners[0].index], [-40.0, 0.0], atol=1e-6)


def test_simplify_a_kind_fit_cannot_make_comes_back_as_bezier():
    dense = sp.NaturalCubicSpline(circle(30.0, 80)[:60])
    lean = sp.simplify(dense, 0.05)
    assert lean.kind == "bezier"
    assert polyline_distance(dense.sample(64), lean.sample(64)).max() <= 0.05 + 1e-6


def test_a_tight_fit_of_a_real_coastline_does_not_loop_away_between_points():
    """Found trying `splineview fit coastline.csv --tolerance 0.002` (below the points'
    spacing of up to 0.04): a near-singular least-squares piece got 170-unit handles on a
    0.06-unit stretch, passing its points but looping far away between them."""
    data = np.loadtxt(Path(__file__).parent / "data" / "real" / "coastline-salish-sea.csv",
                      delimiter=",", skiprows=2)
    spacing = float(np.linalg.norm(np.diff(data, axis=0), axis=1).max())
    for tolerance in (0.002, 0.01):
        curve = sp.fit(data, kind="bezier", tolerance=tolerance)
        assert_within(curve, data, tolerance)
        low, high = data.min(axis=0), data.max(axis=0)
        margin = 0.05 * (high - low)
        assert (curve.points >= low - margin).all() and (curve.points <= high + margin).all()
        # Between the points, the curve stays near the polyline through them.
        away = polyline_distance(curve.sample(64), data)
        assert away.max() <= max(4 * tolerance, spacing / 3)


# -- real outlines, every kind open and closed (issue 17) -------------------------------


def ampersand_outline() -> np.ndarray:
    """The outer contour of DejaVu Serif Italic "&" (matplotlib's bundled font, through its
    TextPath), 1000 units high: curved strokes, sharp serifs, long straight edges given by
    their two ends only."""
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextPath

    path = TextPath((0, 0), "&", size=1000,
                    prop=FontProperties(family="DejaVu Serif", style="italic"))
    return max(path.to_polygons(closed_only=True), key=len)[:-1]


def coastline() -> np.ndarray:
    return np.loadtxt(Path(__file__).parent / "data" / "real" / "coastline-salish-sea.csv",
                      delimiter=",", skiprows=2)


def measured_deviation(curve: sp.Curve, points: np.ndarray, tolerance: float) -> float:
    """Largest distance from a point to the curve, from samples at most tolerance / 50
    apart (an upper bound, within (tolerance/100)² / tolerance of the truth)."""
    chord = np.linalg.norm(np.diff(curve.to_bezier(), axis=1), axis=2).sum(axis=1).max()
    per_segment = int(np.ceil(chord / (tolerance / 50)))
    return float(cKDTree(curve.sample(per_segment)).query(points)[0].max())


@pytest.mark.parametrize("closed", [True, False], ids=["closed", "open"])
@pytest.mark.parametrize("kind", sp.FIT_KINDS)
@pytest.mark.parametrize("name, tolerance", [("ampersand", 2.0), ("coastline", 0.02)])
def test_real_outlines_fit_within_tolerance_with_the_deviation_reported(name, tolerance, kind,
                                                                        closed):
    points = ampersand_outline() if name == "ampersand" else coastline()
    extra = {"tension": 0.3} if kind == "cardinal" else {}
    curve = sp.fit(points, kind=kind, tolerance=tolerance, closed=closed, **extra)
    measured = measured_deviation(curve, points, tolerance)
    assert measured <= tolerance * (1 + 1e-3), (len(curve.points), measured)
    assert abs(curve.fit_deviation - measured) <= 0.01 * tolerance, (curve.fit_deviation,
                                                                     measured)
    assert len(curve.points) < len(points)
    if name == "ampersand" and kind != "bezier":
        # No spike (closed Catmull-Rom had keys 200 units out): between the points the
        # curve stays near the outline through them. NB: Bezier pieces answer to the
        # points only and may bulge a few tolerances off a long straight edge.
        outline = np.vstack([points, points[:1]]) if closed else points
        away = polyline_distance(curve.sample(32), outline)
        assert away.max() <= 1.5 * tolerance, away.max()
