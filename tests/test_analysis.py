"""splines.analysis against independent references: scipy, closed forms, hand-built joints."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize_scalar
from scipy.spatial import ConvexHull

from splines import analysis
from splines.analysis import (
    Joint,
    arc_length,
    arc_length_parameters,
    closest_parameter,
    continuity,
    convex_hull,
    frames,
    segment_lengths,
)


@pytest.fixture(autouse=True)
def _raise_on_float_errors():
    # Silent NaNs / overflows in the analysis must fail the test.
    with np.errstate(all="raise"):
        yield


# -- helpers (independent of the library) ----------------------------------------------


def hermite_coeffs(p0, p1, m0, m1) -> np.ndarray:
    """Power-basis rows of one Hermite segment, written out from H0..H3."""
    p0, p1, m0, m1 = (np.asarray(x, dtype=float) for x in (p0, p1, m0, m1))
    return np.stack([2 * p0 - 2 * p1 + m0 + m1, -3 * p0 + 3 * p1 - 2 * m0 - m1, m0, p0])


def bezier_coeffs(b0, b1, b2, b3) -> np.ndarray:
    b0, b1, b2, b3 = (np.asarray(x, dtype=float) for x in (b0, b1, b2, b3))
    return np.stack([b3 - 3 * b2 + 3 * b1 - b0, 3 * b2 - 6 * b1 + 3 * b0, 3 * b1 - 3 * b0, b0])


def scipy_coeffs(spline: CubicSpline) -> np.ndarray:
    """(segments, 4, dim) from a PPoly on x = 0, 1, 2, ...: c[m, k] multiplies (x−k)^(3−m)."""
    return np.transpose(spline.c, (1, 0, 2))


def evaluate(coeffs: np.ndarray, t: float, nu: int = 0) -> np.ndarray:
    k = min(int(np.floor(t)), len(coeffs) - 1)
    u = t - k
    a, b, c, d = coeffs[k]
    return [a * u**3 + b * u**2 + c * u + d, 3 * a * u**2 + 2 * b * u + c, 6 * a * u + 2 * b][nu]


def speed(coeffs: np.ndarray, k: int):
    a, b, c, _ = coeffs[k]
    return lambda u: float(np.linalg.norm(3 * a * u**2 + 2 * b * u + c))


def quad_length(coeffs: np.ndarray, k: int, u1: float = 1.0) -> float:
    return quad(speed(coeffs, k), 0.0, u1, epsabs=1e-14, epsrel=1e-13, limit=200)[0]


def quad_length_to(coeffs: np.ndarray, t: float) -> float:
    k = min(int(np.floor(t)), len(coeffs) - 1)
    return sum(quad_length(coeffs, j) for j in range(k)) + quad_length(coeffs, k, t - k)


def random_coeffs(seed: int, segments: int, dim: int) -> np.ndarray:
    """A C1 Hermite chain through random keys with random tangents."""
    rng = np.random.default_rng(seed)
    keys = rng.uniform(-10, 10, (segments + 1, dim))
    tangents = rng.normal(0, 6, (segments + 1, dim))
    return np.stack(
        [
            hermite_coeffs(keys[k], keys[k + 1], tangents[k], tangents[k + 1])
            for k in range(segments)
        ]
    )


# -- continuity --------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("dim", [2, 3])
def test_scipy_natural_spline_is_c2_everywhere(seed, dim):
    points = np.random.default_rng(seed).uniform(-5, 5, (9, dim))
    coeffs = scipy_coeffs(CubicSpline(np.arange(9), points, bc_type="natural"))
    joints = continuity(coeffs, closed=False)
    assert [j.index for j in joints] == list(range(1, 8))
    assert all((j.parametric, j.geometric) == (2, 2) for j in joints)


def test_scipy_periodic_spline_is_c2_including_the_wrap_joint():
    points = np.random.default_rng(7).uniform(-5, 5, (7, 3))
    points[-1] = points[0]
    coeffs = scipy_coeffs(CubicSpline(np.arange(7), points, bc_type="periodic"))
    joints = continuity(coeffs, closed=True)
    assert [j.index for j in joints] == list(range(6))
    assert all(str(j) == "C2/G2" for j in joints)
    # The same curve read as open has no wrap joint.
    assert [j.index for j in continuity(coeffs, closed=False)] == list(range(1, 6))


def test_hermite_tangents_scaled_differently_are_g1_not_c1():
    p = np.array([[0.0, 0.0], [2.0, 1.0], [3.0, -1.0]])
    m = np.array([1.0, 2.0])
    coeffs = np.stack(
        [hermite_coeffs(p[0], p[1], [1, 0], m), hermite_coeffs(p[1], p[2], 2.5 * m, [0, -1])]
    )
    (joint,) = continuity(coeffs, closed=False)
    assert (joint.index, joint.parametric, joint.geometric) == (1, 0, 1)


def test_kink_and_reversed_tangent_are_g0():
    p0, p1, p2 = [0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 0.0, 1.0]
    kink = np.stack(
        [hermite_coeffs(p0, p1, [1, 0, 0], [1, 0, 0]), hermite_coeffs(p1, p2, [0, 1, 0], [1, 0, 0])]
    )
    reverse = np.stack(
        [
            hermite_coeffs(p0, p1, [1, 0, 0], [1, 1, 0]),
            hermite_coeffs(p1, p2, [-1, -1, 0], [1, 0, 0]),
        ]
    )
    assert str(continuity(kink, closed=False)[0]) == "C0/G0"
    assert str(continuity(reverse, closed=False)[0]) == "C0/G0"


def test_c1_joint_with_a_curvature_jump_is_c1_not_g2():
    p0, p1, p2 = np.array([0.0, 0.0]), np.array([1.0, 0.0]), np.array([2.0, 0.0])
    # Same tangent (1, 0) at the joint; the second segment bends away, the first is straight.
    coeffs = np.stack(
        [hermite_coeffs(p0, p1, [1, 0], [1, 0]), hermite_coeffs(p1, p2 + [0, 1], [1, 0], [1, 0])]
    )
    (joint,) = continuity(coeffs, closed=False)
    assert (joint.parametric, joint.geometric) == (1, 1)


def test_reparameterized_joint_is_g2_not_c1():
    # Continue P_in past u = 1 as P_in(1 + λu) would: equal curvature, other speed, plus a
    # tangential acceleration term μ·P' that changes no curvature.
    incoming = np.array([[1.0, -2.0, 0.5], [0.5, 1.0, 0.0], [1.0, 1.0, 1.0], [0.0, 0.0, 0.0]])
    a, b, c, d = incoming
    position, d1, d2 = a + b + c + d, 3 * a + 2 * b + c, 6 * a + 2 * b
    lam, mu = 1.7, 0.3
    outgoing = np.stack([[0.2, 0.1, -0.4], (lam**2 * d2 + mu * d1) / 2, lam * d1, position])
    (joint,) = continuity(np.stack([incoming, outgoing]), closed=False)
    assert (joint.parametric, joint.geometric) == (0, 2)
    # A perpendicular nudge of the second derivative breaks G2 but not G1.
    normal = np.cross(d1, [0.0, 0.0, 1.0])
    nudged = outgoing.copy()
    nudged[1] += 1e-3 * normal
    (joint,) = continuity(np.stack([incoming, nudged]), closed=False)
    assert (joint.parametric, joint.geometric) == (0, 1)


def test_bezier_joint_with_collinear_points_is_g1():
    b = np.array([[0, 0], [1, 2], [2, 2], [3, 1], [5, -1], [6, 0], [7, 2]], dtype=float)
    # b[2], b[3], b[4] collinear with b[3] between them, unequal spans: G1, not C1.
    coeffs = np.stack([bezier_coeffs(*b[0:4]), bezier_coeffs(*b[3:7])])
    assert str(continuity(coeffs, closed=False)[0]) == "C0/G1"


def test_zero_velocity_uses_the_direction_of_travel():
    # Incoming Bezier with b2 = b3: P'(1) = 0, the curve arrives along b2 − b1 = (1, 0).
    arrive = bezier_coeffs([0, 1], [1, 0], [2, 0], [2, 0])
    leave_on = bezier_coeffs([2, 0], [3, 0], [4, 1], [5, 1])
    leave_back = bezier_coeffs([2, 0], [1, 0.0], [0, -1], [0, -2])
    assert str(continuity(np.stack([arrive, leave_on]), closed=False)[0]) == "C0/G1"
    assert str(continuity(np.stack([arrive, leave_back]), closed=False)[0]) == "C0/G0"


def test_c1_with_zero_velocity_can_be_a_cusp():
    # (u − 1)²·v arrives at the origin moving along −v; u²·v leaves it along +v. Position,
    # velocity (0) and acceleration (2v) all agree, yet the curve reverses: C2 but G0.
    v = np.array([1.0, 1.0])
    inward = np.stack([0 * v, v, -2 * v, v])
    outward = np.stack([0 * v, v, 0 * v, 0 * v])
    (joint,) = continuity(np.stack([inward, outward]), closed=False)
    assert (joint.parametric, joint.geometric) == (2, 0)


def test_positions_that_differ_report_minus_one():
    coeffs = np.stack(
        [
            hermite_coeffs([0, 0], [1, 0], [1, 0], [1, 0]),
            hermite_coeffs([1, 1e-6], [2, 0], [1, 0], [1, 0]),
        ]
    )
    (joint,) = continuity(coeffs, closed=False)
    assert (joint.parametric, joint.geometric, str(joint)) == (-1, -1, "C-1/G-1")


@pytest.mark.parametrize("scale", [1e-6, 1.0, 1e6])
def test_continuity_is_scale_and_translation_invariant(scale):
    base = scipy_coeffs(CubicSpline(np.arange(6), np.random.default_rng(3).uniform(0, 1, (6, 2))))
    kinked = base.copy()
    # Turn the start tangent of segment 3 (a kink at joint 3), keeping its end point and
    # end tangent (a curvature jump at joint 4): δa = δc, δb = −2δc.
    delta = kinked[3, 2] * [0.0, 0.3]
    kinked[3] += np.stack([delta, -2 * delta, delta, 0 * delta])
    scaled = kinked * scale
    scaled[:, 3] += 1e3 * scale  # translate the positions (row d)
    reports = [(j.parametric, j.geometric) for j in continuity(scaled, closed=False)]
    assert reports == [(2, 2), (2, 2), (0, 0), (1, 1)]


def test_continuity_degenerate_counts_and_errors():
    one = hermite_coeffs([0, 0], [1, 1], [1, 0], [0, 1])[None]
    assert continuity(one, closed=False) == []
    assert [j.index for j in continuity(one, closed=True)] == [0]
    assert str(Joint(index=2, parametric=1, geometric=2)) == "C1/G2"
    bad = np.zeros((2, 4, 2))
    bad[1, 2, 0] = np.nan
    with pytest.raises(ValueError, match=r"coeffs\[1, 2, 0\]"):
        continuity(bad, closed=False)
    with pytest.raises(ValueError, match="shape"):
        continuity(np.zeros((2, 3, 2)), closed=False)
    with pytest.raises(ValueError, match="rtol"):
        continuity(one, closed=False, rtol=0.0)


# -- arc length -------------------------------------------------------------------------


def test_straight_line_with_varying_speed_has_its_chord_length():
    direction = np.array([3.0, -4.0, 12.0])  # |direction| = 13
    # P(u) = (u³ + u) · direction, monotone, from 0 to 2·direction.
    coeffs = np.stack([direction, 0 * direction, direction, 0 * direction])[None]
    assert arc_length(coeffs) == pytest.approx(26.0, rel=1e-14)


def test_parabola_closed_form():
    coeffs = np.array([[[0, 0], [0, 1], [1, 0], [0, 0]]], dtype=float) * 3.0  # 3·(u, u²)
    # ∫₀¹ |(3, 6u)| du = 3 · (2√5 + asinh 2) / 4
    assert arc_length(coeffs) == pytest.approx(3 * (2 * np.sqrt(5) + np.arcsinh(2)) / 4, rel=1e-13)


def test_planar_cusp_closed_form():
    # P(u) = ((u − ½)², (u − ½)³): P' = 0 at u = ½, where |P'| = |v|·√(4 + 9v²) has a kink.
    a = np.array([0.0, 1.0])
    b = np.array([1.0, -1.5])
    c = np.array([-1.0, 0.75])
    d = np.array([0.25, -0.125])
    exact = (2 / 27) * (6.25**1.5 - 8.0)
    assert arc_length(np.stack([a, b, c, d])[None]) == pytest.approx(exact, rel=1e-11)


@pytest.mark.parametrize("seed,dim", [(0, 2), (1, 3), (2, 3)])
def test_segment_lengths_match_scipy_quad(seed, dim):
    coeffs = random_coeffs(seed, 12, dim)
    reference = np.array([quad_length(coeffs, k) for k in range(len(coeffs))])
    lengths = segment_lengths(coeffs)
    assert lengths.shape == (12,)
    np.testing.assert_allclose(lengths, reference, rtol=0, atol=1e-10 * reference.sum())
    assert arc_length(coeffs) == pytest.approx(reference.sum(), rel=1e-10)


def test_zero_length_segment_and_invariance():
    coeffs = random_coeffs(4, 3, 2)
    point = coeffs[1, 3]
    flat = np.stack([np.zeros(2), np.zeros(2), np.zeros(2), point])
    with_flat = np.concatenate([coeffs[:1], flat[None], coeffs[1:]])
    lengths = segment_lengths(with_flat)
    assert lengths[1] == 0.0
    assert lengths.sum() == pytest.approx(arc_length(coeffs), rel=1e-12)
    moved = coeffs * 1e4
    moved[:, 3] += 5e6
    assert arc_length(moved) == pytest.approx(1e4 * arc_length(coeffs), rel=1e-11)


# -- arc-length parameters --------------------------------------------------------------


@pytest.mark.parametrize("seed,dim", [(0, 2), (5, 3)])
def test_arc_length_parameters_are_equally_spaced(seed, dim):
    coeffs = random_coeffs(seed, 6, dim)
    t = arc_length_parameters(coeffs, 13)
    total = sum(quad_length(coeffs, k) for k in range(len(coeffs)))
    assert t[0] == 0.0 and t[-1] == 6.0
    assert np.all(np.diff(t) > 0)
    travelled = np.array([quad_length_to(coeffs, float(x)) for x in t])
    np.testing.assert_allclose(travelled, np.linspace(0, total, 13), rtol=0, atol=1e-9 * total)


def test_arc_length_parameters_across_a_cusp_and_a_zero_length_segment():
    cusp = np.array([[0.0, 1.0], [1.0, -1.5], [-1.0, 0.75], [0.25, -0.125]])
    end = cusp.sum(axis=0)
    flat = np.stack([np.zeros(2), np.zeros(2), np.zeros(2), end])
    tail = hermite_coeffs(end, end + [1.0, 0.5], [0.0, 1.0], [1.0, 0.0])
    coeffs = np.stack([cusp, flat, tail])
    t = arc_length_parameters(coeffs, 21)
    total = sum(quad_length(coeffs, k) for k in (0, 2))
    travelled = np.array([quad_length_to(coeffs, float(x)) for x in t])
    np.testing.assert_allclose(travelled, np.linspace(0, total, 21), rtol=0, atol=1e-9 * total)
    assert np.all(np.diff(t) >= 0)


def test_arc_length_parameters_edge_cases():
    point = np.zeros((2, 4, 3))
    np.testing.assert_array_equal(arc_length_parameters(point, 3), [0.0, 1.0, 2.0])
    line = np.array([[[0, 0], [0, 0], [2, 0], [0, 0]]], dtype=float)
    np.testing.assert_allclose(arc_length_parameters(line, 5), [0, 0.25, 0.5, 0.75, 1.0])
    for count in (1, 2.5, True, 0):
        with pytest.raises(ValueError, match="count"):
            arc_length_parameters(line, count)


# -- closest point ----------------------------------------------------------------------


def reference_closest(coeffs: np.ndarray, q: np.ndarray) -> float:
    """Smallest distance: a dense scan per segment refined by scipy's bounded minimizer."""
    best = np.inf
    grid = np.linspace(0, 1, 401)
    for k in range(len(coeffs)):
        points = np.array(
            [evaluate(coeffs, k + u) for u in grid[:-1]] + [evaluate(coeffs, k + 1.0)]
        )
        i = int(np.argmin(np.linalg.norm(points - q, axis=1)))
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, 400)]
        a, b, c, d = coeffs[k]

        def distance(u, a=a, b=b, c=c, d=d):
            return float(np.linalg.norm(((a * u + b) * u + c) * u + d - q))

        result = minimize_scalar(
            distance, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12}
        )
        best = min(best, result.fun, distance(0.0), distance(1.0))
    return best


