"""Dragging one point of a big net re-converts and re-uploads only the patches it touches
(issue 20): ``splines.Surface.moved`` against a fresh ``Surface`` of the moved net, the
layers' ``surface_form`` against ``SurfaceSpec.bezier_patches``, and the GPU mesh after
``SurfaceRenderer.update_patches`` against a fresh upload, with every record outside the
touched patches poisoned on the GPU beforehand (still poisoned after: never written).
"""

from __future__ import annotations

import numpy as np
import pytest

import splines as sp
from viewer.camera import look_at, perspective
from viewer.gl.surfaces import SurfaceRenderer
from viewer.layers import SurfacePrimitive, SurfaceStyle, surface_form
from viewer.scene import CurveSpec, Scene, SurfaceSpec

SIZE = (320, 240)


def _net(rows: int, cols: int, seed: int = 3) -> np.ndarray:
    x, y = np.meshgrid(np.arange(rows, dtype=float), np.arange(cols, dtype=float),
                       indexing="ij")
    bumps = 0.3 * np.random.default_rng(seed).standard_normal((rows, cols))
    return np.dstack([x, y, np.sin(x / 3) * np.cos(y / 4) + bumps])


@pytest.mark.parametrize(("kind", "closed", "params", "reach"), [
    ("b-spline", (False, False), {}, (4, 4)),
    ("b-spline", (True, False), {}, (4, 4)),
    (("catmull-rom", "cardinal"), (False, True), {"tension": 0.4}, (4, 4)),
    ("bezier", (False, False), {}, (1, 1)),
    ("natural", (False, False), {}, None),
])
def test_moved_equals_a_fresh_surface_and_keeps_the_rest(kind, closed, params, reach):
    net = _net(31 if kind == "bezier" else 32, 31 if kind == "bezier" else 32)
    surface = sp.Surface(kind, net, closed=closed, **params)
    at = (12, 15)             # a Bezier net's interior point of one patch (12 = 3·4)
    if kind == "bezier":
        at = (13, 16)
    moved_net = net.copy()
    moved_net[at] += (0.2, -0.1, 0.7)
    moved, (along_u, along_v) = surface.moved(moved_net, [at])
    fresh = sp.Surface(kind, moved_net, closed=closed, **params)
    np.testing.assert_allclose(moved.to_bezier(), fresh.to_bezier(), rtol=0, atol=1e-13)
    np.testing.assert_array_equal(moved.net, moved_net)
    differs = (fresh.to_bezier() != surface.to_bezier()).any(axis=(2, 3, 4))
    touched = np.zeros(surface.patches, dtype=bool)
    touched[np.ix_(along_u, along_v)] = True
    # Every patch the move changes is touched, every other one kept bit for bit.
    assert not (differs & ~touched).any()
    np.testing.assert_array_equal(moved.to_bezier()[~touched], surface.to_bezier()[~touched])
    if reach is None:           # a natural spline is global: every patch
        assert touched.all()
    else:
        assert (len(along_u), len(along_v)) == reach
        assert differs[touched].all()
    assert moved.evaluate(3.3, 7.1) == pytest.approx(fresh.evaluate(3.3, 7.1), abs=1e-12)


def test_moved_weights_of_a_rational_surface():
    torus = sp.revolve(sp.circle((2.0, 0.0, 0.0), 0.5, (0.0, 1.0, 0.0)))
    weights = np.array(torus.weights)
    weights[2, 5] *= 1.5
    moved, _ = torus.moved(torus.net, [[2, 5]], weights)
    fresh = sp.Surface(torus.kinds, torus.net, closed=torus.closed, weights=weights)
    np.testing.assert_allclose(moved.to_bezier(), fresh.to_bezier(), atol=1e-13)
    np.testing.assert_allclose(moved.bezier_weights(), fresh.bezier_weights(), atol=1e-13)


def test_moved_refuses_what_it_cannot_do():
    surface = sp.Surface("b-spline", _net(6, 6))
    with pytest.raises(ValueError, match=r"net: expected shape \(6, 6, 3\)"):
        surface.moved(_net(6, 7), [[0, 0]])
    with pytest.raises(ValueError, match=r"changed: net index \[6, 0\] is outside"):
        surface.moved(_net(6, 6), [[6, 0]])
    with pytest.raises(ValueError, match="not rational"):
        surface.moved(_net(6, 6), [[0, 0]], np.ones((6, 6)))
    bad = _net(6, 6)
    bad[2, 3, 1] = np.nan
    with pytest.raises(ValueError, match=r"net\[2\]\[3\]: coordinate 1"):
        surface.moved(bad, [[2, 3]])


def test_the_layers_convert_only_what_an_edit_touched():
    spec = SurfaceSpec("b-spline", _net(32, 32), show_net=True)
    scene = Scene(surfaces=[spec])
    first = surface_form(scene, 0)
    assert first.changed is None and len(first.patches) == 31 * 31
    assert surface_form(scene, 0) is first           # nothing changed: kept
    spec.net[20, 7] += (0.0, 0.0, 1.0)
    second = surface_form(scene, 0)
    assert second.base == first.key and second.key != first.key
    assert len(second.changed) == 16
    expected, weights = spec.bezier_patches(scene)
    assert weights is None
    np.testing.assert_allclose(second.patches, expected, atol=1e-13)
    outside = np.setdiff1d(np.arange(len(expected)), second.changed)
    np.testing.assert_array_equal(second.patches[outside], first.patches[outside])
    # A change of kind parameters is not an edit of points: made afresh.
    spec.kind = "cardinal"
    spec.tension = 0.5
    third = surface_form(scene, 0)
    assert third.changed is None
    np.testing.assert_allclose(third.patches, spec.bezier_patches(scene)[0], atol=0)


