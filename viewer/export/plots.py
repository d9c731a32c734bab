"""Pictures of the math: blending-function plots and side-by-side comparisons.

:func:`basis_plot` draws the four blending functions of a kind — the columns of ``U · M``
from :func:`splines.blending_functions` — over ``u ∈ [0, 1]``, with axes, ticks, a grid
and a legend, the figure a textbook shows. Every line is drawn by our own renderer: the
graph ``(u, f(u))`` of a cubic polynomial is itself a cubic curve, whose Bezier control
points are ``(i/3, b_i)`` with ``b = POWER_TO_BEZIER @ coefficients``, so each function is
one exact ``bezier`` curve of a synthetic 2D scene rendered by :func:`viewer.gl.renderer.render`
(axes and grid are straight Bezier segments of the same scene). Only the text is drawn
with Pillow, on top.

:func:`compare_image` renders the same keys under several kinds (or several tensions)
side by side, one labelled panel each.

Example
-------
>>> image = basis_plot("cardinal", tension=0.5)           # doctest: +SKIP
>>> image.size                                            # doctest: +SKIP
(800, 500)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from PIL import Image, ImageDraw, ImageFont

import splines
from viewer.scene import KINDS, Camera, CurveSpec, Overlays, Scene

__all__ = ["FUNCTION_COLORS", "basis_plot", "basis_scene", "compare_image", "compare_variants",
           "geometry_labels", "nice_ticks", "speed_plot", "speed_scene"]

#: Colours of the four blending functions (matplotlib's first four).
FUNCTION_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728")

_AXIS_COLOR = "#333333"
_GRID_COLOR = "#dddddd"
_MARGINS = (72, 36, 200, 56)   # left, top, right, bottom, pixels


def geometry_labels(kind: str) -> tuple[str, str, str, str]:
    """What each blending function weights, in the order of the kind's geometry ``G``.

    Examples
    --------
    >>> geometry_labels("hermite")
    ('p_k', 'p_k+1', "p'_k", "p'_k+1")
    """
    if kind not in KINDS:
        raise ValueError(f"kind: unknown kind {kind!r}; expected one of {', '.join(KINDS)}")
    info = splines.kind_info(kind)
    if info.tangents == "cpu":  # M_H: two keys and their tangents
        return ("p_k", "p_k+1", "p'_k", "p'_k+1")
    if info.handles:
        return ("b_0", "b_1", "b_2", "b_3")
    return ("p_k-1", "p_k", "p_k+1", "p_k+2")


def nice_ticks(low: float, high: float, count: int = 6) -> np.ndarray:
    """Round tick values covering ``[low, high]``: steps of 1, 2 or 5 times a power of 10.

    Examples
    --------
    >>> nice_ticks(-0.2, 1.1, count=8).tolist()
    [-0.2, 0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2]
    """
    if not (np.isfinite(low) and np.isfinite(high) and high > low):
        raise ValueError(f"nice_ticks: expected finite low < high, got {low!r}, {high!r}")
    raw = (high - low) / max(count - 1, 1)
    magnitude = 10.0 ** np.floor(np.log10(raw))
    step = next(m * magnitude for m in (1, 2, 5, 10) if m * magnitude >= raw)
    first, last = np.floor(low / step + 1e-9), np.ceil(high / step - 1e-9)
    return np.round(np.arange(first, last + 1) * step, 10)


def _font(size: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    # NB: Pillow ≥ 10.1 bundles a scalable default font; older ones fall back to a bitmap.
    try:
        return ImageFont.load_default(size=size)
    except TypeError:
        return ImageFont.load_default()


def _segment(a: Sequence[float], b: Sequence[float], color: str, width: float) -> CurveSpec:
    """A straight line as a cubic Bezier (control points evenly along it)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    points = a + np.linspace(0.0, 1.0, 4)[:, None] * (b - a)
    return CurveSpec("bezier", points, color=color, width=width)


