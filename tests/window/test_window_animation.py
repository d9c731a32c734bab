"""The real object moving in the real window (Xvfb, X events): a scene whose
``animation.object`` is a small closed red curve riding a timed 3D path. Played and paused
twice with the space bar, the window's screenshots show the object's centre where the path
projects at the timeline's time (within 3 px), drawn in 3D through the GPU pipeline (not
the flat marker), and Ctrl+S writes the file exactly as it was: the pose is a view of the
scene, never an edit.
"""

from __future__ import annotations

import time

import numpy as np

from tests.window.xwindow import XWindow, need_display
from viewer.camera import project_to_pixels, view_projection
from viewer.export.animate import scene_motion
from viewer.scene import Animation, Camera, CurveSpec, Overlays, Scene

PLAIN = Overlays(control_points=False, control_graph=False, grid=False, axes=False,
                 halo=False, depth_fade=False)
# The object's own place: in view (top right), where it must no longer be drawn once posed
# (a second ring there would pull the red pixels' centre off the path).
RING_AT = (3.8, 1.8, 0.0)


def ring(radius: float, centre, count: int = 8) -> np.ndarray:
    s = np.linspace(0, 2 * np.pi, count, endpoint=False)
    return np.stack([radius * np.cos(s), radius * np.sin(s), np.zeros(count)], 1) + centre


def flight() -> Scene:
    path = CurveSpec("catmull-rom", [[0, -1, 0], [1, 1, -1], [2.5, 0.5, 0.5], [3.5, -1, 0]],
                     color="#d0d0d0", width=1.0, times=[0.0, 1.0, 3.0, 4.0])
    thing = CurveSpec("b-spline", ring(0.15, RING_AT), closed=True, color="#ff0000", width=5.0)
    return Scene(size=(760, 420), camera=Camera(mode="3d", eye=(1.0, 1.0, 6.0),
                                                target=(0.5, 0.0, 0.0), fov=45.0),
                 overlays=PLAIN, curves=[path, thing],
                 animation=Animation(curve=0, object={"curve": 1}, orientation="rmf"))


def red_centre(image: np.ndarray, left: float) -> np.ndarray:
    red = (image[..., 0] > 150) & (image[..., 1] < 110) & (image[..., 2] < 110)
    red[:, : int(np.ceil(left))] = False           # the panel's pixels are not the scene's
    ys, xs = np.nonzero(red)
    assert len(xs) > 20, "the object is not in the window"
    return np.array([xs.mean() + 0.5, ys.mean() + 0.5])


def test_object_plays_in_the_window_where_the_path_projects_and_the_file_stays(tmp_path):
    need_display()
    scene = flight()
    scene_path = tmp_path / "flight.json"
    scene.save(scene_path)
    original = scene_path.read_bytes()
    motion = scene_motion(scene)
    window = XWindow(tmp_path, str(scene_path))
    try:
        size = next(r["framebuffer"] for r in window.records() if r["event"] == "ready")
        left = window.widget("panel")[2]
        found, expected = [], []
        for played in (0.8, 1.5):
            after = window.mark()
            window.key("space")                    # play
            time.sleep(played)
            window.key("space")                    # pause: the object stays where it is
            stop = window.wait_for(lambda r: r["event"] == "timeline"
                                   and r["timeline"] is not None, after=after)
            image = window.screenshot()
            camera = [r["camera"] for r in window.records() if r["event"] == "camera"][-1]
            seconds = motion.start + stop["phase"] * motion.duration
            where = motion.keys.evaluate(np.array([seconds]))      # Hermite form in time
            mvp = view_projection(Camera(**{k: tuple(v) if isinstance(v, list) else v
                                            for k, v in camera.items()}), size)
            pixels, _ = project_to_pixels(where, mvp, size)
            expected.append([pixels[0, 0], size[1] - pixels[0, 1]])
            found.append(red_centre(image, left))
        found, expected = np.array(found), np.array(expected)
        assert np.all(np.hypot(*(found - expected).T) < 3.0), (found, expected)
        assert np.hypot(*(expected[1] - expected[0])) > 10, "the object did not move"
        record = window.save()
        assert record["event"] == "save", record
        assert scene_path.read_bytes() == original       # no pose baked into the file
    finally:
        window.close()
