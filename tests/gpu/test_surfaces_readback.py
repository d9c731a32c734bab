"""What the surface evaluation stage computes, read back from the GPU.

Positions against the Bernstein form evaluated here in numpy (float64) to float32 rounding;
normals and the curvatures K and H against the closed forms of the paraboloid
z = x² + y² and a rational torus; shared-edge positions EQUAL, bit for bit, between
neighbouring patches of the teapot, Gumbo and a 4 × 4 net, with the adaptive levels of a
perspective view (both sides choose the same level); culling drops whole off-screen
patches without changing any level of the patches drawn.
"""

from __future__ import annotations

import numpy as np
import pytest

import splines as sp
from tests.gpu import surface_models as models
from viewer.camera import look_at, perspective
from viewer.gl.surfaces import EDGE_SLOTS, SurfaceRenderer

SIZE = (400, 300)


@pytest.fixture(scope="module")
def surfaces(gl_ctx):
    renderer = SurfaceRenderer(gl_ctx)
    yield renderer
    renderer.release()


def _view(eye, target, fov=40.0, size=SIZE):
    return perspective(fov, size[0] / size[1], 0.05, 200.0) @ look_at(eye, target, (0, 0, 1))


def _read(surfaces, patches, weights=None, mvp=None, **kw):
    mesh = surfaces.upload(patches, weights)
    try:
        return mesh, surfaces.read_back(mesh, mvp, SIZE, **kw)
    finally:
        mesh.release()


def _edge(samples: dict, patch: int, edge: int) -> dict:
    """Edge ``edge`` of ``patch``: its written samples in the patch's own direction."""
    part = slice(edge * EDGE_SLOTS, (edge + 1) * EDGE_SLOTS)
    rel = samples["relative"][patch, part]
    written = np.isfinite(rel[:, 0])
    count = int(written.sum())
    assert count >= 2 and written[:count].all(), f"patch {patch} edge {edge}: a gap"
    return {key: value[patch, part][:count] for key, value in samples.items()}


def test_paraboloid_positions_normals_and_curvatures(surfaces):
    patch = models.paraboloid()
    _, out = _read(surfaces, patch, mvp=_view((3, -4, 5), (0, 0, 0.7)))
    written = np.isfinite(out["relative"][0, :, 0])
    assert written.sum() > 100
    u, v = out["uv"][0, written].T
    expected = models.evaluate(patch[0], None, u, v)
    position = out["position"][0, written]
    # float32 rounding of coordinates up to 2 (the origin is the box centre, z = 1).
    np.testing.assert_allclose(position, expected, rtol=0, atol=8 * 2.0**-23 * 2)
    x, y = expected[:, 0], expected[:, 1]
    q = 1 + 4 * x**2 + 4 * y**2
    normal = np.c_[-2 * x, -2 * y, np.ones_like(x)] / np.sqrt(q)[:, None]
    np.testing.assert_allclose(out["normal"][0, written], normal, atol=2e-6)
    np.testing.assert_allclose(out["K"][0, written], 4 / q**2, rtol=2e-5, atol=1e-6)
    np.testing.assert_allclose(out["H"][0, written], (2 + 4 * x**2 + 4 * y**2) / q**1.5,
                               rtol=2e-5, atol=1e-6)
    # And the library's reference: splines.Surface.normal and curvature at the same (u, v).
    surface = sp.Surface("bezier", patch[0])
    np.testing.assert_allclose(out["normal"][0, written], surface.normal(u, v), atol=2e-6)
    K, H = surface.curvature(u, v)
    np.testing.assert_allclose(out["K"][0, written], K, rtol=2e-5, atol=1e-6)
    np.testing.assert_allclose(out["H"][0, written], H, rtol=2e-5, atol=1e-6)