@pytest.mark.parametrize("seed,dim", [(0, 2), (1, 2), (2, 3), (3, 3)])
def test_closest_point_matches_scipy_minimizer(seed, dim):
    coeffs = random_coeffs(seed, 5, dim)
    rng = np.random.default_rng(100 + seed)
    for q in rng.uniform(-14, 14, (4, dim)):
        t, point = closest_parameter(coeffs, q)
        assert 0.0 <= t <= 5.0
        np.testing.assert_allclose(point, evaluate(coeffs, t), atol=1e-12)
        found = np.linalg.norm(point - q)
        assert found == pytest.approx(reference_closest(coeffs, q), abs=1e-9)


def test_closest_point_on_the_curve_and_on_low_degree_segments():
    coeffs = random_coeffs(9, 4, 3)
    target = evaluate(coeffs, 2.37)
    t, point = closest_parameter(coeffs, target)
    assert t == pytest.approx(2.37, abs=1e-9)
    np.testing.assert_allclose(point, target, atol=1e-10)
    # A straight segment (a = b = 0: the quintic degenerates to degree 1) and a parabola (a = 0).
    line = np.array([[[0, 0], [0, 0], [4, 2], [1, 1]]], dtype=float)
    t, point = closest_parameter(line, np.array([3.0, 4.0]))
    # Projection of (2, 3) on (4, 2): u = (8 + 6) / 20.
    assert t == pytest.approx(0.7, abs=1e-13)
    parabola = np.array([[[0, 0], [0, 1], [1, 0], [0, 0]]], dtype=float)
    t, point = closest_parameter(parabola, np.array([0.0, 1.0]))
    assert t == pytest.approx(np.sqrt(0.5), abs=1e-13)
    # Beyond the end: the end point.
    t, point = closest_parameter(parabola, np.array([5.0, 5.0]))
    assert t == 1.0


