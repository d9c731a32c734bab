"""Surfaces built from curves: ``revolve``, ``extrude``, ``sweep``, ``loft``; exact circles.

Each returns a :class:`splines.Surface`. Profiles and paths are any :class:`splines.Curve`
(2D curves lifted to z = 0, except by ``revolve``: see there) or a
:class:`splines.surface.RationalBezierCurve` (such as :func:`circle`), taken in their exact
Bezier form.

Exact circles: a circle is four rational cubic Bezier arcs of 90° each (a revolution by
``angle`` uses ``ceil(angle / 90°)`` equal arcs). Each arc is the degree elevation of the
quadratic rational arc (end points on the circle, the middle point at the tangents'
intersection with weight ``cos(θ/2)``): control points ``P0, (P0 + 2c P1)/(1 + 2c),
(P2 + 2c P1)/(1 + 2c), P2`` with weights ``1, (1 + 2c)/3, (1 + 2c)/3, 1`` — every point
at exactly the radius (no quadratic patch ever enters the net).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .surface import RationalBezierCurve, Surface, curve_bezier_form

__all__ = ["circle", "extrude", "loft", "revolve", "sweep"]


def _arc_controls(angle_rad: float, arcs: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit-circle control points ``(cos, sin)`` and weights of ``arcs`` equal cubic
    rational arcs from angle 0 to ``angle_rad``: ``(3·arcs + 1, 2)`` and ``(3·arcs + 1,)``."""
    theta = angle_rad / arcs
    c = math.cos(theta / 2.0)
    points = np.empty((3 * arcs + 1, 2))
    weights = np.empty(3 * arcs + 1)
    for k in range(arcs):  # NB: at most a handful of arcs
        a0, a1 = k * theta, (k + 1) * theta
        p0 = np.array([math.cos(a0), math.sin(a0)])
        p2 = np.array([math.cos(a1), math.sin(a1)])
        mid = (a0 + a1) / 2.0
        p1 = np.array([math.cos(mid), math.sin(mid)]) / c
        points[3 * k] = p0
        points[3 * k + 1] = (p0 + 2.0 * c * p1) / (1.0 + 2.0 * c)
        points[3 * k + 2] = (p2 + 2.0 * c * p1) / (1.0 + 2.0 * c)
        weights[3 * k] = 1.0
        weights[3 * k + 1] = weights[3 * k + 2] = (1.0 + 2.0 * c) / 3.0
    points[-1] = [math.cos(angle_rad), math.sin(angle_rad)]
    weights[-1] = 1.0
    return points, weights


def _unit(vector: ArrayLike, name: str) -> np.ndarray:
    v = np.asarray(vector, dtype=float).reshape(-1)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: expected a finite 3D vector, got {vector!r}")
    length = float(np.linalg.norm(v))
    if length == 0.0:
        raise ValueError(f"{name}: must not be the zero vector")
    return v / length


def _perpendicular(axis: np.ndarray) -> np.ndarray:
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    e1 = np.cross(axis, helper)
    return e1 / np.linalg.norm(e1)


def circle(
    center: ArrayLike = (0.0, 0.0, 0.0), radius: float = 1.0, normal: ArrayLike = (0.0, 0.0, 1.0)
) -> RationalBezierCurve:
    """An exact circle: a closed rational Bezier curve of four 90° cubic arcs.

    Starts at ``center + radius · e1`` and runs counter-clockwise about ``normal``
    (``e1`` = x for the default normal).

    Examples
    --------
    >>> c = circle(radius=2.0)
    >>> float(np.abs(np.linalg.norm(c.sample(8), axis=1) - 2.0).max()) < 1e-14
    True
    """
    n = _unit(normal, "normal")
    r = float(radius)
    if not (math.isfinite(r) and r > 0):
        raise ValueError(f"radius: must be finite and > 0, got {radius!r}")
    e1 = np.array([1.0, 0.0, 0.0]) if abs(n[2]) == 1.0 else _perpendicular(n)
    e2 = np.cross(n, e1)
    unit, weights = _arc_controls(2.0 * math.pi, 4)
    points = np.asarray(center, dtype=float) + r * (unit[:, :1] * e1 + unit[:, 1:] * e2)
    return RationalBezierCurve(points[:-1], weights[:-1], closed=True)