def _layout(size: tuple[int, int], y_range: tuple[float, float]):
    width, height = size
    left, top, right, bottom = _MARGINS
    x0, x1 = left, width - right
    y0, y1 = bottom, height - top          # scene y is up; the plot spans y0..y1
    lo, hi = y_range

    def to_pixels(u: np.ndarray, value: np.ndarray) -> np.ndarray:
        return np.stack([x0 + (x1 - x0) * np.asarray(u),
                         y0 + (y1 - y0) * (np.asarray(value) - lo) / (hi - lo)], axis=-1)

    return (x0, y0, x1, y1), to_pixels


def _y_range(values: np.ndarray) -> tuple[float, np.ndarray]:
    ticks = nice_ticks(min(0.0, float(values.min())), max(1.0, float(values.max())), count=8)
    return (float(ticks[0]), float(ticks[-1])), ticks


def basis_scene(kind: str, size: Sequence[int] = (800, 500), **parameters: float
                ) -> tuple[Scene, dict[str, Any]]:
    """The synthetic 2D scene of a basis plot, and where its labels go.

    Parameters
    ----------
    kind : str
        One of the kinds (``splines.blending_functions`` names).
    size : (width, height)
        Pixels; scene units are pixels too (camera bounds = the image).
    **parameters
        ``tension``, ``bias``, ``continuity`` where the kind has them.

    Returns
    -------
    scene : Scene
        Grid, axes, then the four functions as exact ``bezier`` curves.
    labels : dict
        ``"ticks_x"``, ``"ticks_y"`` ((value, pixel) pairs), ``"plot"`` (x0, y0, x1, y1)
        in scene pixels (y up), ``"y_range"``.

    Examples
    --------
    >>> scene, labels = basis_scene("b-spline")
    >>> [c.kind for c in scene.curves][-4:]
    ['bezier', 'bezier', 'bezier', 'bezier']
    """
    width, height = (int(v) for v in size)
    if width < 300 or height < 200:
        raise ValueError(f"size: a basis plot needs at least 300 × 200 pixels, got {size!r}")
    matrix = splines.basis_for_kind(kind, **parameters)
    # Column i of U·M is the polynomial (M[0, i] u³ + M[1, i] u² + M[2, i] u + M[3, i]).
    bezier_values = splines.POWER_TO_BEZIER @ matrix          # (4 control points, 4 functions)
    dense = splines.blending_functions(kind, np.linspace(0, 1, 201), **parameters)
    y_range, ticks_y = _y_range(dense)
    (x0, y0, x1, y1), to_pixels = _layout((width, height), y_range)
    ticks_x = np.linspace(0.0, 1.0, 6)

    curves = []
    for value in ticks_y:
        y = to_pixels(0.0, value)[1]
        curves.append(_segment((x0, y), (x1, y), _GRID_COLOR, 1.0))
    for u in ticks_x[1:]:
        x = to_pixels(u, 0.0)[0]
        curves.append(_segment((x, y0), (x, y1), _GRID_COLOR, 1.0))
    zero_y = to_pixels(0.0, 0.0)[1]
    curves.append(_segment((x0, zero_y), (x1, zero_y), _AXIS_COLOR, 1.5))   # u axis
    curves.append(_segment((x0, y0), (x0, y1), _AXIS_COLOR, 1.5))           # value axis
    tick_length = 6.0
    for value in ticks_y:
        y = to_pixels(0.0, value)[1]
        curves.append(_segment((x0 - tick_length, y), (x0, y), _AXIS_COLOR, 1.5))
    for u in ticks_x:
        x = to_pixels(u, 0.0)[0]
        curves.append(_segment((x, y0 - tick_length), (x, y0), _AXIS_COLOR, 1.5))
    control_u = np.linspace(0.0, 1.0, 4)
    for index, color in enumerate(FUNCTION_COLORS):
        curves.append(CurveSpec("bezier", to_pixels(control_u, bezier_values[:, index]),
                                color=color, width=3.0, name=f"function {index}"))
    # Legend swatches: short straight strokes beside the plot.
    legend_x = x1 + 24
    for index, color in enumerate(FUNCTION_COLORS):
        y = y1 - 30 - 28 * index
        curves.append(_segment((legend_x, y), (legend_x + 28, y), color, 3.0))

    # NB: the functions are named (for the scene's readers), but the plot has its own
    # legend, with what each function weights: the scene's legend stays off.
    scene = Scene(size=(width, height), background="#ffffff",
                  camera=Camera(mode="2d", bounds=(0.0, 0.0, float(width), float(height))),
                  overlays=Overlays(control_points=False, control_graph=False, legend=False),
                  curves=curves)
    labels = {
        "ticks_x": [(float(u), float(to_pixels(u, 0.0)[0])) for u in ticks_x],
        "ticks_y": [(float(v), float(to_pixels(0.0, v)[1])) for v in ticks_y],
        "plot": (x0, y0, x1, y1),
        "y_range": y_range,
        "legend": [(legend_x + 36, y1 - 30 - 28 * i) for i in range(4)],
    }
    return scene, labels


