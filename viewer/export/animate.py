"""``splineview animate``: an object (or a marker) travelling a path, as GIF or MP4.

When is the object where: :func:`scene_motion` makes a :class:`splines.timing.Motion` of
the scene's path (``animation.curve``) from its ``times`` and per-key eases, or from
``animation.duration`` and ``speed`` (constant speed by default, as this command always
did), with ``animation.easing`` over the pass. How it turns: :func:`poses` adds the
rotation of :func:`splines.orientation.orientation` (``animation.orientation``).

With ``animation.object`` (``{"curve": i}``, or ``{"surface": j}`` where the scene has
surfaces) that item itself moves: :func:`scene_at` is the scene at one time, its keys
placed rigidly at ``R · (p − origin) + position`` (``origin``: ``animation.origin``, or
the centre of the item's bounding box), and each frame is that scene rendered by
:func:`viewer.render` — the GPU pipeline, in 3D with depth. ``animation.camera_path``
puts the eye on another curve, looking along its tangent (a fly-through). Without an
object, the scene is rendered once and a marker (``animation.shape``) is composited on
each frame, as before (drawn with Pillow at 4× and downsampled; above everything, like
the control points).

Example
-------
>>> from viewer.scene import Scene
>>> positions = animate(Scene.demo(), "demo.gif", frames=24, fps=12)   # doctest: +SKIP
>>> positions.shape                                                      # doctest: +SKIP
(24, 2)
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, TextIO

import numpy as np
from PIL import Image, ImageDraw

from splines.orientation import orientation, quaternions
from splines.timing import Motion
from viewer.camera import project_to_pixels, view_projection

__all__ = ["marker_stops", "marker_pixels", "draw_marker", "animate", "write_frames",
           "ProgressBar", "Poses", "scene_motion", "poses", "object_origin", "place",
           "scene_at", "camera_at"]

_SUPERSAMPLE = 4
#: The marker: dark fill with a white rim, visible on light and dark backgrounds alike and
#: on top of a curve of any colour.
MARKER_FILL = (0.13, 0.13, 0.13, 1.0)
_RIM_COLOR = (255, 255, 255)

# Unit outlines, pointing along +x, centred on the stop; scaled by the marker size (px).
_SHAPES = {
    "arrow": np.array([[0.5, 0.0], [-0.5, 0.42], [-0.25, 0.0], [-0.5, -0.42]]),
    "triangle": np.array([[0.5, 0.0], [-0.5, 0.45], [-0.5, -0.45]]),
    "square": np.array([[0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5], [0.5, -0.5]]),
}


def scene_motion(scene: Any, index: int | None = None, *, curve: Any = None,
                 previous: Motion | None = None) -> Motion:
    """The :class:`splines.timing.Motion` of curve ``index`` (default: the path,
    ``animation.curve``) under the scene's animation settings.

    ``curve`` is the curve's built form when the caller has it (the editor's document);
    ``previous`` its motion before an edit, whose arc-length table is kept for the
    segments the edit left alone (:class:`~splines.timing.Motion`).

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> motion = scene_motion(Scene.demo())
    >>> motion.duration, motion.speed_mode
    (4.0, 'constant')
    """
    animation = scene.animation
    index = animation.curve if index is None else index
    if not 0 <= index < len(scene.curves):
        raise ValueError(
            f"animation.curve: {index} is not a curve index (the scene has "
            f"{len(scene.curves)} curve(s))")
    spec = scene.curves[index]
    speed = animation.speed or ("keys" if spec.times is not None else "constant")
    try:
        return Motion(spec.to_curve() if curve is None else curve, spec.times,
                      duration=animation.duration, speed=speed, ease_to=spec.ease_to,
                      ease_from=spec.ease_from, easing=animation.easing, previous=previous)
    except ValueError as error:
        raise ValueError(f"curves[{index}].{error}") from None


@dataclass(frozen=True)
class Poses:
    """Where the moving object is and how it is turned at each of ``times``.

    Attributes
    ----------
    times : (n,) seconds
    positions : (n, 3) scene units (z = 0 for a 2D path)
    rotations : (n, 3, 3) columns: the object's +x (forward), +y, +z in the scene
    quaternions : (n, 4) the rotations as (x, y, z, w)
    """

    times: np.ndarray
    positions: np.ndarray
    rotations: np.ndarray

    @property
    def quaternions(self) -> np.ndarray:
        return quaternions(self.rotations)


def _lift(points: np.ndarray) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64)
    if points.shape[-1] == 2:
        return np.concatenate([points, np.zeros((*points.shape[:-1], 1))], axis=-1)
    return points


def poses(scene: Any, times: np.ndarray, motion: Motion | None = None) -> Poses:
    """Position and rotation of the moving object at ``times`` (seconds).

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> p = poses(Scene.demo(), [0.0, 2.0])
    >>> p.positions.shape, p.rotations.shape
    ((2, 3), (2, 3, 3))
    """
    motion = scene_motion(scene) if motion is None else motion
    animation = scene.animation
    tau = np.atleast_1d(np.asarray(times, dtype=np.float64))
    t, _ = motion.parameter(tau)
    positions = _lift(motion.path.evaluate(t).reshape(len(t), -1))
    if animation.orientation == "none":
        rotations = np.broadcast_to(np.eye(3), (len(t), 3, 3)).copy()
    else:
        lateral = motion.lateral_acceleration(tau) if animation.max_bank > 0 else None
        rotations = orientation(motion.path, t, animation.orientation, up=animation.up,
                                lateral=lateral, gravity=animation.gravity,
                                max_bank=animation.max_bank)
    return Poses(tau, positions, rotations)


def _moving_item(scene: Any) -> tuple[str, int]:
    moving = scene.animation.object or {}
    (kind, index), = moving.items()
    items = scene.curves if kind == "curve" else getattr(scene, "surfaces", [])
    if not 0 <= index < len(items):
        raise ValueError(f"animation.object.{kind}: {index} does not exist (the scene has "
                         f"{len(items)})")
    return kind, index


def _item_points(scene: Any) -> np.ndarray:
    kind, index = _moving_item(scene)
    if kind == "curve":
        return _lift(scene.curves[index].points)
    patches, _ = scene.surfaces[index].bezier_patches(scene)
    return np.asarray(patches, dtype=np.float64).reshape(-1, 3)


def object_origin(scene: Any) -> np.ndarray:
    """The point of the moving object that rides on the path, (3,): ``animation.origin``,
    or the centre of the bounding box of the object's keys."""
    if scene.animation.origin is not None:
        return _lift(np.asarray(scene.animation.origin, dtype=np.float64))
    points = _item_points(scene)
    return (points.min(axis=0) + points.max(axis=0)) / 2