def test_a_patch_set_edit_lists_the_patches_that_changed(shared_data):
    teapot = sp.read_bpt(shared_data / "teapot.bpt")
    patches = np.stack([s.net for s in teapot])
    spec = SurfaceSpec(patches=patches)
    scene = Scene(surfaces=[spec])
    first = surface_form(scene, 0)
    corner = spec.patches[0, 0, 0].copy()
    spec.patches[(spec.patches == corner).all(axis=-1)] += 0.05
    second = surface_form(scene, 0)
    expected = np.flatnonzero((spec.patches != patches).any(axis=(1, 2, 3)))
    assert len(expected) >= 2
    np.testing.assert_array_equal(second.changed, expected)
    assert second.base == first.key
    np.testing.assert_array_equal(second.patches, spec.patches)


def test_a_built_surface_is_rebuilt_when_its_curves_change_only():
    profile = CurveSpec("catmull-rom", np.array([[1.0, 0.0], [1.5, 1.0], [1.0, 2.0]]))
    other = CurveSpec("natural", np.array([[5.0, 0.0], [6.0, 1.0], [7.0, 0.0]]))
    scene = Scene(curves=[profile, other],
                  surfaces=[SurfaceSpec(source={"op": "revolve", "curves": [0]})])
    first = surface_form(scene, 0)
    scene.curves[1].points[1] += 0.5                 # not its curve
    assert surface_form(scene, 0) is first
    scene.curves[0].points[1] += (0.25, 0.0)         # its profile
    second = surface_form(scene, 0)
    assert second is not first
    np.testing.assert_allclose(second.patches, scene.surfaces[0].bezier_patches(scene)[0],
                               atol=0)
    assert np.abs(second.patches - first.patches).max() > 0.1


@pytest.fixture(scope="module")
def renderer(gl_ctx):
    surfaces = SurfaceRenderer(gl_ctx)
    yield surfaces
    surfaces.release()


def _mvp():
    return perspective(40.0, SIZE[0] / SIZE[1], 0.5, 500.0) @ look_at(
        (15.5, -30.0, 40.0), (15.5, 15.5, 0.0), (0, 0, 1))


def _records(mesh) -> np.ndarray:
    return np.frombuffer(mesh.vertices.read(), dtype=np.float32).reshape(-1, 4)


def test_the_gpu_rewrites_only_the_touched_patches_records(renderer):
    spec = SurfaceSpec("b-spline", _net(32, 32), show_net=True)
    scene = Scene(surfaces=[spec])
    style = SurfaceStyle()
    form = surface_form(scene, 0)
    mesh = renderer.mesh_for(SurfacePrimitive(form.patches, None, style, 0, "", form.key))
    renderer.end_frame()
    spec.net[9, 22] += (0.3, -0.2, 1.5)
    edit = surface_form(scene, 0)
    touched = np.unique(mesh.index_data.reshape(-1, 16)[edit.changed])
    # Poison every record the touched patches do not use, on the GPU only.
    poisoned = np.setdiff1d(np.arange(mesh.points), touched)
    poison = _records(mesh).copy()
    poison[poisoned] = np.nan
    mesh.vertices.write(poison.tobytes())
    edited = renderer.mesh_for(SurfacePrimitive(edit.patches, None, style, 0, "", edit.key,
                                                edit.base, edit.changed))
    renderer.end_frame()
    assert edited is mesh and mesh.key == edit.key
    after = _records(mesh)
    assert np.isnan(after[poisoned]).all()           # not one of them was written
    # The touched records are a fresh upload's of the moved net.
    fresh = renderer.upload(spec.bezier_patches(scene)[0])
    try:
        assert fresh.points == mesh.points
        np.testing.assert_array_equal(mesh.index_data, fresh.index_data)
        expected = np.frombuffer(fresh.vertices.read(), dtype=np.float32).reshape(-1, 4)
        shift = (fresh.origin - mesh.origin).astype(np.float32)
        np.testing.assert_allclose(after[touched, :3], expected[touched, :3] + shift,
                                   atol=4e-6)
        np.testing.assert_array_equal(after[touched, 3], expected[touched, 3])
        np.testing.assert_array_equal(mesh.vertex_data[touched], after[touched])
    finally:
        fresh.release()


def test_a_spec_asked_about_on_its_own_and_weights_of_another_shape():
    from viewer.layers import surface_normals, surface_style

    x, y = np.mgrid[0:4, 0:4].astype(float)
    scene = Scene(surfaces=[SurfaceSpec(net=np.dstack([x, y, x * y]))])
    alone = SurfaceSpec(net=np.dstack([x, y, x * y]), shading="gaussian")
    low, high = surface_style(scene, alone).curvature_range       # not one of the scene's
    assert low < high < 0                                         # K of z = xy is < 0
    assert len(surface_normals(scene, alone)[0]) == 9
    surface_form(scene, 0)
    scene.surfaces[0].weights = np.ones((4, 5))                   # not the net's shape
    with pytest.raises(ValueError, match=r"weights: expected shape \(4, 4\)"):
        surface_form(scene, 0)