def revolve(profile, axis=((0.0, 0.0, 0.0), (0.0, 0.0, 1.0)), angle: float = 360.0) -> Surface:
    """The surface of revolution of a profile about an axis: exact (rational).

    Parameters
    ----------
    profile : Curve or RationalBezierCurve
        3D, or 2D read as ``(x, z)`` in the xz-plane (radius and height for the default
        axis). Runs along u.
    axis : (origin, direction)
        The axis of revolution.
    angle : float
        Degrees, in (0, 360]; 360 closes the surface in v. The rotation is
        counter-clockwise about ``direction``, in ``ceil(angle / 90)`` equal rational arcs.

    Returns
    -------
    Surface
        Kind ``bezier`` both ways, weights = profile weight × arc weight; v runs around.

    Examples
    --------
    >>> import splines as sp
    >>> s = revolve(sp.BezierSpline([[1, -1], [1, 0], [1, 0.5], [1, 1]]))   # a cylinder
    >>> s.patches, float(np.abs(np.hypot(*s.sample(4)[..., :2].T) - 1).max()) < 1e-14
    ((1, 4), True)
    """
    origin, direction = axis
    origin = np.asarray(origin, dtype=float).reshape(-1)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        raise ValueError(f"axis: origin must be a finite 3D point, got {axis[0]!r}")
    a = _unit(direction, "axis direction")
    angle = float(angle)
    if not (math.isfinite(angle) and 0.0 < angle <= 360.0):
        raise ValueError(f"angle: degrees in (0, 360], got {angle!r}")
    if isinstance(profile, RationalBezierCurve) or profile.dim == 3:
        line, line_w, profile_closed = curve_bezier_form(profile)
    else:
        flat, line_w, profile_closed = curve_bezier_form(profile)
        line = np.column_stack([flat[:, 0], np.zeros(len(flat)), flat[:, 1]])
    full = angle == 360.0
    arcs = max(1, math.ceil(angle / 90.0 - 1e-12))
    unit, arc_w = _arc_controls(math.radians(angle), arcs)
    if full:
        unit, arc_w = unit[:-1], arc_w[:-1]
    relative = line - origin
    height = relative @ a  # (rows,)
    radial = relative - height[:, None] * a  # p⊥
    turned = np.cross(a, radial)  # a × p⊥
    # R(φ) p = h a + cos φ p⊥ + sin φ (a × p⊥), and (cos φ, sin φ) is the rational circle,
    # so the net's point (i, j) is that with the arc's control point j, weight w_i · w_j.
    net = (
        origin
        + height[:, None, None] * a
        + unit[None, :, :1] * radial[:, None, :]
        + unit[None, :, 1:] * turned[:, None, :]
    )
    weights = line_w[:, None] * arc_w[None, :]
    return Surface("bezier", net, closed=(profile_closed, full), weights=weights)


def extrude(curve, vector: ArrayLike) -> Surface:
    """The curve swept along a straight vector: u along the curve, v along ``vector``.

    Examples
    --------
    >>> import splines as sp
    >>> s = extrude(sp.CatmullRomSpline([[0, 0], [1, 1], [2, 0]]), (0, 0, 3))
    >>> s.patches, s.evaluate(0.0, 1.0).tolist()
    ((2, 1), [0.0, 0.0, 3.0])
    """
    vec = np.asarray(vector, dtype=float).reshape(-1)
    if vec.shape != (3,) or not np.all(np.isfinite(vec)):
        raise ValueError(f"vector: expected a finite 3D vector, got {vector!r}")
    line, w, closed = curve_bezier_form(curve)
    steps = np.arange(4) / 3.0
    net = line[:, None, :] + steps[None, :, None] * vec
    weights = None if np.all(w == 1.0) else np.repeat(w[:, None], 4, axis=1)
    return Surface("bezier", net, closed=(closed, False), weights=weights)


def _holonomy(tangent: np.ndarray, normal_start: np.ndarray, normal_end: np.ndarray) -> float:
    """Signed angle (radians) from ``normal_start`` to ``normal_end`` about ``tangent``."""
    return float(
        math.atan2(
            np.dot(np.cross(normal_start, normal_end), tangent), np.dot(normal_start, normal_end)
        )
    )