def test_closest_point_errors():
    coeffs = random_coeffs(0, 2, 2)
    with pytest.raises(ValueError, match=r"q: expected shape \(2,\)"):
        closest_parameter(coeffs, np.zeros(3))
    with pytest.raises(ValueError, match=r"q\[1\]"):
        closest_parameter(coeffs, [0.0, np.inf])


# -- frames -----------------------------------------------------------------------------


def assert_orthonormal(tangent, normal, binormal):
    for v in (tangent, normal, binormal):
        np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", tangent, normal), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.cross(tangent, normal), binormal, atol=1e-12)


def test_planar_curve_with_inflections_keeps_binormal_and_does_not_flip():
    # An S through an inflection: the Frenet normal flips there; the RMF must not.
    keys = np.array([[0, 0], [1, 1], [2, 0], [3, -1], [4, 0]], dtype=float)
    coeffs = scipy_coeffs(CubicSpline(np.arange(5), keys, bc_type="natural"))
    t = np.linspace(0, 4, 401)
    tangent, normal, binormal = frames(coeffs, t)
    assert_orthonormal(tangent, normal, binormal)
    np.testing.assert_array_equal(binormal[:, :2], 0.0)  # exactly out of the plane
    np.testing.assert_allclose(binormal[:, 2], 1.0, rtol=0, atol=1e-15)
    velocity = np.array([evaluate(coeffs, x, 1) for x in t])
    np.testing.assert_allclose(tangent[:, :2], velocity / np.linalg.norm(velocity, axis=1)[:, None])
    assert np.all(np.einsum("ij,ij->i", normal[1:], normal[:-1]) > 0.99)


