"""Tracing: a scanned line drawing or a silhouette (PNG, JPEG ...) as fitted Bezier curves.

Three steps, each a library call:

1. **threshold**: the image in grey levels (transparent pixels count as white paper);
   ink is what is darker than the threshold (Otsu's, from
   ``skimage.filters.threshold_otsu``, unless one is given), or lighter with
   ``invert=True``;
2. **contours**: ``skimage.measure.find_contours`` at level ½ of the ink mask, padded by a
   pixel of paper so that every outline closes: marching squares, so the outline runs
   halfway between ink and paper pixel centres;
3. **fitting**: :func:`splines.fit` per outline, closed, within ``tolerance`` pixels,
   with its corner detection; outlines shorter than ``min_length`` pixels (specks of
   dust, scanner noise) are dropped.

A stroke of a line drawing comes back as its outline (both edges of the stroke).

Coordinates: one scene unit is one pixel; pixel (row r, column c) has its centre at
``(c, height − 1 − r)`` (y up), and the camera shows the whole image, so the scene looks
like the picture.

Example
-------
>>> import numpy as np, tempfile, pathlib
>>> from PIL import Image
>>> disc = np.hypot(*np.mgrid[-40:41, -40:41]) > 30          # a black disc on white
>>> path = pathlib.Path(tempfile.mkdtemp()) / "disc.png"
>>> Image.fromarray((disc * 255).astype(np.uint8)).save(path)
>>> scene = scene_from_image(path, tolerance=1.0)
>>> len(scene.curves), scene.curves[0].kind, scene.curves[0].closed
(1, 'bezier', True)
"""

from __future__ import annotations

import io
import os
import re

import numpy as np

import splines
from viewer.scene.model import (
    Camera,
    CurveSpec,
    LimitError,
    Overlays,
    Scene,
    SceneError,
    check_limit,
    read_source,
)

__all__ = ["ink_mask", "outlines", "scene_from_image"]


def scene_from_image(
    path: str | os.PathLike[str],
    tolerance: float = 1.0,
    *,
    threshold: float | None = None,
    invert: bool = False,
    min_length: float = 8.0,
    kind: str = "bezier",
    corner_angle: float | None = 45.0,
    color: str = "#000000",
    width: float = 1.5,
) -> Scene:
    """A 2D scene of the outlines of the ink in an image, as fitted curves.

    Parameters
    ----------
    path : str or os.PathLike
        Any image PIL reads (PNG, JPEG, TIFF ...).
    tolerance : float > 0
        Largest distance, in pixels, between an outline (the marching-squares contour)
        and its curve.
    threshold : float in (0, 1), optional
        Grey level (0 black, 1 white) between paper and ink; default: Otsu's.
    invert : bool
        Light ink on dark paper.
    min_length : float ≥ 0
        Outlines shorter than this many pixels are dropped.
    kind : str
        Kind of the curves (one of :data:`splines.FIT_KINDS`).
    corner_angle : float or None
        As in :func:`splines.fit`.
    color, width
        How the curves are drawn (width in pixels).

    Returns
    -------
    Scene
        One closed curve per outline, the largest first; the image's size; no overlays.

    Raises
    ------
    SceneError
        The file cannot be read as an image, has no ink (or only ink), or a parameter is
        out of range; the message starts with the file name.

    Examples
    --------
    >>> import numpy as np, tempfile, pathlib
    >>> from PIL import Image
    >>> square = np.ones((60, 80), dtype=np.uint8) * 255
    >>> square[10:50, 20:60] = 0
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "square.png"
    >>> Image.fromarray(square).save(path)
    >>> curve = scene_from_image(path, tolerance=0.5).curves[0].to_curve()
    >>> curve.segments        # four straight sides, corners cut by half a pixel
    8
    """
    source = os.fspath(path)
    grey = _grey_image(source)
    height, width_px = grey.shape
    try:
        mask = ink_mask(grey, threshold=threshold, invert=invert)
        traced = outlines(mask, min_length=min_length)
        if not traced:
            raise ValueError(f"no outline is {min_length:g} pixels long or longer")
        curves = []
        for outline in traced:
            # (row, col) → (x, y) with y up and pixel centres on integers.
            points = np.column_stack([outline[:, 1], height - 1 - outline[:, 0]])
            curve = splines.fit(
                points, kind=kind, tolerance=tolerance, closed=True, corner_angle=corner_angle
            )
            spec = CurveSpec(
                curve.kind, np.array(curve.points), closed=True, color=color, width=width
            )
            curves.append(spec)
            check_limit("scene_points", sum(len(c.points) for c in curves), "the traced curves")
    except (ValueError, LimitError) as error:
        raise SceneError(source, "", str(error)) from None
    scene = Scene(
        size=(width_px, height),
        camera=Camera(mode="2d", bounds=(-0.5, -0.5, width_px - 0.5, height - 0.5)),
        overlays=Overlays(control_points=False, control_graph=False),
        curves=curves,
    )
    scene.validate(source)
    return scene