def place(points: np.ndarray, origin: np.ndarray, position: np.ndarray,
          rotation: np.ndarray) -> np.ndarray:
    """``R · (p − origin) + position`` for points ``(..., 3)``.

    Examples
    --------
    >>> quarter = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    >>> place(np.array([[1.0, 0, 0]]), np.zeros(3), np.array([5.0, 0, 0]), quarter).tolist()
    [[5.0, 1.0, 0.0]]
    """
    return (np.asarray(points) - origin) @ rotation.T + position


_TANGENT_FIELDS = ("start_tangent", "end_tangent", "tangents", "tangents_in", "tangents_out")


def _placed_curve(spec: Any, origin: np.ndarray, position: np.ndarray,
                  rotation: np.ndarray, dim: int) -> Any:
    def cut(values: np.ndarray) -> np.ndarray:
        return values[..., :dim]

    moved = {"points": cut(place(_lift(spec.points), origin, position, rotation))}
    for name in _TANGENT_FIELDS:
        value = getattr(spec, name)
        if value is not None:
            moved[name] = cut(_lift(value) @ rotation.T)
    return replace(spec, **moved)


def scene_at(scene: Any, pose_index: int, posed: Poses, origin: np.ndarray | None = None
             ) -> Any:
    """The scene with the moving object placed at pose ``pose_index`` of ``posed`` (and
    the camera on ``animation.camera_path`` at that time).

    A 2D scene keeps a 2D object (the pose's z and out-of-plane turns dropped: a 2D
    path's frames turn in the plane); a 3D path lifts a 2D object to z = 0.
    """
    origin = object_origin(scene) if origin is None else origin
    kind, index = _moving_item(scene)
    position, rotation = posed.positions[pose_index], posed.rotations[pose_index]
    changes: dict[str, Any] = {}
    if kind == "curve":
        spec = scene.curves[index]
        path_dim = scene.curves[scene.animation.curve].points.shape[1]
        dim = 3 if scene.camera.mode == "3d" or path_dim == 3 else spec.points.shape[1]
        curves = list(scene.curves)
        curves[index] = _placed_curve(spec, origin, position, rotation, dim)
        changes["curves"] = curves
    else:
        surfaces = list(scene.surfaces)
        surfaces[index] = _placed_surface(surfaces[index], scene, origin, position, rotation)
        changes["surfaces"] = surfaces
    if scene.animation.camera_path is not None:
        changes["camera"] = camera_at(scene, float(posed.times[pose_index]))
    return replace(scene, **changes)


