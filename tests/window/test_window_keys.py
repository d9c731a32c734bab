"""Who gets the keyboard in the real window, with real X events (xdotool, Xvfb).

Keys typed into a text field or a question go to it and never to the shortcuts; typed
text arrives whole without the mouse moving (ImGui takes its queued input a few events
a frame, and the window keeps running frames until the queue is empty); Tab switches the
view and never moves ImGui's focus into a field.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from tests.window.test_window_panel import scene
from tests.window.xwindow import XWindow, need_display
from viewer.scene import Scene

pytestmark = pytest.mark.window

NAME = "abcdefghijklmnopqrstuvwxyzabcd"      # 30 letters, many of them shortcuts


def _wait_for_file(path, seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if path.exists():
            return True
        time.sleep(0.05)
    return False


def test_a_name_typed_into_save_as_arrives_whole_and_saves_without_moving_the_mouse(tmp_path):
    need_display()
    path = tmp_path / "scene.json"
    scene().save(path)
    window = XWindow(tmp_path, str(path))
    try:
        # One xdotool call: the name follows Ctrl+Shift+S at once (30 ms a letter), before
        # the question has even been drawn.
        window.xdotool("key", "--delay", "40", "ctrl+shift+s", "ctrl+a")
        window.xdotool("type", "--delay", "30", NAME)
        window.xdotool("key", "Return")
        target = tmp_path / f"{NAME}.json"
        assert _wait_for_file(target, 5.0), sorted(p.name for p in tmp_path.iterdir())
        saved = Scene.load(target)
        assert saved.to_dict() == scene().to_dict()      # no letter reached a shortcut
        assert not list(tmp_path.glob("*screenshot*"))
    finally:
        message = window.close()
    assert window.process.returncode == 0, message


def test_letters_typed_into_the_open_question_never_fire_shortcuts(tmp_path):
    need_display()
    path = tmp_path / "scene.json"
    scene().save(path)
    original = scene().to_dict()
    window = XWindow(tmp_path, str(path))
    try:
        # Every letter below is a shortcut (kinds, closed, overlays, screenshot, width),
        # typed by a fast hand right after Ctrl+O, before the question is drawn.
        letters = "6o1pgxvnmjtbcaw7f"
        after = window.mark()
        window.xdotool("key", "--delay", "5", "ctrl+o", *letters, "Return")
        # They went into the question's field: opening that name fails, and says so.
        failed = window.wait_for(lambda r: r["event"] == "error" and letters in r["error"],
                                 after=after)
        assert "NOT opened" in failed["error"]
        # Anything still queued would fire now, when the mouse moves.
        for x in range(300, 420, 20):
            window.move(x, 400)
        time.sleep(1.0)
        record = window.save()
        assert record["event"] == "save" and record["ok"], record
        assert Scene.load(path).to_dict() == original
        assert not list(tmp_path.glob("*screenshot*"))
    finally:
        message = window.close()
    assert window.process.returncode == 0, message


def test_tab_switches_the_view_and_leaves_the_shortcuts_alive(tmp_path):
    need_display()
    path = tmp_path / "scene.json"
    scene().save(path)
    window = XWindow(tmp_path, str(path))
    try:
        window.key("Tab")
        window.key("x")            # convex hull: alive after Tab
        record = window.save()
        assert record["event"] == "save" and record["ok"], record
        saved = Scene.load(path)
        assert saved.camera.mode == "3d" and saved.overlays.convex_hull is True
        window.key("Tab", "x")
        record = window.save()
        assert record["event"] == "save" and record["ok"], record
        saved = Scene.load(path)
        assert saved.camera.mode == "2d" and saved.overlays.convex_hull is False
        assert saved.curves[0].kind == "catmull-rom"
    finally:
        message = window.close()
    assert window.process.returncode == 0, message


def _edit(window: XWindow) -> None:
    window.key("o")                                     # close the curve: an edit


def test_ctrl_q_with_unsaved_edits_asks_and_cancel_save_discard_do_what_they_say(tmp_path):
    need_display()
    path = tmp_path / "scene.json"
    scene().save(path)
    recovery = tmp_path / "scene.recovery.json"
    window = XWindow(tmp_path, str(path))
    try:
        _edit(window)
        assert _wait_for_file(recovery, 3.0)
        after = window.mark()
        window.key("ctrl+q")
        window.prompt("close", after=after)
        time.sleep(0.5)
        assert window.process.poll() is None and recovery.exists()   # asks; keeps it
        after = window.mark()
        window.click("prompt:cancel")
        window.wait_for(lambda r: r["event"] == "prompt" and r["prompt"] is None, after=after)
        time.sleep(0.3)
        assert window.process.poll() is None and recovery.exists()
        # The close button asks the same question; Save writes the file and closes.
        after = window.mark()
        window.close_button()
        window.prompt("close", after=after)
        assert window.process.poll() is None
        window.click("prompt:save")
        assert window.process.wait(10) == 0
    finally:
        message = window.close()
    assert "unsaved" not in message
    assert Scene.load(path).curves[0].closed is True and not recovery.exists()

    # Discard: closes, the file as it was, no recovery copy.
    window = XWindow(tmp_path, str(path), log_name="second.log")
    try:
        _edit(window)
        assert _wait_for_file(recovery, 3.0)
    finally:
        message = window.close(answer="discard")
    assert window.process.returncode == 0, message
    assert [r for r in window.records() if r["event"] == "prompt" and r["prompt"]
            and r["prompt"]["kind"] == "close"]                      # it did ask
    assert Scene.load(path).curves[0].closed is True and not recovery.exists()


def test_number_key_6_then_undo_restores_the_kind_and_keys_and_redo_redoes_it(tmp_path):
    need_display()
    path = tmp_path / "scene.json"
    scene().save(path)
    original = Scene.load(path).to_dict()
    window = XWindow(tmp_path, str(path))
    try:
        window.key("6")
        assert window.save()["ok"]
        bezier = Scene.load(path).curves[0]
        assert bezier.kind == "bezier" and len(bezier.points) == 10     # 4 keys, 3 segments
        window.key("ctrl+z")
        assert window.save()["ok"]
        assert Scene.load(path).to_dict() == original
        window.key("ctrl+y")
        assert window.save()["ok"]
        np.testing.assert_array_equal(Scene.load(path).curves[0].points, bezier.points)
    finally:
        message = window.close()
    assert window.process.returncode == 0, message


def _latest(window: XWindow, event: str):
    found = [r[event] for r in window.records() if r["event"] == event]
    return found[-1] if found else None


def _window_points(camera: dict, points, size) -> np.ndarray:
    """Window coordinates (y down) of scene points under ``camera``, by viewer.camera."""
    from viewer.camera import project_to_pixels, view_projection
    from viewer.scene import Camera

    view = Camera(**{k: tuple(v) if isinstance(v, list) else v for k, v in camera.items()})
    padded = np.column_stack([points, np.zeros(len(points))])
    pixels, _ = project_to_pixels(padded, view_projection(view, size), size)
    return np.column_stack([pixels[:, 0], size[1] - pixels[:, 1]])


def test_at_start_the_curve_being_edited_is_not_under_the_panel(tmp_path):
    need_display()
    window = XWindow(tmp_path)                     # the demo: curve 0 in the top-left corner
    try:
        ready = window.records()[0]
        assert ready["event"] == "ready"
        size = tuple(ready["framebuffer"])
        window.wait_for(lambda r: r["event"] == "stats" or r["event"] == "camera")
        time.sleep(0.5)
        panel = window.widget("panel")
        keys = np.asarray(Scene.demo().curves[0].points)
        inside = _window_points(_latest(window, "camera"), keys, size)
        x0, y0, x1, y1 = panel
        under = ((inside[:, 0] >= x0) & (inside[:, 0] <= x1) & (inside[:, 1] >= y0)
                 & (inside[:, 1] <= y1))
        assert not under.any(), (panel, inside)
        assert (inside[:, 0] < size[0]).all() and (inside[:, 1] > 0).all()
        # The demo's own camera had them under the panel: the window framed them beside it.
        demo = Scene.demo().to_dict()["camera"]
        start = _window_points(demo, keys, size)
        assert ((start[:, 0] >= x0) & (start[:, 0] <= x1) & (start[:, 1] >= y0)
                & (start[:, 1] <= y1)).any()
        # F frames beside it too (after a pan that put them back under it).
        window.drag([(700, 400), (500, 400), (300, 400)], pause=0.05)
        time.sleep(0.5)
        panned = _window_points(_latest(window, "camera"), keys, size)
        assert (panned[:, 0] < x1).any()
        window.key("f")
        time.sleep(0.5)
        again = _window_points(_latest(window, "camera"), keys, size)
        assert (again[:, 0] > x1).all()
    finally:
        message = window.close()
    assert window.process.returncode == 0, message


def test_a_scene_larger_than_the_screen_opens_a_window_that_fits_it(tmp_path):
    need_display()
    from viewer.app.window import fit_size
    from viewer.scene import Camera, CurveSpec

    path = tmp_path / "big.json"
    big = Scene(size=(2400, 1800), camera=Camera(bounds=(0, 0, 2400, 1800)),
                curves=[CurveSpec("natural", [[600, 300], [1200, 1500], [2200, 900]])])
    big.save(path)
    window = XWindow(tmp_path, str(path))
    try:
        screen = tuple(int(v) for v in window.xdotool("getdisplaygeometry").split())
        width, height = window.records()[0]["window"]
        assert width <= screen[0] and height <= screen[1]
        assert max(width, height) >= 0.9 * min(screen)         # fitted, not tiny
        assert abs(width / height - 2400 / 1800) < 2 / height   # the aspect kept
        # A question opens inside the screen.
        after = window.mark()
        window.key("ctrl+shift+s")
        window.prompt("save_as", after=after)
        box = window.widget("prompt")
        assert 0 <= box[0] and box[2] <= width and 0 <= box[1] and box[3] <= height
        window.key("Escape")
        assert window.save()["ok"]
        assert Scene.load(path).size == (2400, 1800)           # the scene keeps its size
    finally:
        message = window.close()
    assert window.process.returncode == 0, message
    assert fit_size((2400, 1800), (1280, 1024)) == (1280, 960)
    assert fit_size((1000, 3000), (1280, 1024)) == (341, 1024)
    assert fit_size((640, 480), (1280, 1024)) == (640, 480)