def _vertical_text(image: Image.Image, centre: tuple[float, float], text: str, font) -> None:
    """Draw ``text`` rotated a quarter turn counter-clockwise, centred on ``centre``."""
    box = ImageDraw.Draw(image).textbbox((0, 0), text, font=font)
    label = Image.new("L", (box[2] + 4, box[3] + 4), 0)
    ImageDraw.Draw(label).text((2, 2), text, fill=255, font=font)
    label = label.rotate(90, expand=True)
    ink = Image.new("RGB", label.size, _AXIS_COLOR)
    image.paste(ink, (int(centre[0] - label.width / 2), int(centre[1] - label.height / 2)),
                label)


def _title(kind: str, parameters: dict[str, float]) -> str:
    shown = ", ".join(f"{name} = {value:g}" for name, value in parameters.items())
    return f"{kind} blending functions" + (f" ({shown})" if shown else "")


def basis_plot(kind: str, size: Sequence[int] = (800, 500), **parameters: float) -> Image.Image:
    """The four blending functions of ``kind`` over ``u ∈ [0, 1]``, as an RGB image.

    Parameters
    ----------
    kind : str
        ``natural``, ``hermite``, ``cardinal``, ``catmull-rom``, ``kochanek-bartels``,
        ``bezier`` or ``b-spline``.
    size : (width, height)
        Pixels, at least 300 × 200.
    **parameters
        ``tension`` (cardinal, Kochanek-Bartels), ``bias``, ``continuity``
        (Kochanek-Bartels), in [-1, 1].

    Returns
    -------
    PIL.Image.Image
        Curves, axes, ticks and grid drawn by :func:`viewer.gl.renderer.render`; title, tick
        labels, axis labels and legend text by Pillow.

    Raises
    ------
    ValueError
        Unknown kind or parameter.
    viewer.gl.context.GLUnavailableError
        No OpenGL context.

    Examples
    --------
    >>> basis_plot("kochanek-bartels", continuity=-0.5).size     # doctest: +SKIP
    (800, 500)
    """
    from viewer.gl.renderer import render

    scene, labels = basis_scene(kind, size, **parameters)
    image = render(scene)
    draw, small = _plot_text(image, labels, "u", "weight", _title(kind, parameters))
    names = geometry_labels(kind)
    for index, (x, y) in enumerate(labels["legend"]):
        draw.text((x, image.height - y), f"B{index}: weight of {names[index]}",
                  fill=_AXIS_COLOR, font=small, anchor="lm")
    return image


