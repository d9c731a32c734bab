"""View and projection matrices from a scene camera: plain numpy, no OpenGL.

Conventions (DESIGN.md):

- A 2D camera shows exactly ``bounds = (x0, y0, x1, y1)`` (x right, y up) when the
  viewport has their aspect ratio; otherwise the bounds are widened, centred, to keep it
  (``camera.aspect = "equal"``, the default) or stretched to the viewport
  (``camera.aspect = "fill"``: x and y get different scales, for data plots).
- A 3D camera has ``eye``, ``target``, ``up`` and ``fov`` (vertical field of view in
  degrees), with the OpenGL ``gluLookAt`` / ``gluPerspective`` conventions: the camera
  looks down its −z axis and clip space is the cube ``[-1, 1]³``.
- Pixel coordinates are OpenGL window coordinates: x right from the left edge, y up from
  the bottom edge, pixel ``(i, j)`` covering ``[i, i+1] × [j, j+1]``.

Every matrix here is float64, row-major, acting on column vectors (``clip = P @ V @ p``).
:func:`gl_matrix` is the one place that turns such a matrix into the float32 column-major
bytes a GLSL ``mat4`` uniform expects.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = [
    "fit_bounds",
    "orthographic",
    "perspective",
    "look_at",
    "view_matrix",
    "projection_matrix",
    "view_projection",
    "project_to_pixels",
    "gl_matrix",
    "FRAME_MARGIN",
    "FRAME_DIRECTION",
    "frame_bounds",
    "frame_eye",
]


def _viewport(viewport_size: Sequence[int]) -> tuple[int, int]:
    width, height = (int(v) for v in viewport_size)
    if width <= 0 or height <= 0:
        raise ValueError(
            f"viewport_size: expected two positive pixel counts, got {viewport_size!r}")
    return width, height


def fit_bounds(
    bounds: Sequence[float], viewport_size: Sequence[int], aspect: str = "equal"
) -> tuple[float, float, float, float]:
    """Widen 2D ``bounds`` about their centre to the viewport's aspect ratio.

    Parameters
    ----------
    bounds : (x0, y0, x1, y1)
        Scene-unit rectangle to show, ``x1 > x0`` and ``y1 > y0``.
    viewport_size : (width, height)
        Viewport in pixels.
    aspect : {"equal", "fill"}
        ``"equal"``: one scene unit is as long in x as in y (the bounds are widened);
        ``"fill"``: the bounds are stretched to the viewport, returned as they are.

    Returns
    -------
    (x0, y0, x1, y1)
        The rectangle actually shown: ``bounds`` itself when the aspects match (or with
        ``aspect="fill"``), else wider in x or taller in y, with the same centre.

    Examples
    --------
    >>> fit_bounds((0, 0, 100, 100), (200, 100))
    (-50.0, 0.0, 150.0, 100.0)
    >>> fit_bounds((0, 0, 100, 100), (200, 100), aspect="fill")
    (0.0, 0.0, 100.0, 100.0)
    """
    x0, y0, x1, y1 = (float(v) for v in bounds)
    if not (np.isfinite([x0, y0, x1, y1]).all() and x1 > x0 and y1 > y0):
        raise ValueError(f"camera.bounds: expected finite x0 < x1 and y0 < y1, got {bounds!r}")
    width, height = _viewport(viewport_size)
    if aspect == "fill":
        return (x0, y0, x1, y1)
    if aspect != "equal":
        raise ValueError(f'camera.aspect: expected "equal" or "fill", got {aspect!r}')
    view_aspect = width / height
    span_x, span_y = x1 - x0, y1 - y0
    if span_x / span_y < view_aspect:  # too narrow: widen x
        span_x = span_y * view_aspect
    else:  # too wide (or exact): grow y, a no-op when the aspects match
        span_y = span_x / view_aspect
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    return (cx - span_x / 2, cy - span_y / 2, cx + span_x / 2, cy + span_y / 2)


def orthographic(
    left: float, right: float, bottom: float, top: float, near: float = -1.0, far: float = 1.0
) -> np.ndarray:
    """The ``glOrtho`` matrix, (4, 4) float64.

    Examples
    --------
    >>> orthographic(0, 2, 0, 2) @ [2, 2, 0, 1]
    array([1., 1., 0., 1.])
    """
    if right == left or top == bottom or far == near:
        raise ValueError("orthographic: left/right, bottom/top and near/far must differ")
    m = np.eye(4)
    m[0, 0] = 2 / (right - left)
    m[1, 1] = 2 / (top - bottom)
    m[2, 2] = -2 / (far - near)
    m[:3, 3] = [-(right + left) / (right - left), -(top + bottom) / (top - bottom),
                -(far + near) / (far - near)]
    return m


def perspective(fov_y: float, aspect: float, near: float, far: float) -> np.ndarray:
    """The ``gluPerspective`` matrix, (4, 4) float64; ``fov_y`` in degrees, in (0, 180).

    Examples
    --------
    >>> p = perspective(90, 1.0, 1.0, 10.0)
    >>> clip = p @ [1, 1, -1, 1]
    >>> clip[:3] / clip[3]   # the corner of the near plane
    array([ 1.,  1., -1.])
    """
    if not 0 < fov_y < 180:
        raise ValueError(f"camera.fov: expected degrees in (0, 180), got {fov_y!r}")
    if not (aspect > 0 and 0 < near < far):
        raise ValueError(f"perspective: need aspect > 0 and 0 < near < far, got "
                         f"{aspect!r}, {near!r}, {far!r}")
    f = 1 / np.tan(np.radians(fov_y) / 2)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2 * far * near / (near - far)
    m[3, 2] = -1
    return m


def look_at(eye: Sequence[float], target: Sequence[float], up: Sequence[float]) -> np.ndarray:
    """The ``gluLookAt`` view matrix, (4, 4) float64: eye at the origin, looking down −z.

    Examples
    --------
    >>> v = look_at((0, 0, 5), (0, 0, 0), (0, 1, 0))
    >>> v @ [0, 0, 0, 1]     # the target lies 5 units in front of the eye
    array([ 0.,  0., -5.,  1.])
    """
    eye_v, target_v, up_v = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    for name, v in (("eye", eye_v), ("target", target_v), ("up", up_v)):
        if v.shape != (3,) or not np.isfinite(v).all():
            raise ValueError(f"camera.{name}: expected 3 finite numbers, got {v.tolist()!r}")
    forward = target_v - eye_v
    distance = np.linalg.norm(forward)
    if distance == 0:
        raise ValueError("camera.target: coincides with camera.eye")
    forward /= distance
    side = np.cross(forward, up_v)
    side_norm = np.linalg.norm(side)
    # NB: relative test, so that a tiny but valid up vector is still accepted.
    if side_norm <= 1e-12 * max(np.linalg.norm(up_v), 1e-300):
        raise ValueError(f"camera.up: parallel to the view direction, got {up_v.tolist()!r}")
    side /= side_norm
    true_up = np.cross(side, forward)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = side, true_up, -forward
    m[:3, 3] = -m[:3, :3] @ eye_v
    return m


def view_matrix(camera: Any) -> np.ndarray:
    """The view matrix of a scene camera (``mode`` "2d": identity; "3d": look-at).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> cam = SimpleNamespace(mode="3d", eye=(0, 0, 5), target=(0, 0, 0), up=(0, 1, 0), fov=45)
    >>> float(view_matrix(cam)[2, 3])
    -5.0
    """
    if camera.mode == "2d":
        return np.eye(4)
    if camera.mode == "3d":
        return look_at(camera.eye, camera.target, camera.up)
    raise ValueError(f'camera.mode: expected "2d" or "3d", got {camera.mode!r}')


#: Half the depth range of the 2D camera, in scene units.
_TOP_VIEW_DEPTH = 1e9


def projection_matrix(
    camera: Any,
    viewport_size: Sequence[int],
    near: float | None = None,
    far: float | None = None,
) -> np.ndarray:
    """The projection matrix of a scene camera for a viewport of ``(width, height)`` pixels.

    2D: :func:`orthographic` of :func:`fit_bounds` (with the camera's ``aspect``, "equal"
    when it has none), seen from above: 2D points sit at
    z = 0, and 3D points keep any z within ±10⁹ (the 2D top view of a 3D scene must not
    clip them; 2D drawing uses no depth test, so the depth range costs no precision).
    3D: :func:`perspective`; without ``near``/``far`` they default to 1/100 and 100 times
    the eye-target distance, which keeps a 24-bit depth buffer useful around the target.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> cam = SimpleNamespace(mode="2d", bounds=(0, 0, 800, 600))
    >>> projection_matrix(cam, (800, 600)) @ [800, 600, 0, 1]
    array([1., 1., 0., 1.])
    """
    width, height = _viewport(viewport_size)
    if camera.mode == "2d":
        x0, y0, x1, y1 = fit_bounds(camera.bounds, (width, height),
                                    getattr(camera, "aspect", "equal"))
        return orthographic(x0, x1, y0, y1, -_TOP_VIEW_DEPTH, _TOP_VIEW_DEPTH)
    if camera.mode == "3d":
        distance = float(np.linalg.norm(np.subtract(camera.target, camera.eye, dtype=float)))
        if distance == 0:
            raise ValueError("camera.target: coincides with camera.eye")
        near = distance / 100 if near is None else near
        far = distance * 100 if far is None else far
        return perspective(float(camera.fov), width / height, near, far)
    raise ValueError(f'camera.mode: expected "2d" or "3d", got {camera.mode!r}')


def view_projection(camera: Any, viewport_size: Sequence[int]) -> np.ndarray:
    """``projection @ view``: scene coordinates to clip space, (4, 4) float64.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> cam = SimpleNamespace(mode="2d", bounds=(0, 0, 4, 2))
    >>> view_projection(cam, (200, 100)) @ [2, 1, 0, 1]    # the centre of the bounds
    array([0., 0., 0., 1.])
    """
    return projection_matrix(camera, viewport_size) @ view_matrix(camera)


def project_to_pixels(
    points: np.ndarray, mvp: np.ndarray, viewport_size: Sequence[int]
) -> tuple[np.ndarray, np.ndarray]:
    """Project scene points to window pixels.

    Parameters
    ----------
    points : (n, 2) or (n, 3) array
        Scene coordinates; 2D points get z = 0.
    mvp : (4, 4) array
        Scene to clip space, e.g. :func:`view_projection`.
    viewport_size : (width, height)

    Returns
    -------
    pixels : (n, 2) float64
        Window coordinates (x right, y up, origin at the bottom-left corner); meaningless
        where ``clip_w <= 0`` (behind a perspective eye).
    clip_w : (n,) float64
        The clip-space w of each point.

    Examples
    --------
    >>> px, w = project_to_pixels(np.array([[0.0, 0.0]]), orthographic(-1, 1, -1, 1), (100, 50))
    >>> px
    array([[50., 25.]])
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"points: expected shape (n, 2) or (n, 3), got {pts.shape}")
    width, height = _viewport(viewport_size)
    homogeneous = np.zeros((len(pts), 4))
    homogeneous[:, : pts.shape[1]] = pts
    homogeneous[:, 3] = 1
    clip = homogeneous @ np.asarray(mvp, dtype=np.float64).T
    clip_w = clip[:, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        ndc = clip[:, :2] / clip_w[:, None]
    pixels = (ndc + 1) * 0.5 * np.array([width, height], dtype=np.float64)
    return pixels, clip_w


def gl_matrix(matrix: np.ndarray) -> bytes:
    """A (4, 4) row-major float64 matrix as the float32 column-major bytes of a GLSL mat4.

    The one place where the transpose for OpenGL happens; write the result to a uniform
    with ``program["mvp"].write(gl_matrix(m))``.

    Examples
    --------
    >>> m = np.arange(16.0).reshape(4, 4)
    >>> np.frombuffer(gl_matrix(m), dtype=np.float32)[:4]    # the first column
    array([ 0.,  4.,  8., 12.], dtype=float32)
    """
    m = np.asarray(matrix, dtype=np.float64)
    if m.shape != (4, 4):
        raise ValueError(f"matrix: expected shape (4, 4), got {m.shape}")
    return np.ascontiguousarray(m.T, dtype=np.float32).tobytes()


def fold_origin(mvp: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """``mvp @ translate(origin)`` in float64: the matrix for points given relative to
    ``origin``. Uploading ``points - origin`` (subtracted in float64) with this matrix keeps
    float32 from ever holding a large absolute coordinate ("relative to centre").

    ``origin`` (3,) gives one (4, 4) matrix; (n, 3) origins give (n, 4, 4), one per origin.

    Examples
    --------
    >>> fold_origin(np.eye(4), np.array([1.0, 2.0, 3.0]))[:3, 3]
    array([1., 2., 3.])
    >>> fold_origin(np.eye(4), np.zeros((5, 3))).shape
    (5, 4, 4)
    """
    m = np.asarray(mvp, dtype=np.float64)
    origins = np.asarray(origin, dtype=np.float64)
    folded = np.broadcast_to(m, (*origins.shape[:-1], 4, 4)).copy()
    folded[..., :, 3] = origins[..., :3] @ m[:, :3].T + m[:, 3]
    return folded


def local_origin(points: np.ndarray, mvp: np.ndarray) -> np.ndarray:
    """A float64 origin for drawing ``points`` precisely in the view ``mvp``, (3,).

    The point of the points' bounding box nearest to what the view centres on (the scene
    point at clip (0, 0, 0)): small relative coordinates for whatever is on screen, and for
    compact data anywhere.

    Examples
    --------
    >>> local_origin(np.array([[1e9, 0.0], [1e9 + 2, 2.0]]), np.eye(4))
    array([1.e+09, 0.e+00, 0.e+00])
    """
    pts = np.asarray(points, dtype=np.float64)
    origin = np.zeros(3)
    if pts.size == 0:
        return origin
    dim = pts.shape[1]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    with np.errstate(all="ignore"):
        try:
            centre = np.linalg.solve(np.asarray(mvp, dtype=np.float64), [0.0, 0.0, 0.0, 1.0])
            centre = centre[:3] / centre[3]
        except np.linalg.LinAlgError:
            centre = np.full(3, np.nan)
    guess = np.where(np.isfinite(centre[:dim]), centre[:dim], 0.5 * (lo + hi))
    origin[:dim] = np.clip(guess, lo, hi)
    return origin


#: Margin around framed keys, as a fraction of their largest extent (each side).
FRAME_MARGIN = 0.08
#: The direction (from the target to the eye) of a 3D view framed from nothing.
FRAME_DIRECTION = (0.45, 0.35, 0.82)


def _keys_box(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3) or not len(pts):
        raise ValueError(f"points: expected shape (n, 2) or (n, 3) with n > 0, got {pts.shape}")
    low, high = pts.min(axis=0), pts.max(axis=0)
    if np.isfinite(low).all() and np.isfinite(high).all():
        return low, high
    pts = pts[np.isfinite(pts).all(axis=1)]
    if not len(pts):
        raise ValueError("points: no finite point to frame")
    return pts.min(axis=0), pts.max(axis=0)


def frame_bounds(
    points: np.ndarray, viewport_size: Sequence[int], *, left: float = 0.0,
    aspect: str = "equal",
) -> tuple[float, float, float, float]:
    """2D camera bounds that show ``points`` with :data:`FRAME_MARGIN` around them.

    The one framing rule of a 2D view: the loader's for a scene file without a camera, and
    the window's ``f``. With ``aspect="equal"`` the bounds have the viewport's aspect (one
    unit as long in x as in y), the keys centred in the part of the picture right of the
    fraction ``left`` of its width (what a panel covers, 0 to 0.5); with ``"fill"`` they
    are the keys' box plus the margin (stretched to the picture, ``left`` ignored). A box
    flat in one axis gets the margin of the other.

    Examples
    --------
    >>> frame_bounds(np.array([[0.0, 0.0], [100.0, 50.0]]), (200, 100))
    (-16.0, -8.0, 116.0, 58.0)
    >>> frame_bounds(np.array([[0.0, 0.0], [100.0, 50.0]]), (200, 100), left=0.5)[0] < -100
    True
    """
    low, high = _keys_box(points)
    low, high = low[:2], high[:2]
    centre = (low + high) / 2
    extent = float(np.max(high - low)) or max(float(np.abs(centre).max()) * 1e-3, 1.0)
    half = np.maximum((high - low) / 2 + FRAME_MARGIN * extent, FRAME_MARGIN * extent)
    if aspect == "fill":
        return tuple(float(v) for v in (*(centre - half), *(centre + half)))
    width, height = _viewport(viewport_size)
    left = float(np.clip(left, 0.0, 0.5)) if np.isfinite(left) else 0.0
    # Scene units per pixel that fit the keys into the free part, and bounds of the
    # viewport's aspect that put their centre in the middle of that part.
    units = max(2 * half[0] / ((1 - left) * width), 2 * half[1] / height)
    x0 = centre[0] - (left + (1 - left) / 2) * width * units
    y0 = centre[1] - height * units / 2
    return (float(x0), float(y0), float(x0 + width * units), float(y0 + height * units))


def frame_eye(
    points: np.ndarray, viewport_size: Sequence[int], *,
    direction: Sequence[float] = FRAME_DIRECTION, up: Sequence[float] = (0.0, 1.0, 0.0),
    fov: float = 45.0, left: float = 0.0,
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """``(eye, target)`` of a 3D camera looking along ``-direction`` that shows every one
    of ``points``, the 3D counterpart of :func:`frame_bounds`.

    The keys' bounding sphere, its radius grown by :data:`FRAME_MARGIN`,
    fits the narrower of the vertical ``fov`` and the horizontal one of the part of the
    picture right of ``left`` (a fraction of the width), whose middle the keys' centre
    projects to.

    Examples
    --------
    >>> eye, target = frame_eye(np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]), (100, 100),
    ...                         direction=(0.0, 0.0, 1.0))
    >>> target, round(eye[2], 3)
    ((1.0, 0.0, 0.0), 2.822)
    """
    low, high = _keys_box(points)
    low, high = np.pad(low, (0, 3 - len(low))), np.pad(high, (0, 3 - len(high)))
    centre = (low + high) / 2
    radius = 0.5 * float(np.linalg.norm(high - low)) or 1.0
    way = np.asarray(direction, dtype=np.float64)
    if not (np.isfinite(way).all() and np.linalg.norm(way) > 0):
        way = np.asarray(FRAME_DIRECTION)
    way = way / np.linalg.norm(way)
    width, height = _viewport(viewport_size)
    left = float(np.clip(left, 0.0, 0.5)) if np.isfinite(left) else 0.0
    half_fov = np.radians(float(fov)) / 2
    fit = min(half_fov, float(np.arctan(np.tan(half_fov) * width / height * (1 - left))))
    distance = (1 + FRAME_MARGIN) * radius / np.sin(fit)
    target = centre
    if left > 0.0:
        # Slide sideways so that the centre projects to the middle of the free part.
        right = np.cross(-way, np.asarray(up, dtype=np.float64))
        if np.linalg.norm(right) > 1e-12:
            right /= np.linalg.norm(right)
            target = target - right * left * distance * np.tan(half_fov) * width / height
    eye = target + way * distance
    return tuple(float(v) for v in eye), tuple(float(v) for v in target)
