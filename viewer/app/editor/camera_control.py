"""Camera control: orbit, pan, zoom to the cursor, frame all, and the 2D/3D toggle.

The controller moves ``scene.camera`` in place. Camera moves are views, not edits: they
are neither undone nor counted as unsaved changes. A 2D camera is its ``bounds``; a 3D one
its ``eye``, ``target``, ``up`` and ``fov`` (:class:`viewer.scene.Camera`).
"""

from __future__ import annotations

import copy
import math

import numpy as np

from viewer.camera import frame_bounds, frame_eye
from viewer.scene import Camera, Scene

from .constants import ORBIT_RADIANS_PER_UNIT, ZOOM_PER_WHEEL_STEP
from .viewport import Viewport, pad3

__all__ = ["CameraController"]


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """``v`` turned by ``angle`` (radians) about ``axis`` (Rodrigues)."""
    axis = axis / np.linalg.norm(axis)
    return (v * math.cos(angle) + np.cross(axis, v) * math.sin(angle)
            + axis * (axis @ v) * (1 - math.cos(angle)))


class CameraController:
    """Moves the camera of ``scene`` in response to drags, the wheel and keys.

    Every method takes framebuffer pixels (y up), as :class:`Viewport` makes them.

    Examples
    --------
    >>> scene = Scene(size=(100, 100), camera=Camera(bounds=(0, 0, 100, 100)))
    >>> control = CameraController(scene, Viewport(scene, (100, 100), (100, 100)))
    >>> control.pan(np.array([50.0, 50.0]), np.array([60.0, 50.0]))
    >>> scene.camera.bounds
    (-10.0, 0.0, 90.0, 100.0)
    """

    def __init__(self, scene: Scene, viewport: Viewport) -> None:
        self.scene = scene
        self.viewport = viewport
        self._cameras: dict[str, Camera] = {}   # each mode's last camera, for toggle_view

    def pan(self, previous: np.ndarray, cursor: np.ndarray) -> None:
        """Move the view so that the scene point under ``previous`` follows to ``cursor``
        (in 3D: the point at the target's depth)."""
        camera, view = self.scene.camera, self.viewport
        if camera.mode == "2d":
            delta = (view.unproject(cursor, 0.0) - view.unproject(previous, 0.0))[:2]
            bounds = np.array(camera.bounds, float) - np.tile(delta, 2)
            camera.bounds = tuple(float(v) for v in bounds)
        else:
            target = np.array(camera.target, float)
            depth = view.ndc_depth(target)
            delta = view.unproject(cursor, depth) - view.unproject(previous, depth)
            camera.eye = tuple(float(v) for v in np.array(camera.eye) - delta)
            camera.target = tuple(float(v) for v in target - delta)

    def orbit(self, delta_px: np.ndarray) -> None:
        """Turn the eye about the target: x about ``up``, y about the side axis (3D)."""
        camera = self.scene.camera
        eye, target = np.array(camera.eye, float), np.array(camera.target, float)
        up = np.array(camera.up, float) / np.linalg.norm(camera.up)
        offset = _rotate(eye - target, up, -delta_px[0] * ORBIT_RADIANS_PER_UNIT)
        side = np.cross(up, offset)
        if np.linalg.norm(side) > 1e-12:
            tilted = _rotate(offset, side, delta_px[1] * ORBIT_RADIANS_PER_UNIT)
            # NB: stop short of the poles, where up and the view direction become parallel.
            if abs(tilted @ up) / np.linalg.norm(tilted) < 0.995:
                offset = tilted
        camera.eye = tuple(float(v) for v in target + offset)

    def zoom(self, cursor: np.ndarray, steps: float) -> None:
        """Wheel ``steps`` (positive: zoom in) about the scene point under ``cursor``.

        2D: the bounds shrink about that point; 3D: eye and target move towards the point
        where the cursor ray crosses the target's plane. Zooms that would collapse the
        view or overflow are skipped.
        """
        factor = ZOOM_PER_WHEEL_STEP ** float(np.clip(steps, -10, 10))
        camera, view = self.scene.camera, self.viewport
        if camera.mode == "2d":
            anchor = view.unproject(cursor, 0.0)[:2]
            bounds = np.array(camera.bounds, float).reshape(2, 2)
            new = anchor + (bounds - anchor) * factor
            if np.isfinite(new).all() and (new[1] - new[0]).min() > 1e-9 * max(
                    1.0, float(np.abs(new).max())):
                camera.bounds = tuple(float(v) for v in new.ravel())
        else:
            eye, target = np.array(camera.eye, float), np.array(camera.target, float)
            distance = float(np.linalg.norm(target - eye))
            origin, direction = view.ray(cursor)
            forward = (target - eye) / distance
            anchor = origin + direction * ((target - origin) @ forward) / (direction @ forward)
            new_eye = anchor + (eye - anchor) * factor
            new_target = anchor + (target - anchor) * factor
            if np.isfinite([*new_eye, *new_target]).all() and \
                    np.linalg.norm(new_target - new_eye) > 1e-6:
                camera.eye = tuple(float(v) for v in new_eye)
                camera.target = tuple(float(v) for v in new_target)

    def _all_points(self) -> np.ndarray:
        if not self.scene.curves:
            return np.zeros((0, 3))
        return np.concatenate([pad3(spec.points) for spec in self.scene.curves])

    def frame_all(self, left: float = 0.0) -> bool:
        """Fit the camera to every key, keeping the 3D view direction; False without keys.

        ``left`` in [0, 0.5] is the fraction of the width on the left that something
        covers (the window's panel): the keys are framed in the rest.
        """
        points = self._all_points()
        if not len(points):
            return False
        # NB: one framing rule with the loader's (viewer.camera.frame_bounds / frame_eye).
        camera = self.scene.camera
        size = self.viewport.framebuffer_size
        if camera.mode == "2d":
            camera.bounds = frame_bounds(points[:, :2], size, left=left,
                                         aspect=getattr(camera, "aspect", "equal"))
        else:
            camera.eye, camera.target = frame_eye(
                points, size, direction=np.subtract(camera.eye, camera.target, dtype=float),
                up=camera.up, fov=camera.fov, left=left)
        return True

    def forget_cameras(self) -> None:
        """A new scene came in: the cameras kept for :meth:`toggle_view` were the old one's."""
        self._cameras.clear()

    def toggle_view(self, left: float = 0.0) -> None:
        """Switch between the 2D top view and the 3D perspective view.

        Each mode's last camera is kept, so switching back returns to the same view; a
        first switch frames every key (``left`` as in :meth:`frame_all`).
        """
        camera = self.scene.camera
        self._cameras[camera.mode] = copy.deepcopy(camera)
        if camera.mode == "3d":
            camera.mode = "2d"
            if "2d" in self._cameras:
                camera.bounds = self._cameras["2d"].bounds
            else:
                self.frame_all(left)
        else:
            camera.mode = "3d"
            if "3d" in self._cameras:
                saved = self._cameras["3d"]
                camera.eye, camera.target, camera.up, camera.fov = (
                    saved.eye, saved.target, saved.up, saved.fov)
            else:
                camera.target, camera.up = (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)
                camera.eye = (0.0, -0.6, 0.8)
                self.frame_all(left)