def _placed_surface(spec: Any, scene: Any, origin: np.ndarray, position: np.ndarray,
                    rotation: np.ndarray) -> Any:
    """A surface spec placed rigidly: its Bezier patches moved (weights unchanged)."""
    patches, weights = spec.bezier_patches(scene)
    moved = place(np.asarray(patches, dtype=np.float64), origin, position, rotation)
    # NB: as a patch set (kind "bezier", no net, no source): the moved form of any surface.
    return replace(spec, kind="bezier", patches=moved, weights=weights, net=None,
                   source=None, closed=(False, False))


def camera_at(scene: Any, time: float) -> Any:
    """The scene's camera on ``animation.camera_path`` at ``time``: the eye on the path,
    looking along its direction of travel, ``up`` kept (the camera's own); a 3D camera
    whatever the scene's was.

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> scene = Scene.demo()
    >>> scene.animation.camera_path = 0
    >>> camera_at(scene, 1.0).mode
    '3d'
    """
    index = scene.animation.camera_path
    motion = scene_motion(scene, index)
    eye = _lift(motion.position(time))[0]
    heading = _lift(motion.velocity(time))[0]
    if not np.linalg.norm(heading) > 0:   # at rest: the direction the path goes on in
        t, _ = motion.parameter(time)
        heading = orientation(motion.path, t)[0, :, 0]
    heading = heading / np.linalg.norm(heading)
    camera = scene.camera
    reach = float(np.linalg.norm(np.subtract(camera.target, camera.eye))) if (
        camera.mode == "3d") else float(np.ptp(_lift(scene.curves[index].points), axis=0).max())
    up = np.asarray(camera.up, dtype=np.float64)
    if np.linalg.norm(np.cross(heading, up)) <= 1e-9 * np.linalg.norm(up):
        up = orientation(motion.path, motion.parameter(time)[0])[0, :, 1]
    return replace(camera, mode="3d", eye=tuple(eye.tolist()),
                   target=tuple((eye + (reach or 1.0) * heading).tolist()),
                   up=tuple(float(v) for v in up))


