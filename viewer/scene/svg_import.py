"""SVG drawings as scenes: every path and basic shape as cubic Bezier curves.

The file is read by svgelements, which resolves what SVG layers on top of geometry: the
``viewBox`` and ``width``/``height`` (so coordinates arrive in the picture's pixels,
y down), nested group transforms, ``<use>`` of ``<defs>``, CSS and ``style``
attributes, and the basic shapes (``rect`` with rounded corners, ``circle``,
``ellipse``, ``line``, ``polyline``, ``polygon``) as paths. Every path command (``M L H
V C S Q T A Z`` and their relative forms) then becomes cubic pieces:

- lines are straight cubics ``[p, p + (q − p)/3, p + 2(q − p)/3, q]``; smooth and
  shorthand commands (``S``, ``T``, ``H``, ``V``) are resolved by svgelements;
- a quadratic ``[p₀, c, p₂]`` is the cubic ``[p₀, p₀ + ⅔(c − p₀), p₂ + ⅔(c − p₂), p₂]``,
  exactly (degree elevation);
- an elliptical arc is split into pieces, each the standard cubic of its angle, as many
  as keep the cubics within ``arc_tolerance`` pixels of the true arc.

Each subpath becomes one ``"bezier"`` :class:`~viewer.scene.CurveSpec`; a subpath that
ends with ``Z`` is a closed Bezier spline (``closed=True``, 3k keys; the closing line
included when the path does not end on its start).

Picture: the scene is 2D with y up: a point at SVG pixel ``(x, y)`` becomes
``(x, height − y)``, and the camera's bounds are ``(0, 0, width, height)``, so the
drawing appears as a browser shows it. Widths: ``stroke-width`` arrives in pixels of the
picture (transforms and the viewBox scale included) and is kept; with ``size=`` the
picture is rendered larger or smaller and widths scale alike. A shape with a fill but
no stroke comes in as its outline, 1 px wide, in its fill colour; an element neither
stroked nor filled (or hidden) is left out, as are text and images.

Files written by ``splineview export`` (their curve paths carry ``data-kind``) come back
as their curves alone: the control points, control graphs and hulls drawn around them
are left out, and the background is read back.

Example
-------
>>> scene = scene_from_svg('<svg xmlns="http://www.w3.org/2000/svg" width="100" '
...                        'height="50"><path d="M10,10 Q50,40 90,10" stroke="red"/></svg>')
>>> spec = scene.curves[0]
>>> spec.kind, spec.color, spec.points[[0, -1]].tolist()
('bezier', '#ff0000', [[10.0, 40.0], [90.0, 40.0]])
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from viewer.scene.model import (
    Camera,
    CurveSpec,
    Overlays,
    Scene,
    SceneError,
    read_source,
)

__all__ = ["ARC_TOLERANCE_PX", "dropped_summary", "scene_from_svg", "subpaths_from_svg"]

#: Largest distance, in pixels of the picture, between an arc and the cubics replacing it.
ARC_TOLERANCE_PX = 0.01

#: Widest a curve may be drawn (``CurveSpec.width`` is in (0, 1000]).
_MAX_WIDTH = 1000.0
_FILL_ONLY_WIDTH = 1.0
_SVG_NS = "http://www.w3.org/2000/svg"


def scene_from_svg(
    path_or_text: str | os.PathLike[str] | bytes,
    *,
    size: Sequence[int] | None = None,
    arc_tolerance: float = ARC_TOLERANCE_PX,
    overlays: Overlays | None = None,
    dropped: dict[str, int] | None = None,
) -> Scene:
    """A 2D scene of the drawing in an SVG file (or SVG text).

    Parameters
    ----------
    path_or_text : str, os.PathLike or bytes
        A file name, or the SVG itself (text starting with ``<``, or bytes).
    size : (width, height), optional
        Picture size in pixels; default: the SVG's own ``width`` and ``height``. The
        camera still shows the whole drawing (widened to keep its aspect), and stroke
        widths scale with it.
    arc_tolerance : float > 0
        Pixels (of the SVG's own size) within which arcs are replaced by cubics.
    overlays : Overlays, optional
        Default: none (no control points or control graphs), as a browser shows it.
    dropped : dict, optional
        Filled with what the curves cannot show, counted per element: ``"fill"``,
        ``"hatch"``, ``"dash pattern"``, ``"opacity"`` (:func:`dropped_summary` words it).

    Returns
    -------
    Scene
        One ``"bezier"`` curve per subpath, in document order, with the element's stroke
        colour (and opacity) and width in pixels.

    Raises
    ------
    SceneError
        The file cannot be read, is not SVG, or holds nothing to draw; the message starts
        with the file name (``<svg text>`` for text).

    Examples
    --------
    >>> text = ('<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40">'
    ...         '<circle cx="20" cy="20" r="10" stroke="#00f" stroke-width="2" '
    ...         'fill="none"/></svg>')
    >>> spec = scene_from_svg(text).curves[0]
    >>> spec.closed, len(spec.points), spec.width, spec.color
    (True, 12, 2.0, '#0000ff')
    """
    source, svg = _parse(path_or_text)
    if not (isinstance(arc_tolerance, int | float) and arc_tolerance > 0):
        raise SceneError(source, "arc_tolerance", f"expected a number > 0, got {arc_tolerance!r}")
    width, height = float(svg.width), float(svg.height)
    if not (width > 0 and height > 0 and math.isfinite(width) and math.isfinite(height)):
        raise SceneError(
            source, "svg", f"width and height must be positive, got {width} × {height}"
        )
    if size is None:
        picture = (max(1, round(width)), max(1, round(height)))
    else:
        picture = tuple(int(v) for v in size)
        if len(picture) != 2 or min(picture) <= 0:
            raise SceneError(source, "size", f"expected two positive pixel counts, got {size!r}")
    scale = min(picture[0] / width, picture[1] / height)  # what fit_bounds does ("meet")
    curves = []
    background = "#ffffff"
    counted: set[int] = set()
    for element, pieces, closed in subpaths_from_svg(svg, arc_tolerance):
        if pieces is None:  # the background of one of our own files
            background = element
            continue
        if dropped is not None and id(element) not in counted:
            counted.add(id(element))
            for what in _drops(element):
                dropped[what] = dropped.get(what, 0) + 1
        keys = np.concatenate([pieces[0, :1], pieces[:, 1:].reshape(-1, 2)])
        if closed:
            keys = keys[:-1]
        keys[:, 1] = height - keys[:, 1]
        color, stroke_width = _looks(element)
        curves.append(
            CurveSpec(
                "bezier",
                keys,
                closed=closed,
                color=color,
                width=float(min(max(stroke_width * scale, 1e-3), _MAX_WIDTH)),
                name=str(element.values.get("data-name", "")),
            )
        )
    if not curves:
        raise SceneError(source, "", "no paths or shapes to draw (text and images are not read)")
    scene = Scene(
        size=picture,
        background=background,
        camera=Camera(mode="2d", bounds=(0.0, 0.0, width, height)),
        overlays=overlays
        if overlays is not None
        else Overlays(control_points=False, control_graph=False),
        curves=curves,
    )
    scene.validate(source)
    return scene


def subpaths_from_svg(svg, arc_tolerance: float = ARC_TOLERANCE_PX):
    """Every drawn subpath of a parsed ``svgelements.SVG``, as cubic pieces in pixels.

    Yields ``(element, pieces, closed)``: the shape it belongs to, its cubic Bezier
    pieces ``(k, 4, 2)`` in SVG pixels (y down), and whether it ended with ``Z``. For a
    file written by ``splineview export`` only its curve paths come, after one
    ``(background colour, None, False)``.
    """
    import svgelements as se

    shapes = [e for e in svg.elements() if isinstance(e, se.Shape)]
    ours = [e for e in shapes if "data-kind" in e.values]
    if ours:
        backgrounds = [e for e in shapes if isinstance(e, se.Rect) and e.fill is not None]
        if backgrounds and backgrounds[0].fill.value is not None:
            yield _hex(backgrounds[0].fill), None, False
        shapes = ours
    for element in shapes:
        if not _drawn(element):
            continue
        for pieces, closed in _subpaths(se.Path(element), arc_tolerance):
            yield element, pieces, closed


# -- reading --------------------------------------------------------------------------------


def _parse(path_or_text):
    """``(source name, svgelements.SVG)``; errors as :class:`SceneError`."""
    import xml.etree.ElementTree as ET

    import svgelements as se

    if isinstance(path_or_text, bytes):
        source, data = "<svg text>", path_or_text
    elif isinstance(path_or_text, str) and path_or_text.lstrip().startswith("<"):
        source, data = "<svg text>", path_or_text.encode("utf-8")
    else:
        source = os.fspath(path_or_text)
        data = read_source(source, text=True)
    try:
        data = _with_every_path_d(data)
        svg = se.SVG.parse(io.BytesIO(data), reify=True, ppi=96.0)
    except ET.ParseError as error:
        line, column = error.position
        raise SceneError(source, "", f"line {line}, column {column + 1}: not valid XML") from None
    except (ValueError, TypeError, AttributeError, IndexError) as error:
        raise SceneError(source, "", f"cannot read the SVG: {error}") from None
    if not isinstance(svg, se.SVG):
        raise SceneError(source, "", "no <svg> element")
    return source, svg


def _with_every_path_d(data: bytes) -> bytes:
    """The SVG with ``d=""`` on each ``<path>`` that has no ``d`` (SVG allows it: nothing is
    drawn; matplotlib writes one for the space of a text); svgelements fails on them."""
    import xml.etree.ElementTree as ET

    if b"<path" not in data:
        return data
    root = ET.fromstring(data)
    bare = [e for e in root.iter(f"{{{_SVG_NS}}}path") if "d" not in e.attrib]
    bare += [e for e in root.iter("path") if "d" not in e.attrib]
    if not bare:
        return data
    for element in bare:
        element.set("d", "")
    ET.register_namespace("", _SVG_NS)
    ET.register_namespace("xlink", "http://www.w3.org/1999/xlink")
    return ET.tostring(root)


def _drops(element) -> list[str]:
    """What of a drawn element's looks a curve cannot show (the import keeps the stroke's
    colour, its opacity and width): a fill, a hatch (a pattern fill), a dash pattern, the
    element's own ``opacity``."""
    values = element.values
    lost = []
    fill = str(values.get("fill", "")).strip()
    if fill.startswith("url("):
        lost.append("hatch")
    elif element.fill is not None and element.fill.value is not None:
        lost.append("fill")
    dashes = str(values.get("stroke-dasharray", "none")).strip()
    if dashes not in ("", "none") and element.stroke is not None and (
            element.stroke.value is not None):
        lost.append("dash pattern")
    try:
        if float(values.get("opacity", 1.0)) < 1.0:
            lost.append("opacity")
    except (TypeError, ValueError):
        pass
    return lost