def test_tilted_planar_curve_keeps_the_plane_normal_as_binormal():
    keys2 = np.random.default_rng(1).uniform(-3, 3, (6, 2))
    plane = np.linalg.qr(np.random.default_rng(2).normal(size=(3, 3)))[0]
    keys3 = keys2 @ plane[:, :2].T + [1.0, 2.0, 3.0]
    coeffs = scipy_coeffs(CubicSpline(np.arange(6), keys3, bc_type="natural"))
    tangent, normal, binormal = frames(coeffs, np.linspace(0, 5, 201))
    assert_orthonormal(tangent, normal, binormal)
    np.testing.assert_allclose(binormal, np.tile(binormal[0], (201, 1)), atol=1e-12)
    assert abs(abs(binormal[0] @ plane[:, 2]) - 1.0) < 1e-12


def test_planar_closed_form_agrees_with_the_stepped_rmf_of_a_nearly_planar_curve():
    """Planar curves skip the stepping; a curve lifted 1e-7 off its plane is stepped by
    double reflection from t = 0, and must give the same frames to about that lift."""
    keys2 = np.random.default_rng(4).uniform(-3, 3, (7, 2))
    planar = np.concatenate([keys2, np.zeros((7, 1))], axis=1)
    lifted = planar.copy()
    lifted[:, 2] = 1e-7 * np.random.default_rng(5).normal(size=7)
    t = np.linspace(0, 6, 97)
    closed_form = frames(scipy_coeffs(CubicSpline(np.arange(7), planar, bc_type="natural")), t)
    coeffs = scipy_coeffs(CubicSpline(np.arange(7), lifted, bc_type="natural"))
    assert analysis._plane_normal(coeffs, False) is None  # really takes the stepped path
    stepped = frames(coeffs, t)
    np.testing.assert_allclose(stepped[0], closed_form[0], atol=1e-6)  # the tangents
    # Rotation-minimizing frames along one curve differ by a constant turn about the
    # tangent (whatever normal each one started from): the angle between them is fixed.
    tangent, a, b = closed_form[0], closed_form[1], stepped[1]
    angle = np.arctan2(np.einsum("ij,ij->i", np.cross(a, b), tangent), np.einsum("ij,ij->i", a, b))
    assert np.ptp(np.unwrap(angle)) < 1e-5