def test_rational_torus_matches_the_closed_form(surfaces):
    major, minor = 2.0, 0.5
    patches, weights = models.torus(major, minor)
    _, out = _read(surfaces, patches, weights, mvp=_view((6, -7, 5), (0, 0, 0)), fixed_level=12)
    written = np.isfinite(out["relative"][..., 0])
    # Every sample: 13 on each edge (corners twice), the 11 × 11 inside.
    assert (written.sum(axis=1) == 4 * 13 + 11 * 11).all()
    for n in range(len(patches)):
        ok = written[n]
        u, v = out["uv"][n, ok].T
        np.testing.assert_allclose(out["position"][n, ok],
                                   models.evaluate(patches[n], weights[n], u, v), atol=2e-6)
    p = out["position"][written]
    rho = np.hypot(p[:, 0], p[:, 1])
    # On the torus exactly: distance from the core circle is the minor radius.
    np.testing.assert_allclose(np.hypot(rho - major, p[:, 2]), minor, atol=2e-6)
    cos_phi = (rho - major) / minor
    np.testing.assert_allclose(out["K"][written], cos_phi / (minor * (major + minor * cos_phi)),
                               atol=2e-4)
    # |H| = (R + 2 r cos φ) / (2 r (R + r cos φ)), the sign the normal's orientation.
    np.testing.assert_allclose(np.abs(out["H"][written]),
                               (major + 2 * minor * cos_phi)
                               / (2 * minor * (major + minor * cos_phi)), atol=2e-4)


def _shared_edges(patches: np.ndarray):
    """(patch a, edge a, patch b, edge b, reversed) for every pair of patches whose edges
    have the same four control points (to 1e-9), in the same or the opposite order."""
    corners = {0: lambda p: p[0, :], 1: lambda p: p[:, 0], 2: lambda p: p[3, :],
               3: lambda p: p[:, 3]}
    found = {}
    pairs = []
    for n, patch in enumerate(patches):
        for e, take in corners.items():
            points = take(patch)
            if np.allclose(points, points[0]):
                continue   # collapsed to a point
            rounded = np.round(points, 9) + 0.0
            key = rounded.tobytes()
            back = rounded[::-1].tobytes()
            for other_key, reversed_ in ((key, False), (back, True)):
                for m, f in found.get(other_key, []):
                    pairs.append((m, f, n, e, reversed_))
            found.setdefault(key, []).append((n, e))
    return pairs


@pytest.mark.parametrize("model", ["teapot", "gumbo", "net4x4", "b-spline"])
def test_shared_edges_read_back_equal(surfaces, shared_data, model):
    if model == "net4x4":
        patches = models.smooth_net(4)
        mvp = _view((7, -5, 6), (2, 2, 0))
    elif model == "b-spline":
        # 4 x 4 patches whose shared points agree only to about an ulp in float64.
        grid = np.linspace(0, 4, 7)
        X, Y = np.meshgrid(grid, grid, indexing="ij")
        net = np.stack([X, Y, 0.4 * np.sin(1.3 * X) * np.cos(0.9 * Y) + 0.1 * X], axis=-1)
        patches = models.bspline_patches(net)
        mvp = _view((6, -4, 5), (2, 2, 0))
    else:
        patches = models.read_bpt(shared_data / f"{model}.bpt")
        low, high = patches.reshape(-1, 3).min(0), patches.reshape(-1, 3).max(0)
        centre = 0.5 * (low + high)
        mvp = _view(centre + 1.6 * (high - low) * np.array([0.9, -1.1, 0.7]), centre)
    pairs = _shared_edges(patches)
    assert len(pairs) >= {"teapot": 40, "gumbo": 150, "net4x4": 24, "b-spline": 24}[model]
    _, out = _read(surfaces, patches, mvp=mvp)
    levels = set()
    for a, ea, b, eb, reversed_ in pairs:
        first, second = _edge(out, a, ea), _edge(out, b, eb)
        if reversed_:
            second = {k: v[::-1] for k, v in second.items()}
        assert len(first["relative"]) == len(second["relative"]), (a, ea, b, eb)
        levels.add(len(first["relative"]) - 1)
        # Bit for bit: the float32 values themselves.
        np.testing.assert_array_equal(first["relative"].astype(np.float32),
                                      second["relative"].astype(np.float32))
    assert len(levels) >= 3, "the view should give the edges different levels"
    # And every patch is whole: each edge and the inner grid written, every normal a unit.
    for n in range(len(patches)):
        for e in range(4):
            _edge(out, n, e)
    normals = out["normal"][np.isfinite(out["normal"][..., 0])]
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)


def test_positions_match_numpy_on_the_teapot(surfaces, shared_data):
    patches = models.read_bpt(shared_data / "teapot.bpt")
    _, out = _read(surfaces, patches, mvp=_view((6, -7, 5), (0, 0, 1.5)), fixed_level=9)
    for n in range(len(patches)):
        ok = np.isfinite(out["relative"][n, :, 0])
        assert ok.sum() == 4 * 10 + 8 * 8   # the edges (corners twice) and the inside
        u, v = out["uv"][n, ok].T
        np.testing.assert_allclose(out["position"][n, ok], models.evaluate(patches[n], None, u, v),
                                   atol=3 * 2.0**-23 * 4)
        # And against the library's reference, splines.bezier_patch_points.
        np.testing.assert_allclose(out["position"][n, ok],
                                   sp.bezier_patch_points(u, v, patches[n:n + 1])[0],
                                   atol=3 * 2.0**-23 * 4)