#: How ``dropped`` counts read in words: one of each, many of each.
DROPPED_WORDS = {"fill": "fills", "hatch": "hatches", "dash pattern": "dash patterns",
                 "opacity": "opacities"}


def dropped_summary(dropped: dict[str, int]) -> str:
    """``{"fill": 3, "dash pattern": 2}`` → ``"3 fills, 2 dash patterns"`` ('' for none).

    Examples
    --------
    >>> dropped_summary({"fill": 3, "dash pattern": 1, "hatch": 0})
    '3 fills, 1 dash pattern'
    """
    return ", ".join(f"{n} {word if n == 1 else DROPPED_WORDS.get(word, word + 's')}"
                     for word, n in dropped.items() if n)


def _drawn(element) -> bool:
    values = element.values
    if values.get("display") == "none" or values.get("visibility") in ("hidden", "collapse"):
        return False
    try:
        if float(values.get("opacity", 1.0)) <= 0.0:
            return False
    except (TypeError, ValueError):
        pass
    stroked = element.stroke is not None and element.stroke.value is not None
    filled = element.fill is not None and element.fill.value is not None
    return stroked or filled


def _hex(color) -> str:
    """``#rrggbb`` (``#rrggbbaa`` when translucent) of an svgelements Color."""
    r, g, b, a = color.red, color.green, color.blue, color.alpha
    return f"#{r:02x}{g:02x}{b:02x}" + (f"{a:02x}" if a < 255 else "")