def _plot_text(image: Image.Image, labels: dict[str, Any], x_label: str, y_label: str,
               title: str) -> tuple[ImageDraw.ImageDraw, Any]:
    """Write a plot's tick labels, axis labels and title on ``image`` with Pillow, where
    ``labels`` (``"plot"``, ``"ticks_x"``, ``"ticks_y"``, y up) put them; returns the
    drawing and the small font, for more text."""
    height = image.height
    draw = ImageDraw.Draw(image)
    small, normal = _font(13), _font(16)
    x0, y0, x1, y1 = labels["plot"]
    for value, x in labels["ticks_x"]:
        draw.text((x, height - y0 + 10), f"{value:g}", fill=_AXIS_COLOR, font=small,
                  anchor="mt")
    for value, y in labels["ticks_y"]:
        draw.text((x0 - 10, height - y), f"{value:g}", fill=_AXIS_COLOR, font=small,
                  anchor="rm")
    draw.text(((x0 + x1) / 2, height - y0 + 30), x_label, fill=_AXIS_COLOR, font=normal,
              anchor="mt")
    _vertical_text(image, (18, height - (y0 + y1) / 2), y_label, normal)
    draw.text(((x0 + x1) / 2, 12), title, fill="#000000", font=normal, anchor="mt")
    return draw, small


def compare_variants(
    points: np.ndarray,
    kinds: Sequence[str] | None = None,
    tensions: Sequence[float] | None = None,
    base: CurveSpec | None = None,
) -> list[tuple[str, CurveSpec | None, str]]:
    """The curves of a comparison: ``(label, spec or None, note)`` per panel.

    ``kinds`` (default: every kind) or ``tensions`` (a cardinal, or Kochanek-Bartels when
    ``base`` is one, per tension) — not both. A kind that cannot take these keys (Bezier
    needs 3k + 1 of them) gets ``None`` and a note saying why; Hermite gets
    finite-difference tangents (``numpy.gradient``) unless ``base`` has its own.

    Examples
    --------
    >>> keys = np.array([[0, 0], [1, 2], [3, 2], [4, 0]], dtype=float)
    >>> [label for label, _, _ in compare_variants(keys, tensions=[0, 0.5])]
    ['cardinal t=0', 'cardinal t=0.5']
    """
    if kinds is not None and tensions is not None:
        raise ValueError("compare: give kinds or tensions, not both")
    points = np.asarray(points, dtype=np.float64)
    looks = {"width": base.width if base else 3.0, "closed": bool(base and base.closed)}
    panels: list[tuple[str, CurveSpec | None, str]] = []
    if tensions is not None:
        # NB: the base's own kind where it has a tension (Kochanek-Bartels), else cardinal.
        kind = base.kind if base is not None and splines.kind_info(base.kind).takes(
            "tension") else "cardinal"
        for index, tension in enumerate(tensions):
            color = FUNCTION_COLORS[index % len(FUNCTION_COLORS)]
            spec = CurveSpec(kind, points, tension=float(tension), color=color, **looks)
            panels.append((f"{kind} t={float(tension):g}", spec, ""))
        return panels
    chosen = list(KINDS if kinds is None else kinds)
    for index, kind in enumerate(chosen):
        if kind not in KINDS:
            raise ValueError(f"kinds[{index}]: unknown kind {kind!r}; expected one of "
                             f"{', '.join(KINDS)}")
        color = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                 "#e377c2")[index % 7]
        extra: dict[str, Any] = {}
        note = ""
        info = splines.kind_info(kind)
        if info.handles and (len(points) - 1) % info.joint_stride:
            panels.append((kind, None, f"needs 3k+1 keys, got {len(points)}"))
            continue
        if info.handles and looks["closed"]:
            panels.append((kind, None, "no closed form"))
            continue
        if info.takes("tangents"):
            if base is not None and base.kind == kind:
                extra = {"tangents": base.tangents, "tangents_in": base.tangents_in,
                         "tangents_out": base.tangents_out}
            else:
                extra = {"tangents": np.gradient(points, axis=0)}
                note = "finite-difference tangents"
        spec_looks = dict(looks)
        if info.handles:
            spec_looks.pop("closed")
        panels.append((kind, CurveSpec(kind, points, color=color, **spec_looks, **extra), note))
    return panels