def ink_mask(grey: np.ndarray, threshold: float | None = None, invert: bool = False) -> np.ndarray:
    """Where the ink is: ``grey < threshold`` (``>`` when ``invert``), Otsu's by default.

    Parameters
    ----------
    grey : (h, w) array of floats in [0, 1]
    threshold : float in (0, 1), optional
    invert : bool

    Returns
    -------
    (h, w) bool

    Raises
    ------
    ValueError
        A threshold out of range, or an image of one grey level (nothing to tell apart).

    Examples
    --------
    >>> ink_mask(np.array([[0.1, 0.9], [0.2, 0.8]])).astype(int).tolist()
    [[1, 0], [1, 0]]
    """
    threshold_otsu = _skimage("filters").threshold_otsu

    if threshold is None:
        if float(grey.min()) == float(grey.max()):
            raise ValueError(f"the image is one grey level ({float(grey.min()):.3g}): no ink")
        threshold = float(threshold_otsu(grey))
    elif not (isinstance(threshold, int | float) and 0.0 < threshold < 1.0):
        raise ValueError(f"threshold: expected a grey level in (0, 1), got {threshold!r}")
    return grey > threshold if invert else grey < threshold


def outlines(mask: np.ndarray, min_length: float = 8.0) -> list[np.ndarray]:
    """Closed marching-squares outlines of a bool mask, ``(n, 2)`` (row, col), longest first.

    The mask is padded by one pixel of paper, so outlines touching the border close too;
    each comes without its repeated first point. Outlines shorter than ``min_length``
    pixels are left out.

    Examples
    --------
    >>> mask = np.zeros((5, 5), dtype=bool); mask[1:4, 1:4] = True
    >>> [len(o) for o in outlines(mask, min_length=0)]
    [12]
    """
    measure = _skimage("measure")

    if not (isinstance(min_length, int | float) and min_length >= 0):
        raise ValueError(f"min_length: expected pixels ≥ 0, got {min_length!r}")
    if mask.all():
        raise ValueError("the whole image is ink: no paper to tell it from")
    padded = np.pad(mask.astype(np.float64), 1)
    found = []
    for contour in measure.find_contours(padded, 0.5):
        contour = contour[:-1] - 1.0  # closed: the last point repeats the first; unpad
        length = float(np.linalg.norm(np.diff(contour, axis=0, append=contour[:1]), axis=1).sum())
        if length >= min_length and len(contour) >= 3:
            found.append((length, contour))
    found.sort(key=lambda item: -item[0])
    return [contour for _, contour in found]


def _grey_image(source: str) -> np.ndarray:
    """The image at ``source`` in grey levels in [0, 1], transparency as white."""
    from PIL import Image, UnidentifiedImageError

    data = read_source(source, text=False)
    try:
        with Image.open(io.BytesIO(data)) as image:
            check_limit("image_pixels", image.width * image.height, "the image")
            if image.mode in ("I;16", "I;16B", "I;16L", "I"):
                grey = np.asarray(image, dtype=np.float64)
                top = 65535.0 if image.mode.startswith("I;16") else max(float(grey.max()), 1.0)
                return np.clip(grey / top, 0.0, 1.0)
            rgba = np.asarray(image.convert("RGBA"), dtype=np.float64) / 255.0
    except UnidentifiedImageError:
        kind = _first_bytes_are(data)
        raise SceneError(source, "", f"not an image: Pillow recognises none of its image "
                         f"formats in it ({kind})") from None
    except (OSError, ValueError) as error:
        # NB: Pillow read it from memory, so its messages name "<_io.BytesIO object at
        # 0x...>", not the file: say "the file" instead.
        said = re.sub(r"<_io\.BytesIO object at 0x[0-9a-fA-F]+>", "the file", str(error))
        raise SceneError(source, "", f"not a readable image: Pillow says: {said}") from None
    except LimitError as error:
        raise SceneError(source, "", str(error)) from None
    # ITU-R BT.601 luma, composited over white paper.
    luma = rgba[..., :3] @ np.array([0.299, 0.587, 0.114])
    alpha = rgba[..., 3]
    return luma * alpha + (1.0 - alpha)


def _first_bytes_are(data: bytes) -> str:
    """What a file that is no image starts with, in words (for the error message)."""
    if not data:
        return "the file is empty"
    head = data[:64]
    try:
        text = head.decode("utf-8")
    except UnicodeDecodeError:
        return f"it starts with the bytes {head[:8].hex(' ')}"
    first = text.strip().splitlines()[0][:30] if text.strip() else ""
    return f"it is text starting {first!r}" if first else "it is blank text"


def _skimage(module: str):
    """A scikit-image module, or a one-line error saying how to install it.

    NB: scikit-image is an optional extra (``pip install 'splineview[trace]'``): tracing
    is the only thing that needs it, and it is a large install.
    """
    import importlib

    try:
        return importlib.import_module(f"skimage.{module}")
    except ImportError:
        raise ValueError("tracing needs scikit-image: pip install 'splineview[trace]'"
                         ) from None