def _looks(element) -> tuple[str, float]:
    """(colour, width in SVG pixels): the stroke's, or the fill colour at 1 px."""
    stroke = element.stroke
    if stroke is not None and stroke.value is not None:
        width = element.stroke_width
        width = 1.0 if width is None else float(width)
        if width > 0:
            return _hex(stroke), width
    return _hex(element.fill), _FILL_ONLY_WIDTH


# -- geometry -------------------------------------------------------------------------------


def _line(p, q) -> np.ndarray:
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    return np.stack([p, p + (q - p) / 3.0, p + 2.0 * (q - p) / 3.0, q])


def _point(p) -> np.ndarray:
    return np.array([float(p.x), float(p.y)])


def _subpaths(path, arc_tolerance: float):
    """Cubic pieces ``(k, 4, 2)`` and closedness of each subpath of an svgelements Path."""
    import svgelements as se

    pieces: list[np.ndarray] = []
    start = None

    def finish(closed):
        if pieces:
            yield np.stack(pieces), closed

    for segment in path.segments():
        if isinstance(segment, se.Move):
            yield from finish(False)
            pieces = []
            start = _point(segment.end)
        elif isinstance(segment, se.Close):
            if start is not None and pieces:
                end = pieces[-1][3]
                if np.linalg.norm(end - start) > 1e-9 * max(1.0, np.abs(start).max()):
                    pieces.append(_line(end, start))
                else:
                    pieces[-1][3] = start  # exactly closed
            yield from finish(True)
            pieces = []
        elif isinstance(segment, se.Line):
            pieces.append(_line(_point(segment.start), _point(segment.end)))
        elif isinstance(segment, se.QuadraticBezier):
            p0, c, p2 = _point(segment.start), _point(segment.control), _point(segment.end)
            pieces.append(np.stack([p0, p0 + 2 * (c - p0) / 3, p2 + 2 * (c - p2) / 3, p2]))
        elif isinstance(segment, se.CubicBezier):
            pieces.append(
                np.stack(
                    [
                        _point(segment.start),
                        _point(segment.control1),
                        _point(segment.control2),
                        _point(segment.end),
                    ]
                )
            )
        elif isinstance(segment, se.Arc):
            pieces.extend(_arc_pieces(segment, arc_tolerance))
    yield from finish(False)


