"""The window's animation (editor level, no GL): the marker runs the path's key times — one
lap is the times' span, it passes each key at its time, the timeline scrubs to a time and
the panel's time text says it — and falls back to constant speed when an edit leaves the
times not fitting the keys."""

from __future__ import annotations

import numpy as np
import pytest

from viewer.app.editor import Editor
from viewer.scene import Animation, Camera, CurveSpec, Scene

KEYS = np.array([[100.0, 100.0], [300.0, 400.0], [500.0, 150.0], [700.0, 350.0]])
TIMES = [1.0, 2.0, 2.5, 5.0]


def timed_editor() -> Editor:
    scene = Scene(camera=Camera(mode="2d", bounds=(0, 0, 800, 600)),
                  curves=[CurveSpec("catmull-rom", KEYS, times=TIMES)],
                  animation=Animation(duration=10.0))
    return Editor(scene)


def test_marker_passes_each_key_at_its_time():
    editor = timed_editor()
    assert editor.active_curve == 0
    for seconds, key in zip(TIMES[:-1], KEYS[:-1], strict=True):
        editor.scrub(seconds)
        np.testing.assert_allclose(editor.marker()[0][:2], key, atol=1e-9)
        assert editor.animation_time() == f"{seconds:.2f} s / 5.00 s"
    # Between keys: where DESIGN.md's velocity and the Hermite form put it (the PyPI-free
    # check: the velocity at key 1 is (P2 − P0) / (t2 − t0)).
    editor.scrub(2.0)
    h = 1e-6
    before = editor.marker()[0][:2]
    editor.scrub(2.0 + h)
    velocity = (editor.marker()[0][:2] - before) / h
    np.testing.assert_allclose(velocity, (KEYS[2] - KEYS[0]) / (2.5 - 1.0), rtol=1e-4)


def test_one_lap_is_the_span_of_the_times():
    editor = timed_editor()
    editor.key("space")                              # play
    editor.tick(2.0)                                 # 2 s of the 4 s span
    assert editor.phase == pytest.approx(0.5)
    assert editor.animation_time() == "3.00 s / 5.00 s"
    editor.tick(2.0)
    assert editor.phase == pytest.approx(0.0)        # looped


def test_times_that_no_longer_fit_fall_back_to_constant_speed():
    editor = timed_editor()
    spec = editor.scene.curves[0]
    spec.points = np.vstack([spec.points, [[750.0, 100.0]]])  # a key added, times not
    editor.cache.set(0, spec.to_curve())
    editor.scrub(2.5)
    assert editor.animation_time() == "2.50 s / 10.00 s"     # animation.duration, from 0
    assert editor.marker() is not None


def test_panel_plays_scrubs_and_shows_the_time():
    pytest.importorskip("viewer.app.imgui_backend")
    from tests.test_editor_panel_imgui import HeadlessPanel

    editor = timed_editor()
    ui = HeadlessPanel(editor)
    try:
        ui.click("header:animation")
        assert "animation:time" in ui.panel.widgets
        ui.click("animation:play")
        assert editor.playing
        ui.click("animation:play")
        assert not editor.playing
        ui.click("animation:phase")              # somewhere on the timeline
        assert 0.05 < editor.phase < 0.95
        seconds = float(editor.animation_time().split()[0])
        assert seconds == pytest.approx(1.0 + editor.phase * 4.0, abs=0.006)
        np.testing.assert_allclose(editor.marker()[0][:2],
                                   editor.animation.motion(0).position(seconds)[0], atol=2.0)
    finally:
        ui.close()


def moving_object_editor() -> Editor:
    ring = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]) + (400.0, 500.0)
    scene = Scene(camera=Camera(mode="2d", bounds=(0, 0, 800, 600)),
                  curves=[CurveSpec("b-spline", ring, closed=True),
                          CurveSpec("catmull-rom", KEYS, times=TIMES)],
                  animation=Animation(curve=1, object={"curve": 0}, duration=10.0))
    return Editor(scene)


def test_with_a_moving_object_the_timeline_runs_the_path_and_no_marker_is_drawn():
    editor = moving_object_editor()
    assert editor.active_curve == 0                  # the object, not the path, is active
    editor.scrub(2.5)
    # The path's pass (its times), not the active curve's constant-speed 10 s.
    assert editor.animation_time() == "2.50 s / 5.00 s"
    assert editor.phase == pytest.approx((2.5 - 1.0) / 4.0)
    assert editor.marker() is None                   # the object itself shows, posed
    editor.key("space")
    editor.tick(1.0)
    assert editor.animation_time() == "3.50 s / 5.00 s"


def test_posed_view_follows_an_edit_while_paused_and_leaves_the_scene_alone():
    from viewer.app.editor.posed import PosedView
    from viewer.export.animate import object_origin, poses, scene_at

    editor = moving_object_editor()
    scene = editor.scene
    ring = scene.curves[0].points.copy()
    view = PosedView()
    assert view.shown(editor) is None                # not played or scrubbed yet
    editor.scrub(2.0)
    shown, _ = view.shown(editor)
    np.testing.assert_allclose(shown.curves[0].points.mean(axis=0), KEYS[1], atol=1e-9)
    assert editor.set_kind("catmull-rom")            # the object itself edited, paused
    shown, _ = view.shown(editor)
    assert shown.curves[0].kind == "catmull-rom"
    expected = scene_at(scene, 0, poses(scene, [2.0]), object_origin(scene))
    np.testing.assert_allclose(shown.curves[0].points, expected.curves[0].points, atol=1e-12)
    np.testing.assert_array_equal(scene.curves[0].points, ring)   # a view, never an edit
    assert editor.undo() and scene.curves[0].kind == "b-spline"   # one step: the kind only
    assert not editor.undo()


def test_posed_view_flies_the_camera_and_leaves_the_scene_camera():
    from dataclasses import replace

    from viewer.app.editor.posed import PosedView
    from viewer.export.animate import camera_at

    editor = moving_object_editor()
    scene = editor.scene
    scene.animation = replace(scene.animation, camera_path=1)
    before = replace(scene.camera)
    editor.scrub(3.0)
    shown, _ = PosedView().shown(editor)
    assert shown.camera == camera_at(scene, 3.0) and shown.camera.mode == "3d"
    assert scene.camera == before
