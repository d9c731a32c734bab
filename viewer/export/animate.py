"""``splineview animate``: a marker travelling a curve at constant speed, as a GIF (or MP4).

The marker's stops come from ``splines``: ``curve.arc_length_parameters(count)`` gives
parameters equally spaced *by arc length* (so the marker moves at constant speed however
the curve is parametrized), and ``curve.frames(t)`` the rotation-minimizing tangent that
orients it. The scene itself does not change from frame to frame, so it is rendered once
by :func:`viewer.gl.renderer.render`; each frame is that image with the marker composited on
top (dark, white rim), drawn with Pillow at 4× resolution and downsampled (anti-aliased
edges). The GL renderer has no hook for an extra shape in its pass; drawing on the
read-back image keeps the marker above everything, like the control points.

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
from typing import Any, TextIO

import numpy as np
from PIL import Image, ImageDraw

from viewer.camera import project_to_pixels, view_projection

__all__ = ["marker_stops", "marker_pixels", "draw_marker", "animate", "write_frames",
           "ProgressBar"]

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


def _animated_curve(scene: Any) -> Any:
    index = scene.animation.curve
    if not 0 <= index < len(scene.curves):
        raise ValueError(
            f"animation.curve: {index} is not a curve index (the scene has "
            f"{len(scene.curves)} curve(s))")
    return scene.curves[index].to_curve()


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
    """Write an animation of the scene's marker travelling its animated curve.

    Parameters
    ----------
    scene : viewer.scene.Scene
        ``scene.animation`` picks the curve, the marker ``shape`` and its ``size`` (px).
    path : str or os.PathLike
        ``.gif`` (Pillow) or ``.mp4`` (needs ``imageio-ffmpeg``).
    frames : int
        Frames per pass, ≥ 2.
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
        The marker's position in each frame, scene units: equally spaced along the curve.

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
    curve = _animated_curve(scene)
    _, positions, tangents = marker_stops(curve, frames)
    image_size = tuple(int(v) for v in (scene.size if size is None else size))
    centres, angles = marker_pixels(scene, positions, tangents, image_size)
    base = render(scene, image_size)
    # NB: a bar redrawn with "\r" is for eyes: written to a log or a pipe it is noise.
    stream = (sys.stderr if sys.stderr.isatty() else None) if progress is True else (
        progress or None)
    bar = ProgressBar(len(positions), stream, label=f"{os.path.basename(target)}")
    images = []
    for centre, angle in zip(centres, angles, strict=True):
        images.append(draw_marker(base, centre, float(angle), scene.animation.shape,
                                  float(scene.animation.size), MARKER_FILL))
        bar.advance()
    write_frames(images, target, fps)
    bar.close()
    return positions
