"""Vector export: a scene as an SVG document of cubic Bezier paths.

Every kind is converted exactly to cubic Bezier form by ``curve.to_bezier()`` (a 4×4 basis
change per segment, done in :mod:`splines`), and the control points are projected to
pixels by the scene's camera:

- **2D** cameras are an affine map (orthographic, :func:`viewer.camera.view_projection`),
  and an affine image of a cubic Bezier is the Bezier of the mapped control points, so
  the SVG path *is* the curve, not an approximation of it.
- **3D** cameras use a perspective projection, which is not affine: the projection of a
  cubic is a rational curve, not a cubic. Each segment is therefore split (exactly, in 3D)
  into equal pieces, and each piece's projected control points make one SVG cubic; the
  number of pieces is doubled until the SVG cubic stays within
  :data:`PERSPECTIVE_TOLERANCE_PX` of the true projection at interior test parameters.
  Pieces with a control point behind the eye are left out.

What is drawn comes from the layer model, :func:`viewer.layers.build_layers` — the same list
the GL renderer draws (background, dashed convex hulls, control graphs, curves, tangent
handles, control points) — with widths in pixels; this module imports no OpenGL. The SVG
opens at the image size in browsers and in vector editors (Inkscape, Illustrator) and
rasterizes to our own render within a few grey levels.

Example
-------
>>> from viewer.scene import Scene
>>> text = scene_to_svg(Scene.demo())
>>> text.startswith("<?xml") and text.count("<path") > 6
True
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import escape, quoteattr

import numpy as np

import splines
from viewer.camera import project_to_pixels, view_projection
from viewer.layers import (
    CurvePrimitive,
    Discs,
    OverlayStyle,
    Polylines,
    Rect,
    Segments,
    SurfacePrimitive,
    Text,
    View,
    build_layers,
    depth_fade_factor,
    keys_sparse,
    window_depth,
)
from viewer.scene import parse_color

__all__ = ["PERSPECTIVE_TOLERANCE_PX", "SVG_BYTES_PER_KEY", "SVG_DRAWERS", "SvgTarget",
           "bezier_pixels", "scene_to_svg", "svg_primitive", "write_svg"]

#: Largest allowed distance, in pixels, between an SVG cubic and the true perspective
#: projection of the piece of curve it stands for (3D cameras only).
PERSPECTIVE_TOLERANCE_PX = 0.05

_MAX_PIECES_PER_SEGMENT = 256
#: Bytes per key an export is estimated to take, by what is drawn (``docs/limits.md``):
#: checked against ``SPLINEVIEW_MAX_SVG_BYTES`` before anything is written. Tangents or
#: curvature combs share one figure.
SVG_BYTES_PER_KEY = {"path": 48, "control points": 70, "control graph": 32, "tangents": 150}
# NB: interior parameters where a projected piece is compared with the true projection.
_TEST_U = np.array([0.25, 0.5, 0.75])


def _split_bezier(control: np.ndarray, pieces: int) -> np.ndarray:
    """Split cubic Beziers ``(segments, 4, dim)`` into ``pieces`` equal parameter ranges each.

    Returns ``(segments * pieces, 4, dim)``, pieces of one segment consecutive; exact.
    """
    edges = np.linspace(0.0, 1.0, pieces + 1)
    a, b = edges[:-1], edges[1:]
    # NB: blossoming: control point j of the piece [a, b] is the curve's blossom at
    # (3 - j) copies of a and j copies of b.
    args = np.stack([np.stack([a, a, a]), np.stack([a, a, b]), np.stack([a, b, b]),
                     np.stack([b, b, b])])  # (4 piece points, 3 arguments, pieces)
    x, y, z = args[:, 0], args[:, 1], args[:, 2]
    weights = np.stack([
        (1 - x) * (1 - y) * (1 - z),
        x * (1 - y) * (1 - z) + (1 - x) * y * (1 - z) + (1 - x) * (1 - y) * z,
        x * y * (1 - z) + x * (1 - y) * z + (1 - x) * y * z,
        x * y * z,
    ])  # (4 original points, 4 piece points, pieces)
    pieces_points = np.einsum("opn,sod->snpd", weights, control)
    return pieces_points.reshape(-1, 4, control.shape[2])


def _to_svg_pixels(points: np.ndarray, mvp: np.ndarray, size: tuple[int, int]
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Scene points ``(n, dim)`` to SVG pixels (y down) and their clip w."""
    pixels, clip_w = project_to_pixels(points, mvp, size)
    pixels[:, 1] = size[1] - pixels[:, 1]
    return pixels, clip_w