def sweep(profile, path, frames: str = "rmf", twist: float = 0.0, per_segment: int = 4) -> Surface:
    """The profile carried along a path in its rotation-minimizing frames.

    The profile's ``(x, y)`` lie along the frame's normal and binormal (a 3D profile's z
    along the tangent), at ``per_segment`` stations per path segment; the stations are
    joined by a Catmull-Rom direction (v), closed when the path is. On a closed path the
    RMF comes back turned by its holonomy angle; that angle is taken out evenly along the
    path (by arc length) so the surface closes. ``twist`` (degrees) adds a turn growing
    evenly from 0 at the start to ``twist`` at the end.

    Examples
    --------
    >>> import splines as sp
    >>> ring = sp.BSpline([[2, 0, 0], [0, 2, 0], [-2, 0, 0], [0, -2, 0]], closed=True)
    >>> s = sweep(circle(radius=0.25), ring)
    >>> s.closed
    (True, True)
    """
    if frames != "rmf":
        raise ValueError(f'frames: only "rmf" (rotation-minimizing) is offered, got {frames!r}')
    twist = float(twist)
    if not math.isfinite(twist):
        raise ValueError(f"twist: must be finite, got {twist!r}")
    if per_segment < 1:
        raise ValueError(f"per_segment: must be >= 1, got {per_segment!r}")
    from .curve import Curve

    if not isinstance(path, Curve):
        raise ValueError(f"path: expected a splines.Curve, got {type(path).__name__}")
    line, w, profile_closed = curve_bezier_form(profile)
    segments = path.segments
    count = segments * per_segment + (0 if path.closed else 1)
    t = np.arange(count) / per_segment
    tangent, normal, binormal = path.frames(t)
    origin = path.evaluate(t)
    if origin.shape[1] == 2:
        origin = np.column_stack([origin, np.zeros(len(origin))])
    chords = np.linalg.norm(np.diff(origin, axis=0), axis=1)
    length = np.concatenate([[0.0], np.cumsum(chords)])
    total = length[-1]
    if path.closed:
        end_t, end_n, _ = path.frames(np.array([float(segments)]))
        total_closed = total + float(np.linalg.norm(origin[-1] - origin[0]))
        fraction = length / total_closed if total_closed > 0 else np.zeros(count)
        turn = _holonomy(end_t[0], normal[0], end_n[0])
        correction = -turn * fraction
    else:
        fraction = length / total if total > 0 else np.zeros(count)
        correction = np.zeros(count)
    phi = correction + math.radians(twist) * fraction
    cos, sin = np.cos(phi)[:, None], np.sin(phi)[:, None]
    n_rot = cos * normal + sin * binormal
    b_rot = -sin * normal + cos * binormal
    net = (
        origin[None]
        + line[:, None, 0:1] * n_rot[None]
        + line[:, None, 1:2] * b_rot[None]
        + line[:, None, 2:3] * tangent[None]
    )
    weights = None if np.all(w == 1.0) else np.repeat(w[:, None], count, axis=1)
    return Surface(
        ("bezier", "catmull-rom"), net, closed=(profile_closed, path.closed), weights=weights
    )


def loft(curves, kind: str = "catmull-rom", closed: bool = False, **params) -> Surface:
    """The surface through ``curves`` in order: u across the curves (``kind``), v along them.

    Every curve must have the same number of segments and be closed alike; each is taken
    in its exact Bezier form (v is Bezier). Rational curves keep their weights.

    Examples
    --------
    >>> import splines as sp
    >>> rings = [circle((0, 0, z), 1.0 + z * z) for z in (0.0, 1.0, 2.0)]
    >>> s = loft(rings)
    >>> s.patches, s.closed
    ((2, 4), (False, True))
    """
    curves = list(curves)
    if len(curves) < 2:
        raise ValueError(f"curves: a loft needs at least 2 curves, got {len(curves)}")
    lines, weights, closings = [], [], []
    for index, curve in enumerate(curves):
        try:
            line, w, c = curve_bezier_form(curve)
        except ValueError as error:
            raise ValueError(f"curves[{index}]: {error}") from None
        lines.append(line)
        weights.append(w)
        closings.append(c)
    for index in range(1, len(curves)):
        if closings[index] != closings[0]:
            raise ValueError(
                f"curves[{index}]: closed={closings[index]} but curves[0] is "
                f"closed={closings[0]}: loft curves must be closed alike"
            )
        if len(lines[index]) != len(lines[0]):
            raise ValueError(
                f"curves[{index}]: {len(lines[index]) // 3} segments but curves[0] has "
                f"{len(lines[0]) // 3}: loft curves need the same number of segments"
            )
    net = np.stack(lines)
    w = np.stack(weights)
    return Surface(
        (kind, "bezier"),
        net,
        closed=(bool(closed), closings[0]),
        weights=None if np.all(w == 1.0) else w,
        **params,
    )
