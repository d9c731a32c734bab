"""Dragging a surface's net point in the real window with real X events (issue 20): the
point goes where the mouse put it (the recovery file and the saved scene say so, against
the camera's closed form), undo puts it back."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from tests.window.xwindow import XWindow, need_display
from viewer.scene import Camera, Scene, SurfaceSpec

pytestmark = pytest.mark.window

SIZE = (700, 400)
EYE, TARGET, FOV = (0.5, 1.5, 10.0), (0.5, 1.5, 0.0), 40.0
#: Scene units per window unit in the plane z = 0, seen straight down from EYE.
PER_PIXEL = 2 * EYE[2] * math.tan(math.radians(FOV / 2)) / SIZE[1]


def _window_of(point) -> tuple[float, float]:
    return (SIZE[0] / 2 + (point[0] - TARGET[0]) / PER_PIXEL,
            SIZE[1] / 2 - (point[1] - TARGET[1]) / PER_PIXEL)


def _scene() -> Scene:
    # A 4 × 4 Bezier net in z = 0, right of the panel (250 units on the left).
    x, y = np.mgrid[0:4, 0:4].astype(float)
    return Scene(size=SIZE, camera=Camera(mode="3d", eye=EYE, target=TARGET, up=(0, 1, 0),
                                          fov=FOV),
                 surfaces=[SurfaceSpec("bezier", np.dstack([x, y, 0.2 * x * y]),
                                       show_net=True, shading="zebra")])


def test_drag_a_net_point_with_x_events_then_recovery_save_and_undo(tmp_path):
    need_display()
    path = tmp_path / "scene.json"
    _scene().save(path)
    original = Scene.load(path)
    window = XWindow(tmp_path, str(path))
    try:
        assert tuple(window.records()[0]["framebuffer"]) == SIZE
        # net[2][1] is (2, 1, 0.4): off z = 0, so its pixel is the projection at z = 0.4.
        scale = PER_PIXEL * (EYE[2] - 0.4) / EYE[2]
        x = SIZE[0] / 2 + (2.0 - TARGET[0]) / scale
        y = SIZE[1] / 2 - (1.0 - TARGET[1]) / scale
        start = (round(x), round(y))
        end = (start[0] + 40, start[1] - 30)
        before = window.screenshot()
        after = window.mark()
        window.drag([start, (start[0] + 10, start[1] - 5), (start[0] + 25, start[1] - 20), end],
                    pause=0.03)
        expected = [2.0 + 40 * scale, 1.0 + 30 * scale, 0.4]
        # NB: a drag autosaves as it goes (at most once a second): the copy written after
        # the last motion holds where the mouse let go.
        autosave = window.wait_for(lambda r: r["event"] == "autosave", after=after)
        deadline = time.monotonic() + 10
        while True:
            recovered = Scene.load(autosave["path"]).surfaces[0].net
            if np.allclose(recovered[2, 1], expected, atol=1e-6) or time.monotonic() > deadline:
                break
            time.sleep(0.1)
        np.testing.assert_allclose(recovered[2, 1], expected, atol=1e-6)
        # the window drew the moved net and the re-tessellated surface: the picture
        # changed around the point's new place, and the old one
        moved = np.abs(window.screenshot() - before).max(axis=2) > 40
        for cx, cy in (start, end):
            assert moved[cy - 12:cy + 12, cx - 12:cx + 12].sum() > 20
        assert window.save()["ok"]
        saved = Scene.load(path).surfaces[0].net
        np.testing.assert_allclose(saved[2, 1], expected, atol=1e-6)
        moved = np.argwhere((saved != original.surfaces[0].net).any(axis=-1))
        assert moved.tolist() == [[2, 1]]
        window.key("ctrl+z")
        assert window.save()["ok"]
        assert Scene.load(path) == original
    finally:
        message = window.close()
    assert window.process.returncode == 0, message


def test_a_built_surface_follows_its_curve_while_the_key_is_dragged(tmp_path):
    """An extruded band (curve 0 along (0, 1.5, 0)) seen from straight above: while a key
    of its curve is held and moved (real X events), the window's picture already shows
    the band where the moved curve puts it; the saved scene has the key where the mouse
    let go, and the surface is still built from it."""
    need_display()
    from viewer.scene import CurveSpec

    eye, target = (1.5, 1.5, 10.0), (1.5, 1.5, 0.0)

    def window_of(point):
        return (round(SIZE[0] / 2 + (point[0] - target[0]) / PER_PIXEL),
                round(SIZE[1] / 2 - (point[1] - target[1]) / PER_PIXEL))

    keys = np.array([[0.0, 1.0], [1.5, 1.0], [3.0, 1.0], [4.5, 1.0]])
    scene = Scene(size=SIZE, camera=Camera(mode="3d", eye=eye, target=target, up=(0, 1, 0),
                                           fov=FOV),
                  curves=[CurveSpec("catmull-rom", keys, color="#202020")],
                  surfaces=[SurfaceSpec(source={"op": "extrude", "curves": [0],
                                                "vector": [0.0, 1.5, 0.0]},
                                        color="#2050e0")])
    path = tmp_path / "scene.json"
    scene.save(path)
    window = XWindow(tmp_path, str(path))

    def band(picture, point) -> bool:
        x, y = window_of(point)
        r, _, b = picture[y - 2:y + 3, x - 2:x + 3].reshape(-1, 3).mean(axis=0)
        return b - r > 60

    try:
        before = window.screenshot()
        below, above = (3.0, 0.75), (3.0, 2.25)
        assert not band(before, below) and band(before, above)
        start = window_of(keys[2])
        # 30 px down in 6 motions: 0.55 units
        words = ["mousemove", "--window", window.window, *map(str, start), "mousedown", "1"]
        for step in range(1, 7):
            words += ["sleep", "0.05", "mousemove", "--window", window.window,
                      str(start[0]), str(start[1] + 5 * step)]
        window.xdotool(*words)
        time.sleep(0.5)
        held = window.screenshot()                        # the button is still down
        window.xdotool("mouseup", "1")
        # the band's near edge went down with the key (at x = 3 it spans y 0.45 .. 1.95)
        assert band(held, below) and not band(held, above)
        assert band(held, (0.6, 1.5)) and band(before, (0.6, 1.5))   # far from it: kept
        assert window.save()["ok"]
        saved = Scene.load(path)
        np.testing.assert_allclose(saved.curves[0].points[2], [3.0, 1.0 - 30 * PER_PIXEL],
                                   atol=1e-6)
        np.testing.assert_array_equal(saved.curves[0].points[[0, 1, 3]], keys[[0, 1, 3]])
        assert saved.surfaces[0].source == scene.surfaces[0].source
    finally:
        message = window.close()
    assert window.process.returncode == 0, message