def bezier_pixels(curve: Any, camera: Any, size: Sequence[int]) -> np.ndarray:
    """Cubic Bezier control points of ``curve`` in SVG pixels, ``(pieces, 4, 2)``.

    Parameters
    ----------
    curve : splines.Curve
    camera : viewer.scene.Camera
    size : (width, height)
        Image size in pixels; x right, y down from the top-left corner as SVG has it.

    Returns
    -------
    ndarray, shape (pieces, 4, 2)
        2D cameras: exactly one piece per segment, the exact image of the curve. 3D: each
        segment split until within :data:`PERSPECTIVE_TOLERANCE_PX` (see module docs);
        pieces reaching behind the eye are dropped.

    Examples
    --------
    >>> import splines as sp
    >>> from viewer.scene import Camera
    >>> c = sp.BezierSpline([[0, 0], [0, 100], [100, 100], [100, 0]])
    >>> bezier_pixels(c, Camera(bounds=(0, 0, 100, 100)), (100, 100))[0].round(9).tolist()
    [[0.0, 100.0], [0.0, 0.0], [100.0, 0.0], [100.0, 100.0]]
    """
    return _bezier_pieces(curve, camera, size)[0]


def _bezier_pieces(curve: Any, camera: Any, size: Sequence[int]
                   ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`bezier_pixels` and the pieces' control points in scene units, (pieces, 4, dim)."""
    width, height = (int(v) for v in size)
    mvp = view_projection(camera, (width, height))
    control = curve.to_bezier()
    dim = control.shape[2]
    if camera.mode == "2d":
        pixels, _ = _to_svg_pixels(control.reshape(-1, dim), mvp, (width, height))
        return pixels.reshape(-1, 4, 2), control
    pieces = 1
    while True:
        split = _split_bezier(control, pieces)
        pixels, clip_w = _to_svg_pixels(split.reshape(-1, dim), mvp, (width, height))
        in_front = (clip_w.reshape(-1, 4) > 0).all(axis=1)
        pixels = pixels.reshape(-1, 4, 2)
        if pieces >= _MAX_PIECES_PER_SEGMENT:
            return pixels[in_front], split[in_front]
        bernstein = splines.blending_functions("bezier", _TEST_U)  # (3, 4)
        svg_points = np.einsum("uk,pkd->pud", bernstein, pixels)
        true_scene = np.einsum("uk,pkd->pud", bernstein, split)
        true_pixels, true_w = _to_svg_pixels(true_scene.reshape(-1, dim), mvp, (width, height))
        error = np.linalg.norm(svg_points.reshape(-1, 2) - true_pixels, axis=1)
        usable = np.repeat(in_front, len(_TEST_U)) & (true_w > 0)
        if not usable.any() or error[usable].max() <= PERSPECTIVE_TOLERANCE_PX:
            return pixels[in_front], split[in_front]
        pieces *= 2


def _number_format(count: int, template: str) -> str:
    return template * count


def _path_data(pieces: np.ndarray, closed: bool) -> str:
    """``M x,y C ...`` for consecutive Bezier pieces, a new ``M`` wherever pieces do not meet."""
    if len(pieces) == 0:
        return ""
    starts = pieces[:, 0]
    previous_ends = np.roll(pieces[:, 3], 1, axis=0)
    breaks = np.ones(len(pieces), dtype=bool)
    breaks[1:] = np.linalg.norm(starts[1:] - previous_ends[1:], axis=1) > 1e-6
    flat = pieces[:, 1:].reshape(len(pieces), 6)
    # NB: one formatting call per run of joined pieces (not per point): the templates are
    # repeated and filled from the flattened array at once.
    run_starts = np.flatnonzero(breaks)
    run_ends = np.append(run_starts[1:], len(pieces))
    parts = []
    for first, stop in zip(run_starts.tolist(), run_ends.tolist(), strict=True):
        count = stop - first
        x, y = starts[first].tolist()
        parts.append(f"M{x:.3f},{y:.3f}")
        parts.append(_number_format(count, "C%.3f,%.3f %.3f,%.3f %.3f,%.3f")
                     % tuple(flat[first:stop].ravel().tolist()))
    closes = closed and len(run_starts) == 1 and np.linalg.norm(
        pieces[-1, 3] - pieces[0, 0]) <= 1e-6
    return "".join(parts) + ("Z" if closes else "")


def _polyline_data(pixels: np.ndarray, closed: bool) -> str:
    if len(pixels) < 2:
        return ""
    x, y = pixels[0].tolist()
    head = f"M{x:.3f},{y:.3f}"
    rest = _number_format(len(pixels) - 1, "L%.3f,%.3f") % tuple(pixels[1:].ravel().tolist())
    return head + rest + ("Z" if closed else "")


def _paint(rgba: Sequence[float], prefix: str) -> str:
    r, g, b, a = (float(c) for c in rgba)
    hex_color = "#" + "".join(f"{int(round(c * 255)):02x}" for c in (r, g, b))
    opacity = f' {prefix}-opacity="{a:.4g}"' if a < 1 else ""
    return f'{prefix}="{hex_color}"{opacity}'


def _stroke(rgba: Sequence[float], width: float, dash: Sequence[float] | None = None) -> str:
    dash_text = f' stroke-dasharray="{dash[0]:g} {dash[1]:g}"' if dash else ""
    return (f'fill="none" {_paint(rgba, "stroke")} stroke-width="{width:g}" '
            f'stroke-linecap="round" stroke-linejoin="round"{dash_text}')


def _circles(pixels: np.ndarray, diameter: float, rgba: Sequence[float]) -> str:
    if len(pixels) == 0:
        return ""
    template = '<circle cx="%.3f" cy="%.3f" r="' + f'{diameter / 2:g}' + '"/>'
    body = _number_format(len(pixels), template) % tuple(pixels.ravel().tolist())
    return f'<g {_paint(rgba, "fill")} stroke="none">{body}</g>'


def _visible(pixels: np.ndarray, clip_w: np.ndarray) -> np.ndarray:
    return pixels[clip_w > 0]


def _svg_pixels(points: np.ndarray, mvp: np.ndarray | None, viewport: tuple[int, int]
                ) -> tuple[np.ndarray, np.ndarray]:
    """SVG pixels (y down) of scene points (``mvp``) or of window pixels (``mvp`` None)."""
    if mvp is None:
        pixels = np.asarray(points, dtype=np.float64)[:, :2] * [1.0, -1.0] + [0.0, viewport[1]]
        return pixels, np.ones(len(pixels))
    return _to_svg_pixels(points, mvp, viewport)


#: Steps of the depth fade in SVG: each piece of a 3D curve takes the nearest.
_FADE_LEVELS = 16


def _faded_curve(primitive: CurvePrimitive, camera: Any, viewport: tuple[int, int],
                 fade: tuple[float, float, float], background: Sequence[float]) -> str:
    """A 3D curve under the layer's depth fade: runs of pieces of one fade level, each a
    path whose colour is the stroke's moved toward the background as far as the GL stroke's
    opacity (``viewer.layers.depth_fade_factor``) makes it over that background."""
    pixels, pieces = _bezier_pieces(primitive.curve, camera, viewport)
    if not len(pieces):
        return ""
    middles = 0.125 * (pieces[:, 0] + pieces[:, 3]) + 0.375 * (pieces[:, 1] + pieces[:, 2])
    depth = window_depth(middles, view_projection(camera, viewport))
    factor = depth_fade_factor(np.nan_to_num(depth, nan=fade[1]), fade)
    level = np.round(factor * _FADE_LEVELS) / _FADE_LEVELS
    style = primitive.style
    rgb, bg = np.asarray(style.color[:3]), np.asarray(background[:3], dtype=np.float64)
    name = f" data-name={quoteattr(primitive.name)}" if primitive.name else ""
    cuts = np.flatnonzero(np.diff(level)) + 1
    parts = []
    for run in np.split(np.arange(len(pieces)), cuts):
        color = (*(bg + (rgb - bg) * level[run[0]]), style.color[3])
        closed = primitive.curve.closed and len(cuts) == 0
        parts.append(f'<path{name} data-kind="{primitive.kind}" '
                     f'd="{_path_data(pixels[run], closed)}" '
                     f'{_stroke(color, style.width, style.dash)}/>')
    return "".join(parts)


@dataclass(frozen=True)
class SvgTarget:
    """Where a layer's primitives are drawn: what every SVG drawer may read.

    ``mvp`` maps scene points to clip space, or is None for a layer in window pixels;
    ``depth_fade`` is the layer's (near, far, strength) or None; ``background`` RGBA.
    """

    mvp: np.ndarray | None
    camera: Any
    viewport: tuple[int, int]
    depth_fade: tuple[float, float, float] | None = None
    background: Sequence[float] = (1.0, 1.0, 1.0, 1.0)


def _svg_rect(primitive: Rect, target: SvgTarget) -> str:
    corners = np.array([primitive.corner, np.add(primitive.corner, primitive.size)])
    pixels, _ = _svg_pixels(corners, target.mvp, target.viewport)
    (x0, y0), (x1, y1) = pixels.min(axis=0), pixels.max(axis=0)
    return (f'<rect x="{x0:.2f}" y="{y0:.2f}" width="{x1 - x0:.2f}" '
            f'height="{y1 - y0:.2f}" {_paint(primitive.color, "fill")}/>')


def _svg_curve(primitive: CurvePrimitive, target: SvgTarget) -> str:
    if target.depth_fade is not None:
        return _faded_curve(primitive, target.camera, target.viewport, target.depth_fade,
                            target.background)
    pieces = bezier_pixels(primitive.curve, target.camera, target.viewport)
    name = f" data-name={quoteattr(primitive.name)}" if primitive.name else ""
    return (f'<path{name} data-kind="{primitive.kind}" '
            f'd="{_path_data(pieces, primitive.curve.closed)}" '
            f'{_stroke(primitive.style.color, primitive.style.width, primitive.style.dash)}/>')


def _svg_polylines(primitive: Polylines, target: SvgTarget) -> str:
    parts = []
    for path, closed in zip(primitive.paths, primitive.closed, strict=True):
        pixels, clip_w = _svg_pixels(path, target.mvp, target.viewport)
        # NB: a path through a key behind a perspective eye has no outline on screen.
        if len(pixels) >= 2 and (clip_w > 0).all():
            style = primitive.style
            parts.append(f'<path d="{_polyline_data(pixels, closed and len(pixels) > 2)}" '
                         f'{_stroke(style.color, style.width, style.dash)}/>')
    return "".join(parts)


def _svg_segments(primitive: Segments, target: SvgTarget) -> str:
    a, wa = _svg_pixels(primitive.starts, target.mvp, target.viewport)
    b, wb = _svg_pixels(primitive.ends, target.mvp, target.viewport)
    keep = (wa > 0) & (wb > 0)
    segments = np.concatenate([a[keep], b[keep]], axis=1)
    data = _number_format(len(segments), "M%.3f,%.3f L%.3f,%.3f") % tuple(
        segments.ravel().tolist())
    return f'<path d="{data}" {_stroke(primitive.style.color, primitive.style.width)}/>'


def _svg_discs(primitive: Discs, target: SvgTarget) -> str:
    pixels = _visible(*_svg_pixels(primitive.centers, target.mvp, target.viewport))
    text = _circles(pixels, primitive.diameter, primitive.color)
    if primitive.fill_color is not None and primitive.fill_diameter > 0:
        text += _circles(pixels, primitive.fill_diameter, primitive.fill_color)
    return text


def _svg_surface(primitive: SurfacePrimitive, target: SvgTarget) -> str:
    return ""  # NB: no shaded surfaces in SVG; the mesh exports (.glb ...) hold them


def _svg_text(primitive: Text, target: SvgTarget) -> str:
    x, y = primitive.position
    return (f'<text x="{x:.2f}" y="{y + primitive.size:.2f}" font-family="DejaVu Sans, '
            f'sans-serif" font-size="{primitive.size:g}" {_paint(primitive.color, "fill")}>'
            f"{escape(primitive.text)}</text>")


#: Layer primitive type → its SVG drawer ``(primitive, target) -> SVG text``. A new
#: primitive is drawn by adding its entry here (:func:`svg_primitive` refuses unknown ones).
SVG_DRAWERS: dict[type, Callable[[Any, SvgTarget], str]] = {
    Rect: _svg_rect,
    CurvePrimitive: _svg_curve,
    Polylines: _svg_polylines,
    Segments: _svg_segments,
    Discs: _svg_discs,
    SurfacePrimitive: _svg_surface,
    Text: _svg_text,
}


def svg_primitive(primitive: Any, target: SvgTarget) -> str:
    """One layer primitive as SVG elements, by its entry in :data:`SVG_DRAWERS`.

    Examples
    --------
    >>> from viewer.layers import Discs
    >>> svg_primitive(Discs(np.array([[10.0, 20.0]]), (0, 0, 0, 1), 4.0),
    ...               SvgTarget(None, None, (100, 100)))[:41]
    '<g fill="#000000" stroke="none"><circle c'
    """
    for cls in type(primitive).__mro__:
        drawer = SVG_DRAWERS.get(cls)
        if drawer is not None:
            return drawer(primitive, target)
    raise TypeError(f"layer primitive: unknown type {type(primitive).__name__}")


def scene_to_svg(scene: Any, size: Sequence[int] | None = None) -> str:
    """The scene as SVG text (UTF-8 XML), at ``size`` pixels (default ``scene.size``).

    Parameters
    ----------
    scene : viewer.scene.Scene
    size : (width, height), optional

    Returns
    -------
    str
        A standalone SVG 1.1 document: ``width``/``height`` in px and a matching
        ``viewBox``, one ``<path>`` of cubic Bezier commands per curve (with its colour,
        opacity and width in px), dashed ``stroke-dasharray`` hulls, control graphs as
        polylines, control points as circles.

    Raises
    ------
    ValueError
        A curve cannot be built (``spec.to_curve()``), or ``size`` is not two positive
        integers.

    Examples
    --------
    >>> from viewer.scene import Scene
    >>> 'viewBox="0 0 300 200"' in scene_to_svg(Scene.demo(), size=(300, 200))
    True
    """
    from viewer.scene.model import check_limit

    width, height = (int(v) for v in (scene.size if size is None else size))
    if width <= 0 or height <= 0:
        raise ValueError(f"size: expected two positive pixel counts, got {size!r}")
    viewport = (width, height)
    mvp = view_projection(scene.camera, viewport)
    # NB: refused before any work: the text's size estimated from the keys (bytes per key
    # of the path, the control points, the control graph, tangents or combs). Automatic
    # control points and graphs count for the curves whose keys are sparse on screen, as
    # the layers draw them (their raw keys projected: no curve is built for this).
    shown = scene.overlays
    estimate = SVG_BYTES_PER_KEY
    lengths = np.array([len(spec.points) for spec in scene.curves], dtype=np.int64)
    automatic = np.zeros(len(lengths), dtype=bool)   # no curves: nothing automatic shown
    if scene.curves and (shown.control_points is None or shown.control_graph is None):
        automatic = keys_sparse(scene.curves, View(mvp, viewport, scene.camera.mode == "3d"),
                                OverlayStyle())

    def drawn(value: bool | None) -> np.ndarray:
        return automatic if value is None else np.full(len(lengths), bool(value))

    per_key = estimate["path"] + estimate["control points"] * drawn(shown.control_points) \
        + estimate["control graph"] * drawn(shown.control_graph) \
        + estimate["tangents"] * bool(shown.tangents or shown.curvature_comb)
    keys = int(lengths.sum())
    check_limit("svg_bytes", int((per_key * lengths).sum()),
                f"SVG export of {keys} keys (estimated)")
    background = parse_color(scene.background)
    body: list[str] = [
        f'<rect width="{width}" height="{height}" {_paint(background[:3] + (1.0,), "fill")}/>'
    ]
    for layer in build_layers(scene, viewport, style=OverlayStyle()):
        target = SvgTarget(mvp if layer.space == "scene" else None, scene.camera, viewport,
                           layer.depth_fade, background)
        parts = [svg_primitive(p, target) for p in layer.primitives]
        body.append(f'<g id="{layer.name}">' + "".join(parts) + "</g>")

    note = ""
    if scene.camera.mode == "3d":
        note = (f"<!-- 3D camera: each cubic is split until its perspective projection is "
                f"within {PERSPECTIVE_TOLERANCE_PX} px of the SVG cubics -->\n")
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{width}px" '
        f'height="{height}px" viewBox="0 0 {width} {height}">\n'
        "<!-- made by splineview: curves are exact cubic Bezier paths (curve.to_bezier()) -->\n"
        + note + "\n".join(body) + "\n</svg>\n"
    )


def write_svg(scene: Any, path: str | os.PathLike[str], size: Sequence[int] | None = None
              ) -> None:
    """Write :func:`scene_to_svg` to ``path`` (UTF-8).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from viewer.scene import Scene
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "demo.svg"
    >>> write_svg(Scene.demo(), target)
    >>> target.read_text().count("<circle") >= 42
    True
    """
    text = scene_to_svg(scene, size)
    with open(os.fspath(path), "w", encoding="utf-8") as file:
        file.write(text)