def test_straight_line_frames_are_constant():
    d = np.array([1.0, 2.0, 2.0])
    coeffs = np.stack([np.stack([0 * d, d, d, 0 * d]), np.stack([0 * d, 0 * d, 3 * d, 2 * d])])
    tangent, normal, binormal = frames(coeffs, np.linspace(0, 2, 50))
    assert_orthonormal(tangent, normal, binormal)
    for v in (tangent, normal, binormal):
        np.testing.assert_allclose(v, np.tile(v[0], (50, 1)), atol=1e-13)
    np.testing.assert_allclose(tangent[0], d / 3, atol=1e-15)


def helix_coeffs(turns: int, keys_per_turn: int, radius: float, pitch: float) -> np.ndarray:
    """Hermite segments through points of (r cos θ, r sin θ, pitch·θ) with exact tangents."""
    theta = np.linspace(0, 2 * np.pi * turns, turns * keys_per_turn + 1)
    step = theta[1] - theta[0]
    p = np.stack([radius * np.cos(theta), radius * np.sin(theta), pitch * theta], axis=1)
    m = step * np.stack([-radius * np.sin(theta), radius * np.cos(theta), 0 * theta + pitch], 1)
    return np.stack([hermite_coeffs(p[k], p[k + 1], m[k], m[k + 1]) for k in range(len(p) - 1)])


