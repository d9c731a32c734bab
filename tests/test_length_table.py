"""The arc-length table kept across an edit (``splines.analysis.length_table(previous=)``),
which the editor's marker uses while a key is dragged: only the segments an edit changed
are measured again, and the result is the table made afresh."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from splines import analysis
from splines.timing import Motion
from viewer.scene import CurveSpec, Scene


def _walk(keys: int, seed: int = 18) -> np.ndarray:
    return np.cumsum(np.random.default_rng(seed).normal(0, 6.0, (keys, 2)), axis=0)


@pytest.mark.parametrize("kind, key", [("catmull-rom", 0), ("catmull-rom", 150),
                                       ("catmull-rom", 299), ("natural", 40), ("b-spline", 7)])
def test_a_table_kept_across_an_edit_is_the_table_made_afresh(kind: str, key: int) -> None:
    spec = CurveSpec(kind, _walk(300))
    before = analysis.length_table(spec.to_curve().coefficients())
    spec.points[key] += [13.0, -7.0]
    coeffs = spec.to_curve().coefficients()
    kept, fresh = analysis.length_table(coeffs, previous=before), analysis.length_table(coeffs)
    per_segment = [np.bincount(table.segment, weights=table.length, minlength=len(coeffs))
                   for table in (kept, fresh)]
    total = float(per_segment[1].sum())
    # NB: equal to the accuracy both promise (1e-9 of the total), not to the bit: numpy's
    # sums round by batch, which can tip an interval at the tolerance's edge.
    np.testing.assert_allclose(per_segment[0], per_segment[1], rtol=0, atol=1e-10 * total)
    # the changed segment against an independent quadrature of its speed
    segment = min(key, len(coeffs) - 1)
    a, b, c = coeffs[segment, :3]
    exact = quad(lambda u: np.linalg.norm(3 * a * u * u + 2 * b * u + c), 0, 1,
                 epsabs=1e-13, epsrel=1e-13, limit=200)[0]
    assert per_segment[0][segment] == pytest.approx(exact, abs=1e-9 * total)


def test_a_table_of_another_shape_or_curve_is_not_reused() -> None:
    one, other = (CurveSpec("catmull-rom", _walk(50, seed)).to_curve().coefficients()
                  for seed in (1, 2))
    shorter = one[:-3]
    for previous, coeffs in ((one, shorter), (one, other)):
        kept = analysis.length_table(coeffs, previous=analysis.length_table(previous))
        fresh = analysis.length_table(coeffs)
        assert np.array_equal(kept.segment, fresh.segment)
        np.testing.assert_allclose(kept.length, fresh.length, rtol=1e-14, atol=0)


def test_the_editors_marker_during_a_drag_stands_where_a_fresh_motion_puts_it() -> None:
    from viewer.app.editor import Editor

    scene = Scene(size=(400, 400), curves=[CurveSpec("catmull-rom", 200 + _walk(400))])
    scene.camera.bounds = (float(scene.curves[0].points[:, 0].min()) - 10,
                           float(scene.curves[0].points[:, 1].min()) - 10,
                           float(scene.curves[0].points[:, 0].max()) + 10,
                           float(scene.curves[0].points[:, 1].max()) + 10)
    editor = Editor(scene)
    editor.set_phase(0.37)
    editor.marker()                          # the motion before the drag
    key = scene.curves[0].points[200]
    pixel = editor.view.project(np.append(key, 0.0)[None])[0][0]
    x, y = pixel[0], editor.framebuffer_size[1] - pixel[1]
    editor.mouse_down(x, y, 0)
    for step in range(1, 6):
        editor.mouse_move(x + 9 * step, y - 4 * step)
        shown = editor.marker()
        fresh = Motion(scene.curves[0].to_curve(), duration=scene.animation.duration,
                       speed="constant")
        t, _ = fresh.parameter(fresh.start + 0.37 * fresh.duration)
        np.testing.assert_allclose(shown[0][:2], fresh.path.evaluate(t)[0], rtol=0,
                                   atol=1e-9 * fresh.length)
    editor.mouse_up(x + 45, y - 20, 0)
    assert editor.modified
