"""splines.Surface against independent oracles: scipy's NdBSpline and CubicHermiteSpline,
closed forms (paraboloid, torus, sphere), and the real patch models in ../shared/data."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline, NdBSpline
from scipy.spatial import cKDTree

import splines as sp

RNG = np.random.default_rng(19)


def _grid(pu: int, pv: int, per: int = 7):
    u, v = np.meshgrid(
        np.linspace(0, pu, per * pu + 1), np.linspace(0, pv, per * pv + 1), indexing="ij"
    )
    return u, v


def _ndbspline(knots_u, knots_v, coefficients, u, v, nu=(0, 0)):
    spline = NdBSpline((knots_u, knots_v), coefficients, 3)
    xi = np.stack([u.reshape(-1), v.reshape(-1)], axis=-1)
    return spline(xi, nu=nu).reshape(u.shape + (3,))


def _clamped_bezier_knots(segments: int) -> np.ndarray:
    return np.concatenate([[0.0] * 4, np.repeat(np.arange(1, segments), 3), [segments] * 4])


# -- the tensor product against NdBSpline -----------------------------------------------------


@pytest.mark.parametrize("shape", [(4, 4), (7, 10), (10, 4)])
def test_bezier_against_ndbspline_with_clamped_knots(shape):
    net = RNG.normal(size=shape + (3,))
    s = sp.Surface("bezier", net)
    pu, pv = (shape[0] - 1) // 3, (shape[1] - 1) // 3
    assert s.patches == (pu, pv)
    u, v = _grid(pu, pv)
    ku, kv = _clamped_bezier_knots(pu), _clamped_bezier_knots(pv)
    for nu in [(0, 0), (1, 0), (0, 1), (1, 1), (2, 0), (0, 2)]:
        np.testing.assert_allclose(
            s.evaluate(u, v, nu=nu), _ndbspline(ku, kv, net, u, v, nu), atol=1e-11
        )


def test_open_bspline_against_ndbspline_uniform_knots():
    net = RNG.normal(size=(8, 6, 3))
    s = sp.Surface("b-spline", net, ends="open")
    assert s.patches == (5, 3)
    u, v = _grid(5, 3)
    ku, kv = np.arange(8 + 4) - 3.0, np.arange(6 + 4) - 3.0
    for nu in [(0, 0), (1, 0), (0, 1), (2, 2)]:
        np.testing.assert_allclose(
            s.evaluate(u, v, nu=nu), _ndbspline(ku, kv, net, u, v, nu), atol=1e-11
        )


def test_natural_bspline_is_the_open_one_over_reflected_phantom_rows():
    net = RNG.normal(size=(5, 4, 3))
    padded = np.concatenate([2 * net[:1] - net[1:2], net, 2 * net[-1:] - net[-2:-1]], 0)
    padded = np.concatenate(
        [2 * padded[:, :1] - padded[:, 1:2], padded, 2 * padded[:, -1:] - padded[:, -2:-1]], 1
    )
    s = sp.Surface("b-spline", net)
    assert s.patches == (4, 3)
    u, v = _grid(4, 3)
    ku, kv = np.arange(7 + 4) - 3.0, np.arange(6 + 4) - 3.0
    np.testing.assert_allclose(s.evaluate(u, v), _ndbspline(ku, kv, padded, u, v), atol=1e-11)
    np.testing.assert_allclose(s.evaluate(0.0, 0.0), net[0, 0], atol=1e-12)  # corners interpolated


def test_closed_bspline_against_ndbspline_with_wrapped_coefficients():
    net = RNG.normal(size=(5, 6, 3))
    s = sp.Surface("b-spline", net, closed=(True, True))
    assert s.patches == (5, 6)
    # periodic: control points k-1..k+2 wrap; NdBSpline over coefficients repeated 3 more
    wrapped = np.concatenate([net[-1:], net, net[:2]], 0)
    wrapped = np.concatenate([wrapped[:, -1:], wrapped, wrapped[:, :2]], 1)
    u, v = _grid(5, 6, per=3)
    ku, kv = np.arange(8 + 4) - 3.0, np.arange(9 + 4) - 3.0
    np.testing.assert_allclose(s.evaluate(u, v), _ndbspline(ku, kv, wrapped, u, v), atol=1e-11)


def test_rational_bezier_against_ndbspline_in_homogeneous_coordinates():
    net = RNG.normal(size=(4, 7, 3))
    weights = RNG.uniform(0.3, 3.0, size=(4, 7))
    s = sp.Surface("bezier", net, weights=weights)
    assert s.rational
    u, v = _grid(1, 2)
    ku, kv = _clamped_bezier_knots(1), _clamped_bezier_knots(2)
    h = NdBSpline((ku, kv), np.concatenate([net * weights[..., None], weights[..., None]], -1), 3)
    xi = np.stack([u.reshape(-1), v.reshape(-1)], -1)
    values = h(xi)
    expected = (values[:, :3] / values[:, 3:]).reshape(u.shape + (3,))
    np.testing.assert_allclose(s.evaluate(u, v), expected, atol=1e-11)
    # derivatives by the quotient rule against a central difference of the oracle
    eps = 1e-6
    for axis, nu in ((0, (1, 0)), (1, (0, 1))):
        step = np.zeros(2)
        step[axis] = eps
        # away from patch edges (the rational patches only meet C0 there)
        fraction = xi[:, axis] - np.round(xi[:, axis])
        inside = xi[np.abs(fraction) > 2 * eps]
        plus, minus = h(inside + step), h(inside - step)
        diff = (plus[:, :3] / plus[:, 3:] - minus[:, :3] / minus[:, 3:]) / (2 * eps)
        got = s.evaluate(inside[:, 0], inside[:, 1], nu=nu)
        np.testing.assert_allclose(got, diff, atol=1e-6)


# -- interpolating kinds against CubicHermiteSpline in u, then in v ----------------------------


def _cardinal_tangents(values: np.ndarray, s: float, closed: bool) -> np.ndarray:
    """Cardinal tangents s (p[k+1] - p[k-1]) and, open, the natural ends (P'' = 0)."""
    if closed:
        return s * (np.roll(values, -1, 0) - np.roll(values, 1, 0))
    d = np.empty_like(values)
    d[1:-1] = s * (values[2:] - values[:-2])
    d[0] = (3 * (values[1] - values[0]) - d[1]) / 2
    d[-1] = (3 * (values[-1] - values[-2]) - d[-2]) / 2
    return d


def _hermite_line(values: np.ndarray, t: np.ndarray, s: float, closed: bool) -> np.ndarray:
    """The cardinal curve through ``values`` (n, m) at parameters t, by CubicHermiteSpline."""
    if closed:
        values_ext = np.concatenate([values, values[:1]], 0)
        d = _cardinal_tangents(values, s, True)
        d = np.concatenate([d, d[:1]], 0)
    else:
        values_ext, d = values, _cardinal_tangents(values, s, False)
    x = np.arange(len(values_ext), dtype=float)
    return CubicHermiteSpline(x, values_ext, d, axis=0)(t)


@pytest.mark.parametrize(
    "kind, params, s",
    [("catmull-rom", {}, 0.5), ("cardinal", {"tension": 0.4}, 0.3), ("kochanek-bartels", {}, 0.5)],
)
@pytest.mark.parametrize("closed", [(False, False), (True, False), (False, True)])
def test_cardinal_kinds_against_hermite_in_u_then_v(kind, params, s, closed):
    net = RNG.normal(size=(5, 6, 3))
    surface = sp.Surface(kind, net, closed=closed, **params)
    pu, pv = surface.patches
    assert (pu, pv) == (5 if closed[0] else 4, 6 if closed[1] else 5)
    u = np.linspace(0, pu, 11)
    v = np.linspace(0, pv, 13)
    # In u: every column's curve at each u -> (len(u), cols, 3); then in v along each row.
    along_u = _hermite_line(net, u, s, closed[0])
    expected = np.stack([_hermite_line(row, v, s, closed[1]) for row in along_u])
    uu, vv = np.meshgrid(u, v, indexing="ij")
    np.testing.assert_allclose(surface.evaluate(uu, vv), expected, atol=1e-11)


def test_mixed_kinds_and_natural_against_the_curves_directly():
    net = RNG.normal(size=(7, 5, 3))
    s = sp.Surface(("bezier", "natural"), net)
    assert s.kinds == ("bezier", "natural") and s.patches == (2, 4)
    # The natural direction through the Bezier row points at u: scipy's natural CubicSpline.
    from scipy.interpolate import CubicSpline

    u, v = 1.3, np.linspace(0, 4, 9)
    bern = np.array([(1 - 0.3) ** 3, 3 * 0.3 * (1 - 0.3) ** 2, 3 * 0.3**2 * 0.7, 0.3**3])
    column_points = np.einsum("a,ajx->jx", bern, net[3:7])
    expected = CubicSpline(np.arange(5.0), column_points, bc_type="natural")(v)
    np.testing.assert_allclose(s.evaluate(u, v), expected, atol=1e-12)


# -- closed forms -----------------------------------------------------------------------------


def _paraboloid() -> sp.Surface:
    """z = x² + y² on [-1, 1]²: one bicubic Bezier patch, exactly."""
    c = np.array([1.0, -1.0 / 3.0, -1.0 / 3.0, 1.0])  # x² on [-1, 1] in the cubic Bernstein basis
    x = -1.0 + 2.0 * np.arange(4) / 3.0
    xx, yy = np.meshgrid(x, x, indexing="ij")
    return sp.Surface("bezier", np.dstack([xx, yy, c[:, None] + c[None, :]]))


def test_paraboloid_is_exact_and_its_curvatures_are_the_closed_forms():
    s = _paraboloid()
    u, v = _grid(1, 1, per=12)
    p = s.evaluate(u, v)
    x, y = p[..., 0], p[..., 1]
    np.testing.assert_allclose(x, 2 * u - 1, atol=1e-14)
    np.testing.assert_allclose(p[..., 2], x**2 + y**2, atol=1e-14)
    q = 1 + 4 * x**2 + 4 * y**2
    K, H = s.curvature(u, v)
    np.testing.assert_allclose(K, 4 / q**2, rtol=1e-12)
    np.testing.assert_allclose(H, (2 + 4 * x**2 + 4 * y**2) / q**1.5, rtol=1e-12)
    n = s.normal(u, v)
    np.testing.assert_allclose(
        n, np.dstack([-2 * x, -2 * y, np.ones_like(x)]) / np.sqrt(q)[..., None], atol=1e-13
    )


def test_torus_by_revolve_has_the_closed_form_gaussian_and_mean_curvature():
    R, r = 2.0, 0.5
    torus = sp.revolve(sp.circle((R, 0, 0), r, normal=(0, 1, 0)))
    assert torus.rational and torus.closed == (True, True) and torus.patches == (4, 4)
    u, v = _grid(4, 4, per=5)
    p = torus.evaluate(u, v)
    rho = np.hypot(p[..., 0], p[..., 1])
    np.testing.assert_allclose(np.hypot(rho - R, p[..., 2]), r, atol=1e-14)
    cos_theta = (rho - R) / r
    K, H = torus.curvature(u, v)
    np.testing.assert_allclose(K, cos_theta / (r * (R + r * cos_theta)), atol=1e-12)
    np.testing.assert_allclose(
        np.abs(H), (R + 2 * r * cos_theta) / (2 * r * (R + r * cos_theta)), atol=1e-12
    )


def test_sphere_by_revolve_lies_at_the_radius_and_its_poles_have_normals():
    # the half circle from the south pole over +x to the north pole, in the xz-plane: the
    # circle's arcs at 270°, 0° and 90° (it runs counter-clockwise from +x in the xy-plane)
    ring = sp.circle(radius=3.0)
    points = np.roll(ring.points, -9, 0)[:7]
    weights = np.roll(ring.weights, -9)[:7]
    half = sp.RationalBezierCurve(points[:, [0, 2, 1]], weights)
    assert np.allclose(half.evaluate(0.0), [0, 0, -3]) and np.allclose(
        half.evaluate(2.0), [0, 0, 3]
    )
    sphere = sp.revolve(half)
    u, v = _grid(*sphere.patches, per=6)
    p = sphere.evaluate(u, v)
    np.testing.assert_allclose(np.linalg.norm(p, axis=-1), 3.0, atol=1e-14)
    n = sphere.normal(u, v)  # the poles collapse an edge to a point
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(np.einsum("...i,...i", n, p / 3.0)), 1.0, atol=1e-6)
    K, _ = sphere.curvature(u[:, 1:-1], v[:, 1:-1])
    np.testing.assert_allclose(K[1:-1], 1 / 9.0, rtol=1e-10)


def test_cylinder_by_extrude_and_loft_interpolates_its_curves():
    ring = sp.circle(radius=1.0)
    tube = sp.extrude(ring, (0, 0, 2))
    u, v = _grid(*tube.patches, per=4)
    p = tube.evaluate(u, v)
    np.testing.assert_allclose(np.hypot(p[..., 0], p[..., 1]), 1.0, atol=1e-14)
    np.testing.assert_allclose(p[..., 2], 2 * v, atol=1e-14)
    curves = [
        sp.CatmullRomSpline([[0, 0, z], [1, z * z, z], [2, 0, z], [3, 1, z]])
        for z in (0.0, 1.0, 2.5, 3.0)
    ]
    lofted = sp.loft(curves)
    assert lofted.patches == (3, 3)
    t = np.linspace(0, 3, 7)
    for i, curve in enumerate(curves):
        np.testing.assert_allclose(lofted.evaluate(float(i), t), curve.evaluate(t), atol=1e-12)


def test_sweep_closes_on_a_closed_path_without_a_jump():
    # a non-planar closed path: its RMF comes back turned (holonomy), which sweep takes out
    angle = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    path = sp.BSpline(
        np.column_stack([3 * np.cos(angle), 3 * np.sin(angle), np.sin(2 * angle)]), closed=True
    )
    square = sp.BSpline([[-0.3, -0.3], [-0.3, 0.3], [0.3, 0.3], [0.3, -0.3]], closed=True)
    s = sp.sweep(square, path, per_segment=6)
    corner = s.net[0]  # one profile corner at every station
    steps = np.linalg.norm(np.diff(np.vstack([corner, corner[:1]]), axis=0), axis=1)
    assert steps.max() < 1.5 * np.median(steps)  # the wrap step is like the others
    # each station's profile is perpendicular to the path
    tangent, _, _ = path.frames(np.arange(s.net.shape[1]) / 6)
    offsets = s.net - path.evaluate(np.arange(s.net.shape[1]) / 6)[None]
    assert np.abs(np.einsum("ijx,jx->ij", offsets, tangent)).max() < 1e-12
    turned = sp.sweep(square, path, per_segment=6, twist=90.0)
    assert not np.allclose(turned.net, s.net)


# -- conversions, sampling, isocurves ---------------------------------------------------------


@pytest.mark.parametrize("kind", ["catmull-rom", "b-spline", "natural", "kochanek-bartels"])
def test_to_bezier_patches_evaluate_to_the_surface(kind):
    net = RNG.normal(size=(5, 6, 3))
    s = sp.Surface(kind, net, closed=(False, True))
    patches = s.to_bezier()
    pu, pv = s.patches
    assert patches.shape == (pu, pv, 4, 4, 3)
    assert np.array_equal(s.bezier_weights(), np.ones((pu, pv, 4, 4)))
    a, b = np.meshgrid(np.linspace(0, 1, 5), np.linspace(0, 1, 5), indexing="ij")
    got = sp.bezier_patch_points(a, b, patches.reshape(-1, 4, 4, 3)).reshape(pu, pv, 5, 5, 3)
    i, j = np.meshgrid(np.arange(pu), np.arange(pv), indexing="ij")
    uu = i[:, :, None, None] + a[None, None]
    vv = j[:, :, None, None] + b[None, None]
    np.testing.assert_allclose(got, s.evaluate(uu, vv), atol=1e-12)


def test_sample_is_evaluate_on_the_grid_and_isocurves_are_exact():
    torus = sp.revolve(sp.circle((2, 0, 0), 0.5, normal=(0, 1, 0)))
    grid = torus.sample(per_patch=5)
    assert grid.shape == (21, 21, 3)
    u, v = _grid(4, 4, per=5)
    np.testing.assert_allclose(grid, torus.evaluate(u, v), atol=1e-14)
    iso = torus.isocurve("u", 1.3)
    t = np.linspace(0, 4, 9)
    np.testing.assert_allclose(iso.evaluate(t), torus.evaluate(1.3, t), atol=1e-13)
    net = RNG.normal(size=(6, 5, 3))
    s = sp.Surface("catmull-rom", net)
    iso = s.isocurve("v", 2.25)
    assert isinstance(iso, sp.BezierSpline)
    t = np.linspace(0, s.patches[0], 11)
    np.testing.assert_allclose(iso.evaluate(t), s.evaluate(t, 2.25), atol=1e-12)


# -- continuity -------------------------------------------------------------------------------


def test_continuity_levels_of_seams():
    assert {
        str(seam) for seam in sp.Surface("b-spline", RNG.normal(size=(6, 6, 3))).continuity()
    } == {"C2/G2"}
    cr = sp.Surface("catmull-rom", RNG.normal(size=(5, 5, 3))).continuity()
    assert {seam.parametric for seam in cr} == {1}
    # two Bezier patches with a kink along u = 1: the shared row is G0 only
    x, y = np.meshgrid(np.arange(7.0) / 3, np.arange(4.0) / 3, indexing="ij")
    z = np.where(x > 1, 2 * (x - 1), 0.0)
    seams = sp.Surface("bezier", np.dstack([x, y, z])).continuity()
    assert len(seams) == 1
    seam = seams[0]
    assert (seam.direction, seam.index, seam.patches) == ("u", 1, ((0, 0), (1, 0)))
    assert (seam.parametric, seam.geometric) == (0, 0)
    assert seam.gap < 1e-12 and seam.angle == pytest.approx(np.degrees(np.arctan(2)), rel=1e-9)
    # the same net with a tangent continuous row: C1 / G1 but not G2
    z = np.array([0, 0, 0, 0, 0, 0.2, 1.0])[:, None] + 0 * y  # rows 2, 3, 4 collinear
    smooth = sp.Surface("bezier", np.dstack([x, y, z])).continuity()[0]
    assert (smooth.parametric, smooth.geometric) == (1, 1)
    assert smooth.mismatch > 0.1
    # a closed direction reports its wrap seam
    tube = sp.revolve(sp.BezierSpline([[1, 0], [1, 0.3], [1, 0.6], [1, 1]]))
    assert sorted(seam.index for seam in tube.continuity()) == [0, 1, 2, 3]
    assert all(seam.geometric == 2 for seam in tube.continuity())


# -- errors -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: sp.Surface("bezier", np.zeros((5, 4, 3))), "net: 5 rows along u (bezier)"),
        (lambda: sp.Surface("bezier", np.zeros((4, 4, 2))), "net: expected shape (rows, cols, 3)"),
        (lambda: sp.Surface("hermite", np.zeros((4, 4, 3))), "not a surface kind"),
        (lambda: sp.Surface(("bezier", "nope"), np.zeros((4, 4, 3))), "kind (v): 'nope'"),
        (
            lambda: sp.Surface("bezier", np.zeros((4, 4, 3)), weights=-np.ones((4, 4))),
            "weights[0][0]: is -1.0",
        ),
        (
            lambda: sp.Surface("bezier", np.zeros((4, 4, 3)), weights=np.ones((4, 3))),
            "weights: expected shape (4, 4)",
        ),
        (lambda: sp.Surface("catmull-rom", np.zeros((4, 4, 3)), alpha=0.5), "alpha: surfaces take"),
        (
            lambda: sp.Surface("bezier", np.zeros((4, 4, 3)), tension=1.0),
            "tension: not a parameter",
        ),
        (
            lambda: sp.Surface("b-spline", np.zeros((4, 4, 3)), closed=(True,)),
            "closed: expected a pair",
        ),
    ],
)
def test_errors_name_what_is_wrong(call, message):
    with pytest.raises(ValueError) as error:
        call()
    assert message in str(error.value)


def test_nan_in_the_net_is_located():
    net = np.zeros((4, 7, 3))
    net[3, 1, 2] = np.nan
    with pytest.raises(ValueError, match=r"net\[3\]\[1\]: coordinate 2 is nan"):
        sp.Surface("bezier", net)
    s = sp.Surface("bezier", np.zeros((4, 4, 3)) + np.arange(4)[:, None, None])
    with pytest.raises(ValueError, match=r"u\[0\] = 1.5 is outside \[0, 1\]"):
        s.evaluate(1.5, 0.0)


# -- the real patch models --------------------------------------------------------------------

MODELS = {  # patches and the bounding box of the surface (within 1e-3 of the extremes)
    "teapot": (32, [-3.0, -2.0, 0.0], [3.434, 2.0, 3.15]),
    "teacup": (26, None, None),
    "teaspoon": (16, None, None),
    "gumbo": (128, None, None),
}


@pytest.mark.parametrize("name", sorted(MODELS))
def test_real_models_read_with_unit_normals_everywhere_and_closed_seams(name, shared_data):
    surfaces = sp.read_bpt(shared_data / f"{name}.bpt")
    count, low, high = MODELS[name]
    assert len(surfaces) == count and all(s.patches == (1, 1) for s in surfaces)
    a, b = np.meshgrid(np.linspace(0, 1, 9), np.linspace(0, 1, 9), indexing="ij")
    points = np.stack([s.evaluate(a, b) for s in surfaces])
    normals = np.stack([s.normal(a, b) for s in surfaces])
    assert np.all(np.isfinite(normals))
    np.testing.assert_allclose(np.linalg.norm(normals, axis=-1), 1.0, atol=1e-12)
    # ... and they are the limit of the surface's own normal from inside: against the cross
    # product of central differences of positions a little way in (collapsed edges included)
    inner_a, inner_b = 1e-3 + (1 - 2e-3) * a, 1e-3 + (1 - 2e-3) * b
    h = 1e-6
    for s, n in zip(surfaces, normals, strict=True):
        du = s.evaluate(inner_a + h, inner_b) - s.evaluate(inner_a - h, inner_b)
        dv = s.evaluate(inner_a, inner_b + h) - s.evaluate(inner_a, inner_b - h)
        cross = np.cross(du, dv)
        length = np.linalg.norm(cross, axis=-1)
        ok = length > 1e-12 * np.ptp(s.net.reshape(-1, 3), 0).max() ** 2
        inside = cross[ok] / length[ok, None]
        assert np.all(np.einsum("ij,ij->i", inside, n[ok]) > np.cos(np.radians(3)))
    control = np.stack([s.net for s in surfaces]).reshape(-1, 3)
    lo, hi = points.reshape(-1, 3).min(0), points.reshape(-1, 3).max(0)
    assert np.all(lo >= control.min(0) - 1e-12) and np.all(hi <= control.max(0) + 1e-12)
    if low is not None:
        np.testing.assert_allclose(lo, low, atol=2e-3)
        np.testing.assert_allclose(hi, high, atol=2e-3)
    # Shared edges: every boundary sample that lies on another patch's boundary sample is
    # the same point there to rounding (an independent k-d tree match, not our seam finder).
    boundary = np.concatenate([points[:, 0], points[:, -1], points[:, :, 0], points[:, :, -1]], 1)
    owner = np.repeat(np.arange(count), boundary.shape[1])
    flat = boundary.reshape(-1, 3)
    tree = cKDTree(flat)
    scale = np.ptp(control, 0).max()
    pairs = tree.query_pairs(1e-9 * scale, output_type="ndarray")
    across = pairs[owner[pairs[:, 0]] != owner[pairs[:, 1]]]
    assert len(across) > 0
    assert np.abs(flat[across[:, 0]] - flat[across[:, 1]]).max() <= 1e-12 * scale
    seams = sp.patch_set_seams(surfaces)
    assert seams and max(seam.gap for seam in seams) <= 1e-12 * scale


def test_teapot_seams_are_found_by_shared_coordinates(shared_data):
    surfaces = sp.read_bpt(shared_data / "teapot.bpt")
    seams = sp.patch_set_seams(surfaces)
    # each of the 32 patches has 4 edges; 8 collapse to a point and 4 loops stay open
    # (spout tip, handle ends... ), so most edges pair up with one other.
    joined = {end for seam in seams for end in seam.patches}
    assert len(joined) == 32
    assert all(seam.geometric >= 0 for seam in seams)


def test_bpt_errors_name_file_and_line(tmp_path):
    bad = tmp_path / "bad.bpt"
    points = "\n".join(f"{i % 4} {i // 4} 0" for i in range(16))
    bad.write_text("1\n3 3\n" + points.replace("3 3 0", "3 x 0"))
    with pytest.raises(ValueError, match=r"bad.bpt:18: patch 0 point 15: expected 'x y z'"):
        sp.read_bpt(bad)
    bad.write_text("2\n3 3\n" + points)
    with pytest.raises(ValueError, match=r"bad.bpt:\d+: file ends in patch 1 of 2"):
        sp.read_bpt(bad)
    bad.write_text("1\n2 3\n" + points)
    with pytest.raises(ValueError, match=r"bad.bpt:2: patch 0: expected the degrees '3 3'"):
        sp.read_bpt(bad)


def test_cone_apex_normals_are_each_meridians_limit():
    # a cone z = 1 - r: the apex collapses an edge; the limit normal depends on the meridian
    cone = sp.revolve(sp.BezierSpline([[0, 1], [1 / 3, 2 / 3], [2 / 3, 1 / 3], [1, 0]]))
    v = np.linspace(0, 4, 17)
    n = cone.normal(np.zeros_like(v), v)
    point = cone.evaluate(np.full_like(v, 0.5), v)  # a point on each meridian
    radial = point[:, :2] / np.linalg.norm(point[:, :2], axis=1, keepdims=True)
    expected = np.column_stack([radial, np.ones(len(v))]) / np.sqrt(2)
    np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", n, expected)), 1.0, atol=1e-6)


def test_a_small_patch_of_a_large_net_is_not_taken_for_a_degenerate_one():
    # patch (0, 0): the paraboloid z = (x² + y²) / s shrunk to size s; patch (0, 1) reaches
    # a thousand units away. Degeneracy is judged per patch, so the small one keeps its
    # own normals.
    s = 1e-6
    c = np.array([1.0, -1.0 / 3.0, -1.0 / 3.0, 1.0])
    x = -1.0 + 2.0 * np.arange(4) / 3.0
    xx, yy = np.meshgrid(x, x, indexing="ij")
    small = np.dstack([s * xx, s * yy, s * (c[:, None] + c[None, :])])
    far = small[:, 3:4] + np.array([[[0.0, 300.0, 0.0], [0.0, 600.0, 50.0], [0.0, 1e3, 0.0]]])
    net = np.concatenate([small, far], axis=1)
    surface = sp.Surface("bezier", net)
    u, v = np.meshgrid(np.linspace(0.1, 0.9, 5), np.linspace(0.1, 0.9, 5), indexing="ij")
    p = surface.evaluate(u, v)
    expected = np.dstack([-2 * p[..., 0] / s, -2 * p[..., 1] / s, np.ones_like(u)])
    expected /= np.linalg.norm(expected, axis=-1, keepdims=True)
    np.testing.assert_allclose(surface.normal(u, v), expected, atol=1e-9)


def test_a_pair_gives_each_direction_its_own_parameter():
    # S(u, v): u's curves down every column of the net with u's parameters, then v's
    # curve through their points with v's (the curve classes themselves).
    x, y = np.mgrid[0:5, 0:6].astype(float)
    net = np.dstack([x, y, np.sin(x) * np.cos(y)])
    surface = sp.Surface(("cardinal", "kochanek-bartels"), net, tension=(0.2, -0.6),
                         bias=(0.9, 0.3))
    for u, v in ((0.4, 0.7), (2.5, 4.2), (3.9, 1.1)):
        columns = np.array([sp.CardinalSpline(net[:, j], tension=0.2).evaluate(u)
                            for j in range(net.shape[1])])
        expected = sp.KochanekBartelsSpline(columns, tension=-0.6, bias=0.3).evaluate(v)
        np.testing.assert_allclose(surface.evaluate(u, v), expected, atol=1e-12)
    # b-spline ends per direction: open along u, natural along v
    both = sp.Surface("b-spline", net, ends=("open", "natural"))
    assert both.patches == (2, 5)
    with pytest.raises(ValueError, match=r"net: 6 columns along v \(catmull-rom\): ends"):
        sp.Surface(("b-spline", "catmull-rom"), net, ends="open")
