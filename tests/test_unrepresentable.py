"""Scenes no picture can be made of are refused in one line naming the scene path (issue 8).

Overflow in the spline's arithmetic (coordinates near float64's limit), in the view
transform, or keys beyond what float32 holds relative to their curve's centre: `render`
and `export` print one line ``FILE: curves[i].points[j]: ...`` and exit 2 — no warning, no
traceback, no empty picture. A small curve far away (1e39, 1e300) seen by a camera there
is drawn: only what cannot be computed is refused.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import viewer
from viewer.layers import PictureError, View, check_representable
from viewer.scene import Scene

ROOT = Path(__file__).resolve().parent.parent


def _scene_file(tmp_path: Path, points, bounds=(0, 0, 800, 600), kind="catmull-rom") -> Path:
    path = tmp_path / "scene.json"
    path.write_text(json.dumps({
        "version": 1, "size": [120, 90], "camera": {"mode": "2d", "bounds": list(bounds)},
        "curves": [{"kind": kind, "points": points}]}))
    return path


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "viewer", *args], capture_output=True,
                          text=True, cwd=ROOT, check=False)


@pytest.mark.parametrize("command, suffix", [("render", ".png"), ("export", ".svg")])
@pytest.mark.parametrize("kind, value, expected", [
    ("catmull-rom", 1e39, "curves[0].points[3]: "),
    ("catmull-rom", 1e300, "curves[0].points[3]: "),
    ("natural", 1e308, "curves[0].points[3]: "),
    ("natural", 1e301, "curves[0].points[3]: "),
])
def test_unrepresentable_scene_is_one_line_exit_2(tmp_path, command, suffix, kind, value,
                                                  expected):
    scene = _scene_file(tmp_path, [[100, 100], [300, 450], [500, 150], [value, 5]], kind=kind)
    output = tmp_path / f"out{suffix}"
    result = _run(command, str(scene), "-o", str(output))
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr  # no RuntimeWarning, no traceback
    assert lines[0].startswith(f"splineview: error: {scene}: {expected}"), lines[0]
    assert "key_points" not in lines[0]
    assert not output.exists()


def test_view_transform_overflow_names_the_key(tmp_path):
    scene = Scene.loads(json.dumps({
        "version": 1, "size": [120, 90],
        "camera": {"mode": "2d", "bounds": [0, 0, 1e-290, 1e-290]},
        "curves": [{"kind": "bezier", "points": [[0, 0], [1e-290, 1e-290], [2e-290, 0],
                                                 [1e20, 1e-290]]}]}))
    with pytest.raises(PictureError, match=r"curves\[0\]\.points\[3\]: the view transform"):
        viewer.render(scene)


@pytest.mark.parametrize("offset, extent", [(1e9, 4.0), (1e20, 1e8), (1e39, 1e27)])
def test_a_compact_curve_far_away_is_drawn(offset, extent):
    # NB: float64 resolves about 1e-16 of the offset, so a curve must be at least some
    # 1e-13 of its distance from the origin to have distinct keys at all.
    points = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]]) * extent / 4
    scene = Scene.loads(json.dumps({
        "version": 1, "size": [120, 90],
        "camera": {"mode": "2d", "bounds": [offset - extent / 4, -extent / 4,
                                           offset + 1.25 * extent, 0.75 * extent]},
        "overlays": {"control_points": False, "control_graph": False},
        "curves": [{"kind": "catmull-rom", "points": (points + [offset, 0]).tolist()}]}))
    image = np.asarray(viewer.render(scene).convert("L"))
    assert (image < 128).sum() > 20


def test_the_check_names_a_user_key_not_a_phantom():
    from splines import CatmullRomSpline

    view = View(np.eye(4), (100, 100), False)
    with pytest.raises(PictureError, match=r"^curves\[0\]\.points\[2\]"):
        check_representable([CatmullRomSpline([[0, 0], [1, 1], [1e39, 0]])], view)


def test_curves_already_checked_under_a_view_are_not_checked_again(monkeypatch):
    """A window's frame checks only the curves its edits made; a culprit among them is
    still named by its place in the scene."""
    import viewer.layers as layers
    from splines import CatmullRomSpline
    from viewer.layers import CheckedCurves

    checked_now: list[int] = []
    real = layers._check_representable
    monkeypatch.setattr(layers, "_check_representable", lambda curves, view, numbers: (
        checked_now.extend(numbers), real(curves, view, numbers))[1])
    view = View(np.eye(4), (100, 100), False)
    good = [CatmullRomSpline([[0, 0], [1, 1], [2, float(i)]]) for i in range(3)]
    checked = CheckedCurves()
    check_representable(good, view, checked=checked)
    assert checked_now == [0, 1, 2]
    checked_now.clear()
    check_representable(good, view, checked=checked)
    assert checked_now == []
    bad = CatmullRomSpline([[0, 0], [1, 1], [1e39, 0]])
    with pytest.raises(PictureError, match=r"^curves\[3\]\.points\[2\]"):
        check_representable([*good, bad], view, checked=checked)
    assert checked_now == [3]
    checked_now.clear()
    moved = View(np.diag([2.0, 2.0, 1.0, 1.0]), (100, 100), False)
    check_representable(good, moved, checked=checked)    # a new view: all again
    assert checked_now == [0, 1, 2]


@pytest.mark.parametrize("offset", [5e34, 2e35, 9e35])
def test_the_quick_bound_and_the_full_check_agree_near_the_limit(offset):
    """Keys above a tenth of the float32 limit take the full check (5e34 the quick bound):
    a compact curve there is accepted, one spread over the limit is refused."""
    from splines import BSpline

    view = View(np.diag([1e-36, 1e-36, 1.0, 1.0]), (100, 100), False)
    compact = BSpline(np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]]) + offset)
    check_representable([compact], view)
    spread = BSpline(np.array([[-1.2e36, 0.0], [0.0, 1.0], [1.0, 0.0], [1.2e36, 1.0]])
                     + offset)
    with pytest.raises(PictureError, match=r"^curves\[0\]\.points\[3\]: 1.2e\+36 units"):
        check_representable([spread], view)


def test_a_large_scene_with_one_curve_edited_per_frame_checks_only_that_curve(monkeypatch):
    """3000 curves (more than the cache's floor of 1024), one new curve object a frame."""
    import viewer.layers as layers
    from splines import CatmullRomSpline
    from viewer.layers import CheckedCurves

    checked_counts: list[int] = []
    real = layers._check_representable
    monkeypatch.setattr(layers, "_check_representable", lambda curves, view, numbers: (
        checked_counts.append(len(numbers)), real(curves, view, numbers))[1])
    view = View(np.eye(4), (100, 100), False)
    curves = [CatmullRomSpline([[0, 0], [1, 1], [2, float(i)]]) for i in range(3000)]
    checked = CheckedCurves()
    for frame in range(8):
        curves[7] = CatmullRomSpline([[0, 0], [1, 1], [2, float(frame)]])
        check_representable(curves, view, checked=checked)
    assert checked_counts == [3000] + [1] * 7
