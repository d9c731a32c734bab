"""The curve's size kept across an edit (``splines.analysis.segment_boxes(previous=)``),
which the editor's marker hands to its frames while a key is dragged: only the segments an
edit changed get their Bezier boxes again, and the size is the one made afresh, to the bit."""

from __future__ import annotations

import numpy as np
import pytest

from splines import analysis
from splines.orientation import orientation
from splines.timing import Motion
from viewer.scene import CurveSpec, Scene


def _walk(keys: int, dim: int = 2, seed: int = 18) -> np.ndarray:
    return np.cumsum(np.random.default_rng(seed).normal(0, 6.0, (keys, dim)), axis=0)


def _size_from_ends(curve) -> float:
    """Independent reference: each segment's Bezier points from its ends and end tangents
    (P0 = P(k), P1 = P0 + P'(k)/3, P2 = P3 - P'(k+1)/3, P3 = P(k+1)), evaluated by the curve."""
    k = np.arange(curve.segments, dtype=float)
    start, end = curve.evaluate(k), curve.evaluate(k + 1.0)
    d_start = curve.evaluate(k, nu=1)
    # NB: the derivative at the segment's own end (u = 1 of segment k, not u = 0 of k + 1).
    coeffs = curve.coefficients()
    a, b, c = coeffs[:, 0], coeffs[:, 1], coeffs[:, 2]
    d_end = 3 * a + 2 * b + c
    points = np.concatenate([start, start + d_start / 3, end - d_end / 3, end])
    return float(np.linalg.norm(np.ptp(points, axis=0)))


@pytest.mark.parametrize("kind, key, dim", [("catmull-rom", 0, 2), ("catmull-rom", 150, 2),
                                            ("catmull-rom", 299, 3), ("natural", 40, 2),
                                            ("b-spline", 7, 3), ("bezier", 1, 2)])
def test_boxes_kept_across_an_edit_are_the_boxes_made_afresh(kind: str, key: int,
                                                             dim: int) -> None:
    spec = CurveSpec(kind, _walk(301 if kind == "bezier" else 300, dim))
    before = analysis.segment_boxes(spec.to_curve().coefficients())
    for step in range(3):            # each edit kept from the last, as a drag does
        spec.points[key] += 40.0 * (step + 1) * np.ones(dim)
        curve = spec.to_curve()
        kept = analysis.segment_boxes(curve.coefficients(), previous=before)
        fresh = analysis.segment_boxes(curve.coefficients())
        assert np.array_equal(kept.lo, fresh.lo) and np.array_equal(kept.hi, fresh.hi)
        assert kept.scale == fresh.scale
        assert kept.scale == pytest.approx(_size_from_ends(curve), rel=1e-12)
        before = kept


def test_boxes_of_another_shape_or_curve_are_not_reused() -> None:
    one, other = (CurveSpec("catmull-rom", _walk(50, seed=seed)).to_curve().coefficients()
                  for seed in (1, 2))
    for previous, coeffs in ((one, one[:-3]), (one, other)):
        kept = analysis.segment_boxes(coeffs, previous=analysis.segment_boxes(previous))
        assert kept.scale == analysis.segment_boxes(coeffs).scale
        assert np.array_equal(kept.lo, analysis.segment_boxes(coeffs).lo)


def test_frames_with_a_kept_size_are_the_frames_without() -> None:
    for dim in (2, 3):
        curve = CurveSpec("catmull-rom", _walk(200, dim)).to_curve()
        t = np.array([0.0, 17.3, 120.5, 199.0])
        size = analysis.segment_boxes(curve.coefficients()).scale
        for given, computed in zip(curve.frames(t, size=size), curve.frames(t), strict=True):
            assert np.array_equal(given, computed)
    for bad in (np.nan, -1.0, np.inf):
        with pytest.raises(ValueError, match="size"):
            analysis.frames(curve.coefficients(), [0.5], size=bad)


def test_a_motion_kept_across_edits_has_the_size_of_a_fresh_one() -> None:
    spec = CurveSpec("catmull-rom", _walk(400))
    motion = Motion(spec.to_curve(), duration=4.0, speed="constant")
    assert motion.geometry_scale == analysis.segment_boxes(motion.path.coefficients()).scale
    for step in range(4):
        spec.points[123] += [25.0, -60.0 * step]
        motion = Motion(spec.to_curve(), duration=4.0, speed="constant", previous=motion)
        fresh = Motion(spec.to_curve(), duration=4.0, speed="constant")
        assert motion.geometry_scale == fresh.geometry_scale
        assert motion.geometry_scale == pytest.approx(_size_from_ends(spec.to_curve()),
                                                      rel=1e-12)


def test_the_editors_marker_frame_during_a_drag_is_the_fresh_motions() -> None:
    from viewer.app.editor import Editor

    points = 200 + _walk(400)
    scene = Scene(size=(400, 400), curves=[CurveSpec("catmull-rom", points)])
    lo, hi = points.min(axis=0) - 10, points.max(axis=0) + 10
    scene.camera.bounds = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
    editor = Editor(scene)
    editor.set_phase(0.61)
    editor.marker()                          # the motion before the drag
    # the rightmost key, dragged further right: the curve's size changes with each move
    key = scene.curves[0].points[int(np.argmax(points[:, 0]))].copy()
    pixel = editor.view.project(np.append(key, 0.0)[None])[0][0]
    x, y = pixel[0], editor.framebuffer_size[1] - pixel[1]
    editor.mouse_down(x, y, 0)
    for step in range(1, 6):
        editor.mouse_move(x + 30 * step, y - 20 * step)
        _, tangent, normal = editor.marker()
        fresh = Motion(scene.curves[0].to_curve(), duration=scene.animation.duration,
                       speed="constant")
        assert editor.animation.motion(0).geometry_scale == fresh.geometry_scale
        t, _ = fresh.parameter(fresh.start + 0.61 * fresh.duration)
        rotation = orientation(fresh.path, t, "rmf")[0]
        # NB: to the marker's parameter's accuracy (its kept arc-length table rounds by
        # batch, test_length_table), not to the bit.
        np.testing.assert_allclose(tangent, rotation[:, 0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(normal, rotation[:, 1], rtol=0, atol=1e-9)
    editor.mouse_up(x + 150, y - 100, 0)
    assert editor.modified and scene.curves[0].points[:, 0].max() > key[0] + 50