def marker_stops(curve: Any, frames: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where the marker is in each frame: equally spaced along the curve by arc length.

    Parameters
    ----------
    curve : splines.Curve
    frames : int
        Number of frames, ≥ 2. An open curve is run from its first to its last key,
        both included; a closed curve makes a seamless loop (the stop after the last
        frame would be the first one again).

    Returns
    -------
    t : (frames,) parameters in ``[0, segments]``
    positions : (frames, dim) points on the curve, scene units
    tangents : (frames, 3) unit tangents (rotation-minimizing frames; z = 0 in 2D)

    Examples
    --------
    >>> import splines as sp
    >>> line = sp.HermiteSpline([[0, 0], [3, 0]], [[1, 0], [1, 0]])
    >>> marker_stops(line, 4)[1][:, 0]
    array([0., 1., 2., 3.])
    """
    if isinstance(frames, bool) or int(frames) != frames or frames < 2:
        raise ValueError(f"frames: expected an integer ≥ 2, got {frames!r}")
    frames = int(frames)
    if curve.closed:
        t = curve.arc_length_parameters(frames + 1)[:-1]
    else:
        t = curve.arc_length_parameters(frames)
    tangent, _, _ = curve.frames(t)
    return t, curve.evaluate(t), tangent


def marker_pixels(scene: Any, positions: np.ndarray, tangents: np.ndarray,
                  size: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Marker centres in image pixels (x right, y down) and their on-screen directions.

    Returns ``(centres (n, 2), angles (n,))``; an angle is the direction of travel in
    radians, counter-clockwise from +x as seen on the image. Stops behind a 3D eye get
    non-finite centres.
    """
    width, height = (int(v) for v in size)
    mvp = view_projection(scene.camera, (width, height))
    dim = positions.shape[1]
    centres, _ = project_to_pixels(positions, mvp, (width, height))
    # NB: direction on screen from a short step along the tangent (a perspective camera
    # bends directions, so the tangent itself cannot just be projected as a vector).
    extent = float(np.ptp(positions, axis=0).max()) or 1.0
    ahead, _ = project_to_pixels(positions + 1e-4 * extent * tangents[:, :dim], mvp,
                                 (width, height))
    step = ahead - centres
    angles = np.arctan2(step[:, 1], step[:, 0])   # y up: counter-clockwise on the image
    centres[:, 1] = height - centres[:, 1]
    return centres, angles


def draw_marker(image: Image.Image, centre: Sequence[float], angle: float, shape: str,
                size: float, color: Sequence[float]) -> Image.Image:
    """A copy of ``image`` with one anti-aliased marker drawn on it.

    Parameters
    ----------
    image : PIL.Image.Image (RGB)
    centre : (x, y) pixels, y down
    angle : radians, counter-clockwise on the image, the direction the shape points
    shape : {"arrow", "triangle", "square", "circle"}
    size : pixels across
    color : RGBA in 0..1, the fill; the rim is white

    Examples
    --------
    >>> from PIL import Image
    >>> out = draw_marker(Image.new("RGB", (40, 40), "white"), (20, 20), 0.0, "arrow", 16,
    ...                   (1, 0, 0, 1))
    >>> out.getpixel((20, 20))[1] < 128
    True
    """
    if shape not in (*_SHAPES, "circle"):
        raise ValueError(f"shape: expected one of arrow, triangle, square, circle, got {shape!r}")
    cx, cy = (float(v) for v in centre)
    if not (np.isfinite(cx) and np.isfinite(cy)):
        return image.copy()
    # Draw on a patch around the marker at 4x, then downsample: smooth edges, small cost.
    half = int(np.ceil(size * 0.75)) + 2
    left, top = int(np.floor(cx)) - half, int(np.floor(cy)) - half
    side = 2 * half
    scale = _SUPERSAMPLE
    mask = Image.new("L", (side * scale, side * scale), 0)
    fill = Image.new("L", (side * scale, side * scale), 0)
    local = (np.array([cx - left, cy - top])) * scale
    outline_px = max(1.5, size / 10) * scale
    draw_mask, draw_fill = ImageDraw.Draw(mask), ImageDraw.Draw(fill)
    if shape == "circle":
        r = size / 2 * scale
        box = [local[0] - r, local[1] - r, local[0] + r, local[1] + r]
        draw_mask.ellipse(box, fill=255)
        inner = r - outline_px
        draw_fill.ellipse([local[0] - inner, local[1] - inner, local[0] + inner,
                           local[1] + inner], fill=255)
    else:
        # Rows: where the shape's +x and +y go. Image y points down, so the direction
        # of travel at a counter-clockwise angle is (cos, -sin) in image coordinates.
        c, s = np.cos(angle), np.sin(angle)
        rotation = np.array([[c, -s], [s, c]])
        outline = _SHAPES[shape] * size * scale @ rotation + local
        draw_mask.polygon([tuple(p) for p in outline.tolist()], fill=255)
        shrunk = _SHAPES[shape] * (size * scale - 2.5 * outline_px) @ rotation + local
        draw_fill.polygon([tuple(p) for p in shrunk.tolist()], fill=255)
    mask = mask.resize((side, side), Image.Resampling.BOX)
    fill = fill.resize((side, side), Image.Resampling.BOX)
    fill_rgb = tuple(int(round(float(v) * 255)) for v in tuple(color)[:3])
    patch = Image.composite(Image.new("RGB", (side, side), fill_rgb),
                            Image.new("RGB", (side, side), _RIM_COLOR), fill)
    out = image.copy()
    out.paste(patch, (left, top), mask)
    return out


class ProgressBar:
    """A one-line progress bar redrawn in place (``\\r``) on a terminal stream.

    Examples
    --------
    >>> import io
    >>> stream = io.StringIO()
    >>> bar = ProgressBar(4, stream, label="frames", width=8)
    >>> for _ in range(4):
    ...     bar.advance()
    >>> bar.close()
    >>> stream.getvalue().split("\\r")[-1]
    'frames [########] 4/4\\n'
    """

    def __init__(self, total: int, stream: TextIO | None, label: str = "", width: int = 30):
        self.total, self.stream, self.label, self.width = int(total), stream, label, width
        self.done = 0
        self._draw()

    def _draw(self) -> None:
        if self.stream is None:
            return
        filled = self.width * self.done // max(self.total, 1)
        bar = "#" * filled + "-" * (self.width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {self.done}/{self.total}")
        self.stream.flush()

    def advance(self) -> None:
        self.done += 1
        self._draw()

    def close(self) -> None:
        if self.stream is not None:
            self.stream.write("\n")
            self.stream.flush()


def _mp4_writer() -> Any:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise ValueError(
            "MP4 output needs imageio-ffmpeg: pip install imageio-ffmpeg (or write a .gif)"
        ) from None
    return imageio_ffmpeg


def write_frames(frames: list[Image.Image], path: str, fps: float) -> None:
    """Save RGB frames as an endlessly looping GIF (Pillow) or, for ``.mp4``, a video.

    MP4 needs the ``imageio-ffmpeg`` package (``pip install imageio-ffmpeg``), which ships
    an ffmpeg binary; without it a ValueError says so.
    """
    suffix = os.path.splitext(path)[1].lower()
    if suffix == ".gif":
        # GIF delays are whole hundredths of a second in most players.
        duration_ms = max(20, int(round(1000 / fps / 10)) * 10)
        frames[0].save(path, save_all=True, append_images=frames[1:], duration=duration_ms,
                       loop=0, optimize=False, disposal=1)
        return
    if suffix == ".mp4":
        imageio_ffmpeg = _mp4_writer()
        width, height = frames[0].size
        # NB: H.264 in yuv420p wants even sides; pad by one pixel where needed.
        even = (width + width % 2, height + height % 2)
        writer = imageio_ffmpeg.write_frames(path, even, fps=fps, macro_block_size=2,
                                             pix_fmt_out="yuv420p")
        writer.send(None)
        for frame in frames:
            if frame.size != even:
                padded = Image.new("RGB", even, frame.getpixel((0, 0)))
                padded.paste(frame, (0, 0))
                frame = padded
            writer.send(frame.tobytes())
        writer.close()
        return
    raise ValueError(f"{path}: expected a .gif or .mp4 file name")


def _followed_frame(scene: Any, posed: Poses, index: int, size: tuple[int, int]
                    ) -> tuple[Image.Image, np.ndarray, float]:
    """The picture from the flying camera at pose ``index``, and the marker's centre and
    angle in it."""
    from viewer.gl.renderer import render

    view = replace(scene, camera=camera_at(scene, float(posed.times[index])))
    dim = scene.curves[scene.animation.curve].points.shape[1]
    # NB: the step along the tangent that gives the on-screen direction is scaled by the
    # whole path's extent, as for a fixed camera.
    extent = float(np.ptp(posed.positions, axis=0).max()) or 1.0
    here = posed.positions[index : index + 1, :dim]
    ahead = here + 1e-4 * extent * posed.rotations[index : index + 1, :dim, 0]
    pixels, _ = project_to_pixels(np.vstack([here, ahead]), view_projection(view.camera, size),
                                  size)
    step = pixels[1] - pixels[0]
    centre = np.array([pixels[0, 0], size[1] - pixels[0, 1]])
    return render(view, size), centre, float(np.arctan2(step[1], step[0]))


def _check_writable(target: str) -> None:
    """Refuse, before any frame is drawn, a path no file can be written to."""
    if os.path.isdir(target):
        raise ValueError(f"{target}: that is a folder; name the file to write in it "
                         f"(-o {os.path.join(target, 'animation.gif')})")
    folder = os.path.dirname(os.path.abspath(target))
    probe = os.path.join(folder, f".splineview-{os.getpid()}.probe")
    try:
        # NB: a real file, not os.access(): access() says yes to root on any folder.
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        os.remove(probe)
    except OSError as error:
        reason = error.strerror or str(error)
        raise ValueError(f"{target}: cannot write there ({folder}: {reason})") from None


def animate(
    scene: Any,
    path: str | os.PathLike[str],
    frames: int = 60,
    fps: float = 30.0,
    *,
    size: Sequence[int] | None = None,
    progress: TextIO | None | bool = True,
) -> np.ndarray:
    """Write an animation of the scene's moving object (or marker) travelling its path.

    Parameters
    ----------
    scene : viewer.scene.Scene
        ``scene.animation`` picks the path, its timing and orientation, the moving object
        (rendered each frame) or the marker ``shape`` and ``size`` (px).
    path : str or os.PathLike
        ``.gif`` (Pillow) or ``.mp4`` (needs ``imageio-ffmpeg``).
    frames : int
        Frames per pass, ≥ 2, evenly spaced in time over it (a closed path's last frame
        is one step before its first again, so the GIF loops).
    fps : float
        Frames per second, > 0.
    size : (width, height), optional
        Image size (default ``scene.size``).
    progress : text stream, True or None
        Where the progress bar goes: ``True`` for ``sys.stderr`` when it is a terminal
        (nowhere otherwise), None for nowhere, or any text stream.

    Returns
    -------
    (frames, dim) ndarray
        Where the object (its origin) or the marker is in each frame, scene units.

    Raises
    ------
    ValueError
        Bad ``frames``/``fps``/``path`` suffix, a ``path`` that cannot be written (checked
        before any frame is drawn), or an invalid curve.
    viewer.gl.context.GLUnavailableError
        No OpenGL context for the render.

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> animate(Scene.demo(), "out.gif", frames=8, fps=8, progress=None).shape  # doctest: +SKIP
    (8, 2)
    """
    from viewer.gl.renderer import render
    from viewer.scene.model import check_limit

    # NB: refused before any work: the frames, and all their pixels (held until written).
    width, height = (int(v) for v in (scene.size if size is None else size))
    if isinstance(frames, int | np.integer) and not isinstance(frames, bool):
        check_limit("frames", int(frames), f"{int(frames)} frames")
        check_limit("animation_pixels", int(frames) * width * height,
                    f"{int(frames)} frames of {width}x{height}")
    if not (np.isfinite(fps) and fps > 0):
        raise ValueError(f"fps: expected a positive number, got {fps!r}")
    target = os.fspath(path)
    suffix = os.path.splitext(target)[1].lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"{target}: expected a .gif or .mp4 file name")
    if suffix == ".mp4":
        _mp4_writer()     # before the work: fail early when no video writer is installed
    _check_writable(target)
    motion = scene_motion(scene)
    posed = poses(scene, motion.frame_times(frames), motion)
    positions = posed.positions[:, : scene.curves[scene.animation.curve].points.shape[1]]
    image_size = (width, height)
    # NB: a bar redrawn with "\r" is for eyes: written to a log or a pipe it is noise.
    stream = (sys.stderr if sys.stderr.isatty() else None) if progress is True else (
        progress or None)
    bar = ProgressBar(len(positions), stream, label=f"{os.path.basename(target)}")
    images = []
    if scene.animation.object is not None:
        origin = object_origin(scene)
        for index in range(len(positions)):
            images.append(render(scene_at(scene, index, posed, origin), image_size))
            bar.advance()
    else:
        following = scene.animation.camera_path is not None
        tangents = posed.rotations[:, :, 0]
        if not following:   # one picture of the scene, the marker drawn on copies of it
            base = render(scene, image_size)
            centres, angles = marker_pixels(scene, positions, tangents, image_size)
        for index in range(len(positions)):
            frame, centre, angle = (base, centres[index], angles[index]) if not following \
                else _followed_frame(scene, posed, index, image_size)
            images.append(draw_marker(frame, centre, float(angle), scene.animation.shape,
                                      float(scene.animation.size), MARKER_FILL))
            bar.advance()
    write_frames(images, target, fps)
    bar.close()
    return positions