def test_helix_frames_match_an_ode_reference_and_the_analytic_rmf():
    radius, pitch, per_turn = 2.0, 0.5, 24
    coeffs = helix_coeffs(2, per_turn, radius, pitch)
    t = np.linspace(0, len(coeffs), 97)
    tangent, normal, binormal = frames(coeffs, t)
    assert_orthonormal(tangent, normal, binormal)

    # Independent reference on the same cubic: integrate dr/dt = −(r·T') T (the RMF ODE).
    def rhs(x, r):
        d1, d2 = evaluate(coeffs, x, 1), evaluate(coeffs, x, 2)
        s = np.linalg.norm(d1)
        unit = d1 / s
        dt = (d2 - (d2 @ unit) * unit) / s
        return -(r @ dt) * unit

    # NB: the Hermite pieces are only C1, so T' (the right-hand side) jumps at every joint and
    # one solve across them loses accuracy there; integrate segment by segment instead,
    # restarting at each joint with the state carried over.
    reference = np.empty_like(normal)
    state = normal[0]
    for k in range(len(coeffs)):
        inside = (t >= k) & (t <= k + 1)
        with np.errstate(under="ignore"):  # scipy's solvers compute nextafter(0) on a first step
            piece = solve_ivp(rhs, (k, k + 1), state, method="DOP853", dense_output=True,
                              rtol=1e-12, atol=1e-13)
        reference[inside] = piece.sol(t[inside]).T
        state = piece.y[:, -1]
    np.testing.assert_allclose(normal, reference, atol=1e-8)

    # Analytic RMF of the true helix: the normal turns against the Frenet normal by
    # φ = −τ·s, τ = pitch / (r² + pitch²), s = √(r² + pitch²)·θ. Compare up to the
    # cubic's approximation error.
    theta = t * 2 * np.pi / per_turn
    frenet_n = np.stack([-np.cos(theta), -np.sin(theta), 0 * theta], axis=1)
    frenet_b = np.cross(tangent, frenet_n)
    phi = np.arctan2(normal[0] @ frenet_b[0], normal[0] @ frenet_n[0])
    phi = phi - pitch / np.sqrt(radius**2 + pitch**2) * theta
    analytic = np.cos(phi)[:, None] * frenet_n + np.sin(phi)[:, None] * frenet_b
    np.testing.assert_allclose(normal, analytic, atol=1e-4)