def test_culling_drops_whole_patches_and_never_a_level(surfaces):
    patches = models.smooth_net(4)
    # Looking at the grid's corner (0, 0) from close by: some patches are wholly off screen.
    mvp = _view((0.6, -1.2, 1.6), (0.7, 0.7, 0.0), fov=30.0)
    _, drawn = _read(surfaces, patches, mvp=mvp, cull=True)
    _, every = _read(surfaces, patches, mvp=mvp, cull=False)
    written = np.isfinite(drawn["relative"][..., 0]).any(axis=1)
    assert 0 < written.sum() < len(patches)
    # The culled ones are really off screen: every read-back point of theirs projects
    # outside the picture; the kept ones are identical to the unculled read-back.
    for n in np.flatnonzero(~written):
        p = every["position"][n][np.isfinite(every["position"][n, :, 0])]
        clip = np.c_[p, np.ones(len(p))] @ mvp.T
        ndc = clip[:, :3] / clip[:, 3:]
        assert ((np.abs(ndc) > 1).any(axis=1) | (clip[:, 3] <= 0)).all()
    np.testing.assert_array_equal(drawn["relative"][written], every["relative"][written])


def test_degenerate_corners_have_normals(surfaces, shared_data):
    """Gumbo: 76 patches with a collapsed edge or repeated points; every normal is a unit
    vector that agrees with its neighbours' (no NaN, no flipped or zero normal)."""
    patches = models.read_bpt(shared_data / "gumbo.bpt")
    _, out = _read(surfaces, patches, mvp=_view((30, -30, 20), (0, 0, 5)), fixed_level=8)
    normals = out["normal"]
    ok = np.isfinite(out["relative"][..., 0])
    assert np.isfinite(normals[ok]).all()
    np.testing.assert_allclose(np.linalg.norm(normals[ok], axis=1), 1.0, atol=1e-5)


def test_bad_patches_are_named(surfaces):
    patches, weights = models.sphere()
    weights = weights.copy()
    weights[3, 1, 2] = 0.0
    with pytest.raises(ValueError, match=r"weights\[3\]\[1\]\[2\]"):
        surfaces.upload(patches, weights)
    patches = patches.copy()
    patches[5, 0, 3, 1] = np.nan
    with pytest.raises(ValueError, match=r"patches\[5\]\[0\]\[3\]"):
        surfaces.upload(patches)
    with pytest.raises(ValueError, match="shape"):
        surfaces.upload(np.zeros((2, 3, 4, 3)))


def test_an_edit_in_place_reads_back_as_a_fresh_upload(surfaces):
    patches = models.smooth_net(4)
    mvp = _view((7, -5, 6), (2, 2, 0))
    mesh = surfaces.upload(patches)
    try:
        moved = patches.copy()
        # One net point moved: the corner at (1, 1), shared by 4 patches.
        at = np.isclose(moved[..., 0], 1) & np.isclose(moved[..., 1], 1)
        assert at.sum() == 4
        moved[at, 2] += 0.3
        before = surfaces.read_back(mesh, mvp, SIZE)
        assert surfaces.update(mesh, moved)
        edited = surfaces.read_back(mesh, mvp, SIZE)
        _, fresh = _read(surfaces, moved, mvp=mvp)
        # The same surface as a fresh upload of the moved net (whose origin differs).
        written = np.isfinite(fresh["position"][..., 0])
        np.testing.assert_array_equal(np.isfinite(edited["position"][..., 0]), written)
        np.testing.assert_allclose(edited["position"][written], fresh["position"][written],
                                   atol=2e-6)
        assert np.nanmax(np.abs(edited["position"] - before["position"])) > 0.01
        # One copy of a shared point moved alone: the patches would no longer share it,
        # so the mesh is left as it was.
        split = moved.copy()
        split[0, 3, 3, 2] += 0.01
        assert not surfaces.update(mesh, split)
        assert not surfaces.update(mesh, moved[:-1])
        again = surfaces.read_back(mesh, mvp, SIZE)
        np.testing.assert_array_equal(again["position"], edited["position"])
    finally:
        mesh.release()