def _arc_pieces(arc, tolerance: float) -> list[np.ndarray]:
    """An elliptical arc as cubics within ``tolerance`` (pixels) of it.

    The arc is the affine image ``E(t) = c + R(θ) (rx cos t, ry sin t)`` of a unit-circle
    arc. It is cut into ``n`` equal parameter ranges ``φ``, each the standard cubic
    ``[E(t₀), E(t₀) + k E'(t₀), E(t₁) − k E'(t₁), E(t₁)]`` with ``k = 4/3 tan(φ/4)``.
    Its radial error on the unit circle, :func:`_unit_arc_error` (2.7e-4 for a quarter
    circle), scaled by the larger radius bounds the error on the ellipse; ``n`` is the
    least that meets the tolerance, and no piece spans more than 90°.
    """
    sweep = float(arc.sweep)
    rx, ry = abs(float(arc.rx)), abs(float(arc.ry))
    start, end = _point(arc.start), _point(arc.end)
    if sweep == 0.0 or rx == 0.0 or ry == 0.0:
        return [_line(start, end)]
    n = max(1, math.ceil(abs(sweep) / (math.pi / 2) - 1e-12))
    while max(rx, ry) * _unit_arc_error(abs(sweep) / n) > tolerance and n < 4096:
        n += 1
    theta = float(arc.get_rotation())
    rotation = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    centre = _point(arc.center)
    t = float(arc.get_start_t()) + sweep * np.arange(n + 1) / n
    on = centre + (np.column_stack([rx * np.cos(t), ry * np.sin(t)]) @ rotation.T)
    velocity = np.column_stack([-rx * np.sin(t), ry * np.cos(t)]) @ rotation.T
    k = 4.0 / 3.0 * math.tan(sweep / n / 4.0)
    on[0], on[-1] = start, end  # the arc's own end points, exactly
    pieces = np.stack(
        [on[:-1], on[:-1] + k * velocity[:-1], on[1:] - k * velocity[1:], on[1:]], axis=1
    )
    return list(pieces)


@lru_cache(maxsize=4096)
def _unit_arc_error(angle: float) -> float:
    """Largest |radius − 1| of the standard cubic on a unit arc of ``angle`` (handles
    ``4/3 tan(angle/4)`` along the end tangents), measured at 257 parameters (the error
    curve is smooth, with three extrema)."""
    k = 4.0 / 3.0 * math.tan(angle / 4.0)
    p0 = np.array([1.0, 0.0])
    p3 = np.array([math.cos(angle), math.sin(angle)])
    control = np.stack([p0, p0 + k * np.array([0.0, 1.0]), p3 - k * np.array([-p3[1], p3[0]]), p3])
    u = np.linspace(0.0, 1.0, 257)[:, None]
    bernstein = np.hstack([(1 - u) ** 3, 3 * u * (1 - u) ** 2, 3 * u**2 * (1 - u), u**3])
    return float(np.abs(np.linalg.norm(bernstein @ control, axis=1) - 1.0).max())