def test_frames_do_not_depend_on_the_other_parameters_asked_for():
    coeffs = helix_coeffs(1, 6, 1.0, 0.3)
    alone = frames(coeffs, [4.3])
    among = frames(coeffs, np.r_[np.linspace(0, 6, 37), 4.3])
    for a, b in zip(alone, among, strict=True):
        np.testing.assert_allclose(a[0], b[-1], atol=1e-7)


def test_frames_errors():
    coeffs = random_coeffs(0, 3, 3)
    with pytest.raises(ValueError, match=r"t\[1\] = 3.5"):
        frames(coeffs, [0.0, 3.5])
    with pytest.raises(ValueError, match="dim = 4"):
        frames(np.zeros((1, 4, 4)), [0.0])


# -- convex hull ------------------------------------------------------------------------


def scipy_hull_from_lowest(points: np.ndarray) -> list[int]:
    vertices = list(ConvexHull(points).vertices)  # counter-clockwise in 2D
    start = min(vertices, key=lambda i: (points[i, 0], points[i, 1]))
    i = vertices.index(start)
    return vertices[i:] + vertices[:i]


@pytest.mark.parametrize("seed,n", [(0, 5), (1, 50), (2, 400), (3, 3000)])
def test_hull_matches_scipy(seed, n):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(n, 2)) if seed % 2 else rng.uniform(-1, 1, (n, 2))
    assert convex_hull(points).tolist() == scipy_hull_from_lowest(points)


def test_hull_of_points_on_a_circle_and_inside():
    angles = np.random.default_rng(4).permutation(np.linspace(0, 2 * np.pi, 64, endpoint=False))
    ring = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    inner = np.random.default_rng(5).uniform(-0.5, 0.5, (200, 2))
    points = np.concatenate([inner, ring])
    hull = convex_hull(points)
    assert hull.tolist() == scipy_hull_from_lowest(points)
    assert set(hull.tolist()) == set(range(200, 264))


