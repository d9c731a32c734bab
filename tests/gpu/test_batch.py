"""The batched backend: every curve of a scene in shared buffers, one draw per stroke run.

Checks what the batch promises: stroke runs follow the scene's order, an edit writes only
the records it changed, a batch reused for another scene draws it as a fresh one would,
and keys uploaded relative to a float64 origin draw the same picture at any offset (up to
1e9) and zoom as at the origin, 2D and 3D, every kind.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageChops

import splines as sp
from splines.registry import KIND_NAMES
from viewer.camera import view_projection
from viewer.gl.batch import KEY_BYTES, CurveBatch, CurveStyle
from viewer.gl.pipeline import CurvePipeline
from viewer.gl.renderer import Renderer
from viewer.scene import Camera, CurveSpec, Overlays, Scene

FAILURES = Path(__file__).parent / "_failures"
SIZE = (160, 120)
RED, BLUE = (1.0, 0.0, 0.0, 1.0), (0.0, 0.0, 1.0, 1.0)


def _curves(count: int, seed: int = 0, keys: int = 6) -> list[sp.Curve]:
    rng = np.random.default_rng(seed)
    return [sp.CatmullRomSpline(rng.uniform(0, 100, size=(keys, 2))) for _ in range(count)]


@pytest.fixture()
def batch(gl_ctx):
    batch = CurveBatch(gl_ctx)
    yield batch
    batch.release()


def test_stroke_runs_keep_the_scene_order(batch):
    curves = _curves(4)
    styles = [CurveStyle(RED, 2), CurveStyle(RED, 3), CurveStyle(BLUE, 2), CurveStyle(RED, 2)]
    batch.sync(curves, styles)
    assert [(r.color, r.first_curve, r.curves) for r in batch.runs] == [
        (RED, 0, 2), (BLUE, 2, 1), (RED, 3, 1)]
    assert [r.first_patch for r in batch.runs] == [0, 10, 15]
    assert batch.patches == 20


def test_one_moved_key_writes_one_record(batch):
    curves = _curves(50, keys=10)
    styles = [CurveStyle(RED, 2)] * 50
    batch.sync(curves, styles)
    moved = curves[17].points.copy()
    moved[5] += 0.5  # an interior key: no open end's phantom point depends on it
    curves[17] = sp.CatmullRomSpline(moved)
    assert batch.sync(curves, styles, changed={17}) == KEY_BYTES
    assert batch.sync(curves, styles) == 0  # nothing else differs


def test_a_longer_curve_rewrites_only_from_itself_on(batch):
    curves = _curves(10)
    styles = [CurveStyle(RED, 2)] * 10
    batch.sync(curves, styles)
    longer = np.concatenate([curves[8].points, [[50.0, 50.0]]])
    curves[8] = sp.CatmullRomSpline(longer)
    written = batch.sync(curves, styles, changed={8})
    # keys and patches of curves 8 and 9 (the buffers keep their size only if it fits)
    assert 0 < written <= (7 + 6 + 2 + 2) * KEY_BYTES + 10 * (6 + 5) * 16 + batch._keys.nbytes


def _scene(specs, camera) -> Scene:
    return Scene(size=SIZE, camera=camera, overlays=Overlays(control_points=False,
                 control_graph=False), curves=specs)


def _spec(kind: str, points: np.ndarray, color: str = "#000000") -> CurveSpec:
    extra = {}
    if kind == "hermite":
        extra["tangents"] = np.roll(points, -1, axis=0) - points
    if kind == "bezier":
        points = points[: 3 * ((len(points) - 1) // 3) + 1]
    return CurveSpec(kind=kind, points=points, color=color, width=2.0, **extra)


def _save(name: str, a: Image.Image, b: Image.Image) -> str:
    FAILURES.mkdir(exist_ok=True)
    stem = FAILURES / name
    a.save(f"{stem}-a.png")
    b.save(f"{stem}-b.png")
    ImageChops.difference(a, b).save(f"{stem}-diff.png")
    return str(stem)


def test_a_reused_batch_draws_another_scene_like_a_fresh_one(gl_ctx):
    reused, fresh = Renderer(gl_ctx), Renderer(gl_ctx)
    camera = Camera(mode="2d", bounds=(0, 0, 100, 100))
    try:
        rng = np.random.default_rng(3)
        for round_ in range(4):
            specs = [_spec(KIND_NAMES[(round_ + i) % 7], rng.uniform(5, 95, (7, 2)),
                           ["#d62728", "#1f77b4"][i % 2]) for i in range(round_ + 1)]
            scene = _scene(specs, camera)
            a = reused.render_image(scene)
            fresh.release()
            fresh = Renderer(gl_ctx)
            b = fresh.render_image(scene)
            assert np.array_equal(np.asarray(a), np.asarray(b)), _save(f"reuse-{round_}", a, b)
    finally:
        reused.release()
        fresh.release()


def _keys(dim: int) -> np.ndarray:
    base = np.array([[0, 0, 0], [10, 20, 5], [30, -5, -4], [40, 10, 2], [55, 0, 0],
                     [60, 18, 3], [70, 4, 1]], dtype=float)
    return base[:, :dim]


def _camera(dim: int, offset: np.ndarray, zoom: float) -> Camera:
    if dim == 2:
        centre = np.array([35.0, 7.0]) + offset[:2]
        half = np.array([40.0, 30.0]) / zoom
        return Camera(mode="2d", bounds=tuple((*(centre - half), *(centre + half))))
    target = np.array([35.0, 7.0, 0.0]) + offset
    eye = target + np.array([0.0, -30.0, 80.0]) / zoom
    return Camera(mode="3d", eye=tuple(eye), target=tuple(target), up=(0, 0, 1), fov=45.0)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("offset", [5e6, 1e9])
@pytest.mark.parametrize("zoom", [0.01, 1.0, 3.0])
def test_far_from_the_origin_the_picture_is_the_same(gl_ctx, dim, offset, zoom):
    renderer = Renderer(gl_ctx)
    try:
        shift = np.array([offset, -0.8 * offset, 0.3 * offset])[:dim]
        for kind in KIND_NAMES:
            at_origin = _scene([_spec(kind, _keys(dim))], _camera(dim, np.zeros(3), zoom))
            shifted_shift = np.zeros(3)
            shifted_shift[:dim] = shift
            far = _scene([_spec(kind, _keys(dim) + shift)], _camera(dim, shifted_shift, zoom))
            a, b = renderer.render_image(at_origin), renderer.render_image(far)
            difference = np.abs(np.asarray(a, np.int16) - np.asarray(b, np.int16)).max(-1)
            # Anti-aliasing tolerance: the same pixels, up to a few levels of coverage
            # where float32 rounds the relative keys differently.
            bad = int((difference > 24).sum())
            assert bad <= 2, f"{kind}: {bad} pixels differ ({_save(f'far-{kind}-{dim}d', a, b)})"
            assert (np.asarray(a).min(-1) < 128).sum() > (50 if zoom >= 1 else 2)
    finally:
        renderer.release()


@pytest.mark.parametrize("offset", [0.0, 5e6, 1e9])
def test_read_back_far_from_the_origin_stays_within_1e_5_of_the_view(gl_ctx, offset):
    pipeline = CurvePipeline(gl_ctx)
    try:
        for kind in KIND_NAMES:
            spec = _spec(kind, _keys(2) + [offset, offset / 2])
            curve = spec.to_curve()
            camera = _camera(2, np.array([offset, offset / 2, 0.0]), 1.0)
            mvp = view_projection(camera, SIZE)
            samples = pipeline.read_back(pipeline.upload(curve), mvp=mvp, viewport=SIZE,
                                         fixed_level=16)
            t = np.arange(curve.segments)[:, None] + np.linspace(0, 1, 17)[None, :]
            expected = curve.evaluate(t.ravel()).reshape(curve.segments, 17, 2)
            view_size = 80.0  # the camera shows 80 × 60 units
            error = np.abs(samples[..., :2] - expected).max()
            assert error <= 1e-5 * view_size, f"{kind}: {error}"
    finally:
        pipeline.release()


def test_curves_before_a_relayout_keep_their_edits(gl_ctx):
    """Found by the SVG import tests: curve 0 edited in place while curve 1 changed its key
    count in the same sync; curve 0 used to keep its old keys."""
    camera = Camera(mode="2d", bounds=(0, 0, 100, 100))
    reused, fresh = Renderer(gl_ctx), Renderer(gl_ctx)
    try:
        first = _scene([_spec("catmull-rom", np.array([[10, 10], [50, 90], [90, 10.0]])),
                        _spec("b-spline", np.array([[10, 50], [50, 60], [90, 50.0]]))], camera)
        second = _scene([_spec("catmull-rom", np.array([[10, 90], [50, 10], [90, 90.0]])),
                         _spec("b-spline", np.array([[10, 50], [30, 60], [60, 40],
                                                     [90, 50.0]]))], camera)
        reused.render_image(first)
        a, b = reused.render_image(second), fresh.render_image(second)
        assert np.array_equal(np.asarray(a), np.asarray(b)), _save("relayout-edit", a, b)
    finally:
        reused.release()
        fresh.release()


@pytest.mark.parametrize("dim", [2, 3])
def test_a_curve_moved_in_place_farther_than_its_size_draws_as_fresh(gl_ctx, dim):
    """Issue 17: a curve translated in place (same keys, same layout) by more than its own
    size gets a new origin (the batch's re-origin); redrawn under the same camera, its
    matrix must be folded again. A reused renderer draws what a fresh one does."""
    keys = _keys(dim) * 0.5
    camera = _camera(dim, np.zeros(3), 0.5)
    shift = np.array([45.0, -30.0, 10.0])[:dim]       # more than the curve's own size
    other = _spec("b-spline", _keys(dim) * 0.3 + 5.0, "#1f77b4")
    reused = Renderer(gl_ctx)
    try:
        for kind in ("catmull-rom", "natural", "b-spline"):
            before = _scene([_spec(kind, keys, "#d62728"), other], camera)
            moved = _scene([_spec(kind, keys + shift, "#d62728"), other], camera)
            reused.render_image(before)
            a = reused.render_image(moved)
            fresh = Renderer(gl_ctx)
            try:
                b = fresh.render_image(moved)
            finally:
                fresh.release()
            assert (np.asarray(b)[..., 0].astype(int) - np.asarray(b)[..., 2] > 100).sum() > 20
            assert np.array_equal(np.asarray(a), np.asarray(b)), _save(
                f"moved-{kind}-{dim}d", a, b)
    finally:
        reused.release()
