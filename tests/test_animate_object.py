"""A real object moving in 3D: each GIF frame is the scene rendered by the GPU pipeline with
the object's keys placed on the path; its centre, found from the frame's pixels, sits where
the path projects at that frame's time (within 2 px). In 2D a bar-shaped curve turns with
the path: its pixels' principal axis follows the tangent. The camera can fly along a path.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from viewer.camera import project_to_pixels, view_projection
from viewer.export.animate import animate, camera_at, poses, scene_at, scene_motion
from viewer.scene import Animation, Camera, CurveSpec, Overlays, Scene, SceneError

PLAIN = Overlays(control_points=False, control_graph=False, grid=False, axes=False,
                 halo=False, depth_fade=False)


def ring(radius: float, centre, count: int = 8) -> np.ndarray:
    s = np.linspace(0, 2 * np.pi, count, endpoint=False)
    return np.stack([radius * np.cos(s), radius * np.sin(s), np.zeros(count)], 1) + centre


def gif_frames(path) -> list[np.ndarray]:
    frames = []
    with Image.open(path) as gif:
        for index in range(gif.n_frames):
            gif.seek(index)
            frames.append(np.asarray(gif.convert("RGB"), dtype=np.float64))
    return frames


def red_centre(frame: np.ndarray) -> np.ndarray:
    red = (frame[:, :, 0] > 150) & (frame[:, :, 1] < 110) & (frame[:, :, 2] < 110)
    ys, xs = np.nonzero(red)
    assert len(xs) > 20, "the object is not in the frame"
    return np.array([xs.mean() + 0.5, ys.mean() + 0.5])


def test_object_centre_in_each_frame_is_on_the_projected_path(tmp_path):
    path = CurveSpec("catmull-rom", [[-2, -1, 0], [-1, 1, -1], [1, 0.5, 0.5], [2, -1, 0]],
                     color="#d0d0d0", width=1.0, times=[0.0, 0.5, 2.5, 3.0])
    # The object: a ring of its own, somewhere else in the scene; its centre rides the path.
    thing = CurveSpec("b-spline", ring(0.12, (5.0, 5.0, 5.0)), closed=True, color="#ff0000",
                      width=5.0)
    scene = Scene(size=(220, 160), camera=Camera(mode="3d", eye=(0.5, 1.5, 7.0),
                                                 target=(0, 0, 0), fov=50.0),
                  overlays=PLAIN, curves=[path, thing],
                  animation=Animation(curve=0, object={"curve": 1}, orientation="rmf"))
    frames = 7
    positions = animate(scene, tmp_path / "o.gif", frames=frames, fps=7, progress=None)
    images = gif_frames(tmp_path / "o.gif")
    assert len(images) == frames
    # Independent of Motion's evaluation: the per-key Hermite form in time units.
    motion = scene_motion(scene)
    times = np.linspace(0.0, 3.0, frames)
    expected = motion.keys.evaluate(times)
    np.testing.assert_allclose(positions, expected, atol=1e-12)
    mvp = view_projection(scene.camera, scene.size)
    pixels, _ = project_to_pixels(expected, mvp, scene.size)
    pixels[:, 1] = scene.size[1] - pixels[:, 1]
    for index, (image, where) in enumerate(zip(images, pixels, strict=True)):
        found = red_centre(image)
        assert np.hypot(*(found - where)) < 2.0, (index, found, where)
    # The ring is drawn once per frame, at its place, not also where it was.
    original, _ = project_to_pixels(ring(0.12, (5.0, 5.0, 5.0)), mvp, scene.size)
    inside = (original > 0).all(axis=1) & (original < scene.size).all(axis=1)
    assert not inside.any()


def test_nearer_curve_hides_the_object_in_3d(tmp_path):
    # Depth, not compositing: a thick curve between the camera and the path covers the
    # object where it passes behind it.
    path = CurveSpec("catmull-rom", [[-2, 0, 0], [0, 0, 0], [2, 0, 0]], color="#d0d0d0",
                     width=1.0)
    thing = CurveSpec("b-spline", ring(0.2, (0, 0, 0)), closed=True, color="#ff0000",
                      width=6.0)
    wall = CurveSpec("catmull-rom", [[0, -1, 2], [0, 0, 2], [0, 1, 2]], color="#0000ff",
                     width=40.0)
    scene = Scene(size=(200, 120), camera=Camera(mode="3d", eye=(0, 0, 6), target=(0, 0, 0),
                                                 fov=45.0),
                  overlays=PLAIN, curves=[path, thing, wall],
                  animation=Animation(curve=0, object={"curve": 1}, orientation="none",
                                      speed="keys"))
    animate(scene, tmp_path / "d.gif", frames=3, fps=3, progress=None)
    first, middle, _ = gif_frames(tmp_path / "d.gif")
    red = [((f[:, :, 0] > 150) & (f[:, :, 1] < 110) & (f[:, :, 2] < 110)).sum()
           for f in (first, middle)]
    assert red[0] > 50 and red[1] < 0.2 * red[0]


def test_2d_object_turns_with_the_path(tmp_path):
    path = CurveSpec("catmull-rom", [[0, 0], [60, 80], [140, 70], [200, 0]],
                     color="#e0e0e0", width=1.0)
    bar = CurveSpec("hermite", [[-14, 0], [14, 0]], tangents=[[28, 0], [28, 0]],
                    color="#ff0000", width=4.0)
    scene = Scene(size=(240, 160), camera=Camera(mode="2d", bounds=(-20, -20, 220, 120)),
                  overlays=PLAIN, curves=[path, bar],
                  animation=Animation(curve=0, object={"curve": 1}, origin=(0.0, 0.0)))
    animate(scene, tmp_path / "b.gif", frames=5, fps=5, progress=None)
    posed = poses(scene, scene_motion(scene).frame_times(5))
    for image, rotation in zip(gif_frames(tmp_path / "b.gif"), posed.rotations, strict=True):
        red = (image[:, :, 0] > 150) & (image[:, :, 1] < 110) & (image[:, :, 2] < 110)
        ys, xs = np.nonzero(red)
        cloud = np.stack([xs - xs.mean(), -(ys - ys.mean())], 1)     # y up, as the scene
        axis = np.linalg.eigh(cloud.T @ cloud)[1][:, -1]
        forward = rotation[:2, 0] / np.linalg.norm(rotation[:2, 0])
        assert abs(axis @ forward) > np.cos(np.radians(4))
        assert abs(rotation[2, 2] - 1) < 1e-12          # it turns in the plane


def test_scene_at_places_the_keys_rigidly():
    scene = Scene(curves=[CurveSpec("catmull-rom", [[0, 0, 0], [1, 2, 0], [3, 1, 1]]),
                          CurveSpec("hermite", [[1, 0, 0], [2, 0, 0]],
                                    tangents=[[1, 0, 0], [0, 1, 0]])],
                  camera=Camera(mode="3d", eye=(0, 0, 9)),
                  animation=Animation(object={"curve": 1}, origin=(1.5, 0.0, 0.0)))
    posed = poses(scene, [0.0, 1.3, 4.0])
    for index in range(3):
        moved = scene_at(scene, index, posed).curves[1]
        rotation, position = posed.rotations[index], posed.positions[index]
        np.testing.assert_allclose(moved.points, (scene.curves[1].points - [1.5, 0, 0])
                                   @ rotation.T + position, atol=1e-12)
        np.testing.assert_allclose(moved.tangents, scene.curves[1].tangents @ rotation.T,
                                   atol=1e-12)
        # Rigid: distances between keys kept.
        assert np.isclose(np.linalg.norm(np.diff(moved.points, axis=0)), 1.0)
    assert scene_at(scene, 0, posed).curves[0] == scene.curves[0]     # the path stays


def test_camera_flies_along_its_path_looking_ahead():
    scene = Scene(curves=[CurveSpec("catmull-rom", [[0, 0, 0], [1, 2, 0], [3, 1, 1]]),
                          CurveSpec("natural", [[0, 0, 5], [2, 0.5, 3], [4, 0, 1]])],
                  camera=Camera(mode="3d", eye=(0, 0, 9), target=(0, 0, 0)),
                  animation=Animation(camera_path=1, duration=2.0))
    motion = scene_motion(scene, 1)
    for time in (0.0, 0.7, 2.0):
        camera = camera_at(scene, time)
        np.testing.assert_allclose(camera.eye, motion.position(time)[0], atol=1e-12)
        heading = np.subtract(camera.target, camera.eye)
        velocity = motion.velocity(time)[0]
        np.testing.assert_allclose(heading / np.linalg.norm(heading),
                                   velocity / np.linalg.norm(velocity), atol=1e-12)
        assert np.isclose(np.linalg.norm(heading), 9.0)   # the scene camera's reach


def test_unknown_moving_object_is_named():
    scene = Scene(curves=[CurveSpec("catmull-rom", [[0, 0], [1, 1], [2, 0]])])
    scene = replace(scene, animation=Animation(object={"curve": 5}))
    with pytest.raises(ValueError, match="animation.object.curve: 5 does not exist"):
        scene_at(scene, 0, poses(scene, [0.0]))


PATH_2D = '{"kind": "catmull-rom", "points": [[0, 0], [1, 1], [2, 0], [3, 1]]'


@pytest.mark.parametrize("curve, animation, message", [
    (', "times": [0, 1, 1, 2]}', "{}",
     r"s.json: curves\[0\].times\[2\]: expected more than times\[1\] = 1.0, got 1.0"),
    (', "times": [0, 1, 2]}', "{}", r"curves\[0\].times: expected 4 times"),
    (', "ease_to": [0, 1.5, 0, 0]}', "{}", r"curves\[0\].ease_to\[1\]: expected a number in"),
    (', "ease_from": [0, 0.5]}', "{}", r"curves\[0\].ease_from: expected a number or 4 numbers"),
    (', "times": [0, 1, 2, 3]}', '{"speed": "constant"}', r"animation.speed: \"constant\""),
    ("}", '{"object": {"curve": 2}}', r"animation.object.curve: curve 2 does not exist"),
    ("}", '{"object": {"surface": 0}}', r"animation.object.surface: surface 0 does not exist"),
    ("}", '{"object": {"curve": 0, "surface": 0}}', r"animation.object: expected \{\"curve\""),
    ("}", '{"camera_path": 3}', r"animation.camera_path: curve 3 does not exist"),
    ("}", '{"orientation": "up", "up": [0, 0, 0]}', r"animation.up: expected a direction"),
    ("}", '{"easing": "bounce"}', r"animation.easing: unknown easing 'bounce'"),
    ("}", '{"max_bank": 95}', r"animation.max_bank: expected degrees in \[0, 90\)"),
])
def test_scene_file_errors_name_the_place(curve, animation, message):
    text = f'{{"version": 1, "curves": [{PATH_2D}{curve}], "animation": {animation}}}'
    with pytest.raises(SceneError, match=message):
        Scene.loads(text, "s.json")


def test_animation_fields_round_trip_and_stay_out_of_plain_files():
    plain = Scene.loads(f'{{"version": 1, "curves": [{PATH_2D}}}]}}')
    assert set(plain.to_dict()["animation"]) == {"curve", "duration", "shape", "size"}
    text = (f'{{"version": 1, "curves": [{PATH_2D}, "times": [0, 0.5, 2, 3], "ease_to": 0.5}}],'
            ' "animation": {"object": {"curve": 0}, "origin": [1, 0.5], "orientation": "frenet",'
            ' "easing": "ease-out", "rate": 12.5, "camera_path": 0}}')
    scene = Scene.loads(text)
    assert Scene.loads(scene.dumps()) == scene
    assert scene.animation.origin == (1.0, 0.5) and scene.curves[0].ease_to == 0.5


def test_marker_seen_from_the_flying_camera(tmp_path):
    path = CurveSpec("catmull-rom", [[-1, 0, 0], [0, 0.5, 0], [1, 0, 0]], color="#d0d0d0")
    # The camera flies toward the path, looking down −z at it.
    flight = CurveSpec("catmull-rom", [[0.3, 1, 8], [0, 1, 6], [-0.3, 1, 4]], color="#d0d0d0")
    scene = Scene(size=(200, 150), camera=Camera(mode="3d", eye=(0, 1, 6), target=(0, 0, 0)),
                  overlays=PLAIN, curves=[path, flight],
                  animation=Animation(curve=0, camera_path=1, shape="circle", size=12.0,
                                      speed="keys"))
    animate(scene, tmp_path / "f.gif", frames=3, fps=3, progress=None)
    motion = scene_motion(scene)
    for time, image in zip(motion.frame_times(3), gif_frames(tmp_path / "f.gif"), strict=True):
        camera = camera_at(scene, float(time))
        where, _ = project_to_pixels(motion.position(time), view_projection(camera, scene.size),
                                     scene.size)
        dark = image.max(axis=2) < 80                   # the marker's dark fill
        ys, xs = np.nonzero(dark)
        assert len(xs) > 20
        found = np.array([xs.mean() + 0.5, ys.mean() + 0.5])
        assert np.hypot(*(found - [where[0, 0], scene.size[1] - where[0, 1]])) < 2.0