def test_hull_drops_collinear_edge_points_and_duplicates():
    grid = np.stack(np.meshgrid(np.arange(5.0), np.arange(4.0)), axis=-1).reshape(-1, 2)
    points = np.concatenate([grid, grid[::-1]])  # every point twice
    hull = convex_hull(points)
    assert points[hull].tolist() == [[0, 0], [4, 0], [4, 3], [0, 3]]
    assert hull.tolist() == [0, 4, 19, 15]  # the first of each duplicate pair
    x, y = points[hull].T
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) == 12.0  # CCW: positive area


def test_hull_degenerate_inputs():
    assert convex_hull([[1.0, 2.0]]).tolist() == [0]
    assert convex_hull([[1.0, 2.0], [1.0, 2.0]]).tolist() == [0]
    assert convex_hull([[3.0, 0.0], [1.0, 2.0]]).tolist() == [1, 0]
    collinear = np.array([[2, 2], [0, 0], [3, 3], [1, 1], [3, 3]], dtype=float)
    assert convex_hull(collinear).tolist() == [1, 2]
    assert convex_hull(np.array([[0, 0], [1, 0], [0, 1], [0, 1]])).dtype == np.int64


def test_hull_errors():
    with pytest.raises(ValueError, match=r"points_2d\[2, 1\]"):
        convex_hull([[0, 0], [1, 0], [0, np.nan]])
    with pytest.raises(ValueError, match="shape"):
        convex_hull(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="shape"):
        convex_hull(np.zeros((0, 2)))


def test_module_exports():
    assert set(analysis.__all__) >= {"continuity", "frames", "convex_hull", "arc_length"}


# -- through the public API of the kinds -------------------------------------------------


def test_kinds_report_their_textbook_continuity():
    import splines as sp

    points = np.random.default_rng(11).uniform(0, 10, (7, 3))
    assert {str(j) for j in sp.NaturalCubicSpline(points).continuity()} == {"C2/G2"}
    closed = sp.NaturalCubicSpline(points, closed=True).continuity()
    assert [j.index for j in closed] == list(range(7))
    assert {str(j) for j in closed} == {"C2/G2"}
    assert {str(j) for j in sp.BSpline(points).continuity()} == {"C2/G2"}
    catmull = sp.CatmullRomSpline(points).continuity()
    assert {(j.parametric, j.geometric) for j in catmull} == {(1, 1)}
    kb = sp.KochanekBartelsSpline(points, continuity=0.4).continuity()
    assert {(j.parametric, j.geometric) for j in kb} == {(0, 0)}
    tangents = np.random.default_rng(12).normal(size=(7, 3))
    scaled = sp.HermiteSpline(points, tangents_in=tangents, tangents_out=3.0 * tangents)
    assert {(j.parametric, j.geometric) for j in scaled.continuity()} == {(0, 1)}


def test_kinds_arc_length_sampling_and_closest_point():
    import splines as sp

    curve = sp.CatmullRomSpline(np.random.default_rng(13).uniform(0, 10, (6, 2)), alpha=0.5)
    coeffs = curve.coefficients()
    total = sum(quad_length(coeffs, k) for k in range(curve.segments))
    assert curve.arc_length() == pytest.approx(total, rel=1e-10)
    t = curve.arc_length_parameters(9)
    np.testing.assert_allclose(curve.sample_by_arc_length(9), curve(t), atol=1e-12)
    travelled = [quad_length_to(coeffs, float(x)) for x in t]
    np.testing.assert_allclose(travelled, np.linspace(0, total, 9), rtol=0, atol=1e-9 * total)
    q = np.array([4.0, 6.0])
    t_near, point = curve.closest_point(q)
    assert np.linalg.norm(point - q) == pytest.approx(reference_closest(coeffs, q), abs=1e-9)
    tangent, normal, binormal = curve.frames(np.linspace(0, curve.segments, 11))
    assert tangent.shape == normal.shape == binormal.shape == (11, 3)
    np.testing.assert_allclose(binormal[:, 2], 1.0, atol=1e-15)