def compare_image(
    source: Scene | np.ndarray,
    kinds: Sequence[str] | None = None,
    tensions: Sequence[float] | None = None,
    panel_size: Sequence[int] = (400, 300),
    columns: int | None = None,
) -> Image.Image:
    """The same keys under several kinds (or tensions), side by side, one labelled panel each.

    Parameters
    ----------
    source : Scene or (n, dim) array
        The keys: a scene's first curve (its camera, background and overlays are kept),
        or points framed automatically.
    kinds, tensions : sequence, optional
        See :func:`compare_variants`; default every kind.
    panel_size : (width, height)
        Pixels per panel.
    columns : int, optional
        Panels per row; default up to 4.

    Returns
    -------
    PIL.Image.Image

    Examples
    --------
    >>> keys = [[0, 0], [1, 2], [3, 2], [4, 0]]
    >>> compare_image(np.array(keys), kinds=["natural", "b-spline"]).size  # doctest: +SKIP
    (800, 300)
    """
    from viewer.gl.renderer import render

    panel_w, panel_h = (int(v) for v in panel_size)
    if panel_w < 50 or panel_h < 50:
        raise ValueError(f"panel_size: expected at least 50 × 50 pixels, got {panel_size!r}")
    header = 44
    view = (panel_w, panel_h - header)
    if isinstance(source, Scene):
        if not source.curves:
            raise ValueError("compare: the scene has no curve")
        base = source.curves[0]
        # A one-curve scene keeps its camera; otherwise frame the first curve's keys.
        camera = source.camera if len(source.curves) == 1 else \
            Scene.from_points(base.points, kind="natural", size=view).camera
        template = Scene(size=view, background=source.background, camera=camera,
                         overlays=source.overlays)
    else:
        base = None
        template = Scene.from_points(np.asarray(source, dtype=np.float64), kind="natural",
                                     size=view)
        template.curves = []
    points = base.points if base is not None else np.asarray(source, dtype=np.float64)
    panels = compare_variants(points, kinds, tensions, base)
    if not panels:
        raise ValueError("compare: nothing to compare (empty kinds or tensions)")
    columns = min(len(panels), 4) if columns is None else int(columns)
    if columns < 1:
        raise ValueError(f"columns: expected a positive integer, got {columns!r}")
    rows = -(-len(panels) // columns)
    sheet = Image.new("RGB", (columns * panel_w, rows * panel_h), "#ffffff")
    font, small = _font(16), _font(12)
    for index, (label, spec, note) in enumerate(panels):
        scene = Scene(size=template.size, background=template.background,
                      camera=template.camera, overlays=template.overlays,
                      curves=[spec] if spec is not None else [])
        panel = Image.new("RGB", (panel_w, panel_h), template.background)
        panel.paste(render(scene), (0, header))
        draw = ImageDraw.Draw(panel)
        draw.text((10, 6), label, fill="#000000", font=font)
        if note:
            draw.text((10, 26), note, fill="#555555", font=small)
        draw.rectangle([0, 0, panel_w - 1, panel_h - 1], outline="#cccccc")
        sheet.paste(panel, ((index % columns) * panel_w, (index // columns) * panel_h))
    return sheet


# --------------------------------------------------------------------------- velocity graph

#: The colour of the speed graph, and of the marks at the key times.
SPEED_COLOR = "#1f77b4"
_KEY_COLOR = "#ff7f0e"


def _polyline(points: np.ndarray, color: str, width: float) -> CurveSpec:
    """A polyline as one piecewise Bezier curve of straight segments (control points
    evenly along each chord): the renderer draws exactly the polyline."""
    a, b = points[:-1], points[1:]
    thirds = np.linspace(0.0, 1.0, 4)[:3]
    inner = a[:, None, :] + thirds[None, :, None] * (b - a)[:, None, :]
    return CurveSpec("bezier", np.concatenate([inner.reshape(-1, 2), points[-1:]]),
                     color=color, width=width)


def speed_scene(scene: Scene, size: Sequence[int] = (800, 400), samples: int = 600
                ) -> tuple[Scene, dict[str, Any]]:
    """The synthetic 2D scene of :func:`speed_plot`, and where its labels go.

    The speed ``|v(τ)|`` of the scene's animation path (``splines.timing.Motion``, scene
    units per second) at ``samples`` evenly spaced seconds over the pass, as a polyline;
    a mark at each key time (the joints of the path); grid and axes as in
    :func:`basis_scene`.

    Returns
    -------
    scene : Scene
    labels : dict
        ``"ticks_x"``, ``"ticks_y"`` ((value, pixel) pairs), ``"plot"`` (x0, y0, x1, y1),
        ``"y_range"``, ``"times"`` (the sampled seconds), ``"speeds"``, ``"to_pixels"``
        (seconds, speed → scene pixels).

    Examples
    --------
    >>> graph, labels = speed_scene(Scene.demo())
    >>> float(labels["speeds"].std() / labels["speeds"].mean()) < 1e-6   # constant speed
    True
    """
    from viewer.export.animate import scene_motion

    width, height = (int(v) for v in size)
    if width < 300 or height < 200:
        raise ValueError(f"size: a speed graph needs at least 300 × 200 pixels, got {size!r}")
    motion = scene_motion(scene)
    times = np.linspace(motion.start, motion.end, samples)
    speeds = motion.speed(times)
    ticks_y = nice_ticks(0.0, max(float(speeds.max()), 1e-12), count=6)
    y_range = (float(ticks_y[0]), float(ticks_y[-1]))
    (x0, y0, x1, y1), to_unit = _layout((width, height), y_range)

    def to_pixels(seconds: np.ndarray, value: np.ndarray) -> np.ndarray:
        return to_unit((np.asarray(seconds) - motion.start) / motion.duration, value)

    ticks_x = nice_ticks(motion.start, motion.end, count=8)
    ticks_x = ticks_x[(ticks_x >= motion.start - 1e-9) & (ticks_x <= motion.end + 1e-9)]
    curves = []
    for value in ticks_y:
        y = to_pixels(motion.start, value)[1]
        curves.append(_segment((x0, y), (x1, y), _GRID_COLOR, 1.0))
    for seconds in ticks_x:
        x = to_pixels(seconds, 0.0)[0]
        curves.append(_segment((x, y0), (x, y1), _GRID_COLOR, 1.0))
    curves.append(_segment((x0, y0), (x1, y0), _AXIS_COLOR, 1.5))
    curves.append(_segment((x0, y0), (x0, y1), _AXIS_COLOR, 1.5))
    for seconds in motion.times:
        x = to_pixels(seconds, 0.0)[0]
        curves.append(_segment((x, y0), (x, y0 + 10), _KEY_COLOR, 2.0))
    curves.append(_polyline(to_pixels(times, speeds), SPEED_COLOR, 2.5))
    graph = Scene(size=(width, height), background="#ffffff",
                  camera=Camera(mode="2d", bounds=(0.0, 0.0, float(width), float(height))),
                  overlays=Overlays(control_points=False, control_graph=False),
                  curves=curves)
    labels = {
        "ticks_x": [(float(s), float(to_pixels(s, 0.0)[0])) for s in ticks_x],
        "ticks_y": [(float(v), float(to_pixels(motion.start, v)[1])) for v in ticks_y],
        "plot": (x0, y0, x1, y1), "y_range": y_range, "times": times, "speeds": speeds,
        "to_pixels": to_pixels,
    }
    return graph, labels


def speed_plot(scene: Scene, size: Sequence[int] = (800, 400)) -> Image.Image:
    """The velocity graph of the scene's animation: speed over time, as an RGB image.

    Marks on the time axis show the key times. Drawn like :func:`basis_plot`: lines by
    :func:`viewer.gl.renderer.render`, text by Pillow.

    Examples
    --------
    >>> speed_plot(Scene.demo()).size                          # doctest: +SKIP
    (800, 400)
    """
    from viewer.gl.renderer import render

    graph, labels = speed_scene(scene, size)
    image = render(graph)
    _plot_text(image, labels, "time (s)", "speed (units/s)",
               f"speed along curves[{scene.animation.curve}]")
    return image
